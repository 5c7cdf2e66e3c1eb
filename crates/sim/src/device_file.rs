//! Device TOML files: a `[device]` table (`mass_kg`, `damping_ns_per_m`, `coulomb_n`,
//! the parameters of eq 40) and an optional free-form `[identification]` table saying
//! where the numbers came from (method, log, errors). `haptic-iss identify
//! --save-device` and Python's `identify(save_device=...)` write them; every command's
//! `--device-file` and Python's `load_device` read them.
//!
//! ```toml
//! [device]
//! mass_kg = 0.285
//! damping_ns_per_m = 0.739
//! coulomb_n = 0.243
//! ```

use crate::scenario::{toml_error_message, DeviceToml};
use haptic_iss_core::{DeviceParams, ParamError};
use serde::{Deserialize, Serialize};

/// The contents of a device file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DeviceFile {
    /// The parameters (`coulomb_n` may be left out: 0).
    pub device: DeviceToml,
    /// Provenance (method, relative error, log file …); not read by the tools.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub identification: Option<toml::Table>,
}

/// Why a device file was refused.
#[derive(Debug, Clone, PartialEq)]
pub enum DeviceFileError {
    /// Not TOML, or not the tables above: `" line N (`the line`): message"`.
    Syntax(String),
    /// A parameter out of its range, as [`DeviceParams::new`] says.
    Param(ParamError),
}

impl DeviceFile {
    /// The file of `device`, with `identification` as its provenance table.
    pub fn new(device: DeviceParams, identification: Option<toml::Table>) -> Self {
        Self {
            device: DeviceToml {
                mass_kg: device.mass_kg(),
                damping_ns_per_m: device.damping_ns_per_m(),
                coulomb_n: device.coulomb_n(),
            },
            identification,
        }
    }

    /// Parses a file's text and validates its device.
    pub fn parse(text: &str) -> Result<(Self, DeviceParams), DeviceFileError> {
        let file: DeviceFile =
            toml::from_str(text).map_err(|e| DeviceFileError::Syntax(toml_error_message(text, &e)))?;
        let device = file.device().map_err(DeviceFileError::Param)?;
        Ok((file, device))
    }

    /// The validated device of the `[device]` table.
    pub fn device(&self) -> Result<DeviceParams, ParamError> {
        let d = self.device;
        DeviceParams::new(d.mass_kg, d.damping_ns_per_m, d.coulomb_n)
    }

    /// The file's text (the `[device]` table first). Every `f64` is written in its
    /// shortest round-trip form, so [`parse`](Self::parse) gives the same device to the bit.
    pub fn to_toml(&self) -> Result<String, toml::ser::Error> {
        toml::to_string_pretty(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_written_file_reads_back_to_the_bit_with_its_provenance() {
        let device = DeviceParams::new(0.1 + 0.2, 1.0 / 3.0, 0.0).unwrap();
        let mut provenance = toml::Table::new();
        provenance.insert("method".into(), toml::Value::String("output-error".into()));
        let text = DeviceFile::new(device, Some(provenance.clone())).to_toml().unwrap();
        assert!(text.starts_with("[device]\n"), "{text}");
        let (file, read) = DeviceFile::parse(&text).unwrap();
        assert_eq!(read.mass_kg().to_bits(), (0.1f64 + 0.2).to_bits());
        assert_eq!(read.damping_ns_per_m().to_bits(), (1.0f64 / 3.0).to_bits());
        assert_eq!(file.identification, Some(provenance));
    }

    #[test]
    fn coulomb_may_be_left_out_and_bad_files_are_named() {
        let (_, d) = DeviceFile::parse("[device]\nmass_kg = 0.2\ndamping_ns_per_m = 1.5\n").unwrap();
        assert_eq!((d.mass_kg(), d.damping_ns_per_m(), d.coulomb_n()), (0.2, 1.5, 0.0));
        match DeviceFile::parse("[device]\nmass_kg = \"heavy\"\ndamping_ns_per_m = 1\n") {
            Err(DeviceFileError::Syntax(m)) => assert!(m.starts_with(" line 2 (`mass_kg = \"heavy\"`)"), "{m}"),
            other => panic!("{other:?}"),
        }
        match DeviceFile::parse("[device]\nmass_kg = 0.2\ndamping_ns_per_m = 1\nspring = 3\n") {
            Err(DeviceFileError::Syntax(m)) => assert!(m.contains("spring"), "{m}"),
            other => panic!("{other:?}"),
        }
        match DeviceFile::parse("[device]\nmass_kg = -0.2\ndamping_ns_per_m = 1\n") {
            Err(DeviceFileError::Param(e)) => assert_eq!((e.field, e.value), ("mass_kg", -0.2)),
            other => panic!("{other:?}"),
        }
    }
}
