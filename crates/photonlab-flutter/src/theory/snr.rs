//! The SNR of the deconvolved image: spectral variance, noise integral and gain over the
//! best snapshot, for the numerical (Thm III.1.3) and the analog (Thm IV.1.2) shutter.

use crate::code::spectrum::{abs_alpha_hat, abs_alpha_hat_per_dt, invertibility};
use crate::code::Code;
use crate::error::{FlutterError, Result};
use crate::theory::snapshot::best_snapshot_noise;
use photonlab_core::quad::{integrate_with, QuadOptions};
use std::f64::consts::PI;

/// How the code is applied.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ShutterKind {
    /// Numerical flutter shutter (ch. III): the sensor reads each slot, the code combines
    /// the readings afterwards; any real gains. Noise factor `‖α‖₂²`.
    Numerical,
    /// Analog flutter shutter (ch. IV): an optical gain in `[0, 1]` before the sensor.
    /// Noise factor `‖α‖₁`.
    Analog,
}

impl ShutterKind {
    /// Both shutters, numerical first.
    pub const ALL: [ShutterKind; 2] = [ShutterKind::Numerical, ShutterKind::Analog];

    /// `"numerical"` or `"analog"`, as serialised, parsed and displayed.
    ///
    /// ```
    /// use photonlab_flutter::ShutterKind;
    /// assert_eq!(ShutterKind::Numerical.name(), "numerical");
    /// assert_eq!(ShutterKind::Analog.name(), "analog");
    /// ```
    pub fn name(self) -> &'static str {
        match self {
            ShutterKind::Numerical => "numerical",
            ShutterKind::Analog => "analog",
        }
    }
}

impl std::str::FromStr for ShutterKind {
    type Err = FlutterError;

    /// Parses a [`ShutterKind::name`] exactly (lowercase).
    ///
    /// ```
    /// use photonlab_flutter::ShutterKind;
    /// assert_eq!("analog".parse::<ShutterKind>()?, ShutterKind::Analog);
    /// let e = "optical".parse::<ShutterKind>().unwrap_err().to_string();
    /// assert_eq!(e, "invalid shutter: \"optical\": use numerical or analog");
    /// # Ok::<(), photonlab_flutter::FlutterError>(())
    /// ```
    fn from_str(s: &str) -> Result<Self> {
        ShutterKind::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| {
                FlutterError::param("shutter", format!("{s:?}: use numerical or analog"))
            })
    }
}

impl std::fmt::Display for ShutterKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Refuses analog use of a code with a gain outside `[0, 1]` (ch. IV definition).
///
/// ```
/// use photonlab_flutter::snr::check_analog;
/// use photonlab_flutter::BuiltinCode;
/// assert!(check_analog(&BuiltinCode::Agrawal.code(1.0)?).is_ok()); // gains in {0, 1}
/// assert!(check_analog(&BuiltinCode::Random.code(1.0)?).is_err()); // negative gains
/// # Ok::<(), photonlab_flutter::FlutterError>(())
/// ```
pub fn check_analog(code: &Code) -> Result<()> {
    if let Some((k, a)) = code
        .coeffs()
        .iter()
        .enumerate()
        .find(|(_, a)| !(0.0..=1.0).contains(*a))
    {
        return Err(FlutterError::param(
            "code",
            format!(
                "an analog shutter only realises gains in [0, 1], but coefficient {k} is {a}; \
                 use the numerical shutter (drop `analog`) or rescale the code into [0, 1]"
            ),
        ));
    }
    Ok(())
}

/// The noise factor of the variance: `‖α‖₂² = Δt Σα_k²` (Thm III.1.3) or
/// `‖α‖₁ = Δt Σ|α_k|` (Thm IV.1.2).
///
/// ```
/// use photonlab_flutter::snr::noise_factor;
/// use photonlab_flutter::{Code, ShutterKind};
/// let c = Code::new(vec![1.0, 0.5, 0.25], 2.0)?;
/// assert_eq!(noise_factor(&c, ShutterKind::Numerical), c.l2_norm_sq());
/// assert_eq!(noise_factor(&c, ShutterKind::Analog), c.l1_norm());
/// assert_eq!(noise_factor(&c, ShutterKind::Analog), 3.5);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn noise_factor(code: &Code, kind: ShutterKind) -> f64 {
    match kind {
        ShutterKind::Numerical => code.l2_norm_sq(),
        ShutterKind::Analog => code.l1_norm(),
    }
}

/// The variance of the deconvolved image's spectrum at `ξ`, per unit `‖u‖₁`:
/// Thm III.1.3 `‖α‖₂² / |α̂(vξ)|²`, Thm IV.1.2 `‖α‖₁ / |α̂(vξ)|²` (infinite at a zero).
///
/// ```
/// use photonlab_flutter::snr::spectral_variance;
/// use photonlab_flutter::{abs_alpha_hat, BuiltinCode, Code, ShutterKind};
/// // A one-slot snapshot at ξ = 0: Δt / Δt² = 1/Δt.
/// let snap = Code::new(vec![1.0], 0.5)?;
/// assert!((spectral_variance(&snap, 1.0, ShutterKind::Numerical, 0.0) - 2.0).abs() < 1e-12);
/// let c = BuiltinCode::Agrawal.code(1.0)?;
/// let s = spectral_variance(&c, 1.0, ShutterKind::Analog, 0.7);
/// assert!((s - c.l1_norm() / abs_alpha_hat(&c, 0.7).powi(2)).abs() < 1e-12 * s);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn spectral_variance(code: &Code, velocity: f64, kind: ShutterKind, xi: f64) -> f64 {
    noise_factor(code, kind) / abs_alpha_hat(code, velocity * xi).powi(2)
}

const NOISE_QUAD: QuadOptions = QuadOptions {
    rel_tol: 1e-10,
    abs_tol: 1e-300,
    max_intervals: 4000,
};

/// `∫_{-π}^{π} dξ / m(ξ)` for an even, positive `m` (a squared modulus), split at `breaks`
/// (the places where `m` has near-zeros, inside `(0, π)`) so that each peak of `1/m` is at
/// an end of a sub-interval, where the adaptive rule refines.
pub(crate) fn band_integral_of_inverse(
    mut m: impl FnMut(f64) -> f64,
    breaks: &[f64],
) -> Result<f64> {
    let mut points = Vec::with_capacity(breaks.len() + 2);
    points.push(0.0);
    points.extend(breaks.iter().copied().filter(|&b| b > 0.0 && b < PI));
    points.push(PI);
    let mut total = 0.0;
    for w in points.windows(2) {
        if w[1] > w[0] {
            total += integrate_with(|xi| 1.0 / m(xi), w[0], w[1], NOISE_QUAD)?.value;
        }
    }
    // Symmetry |α̂(-ξ)| = |α̂(ξ)| for a real kernel.
    Ok(2.0 * total)
}

/// The noise integral `N(α, v) = ∫_{-π}^{π} ‖α‖² / |α̂(vξ)|² dξ` (Thm III.1.3, IV.1.2), with
/// `‖α‖² = ‖α‖₂²` (numerical) or `‖α‖₁` (analog); `SNR ∝ 1/√N` (average SNR II.9).
///
/// Fails with [`FlutterError::NotInvertible`] when `α̂(vξ)` vanishes on the band, and
/// refuses analog codes outside `[0, 1]` and `|v|Δt ≥ 2`.
///
/// ```
/// use photonlab_flutter::snapshot::snapshot_noise_integral;
/// use photonlab_flutter::{noise_integral, Code, ShutterKind};
/// // The one-slot code is a snapshot: the same noise as Thm V.1.2's closed form.
/// let snap = Code::new(vec![1.0], 1.0)?;
/// let n = noise_integral(&snap, 1.0, ShutterKind::Numerical)?;
/// assert!((n / snapshot_noise_integral(1.0, 1.0)? - 1.0).abs() < 1e-8);
/// // The accumulation code is not invertible at |v|Δt = 1.
/// let acc = photonlab_flutter::BuiltinCode::Accumulation.code(1.0)?;
/// assert!(noise_integral(&acc, 1.0, ShutterKind::Numerical).is_err());
/// # Ok::<(), photonlab_flutter::FlutterError>(())
/// ```
pub fn noise_integral(code: &Code, velocity: f64, kind: ShutterKind) -> Result<f64> {
    snr_report(code, velocity, kind)?
        .noise_integral
        .ok_or_else(|| not_invertible(code, velocity))
}

fn not_invertible(code: &Code, velocity: f64) -> FlutterError {
    let min = invertibility(code, velocity).map_or(0.0, |i| i.min_abs_ft);
    FlutterError::NotInvertible {
        min_abs_ft: min,
        reason: format!(
            "the transform vanishes on the band at v = {velocity}, dt = {}: change dt or the code",
            code.dt()
        ),
    }
}

/// The gain over the best snapshot, `√(N*_snapshot(v) / N(α, v))` (Thm V.1.2, ch. VI).
///
/// ```
/// use photonlab_flutter::{gain_vs_best_snapshot, BuiltinCode, ShutterKind};
/// // The 52-tap motion-invariant code at v = 1, Δt = 1 (docs/flutter/theory.md, `snr --all`).
/// let mip = BuiltinCode::Mip.code(1.0).unwrap();
/// let g = gain_vs_best_snapshot(&mip, 1.0, ShutterKind::Numerical).unwrap();
/// assert!((g - 0.6185).abs() < 1e-3);
/// ```
pub fn gain_vs_best_snapshot(code: &Code, velocity: f64, kind: ShutterKind) -> Result<f64> {
    snr_report(code, velocity, kind)?
        .gain_vs_best_snapshot
        .ok_or_else(|| not_invertible(code, velocity))
}

/// Everything the SNR theory says about one code at one velocity.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct SnrReport {
    /// Numerical or analog.
    pub kind: ShutterKind,
    /// Whether `|α̂(vξ)| > 0` on the band (see [`crate::code::spectrum::INVERTIBILITY_REL_TOL`]).
    pub invertible: bool,
    /// `min_{ξ∈[-π,π]} |α̂(vξ)|`.
    pub min_abs_ft: f64,
    /// `‖α‖₁ = Δt Σ|α_k|`.
    pub l1_norm: f64,
    /// `‖α‖₂² = Δt Σα_k²`.
    pub l2_norm_sq: f64,
    /// `N(α, v)`; `None` when not invertible.
    pub noise_integral: Option<f64>,
    /// `√(N*_snapshot(v) / N(α, v))`; `None` when not invertible.
    pub gain_vs_best_snapshot: Option<f64>,
}

/// The SNR report of a code at a velocity. A non-invertible code is not an error here: its
/// report has `invertible: false` and no noise integral or gain.
///
/// ```
/// use photonlab_flutter::{snr_report, BuiltinCode, ShutterKind};
/// let code = BuiltinCode::Agrawal.code(1.0).unwrap();
/// let r = snr_report(&code, 1.0, ShutterKind::Numerical).unwrap();
/// assert!(r.invertible);
/// assert!((r.gain_vs_best_snapshot.unwrap() - 0.5638).abs() < 1e-3);
/// ```
pub fn snr_report(code: &Code, velocity: f64, kind: ShutterKind) -> Result<SnrReport> {
    if kind == ShutterKind::Analog {
        check_analog(code)?;
    }
    let inv = invertibility(code, velocity)?;
    let (noise, gain) = if inv.invertible {
        // Thm III.1.3 / IV.1.2: N = ‖α‖² ∫ dξ / |α̂(vξ)|², integrated per unit slot length
        // (|α̂|² underflows for tiny Δt) and scaled back: |α̂|² = Δt² |α̂/Δt|².
        let integral = band_integral_of_inverse(
            |xi| abs_alpha_hat_per_dt(code, velocity * xi).powi(2),
            &inv.local_minima,
        )?;
        let n = noise_factor(code, kind) / code.dt() * (integral / code.dt());
        (Some(n), Some((best_snapshot_noise(velocity)? / n).sqrt()))
    } else {
        (None, None)
    };
    Ok(SnrReport {
        kind,
        invertible: inv.invertible,
        min_abs_ft: inv.min_abs_ft,
        l1_norm: code.l1_norm(),
        l2_norm_sq: code.l2_norm_sq(),
        noise_integral: noise,
        gain_vs_best_snapshot: gain,
    })
}

#[allow(clippy::unwrap_used)]
#[cfg(test)]
mod tests {
    use super::*;
    use crate::code::catalog::BuiltinCode;
    use crate::code::discretize::sinc_code;
    use crate::theory::snapshot::{best_snapshot, snapshot_noise_integral};
    use proptest::prelude::*;

    fn gain(code: &Code, v: f64, kind: ShutterKind) -> f64 {
        gain_vs_best_snapshot(code, v, kind).unwrap()
    }

    #[test]
    fn the_figures_depend_on_v_dt_only_whatever_the_magnitude_of_dt() {
        // (Δt, v) → (λΔt, v/λ): α̂ scales by λ, N = ‖α‖² ∫ 1/|α̂|² by 1/λ, the gain not at
        // all. |α̂|² underflows for Δt ≈ 1e-300, hence the band searched per unit slot length.
        let base = BuiltinCode::Agrawal.code(1.0).unwrap();
        let r1 = snr_report(&base, 1.0, ShutterKind::Numerical).unwrap();
        for lambda in [1e-300, 1e-200, 1e-100, 1e-8, 1e8, 1e100, 1e200] {
            let code = base.with_dt(lambda).unwrap();
            let inv = invertibility(&code, 1.0 / lambda).unwrap();
            assert!(inv.invertible, "dt {lambda}");
            assert!(
                (inv.min_abs_ft / lambda / r1.min_abs_ft - 1.0).abs() < 1e-12,
                "dt {lambda}"
            );
            let r = snr_report(&code, 1.0 / lambda, ShutterKind::Numerical).unwrap();
            let n = r.noise_integral.unwrap();
            assert!(
                (n * lambda / r1.noise_integral.unwrap() - 1.0).abs() < 1e-9,
                "dt {lambda}"
            );
            let (g, g1) = (
                r.gain_vs_best_snapshot.unwrap(),
                r1.gain_vs_best_snapshot.unwrap(),
            );
            assert!((g / g1 - 1.0).abs() < 1e-9, "dt {lambda}: gain {g} vs {g1}");
        }
        // The accumulation code stays not invertible at vΔt = 1, whatever Δt.
        let acc = BuiltinCode::Accumulation.code(1e-300).unwrap();
        assert!(!invertibility(&acc, 1e300).unwrap().invertible);
    }

    #[test]
    fn snapshot_code_matches_the_snapshot_theory() {
        // A one-slot code is a snapshot: its N is the closed form 4π ln 2 at |v|Δt = 1.
        let snap = BuiltinCode::Snapshot.code(1.0).unwrap();
        let n = noise_integral(&snap, 1.0, ShutterKind::Numerical).unwrap();
        assert!((n - 4.0 * PI * 2f64.ln()).abs() < 1e-8, "{n}");
        assert!(gain(&snap, 1.0, ShutterKind::Numerical) < 1.0);
        let best = best_snapshot(1.0).unwrap();
        let at_best = snap.with_dt(best.best_exposure).unwrap();
        for kind in [ShutterKind::Numerical, ShutterKind::Analog] {
            assert!((gain(&at_best, 1.0, kind) - 1.0).abs() < 1e-9);
        }
        for dt in [0.3, 0.8, 1.3, 1.9] {
            let g = gain(&snap.with_dt(dt).unwrap(), 1.0, ShutterKind::Numerical);
            assert!(g <= 1.0 + 1e-12, "dt {dt}: {g}");
            let n = noise_integral(&snap.with_dt(dt).unwrap(), 1.0, ShutterKind::Numerical);
            assert!((n.unwrap() - snapshot_noise_integral(1.0, dt).unwrap()).abs() < 1e-7);
        }
    }

    #[test]
    fn sinc_code_approaches_the_ideal_bound() {
        let best = best_snapshot(1.0).unwrap();
        let bound = best.ideal_flutter_gain;
        // At |v|Δt = 1 the infinite sinc code has |α̂| = 1 on the band and, by Parseval,
        // ‖α‖₂² = (1/2π) ∫ dξ / sinc²(ξ/2π) = 2 ln 2: the noise of a one-pixel snapshot,
        // N = 4π ln 2 (Cor III.2.2: discretising loses SNR). The 52-tap code is close to it.
        let at_unit = (best.noise_integral / (4.0 * PI * 2f64.ln())).sqrt();
        let c52 = BuiltinCode::Sinc.code(1.0).unwrap();
        let g52 = gain(&c52, 1.0, ShutterKind::Numerical);
        assert!((g52 - at_unit).abs() < 1e-3, "{g52} vs {at_unit}");
        // Thm VI.1.4, Cor VI.1.7: with Δt → 0 (and the code spanning ≥ 52 pixels) the gain
        // rises to 1/(2π·0.1359) ≈ 1.17 and never exceeds it.
        let mut last = 0.0;
        for blur in [1.0, 0.5, 0.25, 0.125] {
            let len = (52.0 / blur) as usize;
            let c = sinc_code(len, blur).unwrap();
            let g = gain(&c, 1.0, ShutterKind::Numerical);
            assert!(g <= bound + 1e-6, "blur {blur}: {g} > {bound}");
            assert!(g > last, "blur {blur}: {g} <= {last}");
            last = g;
        }
        assert!(last > 1.15 && bound - last < 0.02, "{last} vs {bound}");
    }

    #[test]
    fn accumulation_is_not_invertible() {
        let acc = BuiltinCode::Accumulation.code(1.0).unwrap();
        let r = snr_report(&acc, 1.0, ShutterKind::Numerical).unwrap();
        assert!(!r.invertible && r.gain_vs_best_snapshot.is_none());
        assert!(matches!(
            gain_vs_best_snapshot(&acc, 1.0, ShutterKind::Numerical),
            Err(FlutterError::NotInvertible { .. })
        ));
    }

    #[test]
    fn analog_refusals_and_ordering() {
        let random = BuiltinCode::Random.code(1.0).unwrap();
        assert!(snr_report(&random, 1.0, ShutterKind::Analog).is_err());
        let agrawal = BuiltinCode::Agrawal.code(1.0).unwrap();
        let a = gain(&agrawal, 1.0, ShutterKind::Analog);
        let n = gain(&agrawal, 1.0, ShutterKind::Numerical);
        // Binary code: Σα² = Σ|α|, so both kinds coincide.
        assert!((a - n).abs() < 1e-12);
        assert!(snr_report(&agrawal.with_dt(2.0).unwrap(), 1.0, ShutterKind::Numerical).is_err());
    }

    #[test]
    fn spectral_variance_integrates_to_the_noise_integral() {
        let c = BuiltinCode::Random.code(0.8).unwrap();
        let n = noise_integral(&c, 1.1, ShutterKind::Numerical).unwrap();
        let q = photonlab_core::quad::integrate(
            |xi| spectral_variance(&c, 1.1, ShutterKind::Numerical, xi),
            -PI,
            PI,
        )
        .unwrap();
        assert!(((q - n) / n).abs() < 1e-8);
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]

        #[test]
        fn analog_gain_never_beats_numerical(
            c in proptest::collection::vec(0.0f64..=1.0, 2..40),
            dt in 0.05f64..1.5,
        ) {
            // Thm IV.2.2: for gains in [0, 1], Σα² ≤ Σα, so N_analog ≥ N_numerical.
            prop_assume!(c.iter().any(|&x| x > 1e-3));
            let code = Code::new(c, dt).unwrap();
            let a = snr_report(&code, 1.0, ShutterKind::Analog).unwrap();
            let n = snr_report(&code, 1.0, ShutterKind::Numerical).unwrap();
            prop_assert_eq!(a.invertible, n.invertible);
            if let (Some(ga), Some(gn)) = (a.gain_vs_best_snapshot, n.gain_vs_best_snapshot) {
                prop_assert!(ga <= gn * (1.0 + 1e-9), "{} > {}", ga, gn);
            }
        }

        #[test]
        fn numerical_gain_is_scale_invariant(
            c in proptest::collection::vec(-1.0f64..=1.0, 2..40),
            lambda in prop_oneof![-1e3f64..-1e-3, 1e-3f64..1e3],
            v in 0.2f64..1.5,
        ) {
            prop_assume!(c.iter().any(|&x| x.abs() > 1e-3));
            let code = Code::new(c, 1.0).unwrap();
            let r1 = snr_report(&code, v, ShutterKind::Numerical).unwrap();
            let r2 = snr_report(&code.scaled(lambda).unwrap(), v, ShutterKind::Numerical).unwrap();
            prop_assert_eq!(r1.invertible, r2.invertible);
            if let (Some(g1), Some(g2)) = (r1.gain_vs_best_snapshot, r2.gain_vs_best_snapshot) {
                prop_assert!(((g1 - g2) / g1).abs() < 1e-7, "{} vs {}", g1, g2);
            }
        }
    }
}
