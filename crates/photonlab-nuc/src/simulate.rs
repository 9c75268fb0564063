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
//!
//! That model is [`NuFamily::Bowed`], the default of [`simulate_nu`]. [`simulate_nu_family`]
//! draws from other families of transfer functions, for benchmarks that do not favour one
//! shape of non-uniformity (see [`NuFamily`] for each formula): offsets only, gain and offset,
//! a per-line gamma, and a slow drift across the lines. Rows readout is the same call with
//! [`Axis::Rows`].

use crate::axis::Axis;
use crate::error::{NucError, Result};
use crate::input::check_input;
use photonlab_core::{Image, SampleFormat};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal, Poisson, StandardNormal};

/// The shape of the per-line transfer functions φ_j; as a string (`FromStr`, `Display`,
/// serde) `bowed`, `offset`, `gain-offset`, `gamma` or `drift` (`FromStr` also takes any
/// case, `default` and `gain_offset`).
///
/// With `a`, `span` the clean range, `x = (v − a)/span`, X the strength and `z`, `z'`
/// standard normal AR(1) sequences along the lines (coefficient
/// [`SimulationConfig::correlation`]), drawn from the seed:
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "kebab-case")]
pub enum NuFamily {
    /// The model of the module documentation: gain `exp(0.05 X z₁)`, offset `0.03 X z₂`
    /// and bowing `clamp(0.3 X z₃, ±0.9)` (a gamma-like mid-tone shift). The default, and
    /// the only model of [`simulate_nu`].
    #[default]
    Bowed,
    /// Offsets only: `φ_j(v) = v + 0.03 X z span`, the textbook fixed-pattern noise.
    Offset,
    /// Gain and offset: `φ_j(v) = a + 0.03 X z span + exp(0.05 X z') (v − a)`.
    GainOffset,
    /// Per-line gamma, fixing black and white: `φ_j = a + span G_j(x)` with
    /// `G_j(x) = ((x + ε)^γ_j − ε^γ_j) / ((1 + ε)^γ_j − ε^γ_j)`, `γ_j = exp(0.15 X z)`,
    /// `ε = 0.1` (which bounds the slope at black), extended linearly outside `[0, 1]` so
    /// noise below black or above white stays monotone.
    Gamma,
    /// A slow drift across the lines: offset `0.05 X d(j)` and gain `exp(0.03 X d'(j))`,
    /// with `d`, `d'` smooth random curves of unit RMS (sums of four sinusoids of periods
    /// `n`, `n/2`, `n/3`, `n/4` lines with random phases and N(0,1) amplitudes, `n` the
    /// number of lines), plus a small white offset `0.005 X z`. Low-frequency
    /// non-uniformity, which single-frame methods cannot tell from the scene.
    Drift,
}

impl NuFamily {
    /// Every family, in the order of the benchmark tables.
    pub const ALL: [NuFamily; 5] = [
        NuFamily::Offset,
        NuFamily::GainOffset,
        NuFamily::Gamma,
        NuFamily::Bowed,
        NuFamily::Drift,
    ];

    /// The family's name: `bowed`, `offset`, `gain-offset`, `gamma` or `drift`.
    ///
    /// ```
    /// use photonlab_nuc::NuFamily;
    /// assert_eq!(NuFamily::GainOffset.name(), "gain-offset");
    /// assert_eq!(NuFamily::default().name(), "bowed");
    /// ```
    pub fn name(self) -> &'static str {
        match self {
            NuFamily::Bowed => "bowed",
            NuFamily::Offset => "offset",
            NuFamily::GainOffset => "gain-offset",
            NuFamily::Gamma => "gamma",
            NuFamily::Drift => "drift",
        }
    }
}

impl std::fmt::Display for NuFamily {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for NuFamily {
    type Err = NucError;

    fn from_str(s: &str) -> Result<Self> {
        match s.to_ascii_lowercase().as_str() {
            "bowed" | "default" => Ok(NuFamily::Bowed),
            "offset" => Ok(NuFamily::Offset),
            "gain-offset" | "gain_offset" | "gainoffset" => Ok(NuFamily::GainOffset),
            "gamma" => Ok(NuFamily::Gamma),
            "drift" => Ok(NuFamily::Drift),
            _ => Err(NucError::param(
                "family",
                format!("{s:?}: use bowed, offset, gain-offset, gamma or drift"),
            )),
        }
    }
}

/// With the `clap` feature, [`NuFamily`] is a command-line value (the names of
/// [`NuFamily::name`]).
#[cfg(feature = "clap")]
impl clap::ValueEnum for NuFamily {
    fn value_variants<'a>() -> &'a [Self] {
        &[
            NuFamily::Bowed,
            NuFamily::Offset,
            NuFamily::GainOffset,
            NuFamily::Gamma,
            NuFamily::Drift,
        ]
    }

    fn to_possible_value(&self) -> Option<clap::builder::PossibleValue> {
        let help = match self {
            NuFamily::Bowed => "Gain, offset and bowing (the default model)",
            NuFamily::Offset => "Offsets only",
            NuFamily::GainOffset => "Gain and offset",
            NuFamily::Gamma => "Per-line gamma",
            NuFamily::Drift => "Slow drift across the lines",
        };
        Some(clap::builder::PossibleValue::new(self.name()).help(help))
    }
}

/// One line's transfer function.
#[derive(Clone, Copy, Debug)]
enum Transfer {
    /// `o + g (x + β sin(π x) / π)`.
    Bowed { gain: f64, offset: f64, bow: f64 },
    /// `o + g x` (offset only is `g = 1`).
    Linear { gain: f64, offset: f64 },
    /// The ε-shifted gamma curve of [`NuFamily::Gamma`].
    Gamma { gamma: f64 },
}

/// ε of [`NuFamily::Gamma`].
const GAMMA_EPS: f64 = 0.1;

impl Transfer {
    /// `φ_j(v)` for the clean range `[a, a + span]`.
    fn apply(self, v: f64, a: f64, span: f64) -> f64 {
        let x = (v - a) / span;
        match self {
            // The historical expression, operation for operation, so that the default model's
            // outputs stay bit-identical.
            Transfer::Bowed { gain, offset, bow } => {
                a + offset * span
                    + gain
                        * span
                        * (x + bow * (std::f64::consts::PI * x).sin() / std::f64::consts::PI)
            }
            Transfer::Linear { gain, offset } => a + span * (offset + gain * x),
            Transfer::Gamma { gamma } => {
                let e = GAMMA_EPS;
                let e0 = e.powf(gamma);
                let norm = (1.0 + e).powf(gamma) - e0;
                let slope = |x: f64| gamma * (x + e).powf(gamma - 1.0) / norm;
                let t = if x < 0.0 {
                    slope(0.0) * x
                } else if x > 1.0 {
                    1.0 + slope(1.0) * (x - 1.0)
                } else {
                    ((x + e).powf(gamma) - e0) / norm
                };
                a + span * t
            }
        }
    }
}

/// AR(1) sequences of standard normals along `n` lines, `k` of them interleaved per line.
fn ar1<const K: usize>(rng: &mut ChaCha8Rng, n: usize, rho: f64) -> Vec<[f64; K]> {
    let innov = (1.0 - rho * rho).sqrt();
    let mut z = [0.0f64; K];
    let mut out = Vec::with_capacity(n);
    for l in 0..n {
        for zk in z.iter_mut() {
            let e: f64 = StandardNormal.sample(rng);
            *zk = if l == 0 { e } else { rho * *zk + innov * e };
        }
        out.push(z);
    }
    out
}

/// A smooth random curve over `n` lines: four sinusoids of periods n, n/2, n/3, n/4 lines with
/// N(0, 1) amplitudes and uniform phases, divided by √2 so that `E[d(j)²] = 1`.
fn smooth_curve(rng: &mut ChaCha8Rng, n: usize) -> Vec<f64> {
    let mut terms = [(0.0f64, 0.0f64); 4];
    for t in terms.iter_mut() {
        let amp: f64 = StandardNormal.sample(rng);
        let phase = rand::Rng::random::<f64>(rng) * std::f64::consts::TAU;
        *t = (amp, phase);
    }
    // Each term has E[amp² sin²] = 1/2: the sum of four has variance 2, hence the √2.
    (0..n)
        .map(|j| {
            let u = j as f64 / n.max(1) as f64;
            terms
                .iter()
                .enumerate()
                .map(|(k, &(amp, ph))| {
                    amp * (std::f64::consts::TAU * (k + 1) as f64 * u + ph).sin()
                })
                .sum::<f64>()
                / std::f64::consts::SQRT_2
        })
        .collect()
}

/// The transfer functions of `n` lines of `family`.
fn transfers(
    family: NuFamily,
    rng: &mut ChaCha8Rng,
    n: usize,
    strength: f64,
    rho: f64,
) -> Vec<Transfer> {
    let x = strength;
    match family {
        // The historical draw order (three normals per line), so existing outputs do not move.
        NuFamily::Bowed => ar1::<3>(rng, n, rho)
            .into_iter()
            .map(|z| Transfer::Bowed {
                gain: (0.05 * x * z[0]).exp(),
                offset: 0.03 * x * z[1],
                bow: (0.3 * x * z[2]).clamp(-0.9, 0.9),
            })
            .collect(),
        NuFamily::Offset => ar1::<1>(rng, n, rho)
            .into_iter()
            .map(|z| Transfer::Linear {
                gain: 1.0,
                offset: 0.03 * x * z[0],
            })
            .collect(),
        NuFamily::GainOffset => ar1::<2>(rng, n, rho)
            .into_iter()
            .map(|z| Transfer::Linear {
                gain: (0.05 * x * z[1]).exp(),
                offset: 0.03 * x * z[0],
            })
            .collect(),
        NuFamily::Gamma => ar1::<1>(rng, n, rho)
            .into_iter()
            .map(|z| Transfer::Gamma {
                gamma: (0.15 * x * z[0]).exp(),
            })
            .collect(),
        NuFamily::Drift => {
            let d = smooth_curve(rng, n);
            let dg = smooth_curve(rng, n);
            ar1::<1>(rng, n, rho)
                .into_iter()
                .enumerate()
                .map(|(j, z)| Transfer::Linear {
                    gain: (0.03 * x * dg[j]).exp(),
                    offset: 0.05 * x * d[j] + 0.005 * x * z[0],
                })
                .collect()
        }
    }
}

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

/// Corrupts `clean` (stored as `format`) with a random non-uniformity and noise
/// ([`NuFamily::Bowed`]).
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
    simulate_nu_family(clean, format, config, NuFamily::Bowed)
}

/// Corrupts `clean` (stored as `format`) with a random non-uniformity of `family` and noise.
///
/// ```
/// use photonlab_core::{Image, SampleFormat};
/// use photonlab_nuc::{simulate_nu_family, NuFamily, SimulationConfig};
/// // A vertical ramp 60..180 (8-bit), the same in every column.
/// let clean = Image::grey(32, 16, (0..32 * 16).map(|i| 60.0 + 8.0 * (i / 32) as f32).collect())?;
/// let cfg = SimulationConfig { seed: 5, ..SimulationConfig::default() };
/// let a = simulate_nu_family(&clean, SampleFormat::U8, &cfg, NuFamily::Offset)?;
/// assert_eq!(a.truth.planes(), clean.planes());
/// // Offsets only: corrupted − truth is one value per column (no noise asked for)...
/// let d = |x: usize, y: usize| a.corrupted.get(0, x, y) - clean.get(0, x, y);
/// assert!((0..32).all(|x| (0..16).all(|y| d(x, y) == d(x, 0))));
/// // ...that differs between columns (stripes)...
/// assert!((1..32).any(|x| d(x, 0) != d(0, 0)));
/// // ...and the same seed gives the same frame.
/// let b = simulate_nu_family(&clean, SampleFormat::U8, &cfg, NuFamily::Offset)?;
/// assert_eq!(a.corrupted.planes(), b.corrupted.planes());
/// # Ok::<(), photonlab_nuc::NucError>(())
/// ```
pub fn simulate_nu_family(
    clean: &Image,
    format: SampleFormat,
    config: &SimulationConfig,
    family: NuFamily,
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
    let params = transfers(family, &mut rng, lines.count, c.strength, c.correlation);
    let noise =
        Normal::new(0.0, c.noise_sigma).map_err(|e| NucError::param("noise", e.to_string()))?;
    let max = format.max_value().map(f64::from);
    let mut clipped = 0;
    let mut planes = Vec::with_capacity(clean.channels());
    for p in clean.planes() {
        let mut out = vec![0.0f32; p.len()];
        for (l, &phi) in params.iter().enumerate() {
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
                let phi = phi.apply(v, a, span);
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
