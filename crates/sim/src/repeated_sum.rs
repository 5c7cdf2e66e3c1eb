//! A floating-point sum that adds the same addend (or two in turn) `n` times, to the bit
//! as the loop `for k in 0..n { s += c[k % 2] }`, in a few steps per binade of `s`.
//!
//! The metrics of a stretch of samples at rest add the same numbers sample after sample
//! (the squared force error, the interval, the forces); the loop is a chain of additions,
//! one rounding each, and at 6 000 samples a run it was the slowest part of the stretch.
//!
//! Inside a binade `[2^e, 2^(e+1))` of `s` every representable number is a multiple of
//! `u = 2^(e−52)`, so `s + c` rounds to `s + round(c/u)·u` wherever that stays at least
//! `u` below the binade's end, whatever `s` is, except for a tie (`c/u` an odd multiple
//! of ½, where the rounding to even depends on `s`). So, with `S = s/u` and `D = round(c/u)`
//! integers, `J` additions give `(S + J·D)·u` exactly while `S + J·D ≤ 2^53 − 1`; the sum
//! then crosses into the next binade by one ordinary addition. Anything else (a tie, a
//! zero or subnormal `s`, addends of the other sign than `s`, infinities, NaN) takes
//! ordinary additions: the result is the loop's in every case.

/// `2^53`: the units `u` in a binade's end, `2^(e+1)`.
const BINADE_UNITS: u64 = 1 << 53;

/// `c` in units of `u` rounded to nearest, when that rounding does not tie and the
/// units are few enough for exact integers.
#[inline]
fn units(c: f64, u: f64) -> Option<u64> {
    let q = c / u; // exact: `u` is a power of two, and q ≥ 0 (a tiny q underflows to < ½)
    if q.is_nan() || q >= 4_503_599_627_370_496.0 {
        return None; // ≥ 2^52 (or NaN): leave to an ordinary addition
    }
    let whole = q.floor();
    let frac = q - whole; // exact
    if frac == 0.5 {
        return None;
    }
    Some(whole as u64 + u64::from(frac > 0.5))
}

/// `s` after `n` additions `s += addends[k % 2]`, `k = 0, 1, …`, rounded as each
/// addition rounds (see the module docs).
pub(crate) fn add_repeated(mut s: f64, addends: [f64; 2], n: u64) -> f64 {
    if n > 0 && addends[0] == 0.0 && addends[1] == 0.0 && s.to_bits() != (-0.0f64).to_bits() {
        // ±0 leaves every sum but −0 as it is (a NaN too, to the bit).
        return s;
    }
    let mut done = 0u64;
    while done < n {
        // The next addend first: `order[0]` is added at step `done`.
        let order = if done % 2 == 0 {
            addends
        } else {
            [addends[1], addends[0]]
        };
        // Work with magnitudes: rounding to nearest is symmetric under negation.
        let sign = if s < 0.0 { -1.0 } else { 1.0 };
        let (m, c0, c1) = (sign * s, sign * order[0], sign * order[1]);
        let fast = (f64::MIN_POSITIVE..f64::INFINITY).contains(&m) && c0 >= 0.0 && c1 >= 0.0;
        let block = if fast {
            // u = 2^(e−52) for m in [2^e, 2^(e+1)).
            let u = f64::from_bits((m.to_bits() >> 52).saturating_sub(52) << 52);
            match (u > 0.0).then(|| (units(c0, u), units(c1, u))) {
                Some((Some(d0), Some(d1))) => Some((u, m / u, d0, d1)),
                _ => None,
            }
        } else {
            None
        };
        let Some((u, units_now, d0, d1)) = block else {
            s += order[0];
            done += 1;
            continue;
        };
        // `units_now` is an integer in [2^52, 2^53): exact as u64.
        let start = units_now as u64;
        let room = BINADE_UNITS - 1 - start;
        let left = n - done;
        let pair = d0 + d1;
        let steps = match room.checked_div(pair) {
            None => left, // both addends round to nothing: nothing changes any more
            Some(pairs) => {
                let single = u64::from(room - pairs * pair >= d0);
                (2 * pairs + single).min(left)
            }
        };
        if steps == 0 {
            // At the binade's end: one ordinary addition crosses it.
            s += order[0];
            done += 1;
            continue;
        }
        let total = steps.div_ceil(2) * d0 + (steps / 2) * d1;
        // < 2^53 units of u: exact, and so is the product by the power of two u.
        s = sign * ((start + total) as f64 * u);
        done += steps;
    }
    s
}

#[cfg(test)]
mod tests {
    use super::add_repeated;

    fn by_loop(mut s: f64, c: [f64; 2], n: u64) -> f64 {
        for k in 0..n {
            s += c[(k % 2) as usize];
        }
        s
    }

    fn same(a: f64, b: f64) -> bool {
        a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
    }

    #[test]
    fn equals_the_loop_to_the_bit() {
        let mut z = 0x2545_F491_4F6C_DD1Du64;
        let mut next = move || {
            z ^= z << 13;
            z ^= z >> 7;
            z ^= z << 17;
            z
        };
        let mut unit = move || (next() >> 11) as f64 / (1u64 << 53) as f64;
        let special = [
            0.0,
            -0.0,
            f64::MIN_POSITIVE,
            5e-324,
            -5e-324,
            f64::MAX,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            1.0,
            0.5,
            0.25,
            1.5,
            -1.0,
            3.0,
        ];
        for case in 0..20_000 {
            let pick = |r: f64, scale: f64| (r - 0.3) * scale;
            let scale_s = 10f64.powi((unit() * 24.0) as i32 - 12);
            let scale_c = 10f64.powi((unit() * 24.0) as i32 - 12);
            let mut s = pick(unit(), scale_s);
            let mut c = [pick(unit(), scale_c), pick(unit(), scale_c)];
            match case % 7 {
                0 => c[1] = c[0],
                1 => s = special[(unit() * special.len() as f64) as usize],
                2 => c[0] = special[(unit() * special.len() as f64) as usize],
                // Ties: c half a unit of s's binade, or an odd number of halves.
                3 => {
                    let u = f64::from_bits((s.abs().to_bits() >> 52).saturating_sub(52) << 52);
                    c[0] = u * (0.5 + (unit() * 5.0).floor());
                    c[1] = if unit() < 0.5 { c[0] } else { u * 0.5 };
                }
                // The metrics' case: a positive sum growing by positive addends.
                4 => {
                    s = s.abs();
                    c = [c[0].abs(), c[1].abs()];
                }
                5 => {
                    s = -s.abs();
                    c = [-c[0].abs(), -c[1].abs()];
                }
                _ => {}
            }
            let n = match case % 50 {
                0..=9 => (unit() * 10.0) as u64,
                10 => (unit() * 100_000.0) as u64,
                _ => (unit() * 7000.0) as u64,
            };
            let (want, got) = (by_loop(s, c, n), add_repeated(s, c, n));
            assert!(
                same(want, got),
                "s = {s:e}, c = {c:?}, n = {n}: loop {want:e}, closed form {got:e}"
            );
        }
    }

    #[test]
    fn crosses_binades_and_stalls_as_the_loop_does() {
        // From 1 by 0.1: crosses many binades; by 2^-60 from 1: never moves (c < u/2).
        for (s, c, n) in [
            (1.0, [0.1, 0.1], 300_000u64),
            (1.0, [2f64.powi(-60), 2f64.powi(-60)], 1000),
            (1.0, [2f64.powi(-53), 2f64.powi(-53)], 1000), // a tie every step
            (0.0, [0.002, 0.002], 9500),
            (1e-300, [3e-301, 1e-300], 12_345),
        ] {
            assert!(same(by_loop(s, c, n), add_repeated(s, c, n)), "s = {s}, c = {c:?}");
        }
    }
}
