//! Flutter-shutter codes: `α(t) = Σ_k α_k 1_[kΔt, (k+1)Δt)(t)` (III.3), the built-in tables
//! of the thesis (ch. VIII §1.9) and parsing codes from text.

use crate::discretize::{discretize, mip_ideal_beta_hat, sinc_beta_hat, SlotPhase};
use crate::error::{FlutterError, Result};
use photonlab_core::CoreError;
use std::path::Path;

/// The longest code accepted, in slots: the cap of the code design (`design::MAX_DESIGN_LEN`).
///
/// Not a theoretical limit but a bound on the cost of what follows: the SNR of a code is an
/// integral of `|α̂|⁻²` over the band (Thm III.1.3), whose evaluation grows about with the
/// square of `L` (L = 10 000 took 26 s), so every accepted code is evaluated in seconds.
/// Enforced wherever a [`Code`] is built ([`Code::new`], [`parse_coeffs`], [`resolve_code`]).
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
    pub fn new(coeffs: Vec<f64>, dt: f64) -> Result<Self> {
        check_dt(dt)?;
        check_coeffs(&coeffs)?;
        Ok(Code { coeffs, dt })
    }

    /// The coefficients `α_k`.
    pub fn coeffs(&self) -> &[f64] {
        &self.coeffs
    }

    /// The time step `Δt` (slot length).
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// The number of slots `L`.
    pub fn len(&self) -> usize {
        self.coeffs.len()
    }

    /// Always false (a code has at least one slot); present for API symmetry.
    pub fn is_empty(&self) -> bool {
        self.coeffs.is_empty()
    }

    /// The same coefficients with another time step.
    pub fn with_dt(&self, dt: f64) -> Result<Self> {
        Code::new(self.coeffs.clone(), dt)
    }

    /// The code multiplied by `lambda ≠ 0` (the numerical SNR is invariant, Thm III.1.3 remark).
    pub fn scaled(&self, lambda: f64) -> Result<Self> {
        Code::new(self.coeffs.iter().map(|a| a * lambda).collect(), self.dt)
    }

    /// `‖α‖₁ = Δt Σ |α_k|` (the analog noise factor, Thm IV.1.2; also the sup of `|α̂|`).
    pub fn l1_norm(&self) -> f64 {
        self.dt * self.coeffs.iter().map(|a| a.abs()).sum::<f64>()
    }

    /// `‖α‖₂² = Δt Σ α_k²` (the numerical noise factor, Thm III.1.3).
    pub fn l2_norm_sq(&self) -> f64 {
        self.dt * self.coeffs.iter().map(|a| a * a).sum::<f64>()
    }

    /// True when every gain lies in `[0, 1]`, the codes an analog shutter can realise (ch. IV).
    pub fn is_analog(&self) -> bool {
        self.coeffs.iter().all(|a| (0.0..=1.0).contains(a))
    }

    /// The gain `α(t)` at time `t` (zero outside `[0, LΔt)`).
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

fn check_dt(dt: f64) -> Result<()> {
    if dt.is_finite() && dt > 0.0 {
        Ok(())
    } else {
        Err(FlutterError::param(
            "dt",
            format!("the time step must be a finite positive number, got {dt}"),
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
            "coefficient {k} is {a}; every coefficient must be a finite number"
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
/// finite (`nan`, `inf`, or out of the range of a double such as `1e400`).
pub(crate) fn parse_finite(token: &str) -> std::result::Result<f64, String> {
    let shown = truncate(token, 40);
    let value: f64 = token
        .replace('\u{2212}', "-")
        .parse()
        .map_err(|_| format!("`{shown}` is not a number"))?;
    if value.is_finite() {
        return Ok(value);
    }
    let lower = token.to_ascii_lowercase();
    if value.is_infinite() && !lower.contains("inf") {
        Err(format!(
            "`{shown}` is out of the range of a double (magnitude at most {:e})",
            f64::MAX
        ))
    } else {
        Err(format!("`{shown}` is not a finite number"))
    }
}

/// Parses a list of coefficients: numbers separated by whitespace, commas, semicolons or
/// newlines; `#` starts a comment running to the end of the line. The Unicode minus sign
/// `−` is accepted. At most [`MAX_CODE_LENGTH`] numbers; every one finite, not all zero.
/// Never panics, whatever the input; stops at the first number past the cap.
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

fn truncate(s: &str, n: usize) -> String {
    if s.chars().count() <= n {
        s.to_string()
    } else {
        let head: String = s.chars().take(n).collect();
        format!("{head}…")
    }
}

/// The codes of the thesis (ch. VIII §1.9), plus the generated ideal motion-invariant code.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BuiltinCode {
    /// `(1, 0, …, 0)`, L = 52: a snapshot of exposure `Δt`.
    Snapshot,
    /// `(1, …, 1)`, L = 52: a snapshot of exposure `52 Δt`.
    Accumulation,
    /// The binary code of Agrawal, Raskar and Tumblin (2006), L = 52.
    Agrawal,
    /// The thesis' random code, uniform on `[-1, 1]`, L = 52.
    Random,
    /// The thesis' motion-invariant code, L = 52 (ch. VIII §1.9, code 5 of the IPOL 2012
    /// simulator): the printed table's 51 values with the peak tap 1 restored at index 26
    /// (see [`MIP_RESTORED_INDEX`]).
    Mip,
    /// The sinc code generated by Thm III.2.1 for `|v|Δt = 1`, L = 52, centre tap 1.
    Sinc,
    /// The ideal motion-invariant code `β̂(ξ) = |ξ|^{-1/2} e^{-iπ/4 sign ξ}` discretised by
    /// Thm III.2.1 for `|v|Δt = 1`, L = 52, largest tap 1.
    MipIdeal,
}

const AGRAWAL_BITS: &str = "1010000111000001010000110011110111010111001001100111";

const RANDOM: [f64; 52] = [
    0.5491, -0.4903, -0.6919, -0.5125, -0.9079, 0.3560, -0.6357, 0.0275, 0.9568, 0.8670, 0.4087,
    0.4097, 0.8659, 0.3344, 0.9198, -0.8389, 0.7476, 0.9808, 0.1366, -0.7247, 0.9320, 0.8069,
    -0.5848, 0.9493, -0.1682, 0.9533, -0.2173, -0.5834, 0.7483, 0.4785, 0.2266, 0.9764, -0.4708,
    0.6723, 0.8312, 0.0084, 0.6892, -0.5245, -0.8651, 0.3417, 0.5183, 0.1317, -0.1301, 0.3432,
    -0.3262, 0.4367, -0.9771, -0.2120, 0.1160, 0.6648, 0.9446, 0.0590,
];

/// Where the peak tap of the motion-invariant code sits: the thesis' table (ch. VIII §1.9)
/// prints 51 values for this 52-tap code; the reference simulator published with it (IPOL
/// 2012, "Flutter shutter camera simulator", code 5) has the same values with a `1` between
/// `0.21912` and `0.29949`. The `1` is the `k = 0` tap of Thm III.2.1 (III.22) applied to
/// the ideal motion-invariant transform `|ξ|^{-1/2} e^{-iπ/4 sign ξ}` (Lemma V.2.2) at
/// `v = 1`, `Δt = 1`, slots `k = -26..=25` with the half-slot phase kept, normalised by that
/// tap: the same construction reproduces every printed value to its 5 digits (checked in
/// `tests/thesis_mip.rs`).
pub const MIP_RESTORED_INDEX: usize = 26;

// The 51 printed values (ch. VIII §1.9); the restored peak is inserted by `mip_coeffs`.
const MIP_PRINTED: [f64; 51] = [
    -0.0072629, 0.0075565, -0.0078763, 0.0082229, -0.0086028, 0.0090181, -0.0094769, 0.0099834,
    -0.010549, 0.01118, -0.011893, 0.012702, -0.01363, 0.014703, -0.015961, 0.017451, -0.01925,
    0.021458, -0.024239, 0.027842, -0.032697, 0.03958, -0.050083, 0.067993, -0.10493, 0.21912,
    0.29949, 0.40839, 0.22649, 0.29058, 0.18999, 0.23588, 0.16715, 0.20305, 0.15111, 0.18066,
    0.13904, 0.16419, 0.12953, 0.15143, 0.12177, 0.14119, 0.11529, 0.13274, 0.10976, 0.12561,
    0.10498, 0.11949, 0.10078, 0.11418, 0.097058,
];

/// The 52 taps of the motion-invariant code: the printed 51 with the peak `1` at
/// [`MIP_RESTORED_INDEX`].
fn mip_coeffs() -> Vec<f64> {
    let mut c = MIP_PRINTED.to_vec();
    c.insert(MIP_RESTORED_INDEX, 1.0);
    c
}

/// The length of the thesis' codes.
pub const THESIS_CODE_LEN: usize = 52;

impl BuiltinCode {
    /// Every built-in code, in the thesis' order.
    pub const ALL: [BuiltinCode; 7] = [
        BuiltinCode::Snapshot,
        BuiltinCode::Accumulation,
        BuiltinCode::Agrawal,
        BuiltinCode::Random,
        BuiltinCode::Mip,
        BuiltinCode::Sinc,
        BuiltinCode::MipIdeal,
    ];

    /// The name used on the command line.
    pub fn name(self) -> &'static str {
        match self {
            BuiltinCode::Snapshot => "snapshot",
            BuiltinCode::Accumulation => "accumulation",
            BuiltinCode::Agrawal => "agrawal",
            BuiltinCode::Random => "random",
            BuiltinCode::Mip => "mip",
            BuiltinCode::Sinc => "sinc",
            BuiltinCode::MipIdeal => "mip-ideal",
        }
    }

    /// A one-line description.
    pub fn description(self) -> &'static str {
        match self {
            BuiltinCode::Snapshot => "(1, 0, ..., 0): a plain snapshot of exposure dt",
            BuiltinCode::Accumulation => "(1, ..., 1): a long exposure of 52 dt",
            BuiltinCode::Agrawal => "binary code of Agrawal-Raskar-Tumblin (2006)",
            BuiltinCode::Random => "random gains, uniform on [-1, 1] (thesis table)",
            BuiltinCode::Mip => {
                "motion-invariant code, thesis table + its lost peak tap 1 at index 26 (IPOL code 5)"
            }
            BuiltinCode::Sinc => "sinc code, Thm III.2.1 for |v|dt = 1 (near-optimal, Thm VI.1.4)",
            BuiltinCode::MipIdeal => "ideal motion-invariant code, Thm III.2.1 for |v|dt = 1",
        }
    }

    /// Looks a built-in code up by its name (case-insensitive).
    pub fn from_name(name: &str) -> Option<BuiltinCode> {
        BuiltinCode::ALL
            .into_iter()
            .find(|c| c.name().eq_ignore_ascii_case(name.trim()))
    }

    /// The coefficients (tabulated, or generated by Thm III.2.1 for `sinc` and `mip-ideal`).
    pub fn coeffs(self) -> Result<Vec<f64>> {
        Ok(match self {
            BuiltinCode::Snapshot => {
                let mut c = vec![0.0; THESIS_CODE_LEN];
                c[0] = 1.0;
                c
            }
            BuiltinCode::Accumulation => vec![1.0; THESIS_CODE_LEN],
            BuiltinCode::Agrawal => AGRAWAL_BITS
                .bytes()
                .map(|b| if b == b'1' { 1.0 } else { 0.0 })
                .collect(),
            BuiltinCode::Random => RANDOM.to_vec(),
            BuiltinCode::Mip => mip_coeffs(),
            BuiltinCode::Sinc => {
                // Thm III.2.1 with β̂ = 1 on [-π|v|, π|v|], |v|Δt = 1; centre tap normalised to 1.
                let c = discretize(
                    sinc_beta_hat(1.0),
                    1.0,
                    1.0,
                    THESIS_CODE_LEN,
                    SlotPhase::Drop,
                )?;
                let centre = c.coeffs()[THESIS_CODE_LEN / 2];
                c.coeffs().iter().map(|a| a / centre).collect()
            }
            BuiltinCode::MipIdeal => {
                // Thm III.2.1 with β̂(ξ) = |ξ|^{-1/2} e^{-iπ/4 sign ξ} (Lemma V.2.2, a = 1).
                let c = discretize(
                    mip_ideal_beta_hat(1.0),
                    1.0,
                    1.0,
                    THESIS_CODE_LEN,
                    SlotPhase::Drop,
                )?;
                let max = c.coeffs().iter().fold(0.0_f64, |m, a| m.max(a.abs()));
                c.coeffs().iter().map(|a| a / max).collect()
            }
        })
    }

    /// The code with time step `dt`.
    pub fn code(self, dt: f64) -> Result<Code> {
        Code::new(self.coeffs()?, dt)
    }
}

/// A code with the name it was given (a built-in name, a file path or `inline`).
#[derive(Clone, Debug, PartialEq)]
pub struct NamedCode {
    /// Where the code came from.
    pub name: String,
    /// The code.
    pub code: Code,
}

/// Resolves a code specification: a built-in name, else an existing file (parsed with
/// [`parse_coeffs`]), else an inline list such as `1,0,1,1`.
pub fn resolve_code(spec: &str, dt: f64) -> Result<NamedCode> {
    check_dt(dt)?;
    if let Some(b) = BuiltinCode::from_name(spec) {
        return Ok(NamedCode {
            name: b.name().to_string(),
            code: b.code(dt)?,
        });
    }
    let path = Path::new(spec);
    // Anything that exists is meant as a file: a directory or a device is refused as such,
    // not parsed as a list of numbers.
    if !spec.trim().is_empty() && path.exists() {
        let coeffs = read_code_file(path)?;
        return Ok(NamedCode {
            name: spec.to_string(),
            code: Code::new(coeffs, dt)?,
        });
    }
    let coeffs = parse_coeffs(spec).map_err(|e| match e {
        FlutterError::InvalidCode { reason } => FlutterError::invalid_code(format!(
            "`{}` is not a built-in code ({}), an existing file, or a list of numbers ({reason})",
            truncate(spec, 40),
            BuiltinCode::ALL.map(|b| b.name()).join(", ")
        )),
        other => other,
    })?;
    Ok(NamedCode {
        name: "inline".to_string(),
        code: Code::new(coeffs, dt)?,
    })
}

/// Reads and parses a code file (see [`parse_coeffs`]): a regular file of at most
/// [`MAX_CODE_FILE_BYTES`] bytes and [`MAX_CODE_LENGTH`] coefficients. A missing path, a
/// directory, a device or a pipe is refused before anything is read.
pub fn read_code_file(path: &Path) -> Result<Vec<f64>> {
    let bytes =
        photonlab_core::io::read_input_file(path, MAX_CODE_FILE_BYTES).map_err(|e| match e {
            CoreError::Limits(_) => CoreError::Limits(format!(
                "{}: larger than {} MiB, the limit for a code file (a code has at most \
                 {MAX_CODE_LENGTH} coefficients)",
                path.display(),
                MAX_CODE_FILE_BYTES >> 20
            )),
            other => other,
        })?;
    let text = String::from_utf8(bytes)
        .map_err(|_| FlutterError::invalid_code(format!("{}: not UTF-8 text", path.display())))?;
    parse_coeffs(&text).map_err(|e| match e {
        FlutterError::InvalidCode { reason } => {
            FlutterError::invalid_code(format!("{}: {reason}", path.display()))
        }
        other => other,
    })
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn tables_have_the_published_lengths() {
        for b in BuiltinCode::ALL {
            let n = b.coeffs().unwrap().len();
            assert_eq!(n, THESIS_CODE_LEN, "{}", b.name());
        }
        let m = BuiltinCode::Mip.coeffs().unwrap();
        assert_eq!(&m[24..29], &[-0.10493, 0.21912, 1.0, 0.29949, 0.40839]);
        let a = BuiltinCode::Agrawal.coeffs().unwrap();
        assert_eq!(a.iter().sum::<f64>(), 26.0);
        assert_eq!(&a[..4], &[1.0, 0.0, 1.0, 0.0]);
    }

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

    #[test]
    fn resolution_order() {
        assert_eq!(resolve_code("Agrawal", 1.0).unwrap().name, "agrawal");
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("c.txt");
        std::fs::write(&p, "1 0 1\n").unwrap();
        let n = resolve_code(p.to_str().unwrap(), 2.0).unwrap();
        assert_eq!(n.code.coeffs(), &[1.0, 0.0, 1.0]);
        assert_eq!(n.code.dt(), 2.0);
        let n = resolve_code("1,0,1,1", 1.0).unwrap();
        assert_eq!((n.name.as_str(), n.code.len()), ("inline", 4));
        let e = resolve_code("no-such-code", 1.0).unwrap_err().to_string();
        assert!(e.contains("not a built-in code"), "{e}");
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
        fn resolution_never_panics(s in ".{0,80}", dt in proptest::num::f64::ANY) {
            let _ = resolve_code(&s, dt);
        }

        #[test]
        fn parser_round_trips(v in proptest::collection::vec(-1e6f64..1e6, 1..60)) {
            prop_assume!(v.iter().any(|&x| x != 0.0));
            let text = v.iter().map(|x| format!("{x:e}")).collect::<Vec<_>>().join(", ");
            prop_assert_eq!(parse_coeffs(&text).unwrap(), v);
        }
    }
}
