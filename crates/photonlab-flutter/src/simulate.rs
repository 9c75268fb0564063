//! The flutter-shutter camera simulator (thesis ch. II–IV and VIII §1): exact Poisson photon
//! counts of a landscape moving at velocity v, deconvolution, and the error split into the
//! photon noise and the deterministic (boundary) bias.
//!
//! Model, along image rows (columns are handled by transposition):
//! - analog shutter (IV.1): expected observation `e = (1/v)(α(·/v) ∗ u)`, i.e.
//!   `ê(ξ) = û(ξ) α̂(vξ)` (III.18), then one Poisson draw per pixel;
//! - numerical shutter (III.1): slot observations `e_k = (1/v)(u ∗ 1_[kΔt,(k+1)Δt)(·/v))`, each
//!   Poisson, combined as `o = Σ α_k P_k`. `e_k` is `e_0` translated by `k v Δt`, so in the
//!   Fourier domain `ê_k = û · α̂_slot(vξ) · e^{-ikvξΔt}` (a phase ramp per slot). Slots that share
//!   a coefficient value are drawn together: a sum of independent Poisson variables is Poisson
//!   with the summed intensity, so `Σ_{k∈G} α_G P_k = α_G · Poisson(Σ_{k∈G} λ²e_k)` has exactly
//!   the law of the slot-by-slot draw, at the cost of one draw per pixel and per distinct value
//!   (one for a binary code, L for a generic real code).
//! - photon level: `--snr K` gives λ² = K²/100 photons per grey level and unit time (a pixel of
//!   grey level 100 seen during one unit of time has SNR K); the estimate is rescaled by 1/λ²
//!   (VIII §1.4).

use crate::code::Code;
use crate::deconvolve::{
    blur_transfer, check_invertible, deconvolve_rows, min_margin, Boundary, Filter,
};
use crate::error::{FlutterError, Result};
use crate::snr::{check_analog, noise_integral, ShutterKind};
use crate::spectrum::{alpha_hat, check_slot_blur, check_velocity};
use num_complex::Complex64;
use photonlab_core::fft::Fft1d;
use photonlab_core::metrics;
use photonlab_core::poisson::{chunk_rng, poisson};
use photonlab_core::Image;
use rayon::prelude::*;

/// The direction of the motion blur.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Direction {
    /// Motion along image rows (horizontal).
    Rows,
    /// Motion along image columns (vertical).
    Columns,
}

/// Everything that defines one simulated acquisition and restoration.
#[derive(Clone, Debug)]
pub struct SimulationConfig {
    /// The code (coefficients and Δt).
    pub code: Code,
    /// Velocity in pixels per unit time (sign = direction of motion).
    pub velocity: f64,
    /// Analog or numerical flutter shutter.
    pub kind: ShutterKind,
    /// SNR of a grey level 100 seen during one unit of time (λ = K/10).
    pub snr: f64,
    /// Seed of the photon noise.
    pub seed: u64,
    /// Blur direction.
    pub direction: Direction,
    /// Boundary treatment of the deconvolution.
    pub boundary: Boundary,
    /// Restoration filter.
    pub filter: Filter,
    /// Pixels cropped on each side along the blur (at least ⌈L|v|Δt⌉; `None` = that minimum).
    pub margin: Option<usize>,
}

/// The images of one simulation. The restored images and the ground truth are the valid
/// window: `margin` pixels removed on both sides along the blur direction.
#[derive(Clone, Debug)]
pub struct Simulation {
    /// The noisy observation, full size, in landscape units (photon counts / λ²).
    pub acquired: Image,
    /// The noiseless expected observation, full size, same units.
    pub expected: Image,
    /// The restoration of `acquired`, on the window.
    pub restored: Image,
    /// The restoration of `expected` (what the boundary treatment alone costs), on the window.
    pub restored_noiseless: Image,
    /// The landscape on the window.
    pub truth: Image,
    /// Pixels cropped on each side along the blur direction.
    pub margin: usize,
}

/// Error figures of a simulation, with the theory's prediction.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct SimulationMetrics {
    /// RMSE between the restoration and the truth, on the window, averaged over channels.
    pub rmse: f64,
    /// PSNR (peak 255).
    pub psnr: f64,
    /// Contrast-invariant RMSE (VIII §1.5).
    pub rmse_ci: f64,
    /// Contrast-invariant PSNR.
    pub psnr_ci: f64,
    /// The theory's RMSE of the photon noise after deconvolution (Thm III.1.3 / IV.1.2).
    pub predicted_rmse: f64,
    /// RMSE between the noisy and the noiseless restorations: the measured photon noise.
    pub noise_rmse: f64,
    /// RMSE between the noiseless restoration and the truth: the deterministic error.
    pub bias_rmse: f64,
}

impl SimulationConfig {
    /// Checks the configuration against an image size; returns the margin to use.
    pub fn validate(&self, width: usize, height: usize) -> Result<usize> {
        check_velocity(self.velocity)?;
        check_slot_blur(self.velocity, self.code.dt())?;
        if !(self.snr.is_finite() && self.snr > 0.0) {
            return Err(FlutterError::param(
                "snr",
                format!("{}: must be a positive number", self.snr),
            ));
        }
        if self.kind == ShutterKind::Analog {
            check_analog(&self.code)?;
        }
        if self.filter == Filter::Inverse {
            check_invertible(&self.code, self.velocity)?;
        }
        let min = min_margin(&self.code, self.velocity);
        let margin = self.margin.unwrap_or(min);
        if margin < min {
            return Err(FlutterError::param(
                "margin",
                format!("{margin} pixels is less than the blur support ⌈L|v|Δt⌉ = {min}"),
            ));
        }
        let along = match self.direction {
            Direction::Rows => width,
            Direction::Columns => height,
        };
        if along < 2 * margin + 8 {
            return Err(FlutterError::param(
                "input",
                format!(
                    "the image is {along} pixels along the blur, but the blur support needs a \
                     margin of {margin} pixels on each side plus at least 8 to restore; use a \
                     larger image, a lower velocity or a shorter code"
                ),
            ));
        }
        Ok(margin)
    }
}

/// The photon scale λ² = K²/100 of `--snr K`.
pub fn photons_per_unit(snr: f64) -> f64 {
    snr * snr / 100.0
}

/// The theory's RMSE of the restored image for a landscape of mean `mean_u`: by Parseval and
/// Poisson summation the pixel-averaged variance is
/// `mean(u) (100/K²) (1/2π) ∫_{-π}^{π} ‖α‖²/|α̂(vξ)|² dξ` (‖α‖₂² numerical, ‖α‖₁ analog).
pub fn predicted_rmse(
    code: &Code,
    velocity: f64,
    kind: ShutterKind,
    snr: f64,
    mean_u: f64,
) -> Result<f64> {
    let n = noise_integral(code, velocity, kind)?;
    Ok((mean_u.max(0.0) / photons_per_unit(snr) * n / (2.0 * std::f64::consts::PI)).sqrt())
}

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
                        .filter(|(_, &a)| a == value)
                        .map(|(k, _)| Complex64::from_polar(1.0, -(k as f64) * xi * code.dt()))
                        .sum();
                    let h = alpha_hat(&slot, xi) * ramp;
                    if n % 2 == 0 && b == bins - 1 {
                        // Real gain at Nyquist, as in blur_transfer.
                        Complex64::new(h.re, 0.0)
                    } else {
                        h
                    }
                })
                .collect();
            (value, t)
        })
        .collect()
}

/// Simulates the acquisition of one plane (rows along the blur): returns (acquired, expected).
fn acquire_plane(
    plane: &[f32],
    width: usize,
    cfg: &SimulationConfig,
    stream_base: u64,
) -> Result<(Vec<f32>, Vec<f32>)> {
    let fft = Fft1d::new(width)?;
    let lambda2 = photons_per_unit(cfg.snr);
    let h = blur_transfer(&cfg.code, cfg.velocity, width);
    let groups = match cfg.kind {
        ShutterKind::Numerical => slot_groups(&cfg.code, cfg.velocity, width),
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
                for (r, &v) in s.real.iter_mut().zip(src) {
                    *r = f64::from(v);
                }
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

fn crop_columns(plane: &[f32], width: usize, margin: usize) -> Vec<f32> {
    plane
        .chunks(width)
        .flat_map(|row| row[margin..width - margin].iter().copied())
        .collect()
}

/// Runs the simulation of `cfg` on the landscape `u` (grey or colour; channels independent).
pub fn simulate(u: &Image, cfg: &SimulationConfig) -> Result<Simulation> {
    u.check_finite()?;
    let margin = cfg.validate(u.width(), u.height())?;
    // Work along rows; a column blur is a row blur of the transposed image.
    let rows_image = match cfg.direction {
        Direction::Rows => u.clone(),
        Direction::Columns => u.transpose(),
    };
    let (w, h) = (rows_image.width(), rows_image.height());
    let inner = w - 2 * margin;
    let mut acquired = Vec::new();
    let mut expected = Vec::new();
    let mut restored = Vec::new();
    let mut restored_noiseless = Vec::new();
    let mut truth = Vec::new();
    for (c, plane) in rows_image.planes().iter().enumerate() {
        let (acq, exp) = acquire_plane(plane, w, cfg, (c * h) as u64)?;
        let obs = crop_columns(&acq, w, margin);
        let obs0 = crop_columns(&exp, w, margin);
        restored.push(deconvolve_rows(
            &obs,
            inner,
            &cfg.code,
            cfg.velocity,
            cfg.filter,
            cfg.boundary,
        )?);
        restored_noiseless.push(deconvolve_rows(
            &obs0,
            inner,
            &cfg.code,
            cfg.velocity,
            cfg.filter,
            cfg.boundary,
        )?);
        truth.push(crop_columns(plane, w, margin));
        acquired.push(acq);
        expected.push(exp);
    }
    let orient = |img: Image| match cfg.direction {
        Direction::Rows => img,
        Direction::Columns => img.transpose(),
    };
    Ok(Simulation {
        acquired: orient(Image::new(w, h, acquired)?),
        expected: orient(Image::new(w, h, expected)?),
        restored: orient(Image::new(inner, h, restored)?),
        restored_noiseless: orient(Image::new(inner, h, restored_noiseless)?),
        truth: orient(Image::new(inner, h, truth)?),
        margin,
    })
}

/// Measures a simulation against the truth and the theory.
pub fn evaluate(sim: &Simulation, cfg: &SimulationConfig) -> Result<SimulationMetrics> {
    let m = metrics::compare(&sim.truth, &sim.restored, 0, 255.0)?;
    let noise_rmse = metrics::rmse(&sim.restored_noiseless, &sim.restored, 0)?;
    let bias_rmse = metrics::rmse(&sim.truth, &sim.restored_noiseless, 0)?;
    // Per channel from that channel's mean, then averaged like the measured RMSE. The mean is
    // the landscape's mean on the window (the pixels whose noise is measured).
    let mut predicted = 0.0;
    for c in 0..sim.truth.channels() {
        predicted += predicted_rmse(
            &cfg.code,
            cfg.velocity,
            cfg.kind,
            cfg.snr,
            sim.truth.mean(c),
        )?;
    }
    Ok(SimulationMetrics {
        rmse: m.rmse,
        psnr: m.psnr,
        rmse_ci: m.rmse_ci,
        psnr_ci: m.psnr_ci,
        predicted_rmse: predicted / sim.truth.channels() as f64,
        noise_rmse,
        bias_rmse,
    })
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::code::BuiltinCode;
    use photonlab_core::io::read_image;
    use std::path::PathBuf;

    fn asset(name: &str) -> Image {
        let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../../assets/images")
            .join(name);
        read_image(&p).unwrap().image
    }

    fn config(code: Code, velocity: f64, kind: ShutterKind, seed: u64) -> SimulationConfig {
        SimulationConfig {
            code,
            velocity,
            kind,
            snr: 100.0,
            seed,
            direction: Direction::Rows,
            boundary: Boundary::Mirror,
            filter: Filter::Inverse,
            margin: None,
        }
    }

    #[test]
    fn theory_check_report() {
        let u = asset("camera.png").crop(128, 128, 256, 256).unwrap();
        for name in ["agrawal", "random", "sinc", "mip", "snapshot"] {
            for v in [0.5, 1.0, 1.5] {
                let code = BuiltinCode::from_name(name).unwrap().code(1.0).unwrap();
                let cfg = config(code, v, ShutterKind::Numerical, 1);
                match simulate(&u, &cfg) {
                    Ok(sim) => {
                        let m = evaluate(&sim, &cfg).unwrap();
                        eprintln!(
                            "{name} v={v} pred={:.4} noise={:.4} ratio={:.4} bias={:.4}",
                            m.predicted_rmse,
                            m.noise_rmse,
                            m.noise_rmse / m.predicted_rmse,
                            m.bias_rmse
                        );
                    }
                    Err(e) => eprintln!("{name} v={v}: {e}"),
                }
            }
        }
    }
}
