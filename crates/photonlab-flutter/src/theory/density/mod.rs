//! Velocity densities `ρ(v)` and the weight `w(ξ)` of the optimal code (thesis ch. VII §1).
//!
//! A density is an absolutely continuous part (a truncated Gaussian or a uniform law, with
//! some mass) plus point masses (Dirac masses `m δ_{v_i}`). Every density here is even in
//! effect: the noise of a real code at `-v` equals the one at `v` (`|α̂(-ξ)| = |α̂(ξ)|`),
//! so only `|v|` matters for the design (proof of Thm VII.2.1).
//!
//! # Dirac masses in `w`
//!
//! (VII.2) `w(ξ) = ∫ ρ(v)/|v| 1_{|ξ| ≤ π|v|} dv`. A mass `m δ_{v_i}`, `v_i ≠ 0`, gives the box
//! `m/|v_i| · 1_{|ξ| ≤ π|v_i|}` (integral `2πm`). A mass `m δ_0` (a still background) is the
//! limit of the narrow boxes `m/(2ε) 1_{[-ε, ε]}`, whose weights
//! `w_ε(ξ) = (m/ε) ln(πε/|ξ|) 1_{|ξ| < πε}` tend to the Dirac mass `2πm δ_0(ξ)`. It is kept
//! as such ([`VelocityDensity::w_atom_at_zero`]) and enters the expected noise (VII.1)
//! through `2πm ‖α‖² / |α̂(0)|²`, the `v → 0` limit of `N(α, v)`. Its fourth root, however,
//! contributes nothing to the code of Cor VII.1.2: `∫ w_ε^{1/4} = O(ε^{3/4}) → 0`, so the
//! numerical design of a density with a still part is the limit of the designs of the narrow
//! boxes (checked in `design.rs` tests).
//!
//! The consequence is worth knowing: at finite `L` the code of Cor VII.1.2 does not exploit a
//! still background (a narrow box's spike of `w^{1/4}` near `ξ = 0` is what would buy a large
//! `|α̂(0)|`), so for `trimodal(0.99, 15)`, `L = 52`, `c = 9` the closed-form code
//! ([`numerical_code`](crate::numerical_code)) gains only 0.73 on average, while the analog and
//! binary designs of [`ConstrainedDesign`](crate::ConstrainedDesign), which minimise the expected noise itself, gain
//! 2.49 and 2.48, and the real-gain minimisation of [`design_real`](crate::design_real), which
//! the numerical [`Design`](crate::Design) uses for such densities, 2.62 (the thesis prints 2.7360;
//! `docs/fidelity.md`).

use crate::error::{FlutterError, Result};
use photonlab_core::quad::{integrate_with, QuadOptions};
use std::f64::consts::PI;
use std::path::Path;

/// The largest histogram file read, in bytes (16 MiB): room for [`MAX_HISTOGRAM_ROWS`] rows
/// with comments, and a bound on what a device or a runaway file costs.
pub const MAX_HISTOGRAM_FILE_BYTES: u64 = 16 << 20;

/// The largest number of histogram rows accepted (100 000): the design's cost grows with
/// the number of point masses (a 200 000-row histogram took a minute to design).
pub const MAX_HISTOGRAM_ROWS: usize = 100_000;

/// Where a density came from (for reports).
#[derive(Clone, Debug, PartialEq)]
pub enum DensityKind {
    /// `ρ(v) ∝ exp(-v²/2σ²)` on `|v| ≤ 4σ`.
    Gaussian {
        /// `σ` (pixels per unit time).
        sigma: f64,
    },
    /// `ρ` uniform on `[-v_max, v_max]`.
    Uniform {
        /// `v_max` (pixels per unit time).
        vmax: f64,
    },
    /// `p0 δ_0 + (1-p0)/2 (δ_S + δ_{-S})`.
    Trimodal {
        /// The still mass `p0`.
        p0: f64,
        /// The speed `S` of the moving objects.
        speed: f64,
    },
    /// A known velocity `δ_S`.
    Delta {
        /// `S`.
        speed: f64,
    },
    /// `(1-ε) δ_0 + ε δ_{v_0}`: a still background and a fraction `ε` moving at `v_0`
    /// (thesis ch. VII §1, cause 3: "the background is static, the observed vehicles move").
    StillMixture {
        /// The moving fraction `ε`.
        epsilon: f64,
        /// The speed `v_0` of the moving fraction.
        speed: f64,
    },
    /// A user histogram: point masses `weight_i δ_{v_i}`, normalised.
    Histogram {
        /// The number of rows with a positive weight.
        rows: usize,
    },
    /// A mixture built in code (tests).
    Mixture,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Shape {
    /// Truncated Gaussian on `[-4σ, 4σ]`; `norm = ∫_{-4}^{4} e^{-u²/2} du`.
    Gaussian { sigma: f64, norm: f64 },
    /// Uniform on `[-h, h]`.
    Uniform { half_width: f64 },
}

impl Shape {
    fn pdf(self, v: f64) -> f64 {
        match self {
            Shape::Gaussian { sigma, norm } => {
                if v.abs() <= 4.0 * sigma {
                    (-0.5 * (v / sigma).powi(2)).exp() / (sigma * norm)
                } else {
                    0.0
                }
            }
            Shape::Uniform { half_width } => {
                if v.abs() <= half_width {
                    0.5 / half_width
                } else {
                    0.0
                }
            }
        }
    }

    fn support(self) -> f64 {
        match self {
            Shape::Gaussian { sigma, .. } => 4.0 * sigma,
            Shape::Uniform { half_width } => half_width,
        }
    }

    /// (VII.2) for the unit-mass shape, in closed form.
    fn w(self, xi: f64) -> f64 {
        let a = xi.abs() / PI;
        if a >= self.support() {
            return 0.0;
        }
        if a == 0.0 {
            return f64::INFINITY;
        }
        match self {
            // w = 2∫_a^{4σ} e^{-v²/2σ²}/(σ Z v) dv = (E1(a²/2σ²) - E1(8)) / (σ Z).
            Shape::Gaussian { sigma, norm } => {
                let t = 0.5 * (a / sigma).powi(2);
                ((exp_integral_e1(t) - exp_integral_e1(8.0)) / (sigma * norm)).max(0.0)
            }
            // w = 2∫_a^h dv/(2h v) = ln(h/a)/h.
            Shape::Uniform { half_width } => (half_width / a).ln() / half_width,
        }
    }

    fn scaled(self, s: f64) -> Shape {
        match self {
            Shape::Gaussian { sigma, norm } => Shape::Gaussian {
                sigma: sigma / s,
                norm,
            },
            Shape::Uniform { half_width } => Shape::Uniform {
                half_width: half_width / s,
            },
        }
    }
}

/// The exponential integral `E1(x) = ∫_x^∞ e^{-t}/t dt`, `x > 0` (power series below 1,
/// continued fraction above; relative accuracy ~1e-15).
///
/// ```
/// use photonlab_flutter::density::exp_integral_e1;
/// assert!((exp_integral_e1(1.0) - 0.219_383_934_395_520_3).abs() < 1e-15);
/// // Both branches (series below 1, continued fraction above) agree with E1(2) = 0.04890051…
/// assert!((exp_integral_e1(2.0) - 0.048_900_510_708_061_12).abs() < 1e-15);
/// assert_eq!(exp_integral_e1(0.0), f64::INFINITY);
/// assert!(exp_integral_e1(-1.0).is_nan());
/// ```
pub fn exp_integral_e1(x: f64) -> f64 {
    const EULER: f64 = 0.577_215_664_901_532_860_606_512_090_082_402_431;
    if x.is_nan() || x < 0.0 {
        return f64::NAN;
    }
    if x == 0.0 {
        return f64::INFINITY;
    }
    if x <= 1.0 {
        // E1(x) = -γ - ln x - Σ_{k≥1} (-x)^k / (k k!)
        let mut sum = 0.0;
        let mut term = 1.0;
        for k in 1..60 {
            term *= -x / k as f64;
            let add = term / k as f64;
            sum += add;
            if add.abs() < 1e-18 * sum.abs().max(1e-300) {
                break;
            }
        }
        -EULER - x.ln() - sum
    } else {
        // Modified Lentz for e^{-x} / (x + 1 - 1/(x + 3 - 4/(x + 5 - …))).
        let tiny = 1e-300;
        let mut b = x + 1.0;
        let mut c = 1.0 / tiny;
        let mut d = 1.0 / b;
        let mut h = d;
        for i in 1..200 {
            let an = -((i * i) as f64);
            b += 2.0;
            d = 1.0 / (an * d + b);
            c = b + an / c;
            let del = c * d;
            h *= del;
            if (del - 1.0).abs() < 1e-16 {
                break;
            }
        }
        h * (-x).exp()
    }
}

/// A probability density of velocities: an optional continuous part and point masses.
///
/// Invariants (checked by the constructors): total mass 1, some mass at a non-zero velocity,
/// every parameter finite and positive where it must be.
#[derive(Clone, Debug, PartialEq)]
pub struct VelocityDensity {
    kind: DensityKind,
    shape: Option<Shape>,
    shape_mass: f64,
    /// `(v_i, m_i)`, `m_i > 0`.
    atoms: Vec<(f64, f64)>,
}

fn positive(name: &'static str, x: f64, what: &str) -> Result<()> {
    if x.is_finite() && x > 0.0 {
        Ok(())
    } else {
        Err(FlutterError::param(
            name,
            format!("{what} must be a finite positive number, got {x}"),
        ))
    }
}

impl VelocityDensity {
    /// `ρ(v) ∝ exp(-v²/2σ²)` truncated to `|v| ≤ 4σ` (`v_max = 4σ`).
    ///
    /// ```
    /// use photonlab_flutter::VelocityDensity;
    /// assert!(VelocityDensity::gaussian(0.25).is_ok());
    /// assert!(VelocityDensity::gaussian(-1.0).is_err()); // a ValueError-like parameter error
    /// ```
    pub fn gaussian(sigma: f64) -> Result<Self> {
        positive("sigma", sigma, "the standard deviation sigma")?;
        let norm = integrate_with(
            |u| (-0.5 * u * u).exp(),
            -4.0,
            4.0,
            QuadOptions {
                rel_tol: 1e-15,
                ..QuadOptions::default()
            },
        )?
        .value;
        Ok(VelocityDensity {
            kind: DensityKind::Gaussian { sigma },
            shape: Some(Shape::Gaussian { sigma, norm }),
            shape_mass: 1.0,
            atoms: Vec::new(),
        })
    }

    /// `ρ` uniform on `[-v_max, v_max]`.
    ///
    /// ```
    /// use photonlab_flutter::VelocityDensity;
    /// let d = VelocityDensity::uniform(2.0)?;
    /// assert_eq!((d.v_max(), d.continuous_mass()), (2.0, 1.0));
    /// assert!(VelocityDensity::uniform(0.0).is_err());
    /// # Ok::<(), photonlab_flutter::FlutterError>(())
    /// ```
    pub fn uniform(vmax: f64) -> Result<Self> {
        positive("vmax", vmax, "the largest velocity vmax")?;
        Ok(VelocityDensity {
            kind: DensityKind::Uniform { vmax },
            shape: Some(Shape::Uniform { half_width: vmax }),
            shape_mass: 1.0,
            atoms: Vec::new(),
        })
    }

    /// `p0 δ_0 + (1-p0)/2 (δ_S + δ_{-S})`: a still background with objects at `±S`.
    ///
    /// ```
    /// use photonlab_flutter::VelocityDensity;
    /// let rho = VelocityDensity::trimodal(0.5, -2.0)?;
    /// assert_eq!(rho.atoms(), &[(0.0, 0.5), (-2.0, 0.25), (2.0, 0.25)]);
    /// assert_eq!((rho.mass_at_zero(), rho.v_max()), (0.5, 2.0));
    /// assert!(VelocityDensity::trimodal(1.0, 2.0).is_err()); // p0 = 1: nothing moves
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn trimodal(p0: f64, speed: f64) -> Result<Self> {
        if !(p0.is_finite() && (0.0..1.0).contains(&p0)) {
            return Err(FlutterError::param(
                "p0",
                format!(
                    "the still mass p0 must lie in [0, 1), got {p0} (p0 = 1 is a still scene: \
                     nothing moves, use a long exposure)"
                ),
            ));
        }
        if !(speed.is_finite() && speed != 0.0) {
            return Err(FlutterError::param(
                "speed",
                format!("the speed must be a finite non-zero number, got {speed}"),
            ));
        }
        let s = speed.abs();
        let mut atoms = Vec::new();
        if p0 > 0.0 {
            atoms.push((0.0, p0));
        }
        atoms.push((-s, 0.5 * (1.0 - p0)));
        atoms.push((s, 0.5 * (1.0 - p0)));
        Ok(VelocityDensity {
            kind: DensityKind::Trimodal { p0, speed: s },
            shape: None,
            shape_mass: 0.0,
            atoms,
        })
    }

    /// `(1-ε) δ_0 + ε δ_{v_0}`: a still background with a fraction `ε ∈ (0, 1]` of the scene
    /// moving at `v_0 ≠ 0` (the setting in which ch. VII compares the flutter shutter with a
    /// registered burst, [`Burst`](crate::Burst)). Only `|v_0|` matters for the noise.
    ///
    /// ```
    /// use photonlab_flutter::VelocityDensity;
    /// let rho = VelocityDensity::still_mixture(0.25, -3.0)?;
    /// assert_eq!(rho.mass_at_zero(), 0.75);
    /// assert_eq!(rho.v_max(), 3.0);
    /// assert!(rho.is_atomic());
    /// assert!(VelocityDensity::still_mixture(0.0, 3.0).is_err()); // ε = 0: nothing moves
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn still_mixture(epsilon: f64, speed: f64) -> Result<Self> {
        if !(epsilon.is_finite() && epsilon > 0.0 && epsilon <= 1.0) {
            return Err(FlutterError::param(
                "epsilon",
                format!(
                    "the moving fraction epsilon must lie in (0, 1], got {epsilon} (epsilon = 0 \
                     is a still scene: nothing moves, use a long exposure)"
                ),
            ));
        }
        if !(speed.is_finite() && speed != 0.0) {
            return Err(FlutterError::param(
                "speed",
                format!("the speed must be a finite non-zero number, got {speed}"),
            ));
        }
        let mut atoms = Vec::new();
        if epsilon < 1.0 {
            atoms.push((0.0, 1.0 - epsilon));
        }
        atoms.push((speed, epsilon));
        Ok(VelocityDensity {
            kind: DensityKind::StillMixture { epsilon, speed },
            shape: None,
            shape_mass: 0.0,
            atoms,
        })
    }

    /// A known velocity: `δ_S`.
    ///
    /// ```
    /// use photonlab_flutter::VelocityDensity;
    /// let d = VelocityDensity::delta(-1.5)?;
    /// assert_eq!((d.v_max(), d.is_atomic()), (1.5, true));
    /// assert!(VelocityDensity::delta(0.0).is_err());
    /// # Ok::<(), photonlab_flutter::FlutterError>(())
    /// ```
    pub fn delta(speed: f64) -> Result<Self> {
        if !(speed.is_finite() && speed != 0.0) {
            return Err(FlutterError::param(
                "speed",
                format!(
                    "the speed must be a finite non-zero number, got {speed} (a still scene needs \
                     no flutter shutter)"
                ),
            ));
        }
        Ok(VelocityDensity {
            kind: DensityKind::Delta { speed },
            shape: None,
            shape_mass: 0.0,
            atoms: vec![(speed, 1.0)],
        })
    }

    /// A histogram: point masses `weight_i δ_{v_i}`, normalised. Weights must be finite and
    /// non-negative; some mass must sit at a non-zero velocity.
    ///
    /// ```
    /// use photonlab_flutter::VelocityDensity;
    /// let d = VelocityDensity::histogram(&[(0.5, 1.0), (1.5, 3.0)])?;
    /// assert_eq!(d.v_max(), 1.5);
    /// assert!(d.is_atomic());
    /// assert!(VelocityDensity::histogram(&[(0.0, 1.0)]).is_err()); // no moving mass
    /// # Ok::<(), photonlab_flutter::FlutterError>(())
    /// ```
    pub fn histogram(rows: &[(f64, f64)]) -> Result<Self> {
        if rows.len() > MAX_HISTOGRAM_ROWS {
            return Err(FlutterError::param(
                "density",
                format!(
                    "{} histogram rows, at most {MAX_HISTOGRAM_ROWS} are accepted",
                    rows.len()
                ),
            ));
        }
        let mut atoms: Vec<(f64, f64)> = Vec::new();
        for (i, &(v, m)) in rows.iter().enumerate() {
            if !v.is_finite() || !m.is_finite() || m < 0.0 {
                return Err(FlutterError::param(
                    "density",
                    format!(
                        "histogram row {}: ({v}, {m}); velocities must be finite and weights \
                         finite and non-negative",
                        i + 1
                    ),
                ));
            }
            if m > 0.0 {
                atoms.push((v, m));
            }
        }
        // Weights are relative: divide by the largest before summing, so weights near the
        // top of the double range (1e308) do not overflow the total.
        let largest = atoms.iter().fold(0.0_f64, |m, a| m.max(a.1));
        if largest == 0.0 {
            return Err(FlutterError::param(
                "density",
                "the histogram has no mass (every weight is zero)",
            ));
        }
        for a in &mut atoms {
            a.1 /= largest;
        }
        // A weight below ~1e-308 of the largest underflows to zero: it carries no mass.
        atoms.retain(|a| a.1 > 0.0);
        // 1 <= total <= rows: finite.
        let total: f64 = atoms.iter().map(|a| a.1).sum();
        let moving: f64 = atoms.iter().filter(|a| a.0 != 0.0).map(|a| a.1).sum();
        if moving <= 0.0 {
            return Err(FlutterError::param(
                "density",
                "all the histogram's mass is at v = 0: a still scene needs no flutter shutter \
                 (use a long exposure)",
            ));
        }
        for a in &mut atoms {
            a.1 /= total;
        }
        Ok(VelocityDensity {
            kind: DensityKind::Histogram { rows: atoms.len() },
            shape: None,
            shape_mass: 0.0,
            atoms,
        })
    }

    /// Parses a histogram: two numbers per line (velocity, weight) separated by commas,
    /// semicolons or white space; `#` starts a comment; one header line of words is allowed
    /// before the data. At most [`MAX_HISTOGRAM_ROWS`] rows (parsing stops at the first row
    /// past the cap); every number finite.
    ///
    /// ```
    /// use photonlab_flutter::VelocityDensity;
    /// let d = VelocityDensity::parse_histogram("velocity, weight\n0.5, 1\n1.5; 3 # fast\n")?;
    /// assert_eq!(d, VelocityDensity::histogram(&[(0.5, 1.0), (1.5, 3.0)])?);
    /// assert!(VelocityDensity::parse_histogram("0.5 x").is_err());
    /// # Ok::<(), photonlab_flutter::FlutterError>(())
    /// ```
    pub fn parse_histogram(text: &str) -> Result<Self> {
        let mut rows = Vec::new();
        let mut header_seen = false;
        for (line_no, line) in text.lines().enumerate() {
            let body = line.split('#').next().unwrap_or("");
            let fields: Vec<&str> = body
                .split(|c: char| c.is_whitespace() || c == ',' || c == ';')
                .filter(|t| !t.is_empty())
                .collect();
            if fields.is_empty() {
                continue;
            }
            let nums: Option<Vec<f64>> = fields
                .iter()
                .map(|t| t.replace('\u{2212}', "-").parse::<f64>().ok())
                .collect();
            match nums {
                Some(n) if n.len() == 2 => {
                    // Words are a header; numbers that are not finite are an error here,
                    // named by their line.
                    for t in &fields {
                        crate::code::parse_finite(t).map_err(|why| {
                            FlutterError::param(
                                "density",
                                format!("histogram line {}: {why}", line_no + 1),
                            )
                        })?;
                    }
                    if rows.len() == MAX_HISTOGRAM_ROWS {
                        return Err(FlutterError::param(
                            "density",
                            format!(
                                "more than {MAX_HISTOGRAM_ROWS} histogram rows; merge neighbouring \
                                 velocities into fewer bins"
                            ),
                        ));
                    }
                    rows.push((n[0], n[1]));
                }
                None if rows.is_empty() && !header_seen => header_seen = true,
                _ => {
                    return Err(FlutterError::param(
                        "density",
                        format!(
                            "histogram line {}: expected two numbers `velocity weight`, got \"{}\"",
                            line_no + 1,
                            body.trim().chars().take(60).collect::<String>()
                        ),
                    ))
                }
            }
        }
        if rows.is_empty() {
            return Err(FlutterError::param(
                "density",
                "the histogram has no row `velocity weight`",
            ));
        }
        Self::histogram(&rows)
    }

    /// Reads a histogram file (see [`VelocityDensity::parse_histogram`]): a regular file of
    /// at most [`MAX_HISTOGRAM_FILE_BYTES`] bytes. A missing path, a directory, a device or a
    /// pipe is refused before anything is read (an input error); the operating system failing
    /// to read a file that exists is an I/O error.
    ///
    /// ```
    /// use photonlab_flutter::VelocityDensity;
    /// let text = "velocity,weight\n0.5,1\n1.5,3\n";
    /// let dir = tempfile::tempdir()?;
    /// let path = dir.path().join("velocities.csv");
    /// std::fs::write(&path, text)?;
    /// assert_eq!(VelocityDensity::read_histogram(&path)?, VelocityDensity::parse_histogram(text)?);
    /// // A missing file, or a directory, is the caller's mistake.
    /// assert!(VelocityDensity::read_histogram(&dir.path().join("none.csv")).unwrap_err().is_input_error());
    /// assert!(VelocityDensity::read_histogram(dir.path()).unwrap_err().is_input_error());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn read_histogram(path: &Path) -> Result<Self> {
        let fail = |why: String| {
            FlutterError::param(
                "density",
                format!("cannot read histogram {}: {why}", path.display()),
            )
        };
        let bytes = photonlab_core::io::read_input_file(path, MAX_HISTOGRAM_FILE_BYTES).map_err(
            |e| match e {
                photonlab_core::CoreError::InputPath { reason, .. } => fail(reason),
                photonlab_core::CoreError::Limits(_) => fail(format!(
                    "larger than {} MiB, the limit for a histogram file (at most \
                     {MAX_HISTOGRAM_ROWS} rows; merge neighbouring velocities into fewer bins)",
                    MAX_HISTOGRAM_FILE_BYTES >> 20
                )),
                other => other.into(),
            },
        )?;
        let text = String::from_utf8(bytes).map_err(|_| fail("not UTF-8 text".into()))?;
        Self::parse_histogram(&text).map_err(|e| match e {
            FlutterError::Parameter { reason, .. } => fail(reason),
            other => other,
        })
    }

    /// A mixture: `shape_mass` of a continuous law plus point masses (normalised together).
    /// Used to check that Dirac masses are the limit of narrow boxes.
    #[cfg(test)]
    pub(crate) fn mixture_uniform(
        half_width: f64,
        mass: f64,
        atoms: Vec<(f64, f64)>,
    ) -> Result<Self> {
        positive("vmax", half_width, "the half width")?;
        let total = mass + atoms.iter().map(|a| a.1).sum::<f64>();
        Ok(VelocityDensity {
            kind: DensityKind::Mixture,
            shape: Some(Shape::Uniform { half_width }),
            shape_mass: mass / total,
            atoms: atoms.into_iter().map(|(v, m)| (v, m / total)).collect(),
        })
    }

    /// Where the density came from.
    pub fn kind(&self) -> &DensityKind {
        &self.kind
    }

    /// A short description, e.g. `gaussian(sigma=0.25)`.
    pub fn label(&self) -> String {
        match &self.kind {
            DensityKind::Gaussian { sigma } => format!("gaussian(sigma={sigma})"),
            DensityKind::Uniform { vmax } => format!("uniform(vmax={vmax})"),
            DensityKind::Trimodal { p0, speed } => format!("trimodal(p0={p0}, speed={speed})"),
            DensityKind::Delta { speed } => format!("delta(speed={speed})"),
            DensityKind::StillMixture { epsilon, speed } => {
                format!("still-mixture(epsilon={epsilon}, speed={speed})")
            }
            DensityKind::Histogram { rows } => format!("histogram({rows} point masses)"),
            DensityKind::Mixture => "mixture".to_string(),
        }
    }

    /// `v_max`: the largest `|v|` carrying mass (`ρ = 0` beyond, ch. VII §1).
    pub fn v_max(&self) -> f64 {
        let s = self.shape.map_or(0.0, |s| s.support());
        self.atoms.iter().fold(s, |m, a| m.max(a.0.abs()))
    }

    /// The density of the continuous part at `v` (0 for purely atomic densities).
    pub fn pdf(&self, v: f64) -> f64 {
        self.shape.map_or(0.0, |s| self.shape_mass * s.pdf(v))
    }

    /// The mass of the continuous part.
    pub fn continuous_mass(&self) -> f64 {
        if self.shape.is_some() {
            self.shape_mass
        } else {
            0.0
        }
    }

    /// The upper end of the continuous part's support `[0, s]` in `|v|` (0 if none).
    pub fn continuous_support(&self) -> f64 {
        self.shape.map_or(0.0, |s| s.support())
    }

    /// The point masses `(v_i, m_i)`.
    pub fn atoms(&self) -> &[(f64, f64)] {
        &self.atoms
    }

    /// The mass at `v = 0` (a still background).
    pub fn mass_at_zero(&self) -> f64 {
        self.atoms.iter().filter(|a| a.0 == 0.0).map(|a| a.1).sum()
    }

    /// The distinct non-zero speeds `|v_i|` of the point masses with their total masses,
    /// increasing.
    pub fn atom_speeds(&self) -> Vec<(f64, f64)> {
        let mut s: Vec<(f64, f64)> = self
            .atoms
            .iter()
            .filter(|a| a.0 != 0.0)
            .map(|a| (a.0.abs(), a.1))
            .collect();
        s.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut out: Vec<(f64, f64)> = Vec::with_capacity(s.len());
        for (v, m) in s {
            match out.last_mut() {
                Some(last) if last.0 == v => last.1 += m,
                _ => out.push((v, m)),
            }
        }
        out
    }

    /// True when the density is made of point masses only.
    pub fn is_atomic(&self) -> bool {
        self.shape.is_none()
    }

    /// The weight (VII.2) `w(ξ) = ∫ ρ(v)/|v| 1_{|ξ| ≤ π|v|} dv` without the Dirac mass at
    /// `ξ = 0` of a still background ([`VelocityDensity::w_atom_at_zero`]). Even, zero for
    /// `|ξ| > π v_max`; `+∞` at `ξ = 0` when there is a continuous part (log singularity).
    pub fn w(&self, xi: f64) -> f64 {
        let a = xi.abs();
        let mut w = match self.shape {
            Some(s) => self.shape_mass * s.w(a),
            None => 0.0,
        };
        for &(v, m) in &self.atoms {
            if v != 0.0 && a <= PI * v.abs() {
                w += m / v.abs();
            }
        }
        w
    }

    /// The Dirac mass of `w` at `ξ = 0`: `2π · ρ({0})` (module docs).
    pub fn w_atom_at_zero(&self) -> f64 {
        2.0 * PI * self.mass_at_zero()
    }

    /// The places `ξ ≥ 0` where `w` is not smooth: `π|v_i|` for the point masses and `π`
    /// times the end of the continuous support, increasing, without duplicates.
    pub fn w_breaks(&self) -> Vec<f64> {
        let mut b: Vec<f64> = self
            .atom_speeds()
            .iter()
            .map(|a| PI * a.0)
            .chain(self.shape.map(|s| PI * s.support()))
            .collect();
        b.sort_by(f64::total_cmp);
        b.dedup();
        b
    }

    /// `ρ_s(v) = s ρ(sv)` (Thm VII.3.1): every velocity divided by `s > 0`.
    pub fn scaled(&self, s: f64) -> Result<Self> {
        positive("scale", s, "the scale")?;
        let kind = match self.kind {
            DensityKind::Gaussian { sigma } => DensityKind::Gaussian { sigma: sigma / s },
            DensityKind::Uniform { vmax } => DensityKind::Uniform { vmax: vmax / s },
            DensityKind::Trimodal { p0, speed } => DensityKind::Trimodal {
                p0,
                speed: speed / s,
            },
            DensityKind::Delta { speed } => DensityKind::Delta { speed: speed / s },
            DensityKind::StillMixture { epsilon, speed } => DensityKind::StillMixture {
                epsilon,
                speed: speed / s,
            },
            ref k => k.clone(),
        };
        Ok(VelocityDensity {
            kind,
            shape: self.shape.map(|sh| sh.scaled(s)),
            shape_mass: self.shape_mass,
            atoms: self.atoms.iter().map(|&(v, m)| (v / s, m)).collect(),
        })
    }
}

#[allow(clippy::unwrap_used)]
#[cfg(test)]
mod tests;
