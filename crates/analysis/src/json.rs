//! Conventions shared by every JSON record of the toolkit (docs/SCHEMAS.md).
//!
//! * The first key of a record is `schema_version` ([`SCHEMA_VERSION`]).
//! * A limit that does not exist because nothing bounds the quantity (α with the exact
//!   FOH inverse, a rate with no boundary) is the string `"unbounded"`: use
//!   [`Limit`] or `#[serde(with = "haptic_iss_analysis::json::unbounded")]` on an `f64`
//!   that is `+∞` in that case.
//! * A value that does not apply to the request (a compensator's coefficients when there
//!   is none, a controller option the controller does not take) is `null` (`Option::None`).

pub use haptic_iss_core::SCHEMA_VERSION;
use serde::{Deserialize, Serialize};

/// A bound that may be absent because nothing limits the quantity.
/// Serialized as a number, or as the string `"unbounded"`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Limit {
    /// A finite bound.
    Value(f64),
    /// Nothing bounds the quantity.
    Unbounded(Unbounded),
}

/// The word `"unbounded"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Unbounded {
    /// `"unbounded"`.
    Unbounded,
}

impl Limit {
    /// `Value(x)` for finite `x`, `Unbounded` for `+∞` (and for `−∞`, read as "no lower bound").
    pub fn from_f64(x: f64) -> Self {
        if x.is_finite() {
            Limit::Value(x)
        } else {
            Limit::Unbounded(Unbounded::Unbounded)
        }
    }

    /// The bound as `f64`, `+∞` when unbounded.
    pub fn to_f64(self) -> f64 {
        match self {
            Limit::Value(x) => x,
            Limit::Unbounded(_) => f64::INFINITY,
        }
    }
}

/// `serde(with = ...)` for an `f64` field whose infinity means "no limit".
pub mod unbounded {
    use super::Limit;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    /// Writes a finite value as a number and an infinite one as `"unbounded"`.
    pub fn serialize<S: Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
        Limit::from_f64(*x).serialize(s)
    }

    /// Reads a number, or `"unbounded"` as `+∞`.
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        Limit::deserialize(d).map(Limit::to_f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Serialize, Deserialize)]
    struct R {
        #[serde(with = "unbounded")]
        alpha: f64,
    }

    #[test]
    fn infinity_is_the_word_unbounded_and_reads_back() {
        let inf = serde_json::to_string(&R { alpha: f64::INFINITY }).unwrap();
        assert_eq!(inf, r#"{"alpha":"unbounded"}"#);
        let back: R = serde_json::from_str(&inf).unwrap();
        assert!(back.alpha.is_infinite());
        let v = serde_json::to_string(&R { alpha: 452.5 }).unwrap();
        assert_eq!(v, r#"{"alpha":452.5}"#);
    }
}
