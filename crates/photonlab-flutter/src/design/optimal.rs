//! The design front end (thesis ch. VII, VIII §3): the optimal code of a given length and
//! exposure factor for a velocity density, numerical (Cor VII.1.2 or the direct minimisation
//! of the expected noise) or hardware-feasible (analog, binary), with its performance.

use super::constrained;
use super::numerical::{design_time_step, numerical_code};
use super::real_gain;
use crate::code::Code;
use crate::error::{FlutterError, Result};
use crate::theory::density::VelocityDensity;
use crate::theory::evaluation::{
    best_snapshot_on_average, evaluate, Performance, Reference, SnapshotOnAverage,
};
use crate::theory::snr::ShutterKind;

/// Which codes the hardware can realise.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Constraint {
    /// Any real gains, numerical flutter shutter (ch. III, VII): noise factor `‖α‖₂²`.
    Numerical,
    /// Gains in `[0, 1]`, analog flutter shutter (ch. IV): noise factor `‖α‖₁`.
    Analog,
    /// Gains in `{0, 1}` (Agrawal-type shutters); `‖α‖₁ = ‖α‖₂²`.
    Binary,
}

impl Constraint {
    /// Every constraint, the loosest first.
    pub const ALL: [Constraint; 3] = [
        Constraint::Numerical,
        Constraint::Analog,
        Constraint::Binary,
    ];

    /// `"numerical"`, `"analog"` or `"binary"`, as serialised, parsed and displayed.
    ///
    /// ```
    /// use photonlab_flutter::Constraint;
    /// assert_eq!(Constraint::Numerical.name(), "numerical");
    /// assert_eq!(Constraint::Binary.name(), "binary");
    /// ```
    pub fn name(self) -> &'static str {
        match self {
            Constraint::Numerical => "numerical",
            Constraint::Analog => "analog",
            Constraint::Binary => "binary",
        }
    }

    /// A one-line description (the `--constraint` help).
    ///
    /// ```
    /// use photonlab_flutter::Constraint;
    /// assert!(Constraint::Binary.description().contains("{0, 1}"));
    /// ```
    pub fn description(self) -> &'static str {
        match self {
            Constraint::Numerical => "Real gains (numerical flutter shutter, thesis ch. VII).",
            Constraint::Analog => "Gains in [0, 1] (analog flutter shutter, noise ||alpha||_1).",
            Constraint::Binary => "Gains in {0, 1} (binary shutter).",
        }
    }

    /// The noise model of the constraint's codes.
    ///
    /// ```
    /// use photonlab_flutter::{Constraint, ShutterKind};
    /// assert_eq!(Constraint::Analog.shutter_kind(), ShutterKind::Analog);
    /// // Binary gains have ‖α‖₁ = ‖α‖₂²: the numerical model.
    /// assert_eq!(Constraint::Binary.shutter_kind(), ShutterKind::Numerical);
    /// ```
    pub fn shutter_kind(self) -> ShutterKind {
        match self {
            Constraint::Numerical | Constraint::Binary => ShutterKind::Numerical,
            Constraint::Analog => ShutterKind::Analog,
        }
    }
}

impl std::str::FromStr for Constraint {
    type Err = FlutterError;

    /// Parses a [`Constraint::name`] exactly (lowercase).
    ///
    /// ```
    /// use photonlab_flutter::Constraint;
    /// assert_eq!("binary".parse::<Constraint>()?, Constraint::Binary);
    /// let e = "ternary".parse::<Constraint>().unwrap_err().to_string();
    /// assert_eq!(e, "invalid constraint: \"ternary\": use numerical, analog or binary");
    /// # Ok::<(), photonlab_flutter::FlutterError>(())
    /// ```
    fn from_str(s: &str) -> Result<Self> {
        Constraint::ALL
            .into_iter()
            .find(|c| c.name() == s)
            .ok_or_else(|| {
                FlutterError::param(
                    "constraint",
                    format!("{s:?}: use numerical, analog or binary"),
                )
            })
    }
}

impl std::fmt::Display for Constraint {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// What to design.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DesignConfig {
    /// The code length `L`.
    pub length: usize,
    /// The exposure factor `c`: `L Δt = c Δt*`.
    pub exposure_factor: f64,
    /// Numerical, analog or binary codes.
    pub constraint: Constraint,
    /// The seed of the randomised searches (analog restarts, binary restarts and baselines).
    pub seed: u64,
}

impl DesignConfig {
    /// Velocities on which a design's efficiency curve R(v) is reported by default.
    pub const CURVE_POINTS: usize = 201;
}

impl Default for DesignConfig {
    /// `L = 52` (Agrawal's code length), `c = 5`, numerical codes, seed 0: what
    /// `photonlab design` and `photonlab.design` run without options.
    ///
    /// ```
    /// use photonlab_flutter::design::{Constraint, DesignConfig};
    /// let d = DesignConfig::default();
    /// assert_eq!((d.length, d.exposure_factor, d.constraint, d.seed), (52, 5.0, Constraint::Numerical, 0));
    /// ```
    fn default() -> Self {
        DesignConfig {
            length: 52,
            exposure_factor: 5.0,
            constraint: Constraint::Numerical,
            seed: 0,
        }
    }
}

/// A designed code with its figures.
#[derive(Clone, Debug, PartialEq)]
pub struct Design {
    /// The constraint the code satisfies.
    pub constraint: Constraint,
    /// `L`.
    pub length: usize,
    /// `c`.
    pub exposure_factor: f64,
    /// The best snapshot on average.
    pub snapshot: SnapshotOnAverage,
    /// `Δt = c Δt* / L`.
    pub dt: f64,
    /// The code (numerical codes: largest tap `+1`).
    pub code: Code,
    /// Its performance.
    pub performance: Performance,
    /// Analog and binary designs: the numerical optimum's projection onto the constraint,
    /// the optimiser's starting point.
    pub projection: Option<Reference>,
    /// Binary designs: the Agrawal code at the same exposure budget (52 slots of
    /// `L Δt / 52`) and the best of the random codes with as many open slots.
    pub baselines: Vec<Reference>,
    /// Numerical designs: whether the code is the closed form of Cor VII.1.2 or the direct
    /// minimisation of the expected noise ([`crate::design::real_gain`]); `None` for analog and
    /// binary designs.
    pub numerical_method: Option<real_gain::NumericalMethod>,
    /// Numerical designs up to [`real_gain::MAX_OPTIMISED_LEN`] slots: the closed-form code
    /// of Cor VII.1.2 and its performance (the thesis' design), whichever code was kept.
    pub closed_form: Option<Reference>,
}

/// Designs the optimal code for `density` (numerical: Thm VII.1.1 + Cor VII.1.2, replaced by
/// the direct minimisation of the expected noise of [`crate::design::real_gain`] when the density
/// has a point mass at `v = 0` or when that is better by more than
/// [`real_gain::OPTIMISED_MIN_GAIN`], see [`Design::numerical_method`]; analog and binary:
/// direct minimisation of the expected noise, see [`crate::design::constrained`]).
///
/// ```
/// use photonlab_flutter::{design, Constraint, DesignConfig, VelocityDensity};
/// let density = VelocityDensity::gaussian(0.25).unwrap();
/// let cfg = DesignConfig { length: 52, exposure_factor: 2.0, constraint: Constraint::Numerical, seed: 0 };
/// let d = design(&density, &cfg).unwrap();
/// assert_eq!(d.code.coeffs().len(), 52);
/// // docs/flutter/design.md: numerical average gain 1.193 at c = 2.
/// assert!((d.performance.average_gain - 1.193).abs() < 1e-3);
/// ```
pub fn design(density: &VelocityDensity, config: &DesignConfig) -> Result<Design> {
    let snapshot = best_snapshot_on_average(density)?;
    let dt = design_time_step(&snapshot, config.length, config.exposure_factor)?;
    let numerical = numerical_code(density, config.length, dt)?;
    let mut numerical_method = None;
    let mut closed_form = None;
    let (code, projection, baselines) = match config.constraint {
        Constraint::Numerical if config.length <= real_gain::MAX_OPTIMISED_LEN => {
            // The closed form, or the direct minimisation of the expected noise when the
            // density has a still part or when it is better (crate::design::real_gain).
            let r = real_gain::design_real(density, &snapshot, &numerical, config.seed)?;
            numerical_method = Some(r.method);
            closed_form = Some(Reference {
                name: "closed form (Cor VII.1.2)".to_string(),
                code: numerical,
                performance: r.closed_form,
            });
            (r.code, None, Vec::new())
        }
        Constraint::Numerical => {
            numerical_method = Some(real_gain::NumericalMethod::ClosedForm);
            (numerical, None, Vec::new())
        }
        Constraint::Analog => {
            let r = constrained::design_analog(density, &snapshot, &numerical, config.seed)?;
            (r.code, Some(r.projection), Vec::new())
        }
        Constraint::Binary => {
            let r = constrained::design_binary(density, &snapshot, &numerical, config.seed)?;
            (r.code, Some(r.projection), r.baselines)
        }
    };
    let performance = evaluate(&code, config.constraint.shutter_kind(), density, &snapshot)?;
    Ok(Design {
        numerical_method,
        closed_form,
        constraint: config.constraint,
        length: config.length,
        exposure_factor: config.exposure_factor,
        snapshot,
        dt,
        code,
        performance,
        projection,
        baselines,
    })
}

#[allow(clippy::unwrap_used)]
#[cfg(test)]
mod tests {
    use super::*;
    use crate::code::catalog::BuiltinCode;
    use crate::code::discretize::sinc_code;
    use crate::code::spectrum::abs_alpha_hat;
    use crate::design::numerical::{fit_to_ideal, ideal_modulus};
    use crate::theory::snapshot::best_snapshot;
    use std::f64::consts::PI;

    fn numerical(d: &VelocityDensity, len: usize, c: f64) -> Design {
        design(
            d,
            &DesignConfig {
                length: len,
                exposure_factor: c,
                constraint: Constraint::Numerical,
                seed: 0,
            },
        )
        .unwrap()
    }

    /// The sinc code by its defining integral, computed independently of [`discretize`]:
    /// Thm III.2.1 with β̂ = 1 on the band |s| ≤ πb (b = |v|Δt, half-slot phase dropped) gives
    /// α_k ∝ ∫_{-πb}^{πb} e^{iks} / sinc(s/2π) ds = 2 ∫_0^{πb} cos(ks) (s/2) / sin(s/2) ds, an
    /// integrand smooth on [0, πb] (b ≤ 1), here by composite Simpson on 20000 intervals
    /// (error below 1e-12 for |k| ≤ 26). Slots k = -⌊L/2⌋..L-1-⌊L/2⌋, centre tap 1.
    fn sinc_code_by_quadrature(len: usize, blur: f64) -> Vec<f64> {
        let top = PI * blur;
        let f = |k: f64, s: f64| {
            let kernel = if s == 0.0 {
                1.0
            } else {
                (s / 2.0) / (s / 2.0).sin()
            };
            (k * s).cos() * kernel
        };
        let n = 20_000;
        let h = top / n as f64;
        let simpson = |k: f64| {
            let mut acc = f(k, 0.0) + f(k, top);
            for i in 1..n {
                acc += if i % 2 == 1 { 4.0 } else { 2.0 } * f(k, i as f64 * h);
            }
            acc * h / 3.0
        };
        let half = (len / 2) as i64;
        let raw: Vec<f64> = (-half..len as i64 - half)
            .map(|k| simpson(k as f64))
            .collect();
        let centre = raw[len / 2];
        raw.iter().map(|a| a / centre).collect()
    }

    #[test]
    fn delta_density_gives_the_sinc_code() {
        // ρ = δ_1, L = 52 and Δt = 1 (c = 52/b*): the thesis' sinc code, checked against its
        // defining integral computed independently.
        let d = VelocityDensity::delta(1.0).unwrap();
        let b = best_snapshot_on_average(&d).unwrap().best_blur_on_average;
        let des = numerical(&d, 52, 52.0 / b);
        assert!((des.dt - 1.0).abs() < 1e-12);
        let want = sinc_code_by_quadrature(52, 1.0);
        // The published taps (thesis VIII §1.9) from the centre: the reference is the code.
        for (j, p) in [1.0, -0.0917, 0.0296, -0.0141, 0.0082, -0.0053]
            .iter()
            .enumerate()
        {
            assert!((want[26 + j] - p).abs() < 5e-5, "tap {j}: {}", want[26 + j]);
        }
        // The closed form (Cor VII.1.2) is that code; the design keeps the optimised code, lower
        // in expected noise at L = 52 (crate::design::real_gain).
        let closed = des.closed_form.as_ref().unwrap();
        for (k, (a, x)) in closed.code.coeffs().iter().zip(&want).enumerate() {
            assert!((a - x).abs() < 1e-9, "k = {k}: {a} vs {x}");
        }
        // Any speed and slot blur: the sinc code of that blur.
        let d2 = VelocityDensity::delta(-2.5).unwrap();
        let des2 = numerical(&d2, 40, 10.0);
        let blur = 2.5 * des2.dt;
        assert!(
            blur < 1.0 && (blur - 10.0 * b / 40.0).abs() < 1e-6,
            "{blur}"
        );
        let want = sinc_code_by_quadrature(40, blur);
        let closed2 = des2.closed_form.as_ref().unwrap();
        for (k, (a, x)) in closed2.code.coeffs().iter().zip(&want).enumerate() {
            assert!((a - x).abs() < 1e-9, "k = {k}: {a} vs {x}");
        }
        // The built-in sinc code and `sinc_code` are that code too.
        let builtin = BuiltinCode::Sinc.coeffs().unwrap();
        let by_fn = sinc_code(40, blur).unwrap();
        for (a, x) in builtin.iter().zip(&sinc_code_by_quadrature(52, 1.0)) {
            assert!((a - x).abs() < 1e-9);
        }
        for (a, x) in by_fn.coeffs().iter().zip(&want) {
            assert!((a - x).abs() < 1e-9);
        }
        // Its average gain is the gain over the best snapshot at that speed.
        let g = crate::theory::snr::gain_vs_best_snapshot(&des2.code, 2.5, ShutterKind::Numerical)
            .unwrap();
        assert!((des2.performance.average_gain - g).abs() < 1e-9);
        assert!(des2.performance.risk < 1e-12);
    }

    #[test]
    fn delta_gain_tends_to_the_ideal_bound() {
        // Cor VI.1.7: the gain rises to 1/(2π C) ≈ 1.1715 as c → ∞ with the slot blur c b*/L
        // → 0 (here L = 8 c b*: blur 1/8).
        let d = VelocityDensity::delta(1.0).unwrap();
        let bound = best_snapshot(1.0).unwrap().ideal_flutter_gain;
        let b = best_snapshot(1.0).unwrap().best_blur;
        let mut last = 0.0;
        for c in [2.0, 5.0, 10.0, 40.0] {
            let len = (8.0 * c * b).ceil() as usize;
            let g = numerical(&d, len, c).performance.average_gain;
            assert!(g > last && g <= bound + 1e-9, "c = {c}: {g} (last {last})");
            last = g;
        }
        assert!(last > 1.15, "{last} vs {bound}");
    }

    #[test]
    fn designed_transform_converges_to_w_quarter() {
        // Thm III.2.1: with v_max Δt ≤ 1 fixed, |α̂| → w^{1/4} on the band as L grows.
        let d = VelocityDensity::gaussian(0.25).unwrap();
        let snap = best_snapshot_on_average(&d).unwrap();
        let blur = 0.5;
        let mut errs = Vec::new();
        for len in [26, 52, 104, 208] {
            let c = blur * len as f64 / snap.best_blur_on_average;
            let des = numerical(&d, len, c);
            let lambda = fit_to_ideal(&des.code, &d, 400);
            let top = PI * d.v_max();
            let (mut num, mut den) = (0.0, 0.0);
            for i in 0..400 {
                let xi = top * (0.05 + 0.95 * (i as f64 + 0.5) / 400.0);
                let ideal = ideal_modulus(&d, xi);
                num += (lambda * abs_alpha_hat(&des.code, xi) - ideal).powi(2);
                den += ideal * ideal;
            }
            errs.push((num / den).sqrt());
        }
        for w in errs.windows(2) {
            assert!(w[1] < w[0], "{errs:?}");
        }
        assert!(errs[3] < 0.02 && errs[3] < errs[0] / 3.0, "{errs:?}");
    }

    #[test]
    fn optimal_code_is_scale_invariant() {
        // Thm VII.3.3: ρ_s(v) = sρ(sv), same L and c: the same normalised code (Δt_s = sΔt),
        // R_s(v) = R(sv), hence the same average gain and risk.
        for d in [
            VelocityDensity::gaussian(0.25).unwrap(),
            VelocityDensity::uniform(1.0).unwrap(),
        ] {
            // Thm VII.3.3 is about the closed form (Cor VII.1.2).
            let ad = numerical(&d, 52, 5.0);
            let dt_a = ad.dt;
            let a = ad.closed_form.unwrap();
            for s in [0.2, 7.0] {
                let bd = numerical(&d.scaled(s).unwrap(), 52, 5.0);
                assert!((bd.dt / dt_a - s).abs() < 1e-6 * s);
                let b = bd.closed_form.unwrap();
                for (x, y) in a.code.coeffs().iter().zip(b.code.coeffs()) {
                    assert!((x - y).abs() < 1e-7, "{x} vs {y}");
                }
                let (pa, pb) = (a.performance, b.performance);
                assert!((pa.average_gain - pb.average_gain).abs() < 1e-7);
                assert!((pa.risk - pb.risk).abs() < 1e-6);
                assert!(
                    ((pa.expected_noise_gain - pb.expected_noise_gain) / pa.expected_noise_gain)
                        .abs()
                        < 1e-6
                );
            }
        }
    }

    #[test]
    fn designs_beat_the_snapshot_on_average_and_lengthen_with_c() {
        // Thesis tables A.2/A.3 (L = 52): gains grow with c, Gaussian > uniform.
        for (d, lo) in [
            (VelocityDensity::gaussian(0.25).unwrap(), 1.2),
            (VelocityDensity::uniform(1.0).unwrap(), 1.05),
        ] {
            let g5 = numerical(&d, 52, 5.0).performance;
            let g1 = numerical(&d, 52, 1.0).performance;
            assert!(
                g5.average_gain > lo && g5.average_gain > g1.average_gain,
                "{g5:?} {g1:?}"
            );
            assert!(g5.risk > 0.0 && g5.expected_noise.is_finite());
        }
    }

    #[test]
    fn still_background_is_the_limit_of_narrow_boxes() {
        // ρ = ½δ_0 + ½δ_1 against ½·U[-ε, ε] + ½δ_1: the codes (which differ by the spike of
        // w_ε^{1/4}, of integral O(ε^{3/4})) and the figures converge as ε → 0.
        let d = VelocityDensity::histogram(&[(0.0, 0.5), (1.0, 0.5)]).unwrap();
        let limit_design = numerical(&d, 52, 20.0);
        // The limit of the closed forms (the design itself keeps the optimised code).
        let limit = limit_design.closed_form.clone().unwrap();
        let (mut last_dev, mut last_rel) = (f64::INFINITY, f64::INFINITY);
        for eps in [1e-2, 1e-3, 1e-4, 1e-5, 1e-6] {
            let box_d = VelocityDensity::mixture_uniform(eps, 0.5, vec![(1.0, 0.5)]).unwrap();
            let snap = best_snapshot_on_average(&box_d).unwrap();
            assert!(
                (snap.best_blur_on_average - limit_design.snapshot.best_blur_on_average).abs()
                    < 1e-4
            );
            let dt = design_time_step(&snap, 52, 20.0).unwrap();
            let c = numerical_code(&box_d, 52, dt).unwrap();
            let lim_c = numerical_code(&d, 52, dt).unwrap();
            let dev = c
                .coeffs()
                .iter()
                .zip(lim_c.coeffs())
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            let p = evaluate(&c, ShutterKind::Numerical, &box_d, &snap).unwrap();
            let rel = (p.expected_noise / limit.performance.expected_noise - 1.0).abs();
            assert!(dev < last_dev && rel < last_rel, "eps {eps}: {dev} {rel}");
            (last_dev, last_rel) = (dev, rel);
        }
        assert!(last_dev < 1e-3 && last_rel < 1e-3, "{last_dev} {last_rel}");
    }

    #[test]
    fn bad_requests_are_refused() {
        let d = VelocityDensity::gaussian(0.25).unwrap();
        let cfg = |length, c| DesignConfig {
            length,
            exposure_factor: c,
            constraint: Constraint::Numerical,
            seed: 0,
        };
        assert!(design(&d, &cfg(0, 5.0)).is_err());
        assert!(design(&d, &cfg(52, 0.0)).is_err());
        // c b*/L > 1.
        let e = design(&d, &cfg(52, 40.0)).unwrap_err().to_string();
        assert!(e.contains("exceeds 1"), "{e}");
    }

    fn constrained(d: &VelocityDensity, constraint: Constraint) -> crate::design::optimal::Design {
        design(
            d,
            &DesignConfig {
                length: 52,
                exposure_factor: 5.0,
                constraint,
                seed: 7,
            },
        )
        .unwrap()
    }

    #[test]
    fn analog_and_binary_designs_respect_constraints_and_beat_projections() {
        for d in [
            VelocityDensity::gaussian(0.25).unwrap(),
            VelocityDensity::uniform(1.0).unwrap(),
        ] {
            let a = constrained(&d, Constraint::Analog);
            assert!(a.code.is_analog());
            let pa = a.projection.as_ref().unwrap();
            assert!(a.performance.expected_noise <= pa.performance.expected_noise);
            let b = constrained(&d, Constraint::Binary);
            assert!(b.code.coeffs().iter().all(|&x| x == 0.0 || x == 1.0));
            let pb = b.projection.as_ref().unwrap();
            assert!(b.performance.expected_noise <= pb.performance.expected_noise);
            // At least as good as Agrawal's code and the best of 1000 random codes.
            assert_eq!(b.baselines.len(), 2);
            for r in &b.baselines {
                assert!(
                    b.performance.expected_noise <= r.performance.expected_noise,
                    "{}: {} vs {} {}",
                    d.label(),
                    b.performance.expected_noise,
                    r.name,
                    r.performance.expected_noise
                );
            }
            // Binary codes are analog codes: the analog design starts from the binary minima.
            assert!(a.performance.expected_noise <= b.performance.expected_noise * (1.0 + 1e-4));
            // Thm IV.2.2 ordering on average: numerical ≥ analog in expected noise gain.
            let n = constrained(&d, Constraint::Numerical);
            assert!(n.performance.expected_noise <= a.performance.expected_noise * (1.0 + 1e-6));
        }
    }

    #[test]
    fn binary_design_is_deterministic() {
        let d = VelocityDensity::uniform(1.0).unwrap();
        let a = constrained(&d, Constraint::Binary);
        let b = constrained(&d, Constraint::Binary);
        assert_eq!(a.code, b.code);
    }
}
