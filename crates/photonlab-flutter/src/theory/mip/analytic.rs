//! The accelerating camera's transform in closed form and its noise integral for any sweep
//! (Thm V.2.1, Thm IV.1.2 with `‖K‖₁ = T`), from the Fresnel integrals of [`super::fresnel`].

use super::camera::{check_uniform_sweep, MipCamera, MipReport};
use super::fresnel::{fresnel_envelope, fresnel_series, C_HALF, SERIES_LIMIT};
use crate::code::spectrum::{check_velocity, sinc, INVERTIBILITY_REL_TOL};
use crate::error::{FlutterError, Result};
use crate::theory::snapshot::{best_snapshot_noise, inverse_sinc2_band_integral};
use num_complex::Complex64;
use photonlab_core::quad::{integrate_with, minimize, QuadOptions};
use photonlab_core::CoreError;
use rayon::prelude::*;
use std::f64::consts::PI;

/// The largest number of oscillations of `1/|K̂|²` on `[0, π]` integrated exactly.
pub const EXACT_CYCLES: f64 = 3000.0;

/// A phase is averaged out only beyond the point where it has turned this many times.
pub const AVERAGE_AFTER_CYCLES: f64 = 200.0;

/// The geometry of a camera's kernel that the transform depends on.
#[derive(Clone, Copy, Debug)]
struct Geometry {
    /// `|a|`.
    abs_a: f64,
    /// `s₁ = -T/2 + v/a`, `s₂ = T/2 + v/a`.
    s1: f64,
    s2: f64,
    /// `f_j = |a| s_j² / 2`.
    f1: f64,
    f2: f64,
    /// `|f₂ - f₁| = |v| T`, computed without cancellation.
    df: f64,
    /// The fold `s = 0` lies inside `(s₁, s₂)`.
    fold_inside: bool,
}

impl Geometry {
    fn new(cam: &MipCamera) -> Option<Geometry> {
        if cam.accel == 0.0 {
            return None;
        }
        let r = cam.velocity / cam.accel;
        let (s1, s2) = (-cam.exposure / 2.0 + r, cam.exposure / 2.0 + r);
        let abs_a = cam.accel.abs();
        Some(Geometry {
            abs_a,
            s1,
            s2,
            f1: abs_a * s1 * s1 / 2.0,
            f2: abs_a * s2 * s2 / 2.0,
            df: (cam.velocity * cam.exposure).abs(),
            fold_inside: s1 < 0.0 && s2 > 0.0,
        })
    }

    /// `x_j = s_j √(ξ|a|/π)`.
    fn xs(&self, xi: f64) -> (f64, f64) {
        let mu = (xi * self.abs_a / PI).sqrt();
        (self.s1 * mu, self.s2 * mu)
    }

    /// `|Φ(x₂) - Φ(x₁)|²` at `ξ > 0`, exactly (phases from the frequencies).
    fn g_abs_sq(&self, xi: f64) -> f64 {
        let (x1, x2) = self.xs(xi);
        let (a1, a2) = (x1.abs(), x2.abs());
        if a1 <= SERIES_LIMIT && a2 <= SERIES_LIMIT {
            return (fresnel_series(x2) - fresnel_series(x1)).norm_sqr();
        }
        // Φ(±|x|) = ±(c - e^{-iθ} h(|x|)), θ = ξ f.
        let tail = |ax: f64, f: f64| {
            if ax <= SERIES_LIMIT {
                C_HALF - fresnel_series(ax)
            } else {
                fresnel_envelope(ax) * Complex64::from_polar(1.0, -(xi * f).rem_euclid(2.0 * PI))
            }
        };
        if !self.fold_inside && a1 > SERIES_LIMIT && a2 > SERIES_LIMIT {
            // ±(e^{-iθ₁}h₁ - e^{-iθ₂}h₂): only the relative phase ξ|f₂ - f₁| = ξ|v|T counts.
            let (h_lo, h_hi) = if self.f1 <= self.f2 {
                (fresnel_envelope(a1), fresnel_envelope(a2))
            } else {
                (fresnel_envelope(a2), fresnel_envelope(a1))
            };
            let rel = Complex64::from_polar(1.0, -(xi * self.df).rem_euclid(2.0 * PI));
            return (h_lo - h_hi * rel).norm_sqr();
        }
        let (t1, t2) = (tail(a1, self.f1), tail(a2, self.f2));
        let g = if self.fold_inside {
            // x₁ < 0 < x₂: Φ(x₂) + Φ(|x₁|).
            C_HALF * 2.0 - t1 - t2
        } else if x1 >= 0.0 {
            t1 - t2
        } else {
            t2 - t1
        };
        g.norm_sqr()
    }
}

/// `|K̂(ξ)|` of the camera, in closed form; `T` at `ξ = 0`.
///
/// With `p(t) = a t²/2 + v t` on `[-T/2, T/2]` (V.7) and `s = t + v/a`,
/// `K̂(ξ) = ∫ e^{-iξp(t)} dt = e^{iξv²/2a} ∫_{s₁}^{s₂} e^{-iξa s²/2} ds`, `s₁,₂ = ∓T/2 + v/a`.
/// The substitution `x = s √(|ξa|/π)` turns it into Fresnel integrals:
/// `|K̂(ξ)| = √(π/|ξa|) |Φ(x₂) - Φ(x₁)|`, `Φ(x) = ∫_0^x e^{-iπu²/2} du`. For `x ≥ 0`,
/// `Φ(x) = c - e^{-iθ} h(x)` with `c = (1 - i)/2`, `θ = πx²/2` and the slowly varying
/// envelope `h` of [`fresnel_envelope`]. The phases are formed as `θ_j = ξ f_j` with the
/// endpoint frequencies `f_j = |a| s_j²/2` (the distance in pixels from the kernel's fold,
/// where `p' = 0`, to its ends), never from `x²`, so that they stay exact for sweeps of `10¹¹`
/// pixels.
///
/// ```
/// use photonlab_flutter::mip_analytic::kernel_ft_abs_analytic;
/// use photonlab_flutter::MipCamera;
/// let cam = MipCamera::new(1.5, 2.0, 0.3)?;
/// assert_eq!(kernel_ft_abs_analytic(&cam, 0.0), 2.0); // T
/// for xi in [0.4, 1.7, 3.0] {
///     assert!((kernel_ft_abs_analytic(&cam, xi) - cam.kernel_ft(xi)?.norm()).abs() < 1e-9);
/// }
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn kernel_ft_abs_analytic(cam: &MipCamera, xi: f64) -> f64 {
    let xi = xi.abs();
    match Geometry::new(cam) {
        None => {
            // a = 0: the snapshot of exposure T at velocity v.
            cam.exposure * sinc(xi * cam.velocity * cam.exposure / (2.0 * PI)).abs()
        }
        Some(g) => {
            if xi == 0.0 {
                return cam.exposure;
            }
            (g.g_abs_sq(xi) * PI / (xi * g.abs_a)).sqrt()
        }
    }
}

/// How the band integral of one camera was computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum MipIntegration {
    /// Every oscillation resolved.
    Exact,
    /// The common phase of the two ends averaged out beyond the split (locked ends).
    CommonPhase,
    /// The faster end's phase averaged out beyond the split.
    FasterEnd,
    /// Both phases averaged out beyond the split.
    BothEnds,
    /// The fold outside the exposure: the relative phase averaged out beyond the split.
    RelativePhase,
}

/// The band integral `∫_0^π dξ / |K̂(ξ)|²`, the minimum of `|K̂|` on `[0, π]` (a lower
/// bound of the envelope where phases are averaged) and the method.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct MipBandIntegral {
    /// `∫_0^π dξ / |K̂(ξ)|²`.
    pub half_band_integral: f64,
    /// `min_{ξ∈[0,π]} |K̂(ξ)|` over the evaluation nodes (exact part) and a lower bound of
    /// the envelope (averaged part).
    pub min_abs_ft: f64,
    /// How the oscillations were handled.
    pub integration: MipIntegration,
    /// Where the averaging starts (`π` when exact).
    pub split: f64,
}

const PANEL_QUAD: QuadOptions = QuadOptions {
    rel_tol: 1e-10,
    abs_tol: 1e-300,
    max_intervals: 400,
};

/// The thresholds of [`mip_band_integral_with`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MipIntegrationOptions {
    /// Integrate exactly when the integrand makes at most this many oscillations on `[0, π]`.
    pub exact_cycles: f64,
    /// Average a phase out only beyond the `ξ` where it has turned this many times.
    pub average_after_cycles: f64,
}

impl Default for MipIntegrationOptions {
    fn default() -> Self {
        MipIntegrationOptions {
            exact_cycles: EXACT_CYCLES,
            average_after_cycles: AVERAGE_AFTER_CYCLES,
        }
    }
}

/// The largest number of quadrature panels of one band integral.
pub const MAX_PANELS: usize = 2_000_000;

/// `∫_a^b f` on panels no wider than `width` (and a geometric grading from `a > 0` so that a
/// smooth `ξ`-scale envelope is resolved), each adaptive; also returns the smallest of
/// `lower` on 8 points per panel.
fn panel_integral(
    f: &(dyn Fn(f64) -> f64 + Sync),
    lower: &(dyn Fn(f64) -> f64 + Sync),
    a: f64,
    b: f64,
    width: f64,
) -> Result<(f64, f64)> {
    if b <= a {
        return Ok((0.0, f64::INFINITY));
    }
    let mut edges = vec![a];
    let mut x = a;
    while x < b {
        let step = width
            .min(if x > 0.0 { x / 4.0 } else { width })
            .max((b - a) * 1e-9);
        x = (x + step).min(b);
        edges.push(x);
        if edges.len() > MAX_PANELS {
            return Err(FlutterError::param(
                "accel",
                format!(
                    "the camera's transform needs more than {MAX_PANELS} quadrature panels \
                     (report this camera)"
                ),
            ));
        }
    }
    let parts: Vec<Result<(f64, f64)>> = edges
        .par_windows(2)
        .map(|w| {
            let m = (0..=8)
                .map(|k| lower(w[0] + (w[1] - w[0]) * k as f64 / 8.0))
                .fold(f64::INFINITY, f64::min);
            match integrate_with(f, w[0], w[1], PANEL_QUAD) {
                Ok(q) => Ok((q.value, m)),
                // A panel the adaptive rule cannot resolve holds a peak of 1/|K̂|² too sharp
                // for it: a near-zero of |K̂| (a camera close to uniform motion, whose sinc
                // zeros the acceleration barely lifts). Its depth decides: the caller calls
                // the camera not invertible when it is below the threshold, and refuses it
                // otherwise (the integral is not known to the tolerance).
                // (An integrand that overflows, |K̂|² rounding to 0, is the same case.)
                Err(
                    CoreError::Limits(_)
                    | CoreError::Parameter {
                        name: "integrand", ..
                    },
                ) => Ok((f64::INFINITY, m.min(least(lower, w[0], w[1])))),
                Err(e) => Err(e.into()),
            }
        })
        .collect();
    let mut total = 0.0;
    let mut min = f64::INFINITY;
    for p in parts {
        let (v, m) = p?;
        total += v;
        min = min.min(m);
    }
    Ok((total, min))
}

/// The least value of `g` on `[a, b]`: the least of 64 samples, refined by Brent's method
/// (core's `minimize`, as `band_minima` does) between its neighbours. A panel holds at most
/// about one minimum of `|K̂|²`, whose depth the samples alone overestimate by orders of
/// magnitude near a zero.
fn least(g: &(dyn Fn(f64) -> f64 + Sync), a: f64, b: f64) -> f64 {
    const SAMPLES: usize = 64;
    let h = (b - a) / SAMPLES as f64;
    let at = |i: usize| if i == SAMPLES { b } else { a + h * i as f64 };
    let (mut k, mut best) = (0, f64::INFINITY);
    for i in 0..=SAMPLES {
        let y = g(at(i));
        if y < best {
            (k, best) = (i, y);
        }
    }
    // In a local coordinate u = ξ - ξ_k, so that the tolerance is absolute in u.
    let x0 = at(k);
    let (lo, hi) = (at(k.saturating_sub(1)) - x0, at((k + 1).min(SAMPLES)) - x0);
    match minimize(|u| g(x0 + u), lo, hi, 1e-15) {
        Ok(m) => best.min(m.fx),
        Err(_) => best,
    }
}

/// `∫_0^π dξ / |K̂(ξ)|²` for any sweep ([`mip_band_integral_with`]), default thresholds.
///
/// ```
/// use photonlab_flutter::mip_analytic::mip_band_integral;
/// use photonlab_flutter::MipCamera;
/// use std::f64::consts::PI;
/// // A still camera and scene: |K̂| = T everywhere, so the integral is π / T².
/// let b = mip_band_integral(&MipCamera::new(0.0, 2.0, 0.0)?)?;
/// assert!((b.half_band_integral - PI / 4.0).abs() < 1e-9);
/// assert!((b.min_abs_ft - 2.0).abs() < 1e-12);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn mip_band_integral(cam: &MipCamera) -> Result<MipBandIntegral> {
    mip_band_integral_with(cam, &MipIntegrationOptions::default())
}

/// [`mip_band_integral`] with explicit thresholds (to compare the averaged and the exact
/// integrals where both can run).
///
/// `N = T ∫_{-π}^{π} dξ / |K̂(ξ)|²` (Thm IV.1.2 with `‖K‖₁ = T`), with `|K̂|` as in
/// [`kernel_ft_abs_analytic`]. When the fold is inside the exposure (`|v/a| < T/2`, the camera
/// passes through the landscape's velocity), `Φ(x₂) - Φ(x₁) = 2c - e^{-iθ₂}h₂ - e^{-iθ₁}h₁`:
/// the integrand oscillates with the frequencies `f₁`, `f₂` (up to the sweep, `10¹¹` cycles
/// for the thesis' largest cell) around a smooth mean. Below [`EXACT_CYCLES`] cycles it is
/// integrated exactly (adaptive Gauss–Kronrod on quarter periods). Beyond, the fast phases
/// are averaged out where they have made more than [`AVERAGE_AFTER_CYCLES`] turns, with the
/// closed forms `⟨1/|w - h e^{-iθ}|²⟩_θ = 1/(|w|² - |h|²)` (one phase) and
/// `⟨1/(P - Q cos θ)⟩_θ = 1/√(P² - Q²)` (a second, independent phase): the common phase
/// `(θ₁ + θ₂)/2` when the two are locked (`|f₂ - f₁| = |v|T` small against them), the faster
/// one when they are far apart, both otherwise. The error of an average over a phase that has
/// turned `K` times is `O(|h|/K)` relative (integration by parts); `tests/mip_table.rs`
/// compares the averaged and the exact integrals of every regime where both can run. When
/// the fold is outside the exposure `Φ(x₂) - Φ(x₁) = ±(e^{-iθ₁}h₁ - e^{-iθ₂}h₂)` only depends
/// on `θ₂ - θ₁ = ξ|v|T` (the kernel's support), integrated exactly up to [`EXACT_CYCLES`]
/// cycles and averaged beyond.
///
/// ```
/// use photonlab_flutter::mip_analytic::{
///     mip_band_integral, mip_band_integral_with, MipIntegrationOptions,
/// };
/// use photonlab_flutter::MipCamera;
/// let cam = MipCamera::new(2.0, 1.0, 0.5)?;
/// let default = mip_band_integral_with(&cam, &MipIntegrationOptions::default())?;
/// assert_eq!(default, mip_band_integral(&cam)?);
/// assert!(default.half_band_integral > 0.0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn mip_band_integral_with(
    cam: &MipCamera,
    options: &MipIntegrationOptions,
) -> Result<MipBandIntegral> {
    let Some(g) = Geometry::new(cam) else {
        // a = 0: the snapshot 1/(T² sinc²(ξvT/2π)); invertible only for |v|T < 2.
        let b = (cam.velocity * cam.exposure).abs();
        if b >= 2.0 {
            return Ok(MipBandIntegral {
                half_band_integral: f64::INFINITY,
                min_abs_ft: 0.0,
                integration: MipIntegration::Exact,
                split: PI,
            });
        }
        let full = inverse_sinc2_band_integral(b)?;
        let min = cam.exposure * sinc(b / 2.0);
        return Ok(MipBandIntegral {
            half_band_integral: full / (2.0 * cam.exposure * cam.exposure),
            min_abs_ft: min,
            integration: MipIntegration::Exact,
            split: PI,
        });
    };
    let (f_lo, f_hi) = if g.f1 <= g.f2 {
        (g.f1, g.f2)
    } else {
        (g.f2, g.f1)
    };
    let (s_lo, s_hi) = if g.f1 <= g.f2 {
        (g.s1, g.s2)
    } else {
        (g.s2, g.s1)
    };
    let k = options.average_after_cycles;
    let after = |f: f64| {
        if f > 0.0 {
            (2.0 * PI * k / f).min(PI)
        } else {
            PI
        }
    };
    let exact_freq = if g.fold_inside { f_hi } else { g.df };
    // The plan: (start, end, method, the frequency the region must resolve).
    use MipIntegration::*;
    let plan: Vec<(f64, f64, MipIntegration, f64)> =
        if exact_freq * PI / (2.0 * PI) <= options.exact_cycles {
            vec![(0.0, PI, Exact, exact_freq)]
        } else if !g.fold_inside {
            let a = after(g.df);
            vec![(0.0, a, Exact, g.df), (a, PI, RelativePhase, 0.0)]
        } else {
            let fbar = 0.5 * (f_lo + f_hi);
            if fbar >= 50.0 * g.df {
                let (a, b) = (after(fbar), after(g.df));
                vec![
                    (0.0, a, Exact, f_hi),
                    (a, b, CommonPhase, g.df),
                    (b, PI, BothEnds, 0.0),
                ]
            } else if f_hi >= 50.0 * f_lo {
                let (a, b) = (after(f_hi), after(f_lo));
                vec![
                    (0.0, a, Exact, f_hi),
                    (a, b, FasterEnd, f_lo),
                    (b, PI, BothEnds, 0.0),
                ]
            } else {
                let a = after(f_lo.min(g.df));
                vec![(0.0, a, Exact, f_hi), (a, PI, BothEnds, 0.0)]
            }
        };
    let two_c = C_HALF * 2.0;
    let mu2 = |xi: f64| xi * g.abs_a / PI;
    let env = |xi: f64| {
        let mu = mu2(xi).sqrt();
        (fresnel_envelope(s_lo * mu), fresnel_envelope(s_hi * mu))
    };
    // Lower bound of |K̂|² where the phases are averaged: |G| ≥ √2 - |h₁| - |h₂| with the
    // fold inside, ≥ ||h₂| - |h₁|| outside.
    let envelope_lower = |xi: f64| {
        if xi == 0.0 {
            return cam.exposure * cam.exposure;
        }
        let (h_lo, h_hi) = env(xi);
        let m = if g.fold_inside {
            (two_c.norm() - h_lo.norm() - h_hi.norm()).max(0.0)
        } else {
            (h_hi.norm() - h_lo.norm()).abs()
        };
        m * m / mu2(xi)
    };
    let exact_sq = |xi: f64| {
        if xi == 0.0 {
            cam.exposure * cam.exposure
        } else {
            g.g_abs_sq(xi) / mu2(xi)
        }
    };
    let mut total = 0.0;
    let mut min_sq = f64::INFINITY;
    let mut integration = Exact;
    let mut split = PI;
    let mut unresolved = false;
    for &(a, b, method, resolve) in &plan {
        if b <= a {
            continue;
        }
        if method != Exact && integration == Exact {
            integration = method;
            split = a;
        }
        // ⟨1/|G|²⟩ over the averaged phases, times ξ|a|/π (see the function's docs).
        let integrand = |xi: f64| -> f64 {
            if xi == 0.0 {
                return 1.0 / (cam.exposure * cam.exposure);
            }
            match method {
                Exact => 1.0 / exact_sq(xi),
                CommonPhase => {
                    // G = 2c - e^{-iθ̄}β, |β| = |h_hi e^{-iΔ} + h_lo|, Δ = ξ|v|T.
                    let (h_lo, h_hi) = env(xi);
                    let delta = (xi * g.df).rem_euclid(2.0 * PI);
                    let beta = (h_hi * Complex64::from_polar(1.0, -delta) + h_lo).norm_sqr();
                    mu2(xi) / (two_c.norm_sqr() - beta)
                }
                FasterEnd => {
                    let (h_lo, h_hi) = env(xi);
                    let th = (xi * f_lo).rem_euclid(2.0 * PI);
                    let w = two_c - h_lo * Complex64::from_polar(1.0, -th);
                    mu2(xi) / (w.norm_sqr() - h_hi.norm_sqr())
                }
                BothEnds => {
                    let (h_lo, h_hi) = env(xi);
                    let p = two_c.norm_sqr() + h_lo.norm_sqr() - h_hi.norm_sqr();
                    let q = 2.0 * two_c.norm() * h_lo.norm();
                    mu2(xi) / (p * p - q * q).sqrt()
                }
                RelativePhase => {
                    let (h_lo, h_hi) = env(xi);
                    mu2(xi) / (h_hi.norm_sqr() - h_lo.norm_sqr()).abs()
                }
            }
        };
        let width = if resolve > 0.0 {
            (0.25 * 2.0 * PI / resolve).min(PI / 64.0)
        } else {
            PI / 64.0
        };
        let lower: &(dyn Fn(f64) -> f64 + Sync) = if method == Exact {
            &exact_sq
        } else {
            &envelope_lower
        };
        let (part, m) = panel_integral(&integrand, lower, a, b, width)?;
        if part == f64::INFINITY {
            // A near-zero of |K̂| the panels could not integrate (`panel_integral`): the
            // rest of the band is still scanned for its least |K̂|, which decides below.
            unresolved = true;
            min_sq = min_sq.min(m);
            continue;
        }
        if !(part.is_finite() && part >= 0.0) {
            return Err(FlutterError::param(
                "accel",
                "the averaged noise integrand is not positive: the phases are not separated \
                 enough for the averaging (report this camera)",
            ));
        }
        total += part;
        min_sq = min_sq.min(m);
    }
    if unresolved {
        let depth = min_sq.max(0.0).sqrt();
        if depth <= INVERTIBILITY_REL_TOL * cam.l1_norm() {
            // Not invertible (the report's criterion): the integral diverges for it.
            return Ok(MipBandIntegral {
                half_band_integral: f64::INFINITY,
                min_abs_ft: depth,
                integration,
                split,
            });
        }
        return Err(FlutterError::param(
            "accel",
            format!(
                "|K̂| comes within {:.2e} T of zero (the invertibility threshold is \
                 {INVERTIBILITY_REL_TOL:e} T) and 1/|K̂|² cannot be integrated to tolerance near \
                 it: with `accel` = {}, `velocity` = {}, `exposure` = {} the motion is too close \
                 to uniform; use a larger |`accel`| or a smaller |`velocity`| x `exposure`",
                depth / cam.l1_norm(),
                cam.accel,
                cam.velocity,
                cam.exposure
            ),
        ));
    }
    Ok(MipBandIntegral {
        half_band_integral: total,
        min_abs_ft: min_sq.max(0.0).sqrt(),
        integration,
        split,
    })
}

/// The report of a camera from the closed-form transform ([`mip_band_integral`]), for any
/// sweep, with the band integral it comes from (how it was computed).
///
/// ```
/// use photonlab_flutter::{mip_camera_report_analytic, mip_camera_report_direct, MipCamera};
/// // The closed form agrees with the direct integration of K̂ on a short sweep.
/// let cam = MipCamera::new(2.0, 1.0, 0.5)?;
/// let (closed, _) = mip_camera_report_analytic(&cam, 0.5)?;
/// let direct = mip_camera_report_direct(&cam, 0.5)?;
/// let (a, b) = (closed.gain_vs_best_snapshot.unwrap(), direct.gain_vs_best_snapshot.unwrap());
/// assert!((a / b - 1.0).abs() < 1e-5, "{a} vs {b}");
/// # Ok::<(), photonlab_flutter::FlutterError>(())
/// ```
pub fn mip_camera_report_analytic(
    camera: &MipCamera,
    reference_velocity: f64,
) -> Result<(MipReport, MipBandIntegral)> {
    check_velocity(reference_velocity)?;
    check_uniform_sweep(camera)?;
    let b = mip_band_integral(camera)?;
    let threshold = INVERTIBILITY_REL_TOL * camera.l1_norm();
    let invertible = b.min_abs_ft > threshold && b.half_band_integral.is_finite();
    let (noise, gain) = if invertible {
        // Thm IV.1.2: N = ‖K‖₁ ∫_{-π}^{π} dξ/|K̂|², ‖K‖₁ = T; |K̂| is even.
        let n = camera.l1_norm() * 2.0 * b.half_band_integral;
        (
            Some(n),
            Some((best_snapshot_noise(reference_velocity)? / n).sqrt()),
        )
    } else {
        (None, None)
    };
    Ok((
        MipReport {
            camera: *camera,
            reference_velocity,
            invertible,
            min_abs_ft: b.min_abs_ft,
            l1_norm: camera.l1_norm(),
            noise_integral: noise,
            gain_vs_best_snapshot: gain,
        },
        b,
    ))
}

#[allow(clippy::unwrap_used)]
#[cfg(test)]
mod tests {
    use super::least;

    #[test]
    fn least_finds_the_depth_of_a_sharp_minimum_the_samples_miss() {
        // A minimum of depth 1e-30 between samples 1/64 apart: the samples alone see ~1e-5.
        let g = |x: f64| 1e-30 + (x - 0.3).powi(2);
        let m = least(&g, 0.0, 1.0);
        assert!((1e-30..1e-28).contains(&m), "{m}");
        // At an end of the interval, and on a monotone function.
        assert_eq!(least(&|x: f64| x, 0.25, 0.75), 0.25);
        assert!((least(&|x: f64| (x - 2.0).powi(2), 0.0, 2.0)) < 1e-28);
    }
}
