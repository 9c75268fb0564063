//! The acquisition: exact Poisson photon counts of a landscape moving at velocity `v`
//! through an analog or a numerical flutter shutter (thesis ch. II–IV, VIII §1).

use super::config::{photons_per_unit, SimulationConfig};
use crate::camera::deconvolve::{blur_transfer, centred_transfer, centring};
use crate::camera::direction::Direction;
use crate::code::spectrum::{alpha_hat, check_slot_blur, check_velocity};
use crate::code::Code;
use crate::error::{FlutterError, Result};
use crate::theory::snr::{check_analog, ShutterKind};
use num_complex::Complex64;
use photonlab_core::fft::Fft1d;
use photonlab_core::poisson::{chunk_rng, poisson};
use photonlab_core::Image;
use rayon::prelude::*;

/// Slots grouped by coefficient value, with the phase-ramp transfer of each group:
/// `T_G(ξ) = α̂_slot(vξ) Σ_{k∈G} e^{-ikvξΔt}` on an n-point grid. Zero coefficients are dropped.
fn slot_groups(code: &Code, velocity: f64, n: usize) -> Vec<(f64, Vec<Complex64>)> {
    let mut values: Vec<f64> = code
        .coeffs()
        .iter()
        .copied()
        .filter(|a| *a != 0.0)
        .collect();
    values.sort_by(f64::total_cmp);
    values.dedup();
    let slot = match Code::new(vec![1.0], code.dt()) {
        Ok(c) => c,
        Err(_) => return Vec::new(),
    };
    let bins = n / 2 + 1;
    // At the Nyquist bin of an even grid blur_transfer uses the real gain |α̂(vπ)|. Projecting
    // every group's gain on the phase of α̂(vπ) keeps Σ_G α_G T_G = |α̂(vπ)| there, so the
    // Poisson intensities and the expected observation stay the same linear model.
    let nyquist_phase = {
        let h = centred_transfer(code, velocity, std::f64::consts::PI);
        if h.norm() > 0.0 {
            (h / h.norm()).conj()
        } else {
            Complex64::new(1.0, 0.0)
        }
    };
    values
        .into_iter()
        .map(|value| {
            let t = (0..bins)
                .map(|b| {
                    let xi = velocity * 2.0 * std::f64::consts::PI * b as f64 / n as f64;
                    let ramp: Complex64 = code
                        .coeffs()
                        .iter()
                        .enumerate()
                        .filter(|&(_, &a)| a == value)
                        .map(|(k, _)| Complex64::from_polar(1.0, -(k as f64) * xi * code.dt()))
                        .sum();
                    let h = alpha_hat(&slot, xi) * ramp * centring(code, velocity, xi / velocity);
                    if n.is_multiple_of(2) && b == bins - 1 {
                        Complex64::new((h * nyquist_phase).re, 0.0)
                    } else {
                        h
                    }
                })
                .collect();
            (value, t)
        })
        .collect()
}

/// Half-sample symmetric extension of a row to twice its length: u0..u_{w-1}, u_{w-1}..u0.
pub(super) fn mirror_into(src: &[f32], dst: &mut [f64]) {
    let n = dst.len();
    for (i, &v) in src.iter().enumerate() {
        dst[i] = f64::from(v);
        dst[n - 1 - i] = f64::from(v);
    }
}

/// Simulates the acquisition of one plane (rows along the blur): returns (acquired, expected).
///
/// The landscape beyond the frame is taken as the mirror image of the frame (the rows are
/// extended symmetrically to twice their length before the FFT): the scene then continues
/// without the jump that plain periodisation puts at the frame's edges, whose echo the
/// band-limited kernel's slowly decaying tails would carry deep into the image.
pub(super) fn acquire_plane(
    plane: &[f32],
    width: usize,
    cfg: &SimulationConfig,
    stream_base: u64,
) -> Result<(Vec<f32>, Vec<f32>)> {
    let n = 2 * width;
    let fft = Fft1d::new(n)?;
    let lambda2 = photons_per_unit(cfg.snr);
    let h = blur_transfer(&cfg.code, cfg.velocity, n);
    let groups = match cfg.kind {
        ShutterKind::Numerical => slot_groups(&cfg.code, cfg.velocity, n),
        ShutterKind::Analog => Vec::new(),
    };
    let mut acquired = vec![0.0f32; plane.len()];
    let mut expected = vec![0.0f32; plane.len()];
    acquired
        .par_chunks_mut(width)
        .zip(expected.par_chunks_mut(width))
        .zip(plane.par_chunks(width))
        .enumerate()
        .for_each_init(
            || (fft.scratch(), Vec::new(), vec![0.0f64; width]),
            |(s, u_hat, acc), (y, ((acq, exp), src))| {
                // One photon stream per row: the result does not depend on the thread count.
                let mut rng = chunk_rng(cfg.seed, stream_base + y as u64);
                mirror_into(src, &mut s.real);
                fft.forward(s);
                u_hat.clone_from(&s.spectrum);
                // Noiseless expected observation ê = û α̂(vξ).
                for ((z, u), hk) in s.spectrum.iter_mut().zip(u_hat.iter()).zip(&h) {
                    *z = u * hk;
                }
                fft.inverse(s);
                for (e, &r) in exp.iter_mut().zip(&s.real) {
                    *e = r as f32;
                }
                match cfg.kind {
                    ShutterKind::Analog => {
                        for (a, &r) in acq.iter_mut().zip(&s.real) {
                            *a = (poisson(lambda2 * r, &mut rng) / lambda2) as f32;
                        }
                    }
                    ShutterKind::Numerical => {
                        acc.iter_mut().for_each(|v| *v = 0.0);
                        for (value, t) in &groups {
                            for ((z, u), tk) in s.spectrum.iter_mut().zip(u_hat.iter()).zip(t) {
                                *z = u * tk;
                            }
                            fft.inverse(s);
                            for (a, &r) in acc.iter_mut().zip(&s.real) {
                                *a += value * poisson(lambda2 * r, &mut rng);
                            }
                        }
                        for (a, &v) in acq.iter_mut().zip(acc.iter()) {
                            *a = (v / lambda2) as f32;
                        }
                    }
                }
            },
        );
    Ok((acquired, expected))
}

/// An acquisition without restoration ([`acquire`]).
#[derive(Clone, Debug)]
pub struct Acquisition {
    /// The noisy observation, full size, in landscape units (photon counts / λ²).
    pub acquired: Image,
    /// The noiseless expected observation, full size, same units.
    pub expected: Image,
}

/// Simulates the acquisition of `u` alone, with any code: the photon counts of
/// `simulate` (same model, same seeds, so `acquire(u, cfg).acquired ==
/// simulate(u, cfg)?.acquired` whenever `simulate` accepts `cfg`), without the deconvolution
/// and hence without its requirements: the code need not be invertible (the accumulation
/// code, a long exposure, is the companion image of the two-image scheme of ch. VIII §4,
/// whose spectrum's zeros reveal the velocity), nor the image wide enough for the margins.
/// `boundary`, `filter`, `margin` and `interior` are ignored; the velocity must be non-zero,
/// the slot blur `|v|Δt` below 2 pixels and an analog shutter's gains in [0, 1].
///
///
/// The model, along image rows (columns are handled by transposition):
/// - analog shutter (IV.1): expected observation `e = (1/v)(α(·/v) ∗ u)`, i.e.
///   `ê(ξ) = û(ξ) α̂(vξ)` (III.18), then one Poisson draw per pixel;
/// - numerical shutter (III.1): slot observations `e_k = (1/v)(u ∗ 1_[kΔt,(k+1)Δt)(·/v))`, each
///   Poisson, combined as `o = Σ α_k P_k`. `e_k` is `e_0` translated by `k v Δt`, so in the
///   Fourier domain `ê_k = û · α̂_slot(vξ) · e^{-ikvξΔt}` (a phase ramp per slot). Slots that share
///   a coefficient value are drawn together: a sum of independent Poisson variables is Poisson
///   with the summed intensity, so `Σ_{k∈G} α_G P_k = α_G · Poisson(Σ_{k∈G} λ²e_k)` has exactly
///   the law of the slot-by-slot draw, at the cost of one draw per pixel and per distinct value
///   (one for a binary code, L for a generic real code).
/// - photon level: `--snr K` gives λ² = K²/100 photons per grey level and unit time (a pixel of
///   grey level 100 seen during one unit of time has SNR K); the estimate is rescaled by 1/λ²
///   (VIII §1.4).
///
/// ```
/// use photonlab_core::Image;
/// use photonlab_flutter::simulate::{acquire, simulate, SimulationConfig};
/// use photonlab_flutter::BuiltinCode;
/// // The accumulation code cannot be deconvolved, but it can be acquired.
/// let scene = Image::grey(64, 2, (0..128).map(|i| 50.0 + (i % 4) as f32).collect())?;
/// let acc = SimulationConfig::new(BuiltinCode::Accumulation.code(1.0)?, 1.0);
/// assert!(simulate(&scene, &acc).is_err());
/// let a = acquire(&scene, &acc)?;
/// assert_eq!((a.acquired.width(), a.expected.height()), (64, 2));
/// // Same model and seeds as `simulate`.
/// let cfg = SimulationConfig::new(BuiltinCode::Agrawal.code(1.0)?, 1.0).with_seed(2);
/// let wide = Image::grey(224, 2, (0..448).map(|i| 50.0 + (i % 4) as f32).collect())?;
/// assert_eq!(acquire(&wide, &cfg)?.acquired, simulate(&wide, &cfg)?.acquired);
/// # Ok::<(), photonlab_flutter::FlutterError>(())
/// ```
pub fn acquire(u: &Image, cfg: &SimulationConfig) -> Result<Acquisition> {
    u.check_finite()?;
    check_velocity(cfg.velocity)?;
    check_slot_blur(cfg.velocity, cfg.code.dt())?;
    if !(cfg.snr.is_finite() && cfg.snr > 0.0) {
        return Err(FlutterError::param(
            "snr",
            format!("{}: must be a positive number", cfg.snr),
        ));
    }
    if cfg.kind == ShutterKind::Analog {
        check_analog(&cfg.code)?;
    }
    let rows_image = match cfg.direction {
        Direction::Rows => u.clone(),
        Direction::Columns => u.transpose(),
    };
    let (w, h) = (rows_image.width(), rows_image.height());
    if w < 2 {
        return Err(FlutterError::param(
            "input",
            format!("the image is {w} pixel(s) along the blur: at least 2 are needed"),
        ));
    }
    let mut acquired = Vec::new();
    let mut expected = Vec::new();
    for (c, plane) in rows_image.planes().iter().enumerate() {
        let (acq, exp) = acquire_plane(plane, w, cfg, (c * h) as u64)?;
        acquired.push(acq);
        expected.push(exp);
    }
    let orient = |img: Image| match cfg.direction {
        Direction::Rows => img,
        Direction::Columns => img.transpose(),
    };
    Ok(Acquisition {
        acquired: orient(Image::new(w, h, acquired)?),
        expected: orient(Image::new(w, h, expected)?),
    })
}
