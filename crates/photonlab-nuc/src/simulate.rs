//! A simulator of infrared non-uniformity: `o(i,j) = φ_j(u(i,j) + η(i,j))` (thesis Part II, I.1)
//! with random monotone nonlinear per-column transfer functions φ_j and photon/readout noise η.
//!
//! With the clean image's range `[a, b]` and `x = (v − a)/(b − a)`, each line gets
//!
//! ```text
//! φ_j(v) = a + o_j (b − a) + g_j (b − a) (x + β_j sin(π x) / π)
//! g_j = exp(0.05 X z₁),  o_j = 0.03 X z₂,  β_j = clamp(0.3 X z₃, −0.9, 0.9)
//! ```
//!
//! where X is the strength and z₁, z₂, z₃ standard normal (an AR(1) sequence along the lines
//! with coefficient `correlation`, so neighbouring columns can share their drift). Because
//! `|β_j| < 1`, φ_j is strictly increasing on the whole real line: a gain, an offset and a
//! smooth bowing that moves mid-tones up or down like a gamma. The noise is optional Poisson
//! shot noise (`photons_per_level` photons per grey level) plus Gaussian readout noise of
//! standard deviation `noise_sigma` grey levels. An integer input is quantised and clipped to
//! its own bit depth, as a sensor's ADC would.

use crate::{check_input, Axis, NucError, Result};
use photonlab_core::{Image, SampleFormat};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal, Poisson, StandardNormal};

/// The largest mean photon count of one pixel the shot-noise model accepts.
pub const MAX_PHOTONS: f64 = 1e12;

/// The simulator's parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimulationConfig {
    /// Strength X of the non-uniformity (0 = none; 1 = clearly visible stripes).
    pub strength: f64,
    /// Seed of the random generator (the output is a function of it).
    pub seed: u64,
    /// Which lines get their own transfer function.
    pub axis: Axis,
    /// Standard deviation of the Gaussian noise, in grey levels.
    pub noise_sigma: f64,
    /// Photons per grey level for Poisson shot noise (`None`: no shot noise).
    pub photons_per_level: Option<f64>,
    /// AR(1) correlation of the transfer-function parameters between neighbouring lines, in [0, 1).
    pub correlation: f64,
}

impl Default for SimulationConfig {
    fn default() -> Self {
        SimulationConfig {
            strength: 1.0,
            seed: 0,
            axis: Axis::Columns,
            noise_sigma: 0.0,
            photons_per_level: None,
            correlation: 0.0,
        }
    }
}

/// A simulated corrupted frame with its ground truth.
#[derive(Clone, Debug)]
pub struct NuSimulation {
    /// The corrupted frame `φ_j(u + η)`.
    pub corrupted: Image,
    /// The ground truth u (the clean input).
    pub truth: Image,
    /// Samples clipped to the format's range.
    pub clipped: usize,
}

/// Corrupts `clean` (stored as `format`) with a random non-uniformity and noise.
///
/// ```
/// use photonlab_core::{Image, SampleFormat};
/// use photonlab_nuc::simulate::{simulate_nu, SimulationConfig};
/// let clean = Image::grey(40, 30, (0..40 * 30).map(|i| (i % 200) as f32).collect()).unwrap();
/// let cfg = SimulationConfig { strength: 1.0, seed: 4, ..SimulationConfig::default() };
/// let nu = simulate_nu(&clean, SampleFormat::U8, &cfg).unwrap();
/// assert_eq!(nu.truth, clean);
/// assert_ne!(nu.corrupted, clean);
/// // The same seed gives the same frame.
/// assert_eq!(simulate_nu(&clean, SampleFormat::U8, &cfg).unwrap().corrupted, nu.corrupted);
/// ```
pub fn simulate_nu(
    clean: &Image,
    format: SampleFormat,
    config: &SimulationConfig,
) -> Result<NuSimulation> {
    check_input(clean, config.axis)?;
    let c = config;
    if !(c.strength.is_finite() && c.strength >= 0.0) {
        return Err(NucError::param(
            "strength",
            format!("{}: use a finite value >= 0", c.strength),
        ));
    }
    if !(c.noise_sigma.is_finite() && c.noise_sigma >= 0.0) {
        return Err(NucError::param(
            "noise",
            format!("{}: use a finite value >= 0", c.noise_sigma),
        ));
    }
    if !(0.0..1.0).contains(&c.correlation) {
        return Err(NucError::param(
            "correlation",
            format!("{}: use a value in [0, 1)", c.correlation),
        ));
    }
    if let Some(k) = c.photons_per_level {
        if !(k.is_finite() && k > 0.0) {
            return Err(NucError::param(
                "photons",
                format!("{k}: use a positive number of photons per grey level"),
            ));
        }
    }
    let (lo, hi) = clean.min_max();
    if let Some(k) = c.photons_per_level {
        // Beyond this, f32 samples no longer resolve the shot noise (2⁻²⁴ relative rounding
        // against a 1/√N relative noise), and rand_distr's exact sampler ends at 1.8e19.
        let peak = f64::from(hi).max(0.0) * k;
        if peak > MAX_PHOTONS {
            return Err(NucError::param(
                "photons",
                format!(
                    "{k}: the brightest pixel ({hi}) would collect {peak:.3e} photons, above the \
                     {MAX_PHOTONS:e} the simulator represents exactly; use photons <= {:.3e}",
                    MAX_PHOTONS / f64::from(hi).max(1.0)
                ),
            ));
        }
    }
    let (a, span) = (f64::from(lo), f64::from(hi - lo).max(1.0));
    let lines = c.axis.lines(clean.width(), clean.height());
    let mut rng = ChaCha8Rng::seed_from_u64(c.seed);
    // Per-line parameters: AR(1) sequences of standard normals.
    let rho = c.correlation;
    let innov = (1.0 - rho * rho).sqrt();
    let mut z = [0.0f64; 3];
    let mut params = Vec::with_capacity(lines.count);
    for l in 0..lines.count {
        for zk in z.iter_mut() {
            let e: f64 = StandardNormal.sample(&mut rng);
            *zk = if l == 0 { e } else { rho * *zk + innov * e };
        }
        let gain = (0.05 * c.strength * z[0]).exp();
        let offset = 0.03 * c.strength * z[1];
        let bow = (0.3 * c.strength * z[2]).clamp(-0.9, 0.9);
        params.push((gain, offset, bow));
    }
    let noise =
        Normal::new(0.0, c.noise_sigma).map_err(|e| NucError::param("noise", e.to_string()))?;
    let max = format.max_value().map(f64::from);
    let mut clipped = 0;
    let mut planes = Vec::with_capacity(clean.channels());
    for p in clean.planes() {
        let mut out = vec![0.0f32; p.len()];
        for (l, &(gain, offset, bow)) in params.iter().enumerate() {
            for q in 0..lines.len {
                let i = l * lines.line_stride + q * lines.pos_stride;
                let mut v = f64::from(p[i]);
                if let Some(k) = c.photons_per_level {
                    let lambda = v.max(0.0) * k;
                    v = if lambda > 0.0 {
                        let d = Poisson::new(lambda)
                            .map_err(|e| NucError::param("photons", e.to_string()))?;
                        d.sample(&mut rng) / k
                    } else {
                        0.0
                    };
                }
                if c.noise_sigma > 0.0 {
                    v += noise.sample(&mut rng);
                }
                let x = (v - a) / span;
                let phi = a
                    + offset * span
                    + gain
                        * span
                        * (x + bow * (std::f64::consts::PI * x).sin() / std::f64::consts::PI);
                out[i] = match max {
                    Some(m) => {
                        let r = phi.round();
                        if !(0.0..=m).contains(&r) {
                            clipped += 1;
                        }
                        r.clamp(0.0, m) as f32
                    }
                    None => phi as f32,
                };
            }
        }
        planes.push(out);
    }
    Ok(NuSimulation {
        corrupted: Image::new(clean.width(), clean.height(), planes)?,
        truth: clean.clone(),
        clipped,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ramp() -> Image {
        Image::grey(16, 8, (0..128).map(|i| (i * 2) as f32).collect()).unwrap()
    }

    #[test]
    fn strength_zero_without_noise_is_the_identity() {
        let cfg = SimulationConfig {
            strength: 0.0,
            ..SimulationConfig::default()
        };
        let s = simulate_nu(&ramp(), SampleFormat::U8, &cfg).unwrap();
        assert_eq!(s.corrupted, ramp());
        assert_eq!(s.clipped, 0);
    }

    #[test]
    fn columns_are_monotone_transforms_and_seeded() {
        let cfg = SimulationConfig {
            strength: 2.0,
            seed: 7,
            ..SimulationConfig::default()
        };
        let s = simulate_nu(&ramp(), SampleFormat::F32, &cfg).unwrap();
        assert_eq!(
            s.corrupted,
            simulate_nu(&ramp(), SampleFormat::F32, &cfg)
                .unwrap()
                .corrupted
        );
        assert_ne!(s.corrupted, ramp());
        // The ramp increases down every column, so must every corrupted column.
        let p = s.corrupted.plane(0);
        for j in 0..16 {
            for i in 1..8 {
                assert!(p[i * 16 + j] > p[(i - 1) * 16 + j]);
            }
        }
        let other = simulate_nu(
            &ramp(),
            SampleFormat::F32,
            &SimulationConfig { seed: 8, ..cfg },
        )
        .unwrap();
        assert_ne!(other.corrupted, s.corrupted);
    }

    #[test]
    fn refuses_bad_parameters() {
        for cfg in [
            SimulationConfig {
                strength: -1.0,
                ..Default::default()
            },
            SimulationConfig {
                correlation: 1.0,
                ..Default::default()
            },
            SimulationConfig {
                photons_per_level: Some(0.0),
                ..Default::default()
            },
            SimulationConfig {
                noise_sigma: f64::NAN,
                ..Default::default()
            },
        ] {
            assert!(simulate_nu(&ramp(), SampleFormat::U8, &cfg).is_err());
        }
    }
}
