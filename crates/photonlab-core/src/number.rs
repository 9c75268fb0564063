//! Numbers in messages as people read them: `1e308`, not a 309-digit integer.

use std::fmt;

/// An `f64` that displays as people read it: Rust's shortest round-trip digits (of the `f32`
/// when the value is exactly one, so a value read from a single-precision field shows the
/// digits stored), in exponent form (`1e308`, `2.5e-7`) when the plain form would be long
/// (|x| ≥ 1e15 or 0 < |x| < 1e-5), because `{}` writes every integer digit of 1e308 and
/// every leading zero of 1e-300.
///
/// ```
/// use photonlab_core::number::Num;
/// assert_eq!(Num(1e308).to_string(), "1e308");
/// assert_eq!(Num(-2.5e-7).to_string(), "-2.5e-7");
/// assert_eq!(Num(1.5).to_string(), "1.5");
/// assert_eq!(Num(123456.0).to_string(), "123456");
/// assert_eq!(Num(f64::NAN).to_string(), "NaN");
/// assert_eq!(Num(f64::from(0.95_f32)).to_string(), "0.95");
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Num(pub f64);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let x = self.0;
        let a = x.abs();
        let exponent = x.is_finite() && (a >= 1e15 || (a > 0.0 && a < 1e-5));
        // A value that is exactly a single-precision number (what files such as FLIR records
        // store) is written with that number's digits: the digits the file holds.
        let single = x as f32;
        match (exponent, f64::from(single) == x) {
            (true, true) => write!(f, "{single:e}"),
            (true, false) => write!(f, "{x:e}"),
            (false, true) => write!(f, "{single}"),
            (false, false) => write!(f, "{x}"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Num;

    #[test]
    fn long_numbers_take_the_exponent_form_and_others_stay_plain() {
        for (x, want) in [
            (1e308, "1e308"),
            (f64::MAX, "1.7976931348623157e308"),
            (1e15, "1e15"),
            (999_999_999_999_999.0, "999999999999999"),
            (1e-5, "0.00001"),
            (9.9e-6, "9.9e-6"),
            (f64::MIN_POSITIVE, "2.2250738585072014e-308"),
            (0.0, "0"),
            (-0.0, "-0"),
            (1e6, "1000000"),
            (0.1 + 0.2, "0.30000000000000004"),
            (f64::INFINITY, "inf"),
            (f64::from(292.15_f32) - 273.15, "18.999993896484398"),
            (f64::from(18.999994_f32), "18.999994"),
            (f64::from(1e-7_f32), "1e-7"),
            (f64::NEG_INFINITY, "-inf"),
        ] {
            assert_eq!(Num(x).to_string(), want, "{x:?}");
        }
    }
}
