//! Flutter-shutter codes: the [`Code`] type, `α(t) = Σ_k α_k 1_[kΔt, (k+1)Δt)(t)` (III.3),
//! its norms and limits, and its text parser.

use crate::error::{FlutterError, Result};
use photonlab_core::number::Num;

/// The longest code accepted, in slots: the cap of the code design (`design::MAX_DESIGN_LEN`).
///
/// Not a theoretical limit but a bound on the cost of what follows: the SNR of a code is an
/// integral of `|α̂|⁻²` over the band (Thm III.1.3), whose evaluation grows about with the
/// square of `L`, so that every accepted code is evaluated quickly.
/// Enforced wherever a [`Code`] is built ([`Code::new`], [`parse_coeffs`], hence every code
/// file and built-in code).
pub const MAX_CODE_LENGTH: usize = 4096;

/// The largest code file read, in bytes (16 MiB): far more than [`MAX_CODE_LENGTH`]
/// coefficients need with comments, and a bound on what a device or a runaway file costs.
pub const MAX_CODE_FILE_BYTES: u64 = 16 << 20;

/// A numerical (or analog) flutter-shutter code: gains `α_0..α_{L-1}` applied on consecutive
/// time slots of length `Δt` (time in the unit in which velocities are pixels per unit).
///
/// Invariant (checked by [`Code::new`]): at least one coefficient, all finite, not all
/// zero; `Δt` finite and positive.
#[derive(Clone, Debug, PartialEq)]
pub struct Code {
    coeffs: Vec<f64>,
    dt: f64,
}

impl Code {
    /// Builds a code from its coefficients and its time step `Δt`.
    ///
    /// ```
    /// use photonlab_flutter::Code;
    /// let c = Code::new(vec![1.0, 0.0, 1.0, 1.0], 0.5).unwrap();
    /// assert_eq!((c.coeffs().len(), c.dt()), (4, 0.5));
    /// assert!(Code::new(vec![], 1.0).is_err());
    /// ```
    pub fn new(coeffs: Vec<f64>, dt: f64) -> Result<Self> {
        check_dt(dt)?;
        check_coeffs(&coeffs)?;
        Ok(Code { coeffs, dt })
    }

    /// The coefficients `α_k`.
    ///
    /// ```
    /// use photonlab_flutter::Code;
    /// let c = Code::new(vec![0.5, 1.0, 0.0], 2.0)?;
    /// assert_eq!(c.coeffs(), &[0.5, 1.0, 0.0]);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn coeffs(&self) -> &[f64] {
        &self.coeffs
    }

    /// The time step `Δt` (slot length).
    ///
    /// ```
    /// use photonlab_flutter::Code;
    /// assert_eq!(Code::new(vec![1.0], 0.25)?.dt(), 0.25);
    /// assert!(Code::new(vec![1.0], 0.0).is_err());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// The number of slots `L`.
    ///
    /// ```
    /// use photonlab_flutter::{BuiltinCode, Code};
    /// assert_eq!(Code::new(vec![1.0, 0.0, 1.0], 1.0)?.len(), 3);
    /// assert_eq!(BuiltinCode::Agrawal.code(1.0)?.len(), 52);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn len(&self) -> usize {
        self.coeffs.len()
    }

    /// Always false (a code has at least one slot); present for API symmetry.
    ///
    /// ```
    /// use photonlab_flutter::Code;
    /// let c = Code::new(vec![1.0, 0.0], 1.0)?;
    /// assert_eq!(c.is_empty(), c.len() == 0);
    /// assert!(!c.is_empty());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn is_empty(&self) -> bool {
        self.coeffs.is_empty()
    }

    /// The same coefficients with another time step.
    ///
    /// ```
    /// use photonlab_flutter::Code;
    /// let c = Code::new(vec![1.0, -1.0, 2.0], 1.0)?;
    /// let d = c.with_dt(0.5)?;
    /// assert_eq!((d.coeffs(), d.dt()), (c.coeffs(), 0.5));
    /// assert_eq!(d.l1_norm(), 0.5 * c.l1_norm()); // the norms scale with Δt
    /// assert!(c.with_dt(-1.0).is_err());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn with_dt(&self, dt: f64) -> Result<Self> {
        Code::new(self.coeffs.clone(), dt)
    }

    /// The code multiplied by `lambda ≠ 0` (the numerical SNR is invariant, Thm III.1.3 remark).
    ///
    /// ```
    /// use photonlab_flutter::{gain_vs_best_snapshot, BuiltinCode, Code, ShutterKind};
    /// let c = Code::new(vec![1.0, -1.0, 2.0], 0.5)?;
    /// assert_eq!(c.scaled(-2.0)?.coeffs(), &[-2.0, 2.0, -4.0]);
    /// assert!(c.scaled(0.0).is_err()); // an all-zero code
    /// // The numerical SNR does not depend on the scale.
    /// let a = BuiltinCode::Agrawal.code(1.0)?;
    /// let g = gain_vs_best_snapshot(&a, 1.0, ShutterKind::Numerical)?;
    /// let g3 = gain_vs_best_snapshot(&a.scaled(3.0)?, 1.0, ShutterKind::Numerical)?;
    /// assert!((g3 / g - 1.0).abs() < 1e-9);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn scaled(&self, lambda: f64) -> Result<Self> {
        Code::new(self.coeffs.iter().map(|a| a * lambda).collect(), self.dt)
    }

    /// `∫α = Δt Σ α_k` (III.3): the total gain, `α̂(0)`. A flat landscape of level `u` is
    /// acquired as `u ∫α`, so an acquisition divided by it reads like the landscape.
    ///
    /// ```
    /// use photonlab_flutter::Code;
    /// let c = Code::new(vec![1.0, -0.5, 1.0], 0.5).unwrap();
    /// assert_eq!(c.integral(), 0.75);
    /// assert_eq!(c.l1_norm(), 1.25);
    /// ```
    pub fn integral(&self) -> f64 {
        self.coeffs.iter().sum::<f64>() * self.dt
    }

    /// `‖α‖₁ = Δt Σ |α_k|` (the analog noise factor, Thm IV.1.2; also the sup of `|α̂|`).
    ///
    /// ```
    /// use photonlab_flutter::Code;
    /// let c = Code::new(vec![1.0, -2.0, 0.5], 0.5)?;
    /// let sum_abs: f64 = c.coeffs().iter().map(|a| a.abs()).sum();
    /// assert_eq!(c.l1_norm(), c.dt() * sum_abs);
    /// assert_eq!(c.l1_norm(), 1.75);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn l1_norm(&self) -> f64 {
        self.dt * self.coeffs.iter().map(|a| a.abs()).sum::<f64>()
    }

    /// `‖α‖₂² = Δt Σ α_k²` (the numerical noise factor, Thm III.1.3).
    ///
    /// ```
    /// use photonlab_flutter::{BuiltinCode, Code};
    /// let c = Code::new(vec![1.0, -2.0, 0.5], 0.5)?;
    /// assert_eq!(c.l2_norm_sq(), 0.5 * (1.0 + 4.0 + 0.25));
    /// // For a binary code the two noise factors agree.
    /// let b = BuiltinCode::Agrawal.code(0.5)?;
    /// assert_eq!(b.l2_norm_sq(), b.l1_norm());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn l2_norm_sq(&self) -> f64 {
        self.dt * self.coeffs.iter().map(|a| a * a).sum::<f64>()
    }

    /// True when every gain lies in `[0, 1]`, the codes an analog shutter can realise (ch. IV).
    ///
    /// ```
    /// use photonlab_flutter::{BuiltinCode, Code};
    /// assert!(Code::new(vec![0.0, 0.5, 1.0], 1.0)?.is_analog());
    /// assert!(!Code::new(vec![1.0, 1.5], 1.0)?.is_analog());
    /// assert!(BuiltinCode::Agrawal.code(1.0)?.is_analog()); // binary gains
    /// assert!(!BuiltinCode::Random.code(1.0)?.is_analog()); // negative gains
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn is_analog(&self) -> bool {
        self.coeffs.iter().all(|a| (0.0..=1.0).contains(a))
    }

    /// The gain `α(t)` at time `t` (zero outside `[0, LΔt)`).
    ///
    /// ```
    /// use photonlab_flutter::Code;
    /// let c = Code::new(vec![1.0, -2.0, 0.5], 0.5)?;
    /// assert_eq!((c.gain_at(0.6), c.gain_at(1.6), c.gain_at(-0.1)), (-2.0, 0.0, 0.0));
    /// assert!((c.l2_norm_sq() - 0.5 * 5.25).abs() < 1e-15); // Δt Σ α_k²
    /// assert!(!c.is_analog()); // gains outside [0, 1]
    /// # Ok::<(), photonlab_flutter::FlutterError>(())
    /// ```
    pub fn gain_at(&self, t: f64) -> f64 {
        if t.is_nan() || t < 0.0 {
            return 0.0;
        }
        let k = (t / self.dt).floor();
        if k < self.coeffs.len() as f64 {
            self.coeffs[k as usize]
        } else {
            0.0
        }
    }
}

/// The largest coefficient magnitude a code may have: the SNR squares sums of up to
/// [`MAX_CODE_LENGTH`] of them, which must stay finite (`--evaluate 1e308` read "non-finite
/// modulus at xi = 0").
pub const MAX_COEFFICIENT: f64 = 1e100;

pub(crate) fn check_dt(dt: f64) -> Result<()> {
    if dt.is_finite() && dt > 0.0 {
        Ok(())
    } else {
        Err(FlutterError::param(
            "dt",
            format!(
                "the time step must be a finite positive number, got {dt}",
                dt = Num(dt)
            ),
        ))
    }
}

fn check_coeffs(coeffs: &[f64]) -> Result<()> {
    if coeffs.is_empty() {
        return Err(FlutterError::invalid_code("the code has no coefficient"));
    }
    if coeffs.len() > MAX_CODE_LENGTH {
        return Err(FlutterError::invalid_code(too_long(
            &coeffs.len().to_string(),
        )));
    }
    if let Some((k, a)) = coeffs.iter().enumerate().find(|(_, a)| !a.is_finite()) {
        return Err(FlutterError::invalid_code(format!(
            "coefficient {k} is {a}; every coefficient must be a finite number",
            a = Num(*a)
        )));
    }
    if let Some((k, a)) = coeffs
        .iter()
        .enumerate()
        .find(|(_, a)| a.abs() > MAX_COEFFICIENT)
    {
        return Err(FlutterError::invalid_code(format!(
            "coefficient {k} is {a:e}; coefficients are at most {MAX_COEFFICIENT:e} in \
             magnitude (the spectra square their sums): divide the code, whose gain does not \
             depend on its scale"
        )));
    }
    if coeffs.iter().all(|&a| a == 0.0) {
        return Err(FlutterError::invalid_code(
            "all coefficients are zero: the shutter never lets light in",
        ));
    }
    Ok(())
}

fn too_long(count: &str) -> String {
    format!(
        "{count} coefficients; a code has at most {MAX_CODE_LENGTH} (the cost of its SNR grows \
         with the square of its length)"
    )
}

/// Parses one number of a text input, with the reason it is refused: not a number, or not
/// finite (`nan`, `inf`, or out of the range of a double such as `1e400`). The token is
/// echoed in double quotes: backticks in the libraries' messages name parameters, which the
/// CLI turns into flags (`velocity` → `--velocity`), and a user's `x` must not read as a flag.
pub(crate) fn parse_finite(token: &str) -> std::result::Result<f64, String> {
    let shown = truncate(token, 40);
    let value: f64 = token
        .replace('\u{2212}', "-")
        .parse()
        .map_err(|_| format!("\"{shown}\" is not a number"))?;
    if value.is_finite() {
        return Ok(value);
    }
    let lower = token.to_ascii_lowercase();
    if value.is_infinite() && !lower.contains("inf") {
        Err(format!(
            "\"{shown}\" is out of the range of a double (magnitude at most {:e})",
            f64::MAX
        ))
    } else {
        Err(format!("\"{shown}\" is not a finite number"))
    }
}

/// Parses a list of coefficients: numbers separated by whitespace, commas, semicolons or
/// newlines; `#` starts a comment running to the end of the line. The Unicode minus sign
/// `−` is accepted. At most [`MAX_CODE_LENGTH`] numbers; every one finite, not all zero.
/// Never panics, whatever the input; stops at the first number past the cap.
///
/// ```
/// use photonlab_flutter::parse_coeffs;
/// assert_eq!(parse_coeffs("1, 0; 0.5\t-2 # comment")?, vec![1.0, 0.0, 0.5, -2.0]);
/// assert!(parse_coeffs("1, x").is_err());
/// assert!(parse_coeffs("0 0 0").is_err()); // all zero: no light
/// # Ok::<(), photonlab_flutter::FlutterError>(())
/// ```
pub fn parse_coeffs(text: &str) -> Result<Vec<f64>> {
    let mut out = Vec::new();
    for (line_no, line) in text.lines().enumerate() {
        let body = line.split('#').next().unwrap_or("");
        for token in body
            .split(|c: char| c.is_whitespace() || c == ',' || c == ';')
            .filter(|t| !t.is_empty())
        {
            let value = parse_finite(token).map_err(|why| {
                FlutterError::invalid_code(format!("line {}: {why}", line_no + 1))
            })?;
            if out.len() == MAX_CODE_LENGTH {
                return Err(FlutterError::invalid_code(too_long(&format!(
                    "more than {MAX_CODE_LENGTH}"
                ))));
            }
            out.push(value);
        }
    }
    check_coeffs(&out)?;
    Ok(out)
}

/// `s`, cut to `n` characters with an ellipsis (for echoing user text in errors).
pub(crate) fn truncate(s: &str, n: usize) -> String {
    if s.chars().count() <= n {
        s.to_string()
    } else {
        let head: String = s.chars().take(n).collect();
        format!("{head}…")
    }
}

#[allow(clippy::unwrap_used)]
#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn norms() {
        let c = Code::new(vec![1.0, -2.0, 0.5], 0.5).unwrap();
        assert!((c.l1_norm() - 1.75).abs() < 1e-15);
        assert!((c.l2_norm_sq() - 0.5 * 5.25).abs() < 1e-15);
        assert!(!c.is_analog());
        assert!(Code::new(vec![0.0, 1.0, 0.3], 1.0).unwrap().is_analog());
        assert_eq!(c.gain_at(0.6), -2.0);
        assert_eq!(c.gain_at(1.6), 0.0);
        assert_eq!(c.gain_at(-0.1), 0.0);
    }

    #[test]
    fn parser_accepts_separators_and_comments() {
        let v = parse_coeffs("# header\n1, 0;0.5\t−2 # trailing\n\n3e-1").unwrap();
        assert_eq!(v, vec![1.0, 0.0, 0.5, -2.0, 0.3]);
    }

    #[test]
    fn bad_codes_are_refused() {
        for bad in [
            "",
            "  # only a comment",
            "1,x,2",
            "0,0,0",
            "nan",
            "1,inf",
            "1,,NaN",
        ] {
            assert!(parse_coeffs(bad).is_err(), "{bad:?}");
        }
        assert!(Code::new(vec![1.0], 0.0).is_err());
        assert!(Code::new(vec![1.0], -1.0).is_err());
        assert!(Code::new(vec![1.0], f64::NAN).is_err());
        assert!(Code::new(vec![], 1.0).is_err());
    }

    proptest! {
        #[test]
        fn parser_never_panics_on_strings(s in ".{0,200}") {
            let _ = parse_coeffs(&s);
        }

        #[test]
        fn parser_never_panics_on_bytes(b in proptest::collection::vec(any::<u8>(), 0..200)) {
            let s = String::from_utf8_lossy(&b);
            let _ = parse_coeffs(&s);
        }

        #[test]
        fn parser_round_trips(v in proptest::collection::vec(-1e6f64..1e6, 1..60)) {
            prop_assume!(v.iter().any(|&x| x != 0.0));
            let text = v.iter().map(|x| format!("{x:e}")).collect::<Vec<_>>().join(", ");
            prop_assert_eq!(parse_coeffs(&text).unwrap(), v);
        }
    }
}
