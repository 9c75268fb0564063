//! Binary codes `α_k ∈ {0, 1}` (Agrawal-type shutters): a local search of bit flips and swaps
//! on the expected noise (VII.1), against the Agrawal code and random codes.

use super::candidates::{accurate, best_accurate, ConstrainedDesign};
use super::model::ExpectedNoiseModel;
use crate::code::catalog::{BuiltinCode, THESIS_CODE_LEN};
use crate::code::Code;
use crate::error::{FlutterError, Result};
use crate::theory::density::VelocityDensity;
use crate::theory::evaluation::SnapshotOnAverage;
use crate::theory::snr::ShutterKind;
use photonlab_core::poisson::chunk_rng;
use rand::Rng;
use rayon::prelude::*;

/// The number of random codes of the binary baseline.
pub const RANDOM_BASELINE_TRIALS: usize = 1000;

/// A binary code with its trigonometric sums, for `O(M)` flips and swaps.
pub(super) struct BinaryState<'a> {
    model: &'a ExpectedNoiseModel,
    pub(super) bits: Vec<bool>,
    c: Vec<f64>,
    s: Vec<f64>,
    pub(super) open: usize,
    pub(super) value: f64,
}

impl<'a> BinaryState<'a> {
    pub(super) fn new(model: &'a ExpectedNoiseModel, bits: Vec<bool>) -> Self {
        let coeffs: Vec<f64> = bits.iter().map(|&b| if b { 1.0 } else { 0.0 }).collect();
        let (c, s) = model.trig(&coeffs);
        let open = bits.iter().filter(|&&b| b).count();
        let mut st = BinaryState {
            model,
            bits,
            c,
            s,
            open,
            value: f64::INFINITY,
        };
        st.value = st.objective_with(&[], &[]);
        st
    }

    /// `J` after adding the slot columns `add` and removing `remove` (`‖α‖₂² = Δt · open`).
    fn objective_with(&self, add: &[usize], remove: &[usize]) -> f64 {
        let model = self.model;
        let m = model.weights.len();
        let open = self.open + add.len() - remove.len();
        if open == 0 {
            return f64::INFINITY;
        }
        let mut b = 0.0;
        for i in 0..m {
            let (mut c, mut s) = (self.c[i], self.s[i]);
            for &k in add {
                c += model.cos[k * m + i];
                s += model.sin[k * m + i];
            }
            for &k in remove {
                c -= model.cos[k * m + i];
                s -= model.sin[k * m + i];
            }
            b += model.weights[i] / (c * c + s * s);
        }
        if model.atom0 > 0.0 {
            b += model.atom0 / (open * open) as f64;
        }
        let v = model.dt * open as f64 * b;
        if v.is_nan() {
            f64::INFINITY
        } else {
            v
        }
    }

    fn apply(&mut self, add: &[usize], remove: &[usize], value: f64) {
        let m = self.model.weights.len();
        for &k in add {
            self.bits[k] = true;
            for i in 0..m {
                self.c[i] += self.model.cos[k * m + i];
                self.s[i] += self.model.sin[k * m + i];
            }
        }
        for &k in remove {
            self.bits[k] = false;
            for i in 0..m {
                self.c[i] -= self.model.cos[k * m + i];
                self.s[i] -= self.model.sin[k * m + i];
            }
        }
        self.open = self.open + add.len() - remove.len();
        self.value = value;
    }

    /// Best-improvement flips, then first-improvement swaps, until a local minimum.
    pub(super) fn descend(&mut self) {
        let len = self.bits.len();
        for _ in 0..(40 * len) {
            let tol = 1e-12 * self.value.abs().min(1e300);
            let mut best: Option<(usize, f64)> = None;
            for k in 0..len {
                let v = if self.bits[k] {
                    self.objective_with(&[], &[k])
                } else {
                    self.objective_with(&[k], &[])
                };
                if v < self.value - tol && best.is_none_or(|b| v < b.1) {
                    best = Some((k, v));
                }
            }
            if let Some((k, v)) = best {
                if self.bits[k] {
                    self.apply(&[], &[k], v);
                } else {
                    self.apply(&[k], &[], v);
                }
                continue;
            }
            let mut swapped = false;
            'outer: for i in 0..len {
                if !self.bits[i] {
                    continue;
                }
                for j in 0..len {
                    if self.bits[j] {
                        continue;
                    }
                    let v = self.objective_with(&[j], &[i]);
                    if v < self.value - tol {
                        self.apply(&[j], &[i], v);
                        swapped = true;
                        break 'outer;
                    }
                }
            }
            if !swapped {
                break;
            }
        }
    }
}

fn bits_to_code(bits: &[bool], dt: f64) -> Result<Code> {
    Code::new(
        bits.iter().map(|&b| if b { 1.0 } else { 0.0 }).collect(),
        dt,
    )
}

/// The best thresholding `1_{α_k ≥ τ}` of the numerical optimum (by the search model): its
/// projection onto binary codes.
///
/// ```
/// use photonlab_flutter::constrained::binary_projection;
/// use photonlab_flutter::{Code, ExpectedNoiseModel, VelocityDensity};
/// let m = ExpectedNoiseModel::new(&VelocityDensity::uniform(1.0)?, 6, 0.25)?;
/// let numerical = Code::new(vec![1.0, -0.3, 0.6, 0.9, 0.1, 0.8], 0.25)?;
/// let open = binary_projection(&m, &numerical)?;
/// assert_eq!(open.len(), 6);
/// // A thresholding: every open tap is at least every closed one.
/// let taps = numerical.coeffs();
/// let lowest_open = (0..6).filter(|&k| open[k]).map(|k| taps[k]).fold(f64::INFINITY, f64::min);
/// let closed = (0..6).filter(|&k| !open[k]).map(|k| taps[k]);
/// let highest_closed = closed.fold(f64::NEG_INFINITY, f64::max);
/// assert!(lowest_open >= highest_closed);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn binary_projection(model: &ExpectedNoiseModel, numerical: &Code) -> Result<Vec<bool>> {
    let mut taus: Vec<f64> = numerical
        .coeffs()
        .iter()
        .copied()
        .filter(|&a| a > 0.0)
        .collect();
    taus.sort_by(f64::total_cmp);
    taus.dedup();
    let best = taus
        .iter()
        .map(|&t| {
            let bits: Vec<bool> = numerical.coeffs().iter().map(|&a| a >= t).collect();
            let v = BinaryState::new(model, bits.clone()).value;
            (bits, v)
        })
        .reduce(|a, b| if b.1 < a.1 { b } else { a });
    best.map(|b| b.0).ok_or_else(|| {
        FlutterError::invalid_code("the numerical code has no positive tap: no binary projection")
    })
}

/// The Agrawal code at the exposure budget `L Δt` (52 slots of `L Δt / 52`).
///
/// ```
/// use photonlab_flutter::constrained::agrawal_at_budget;
/// use photonlab_flutter::BuiltinCode;
/// let c = agrawal_at_budget(26, 0.5)?; // a budget of 13 time units
/// assert_eq!(c.len(), 52);
/// assert!((c.dt() - 0.25).abs() < 1e-15);
/// assert_eq!(c.coeffs(), BuiltinCode::Agrawal.coeffs()?.as_slice());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn agrawal_at_budget(len: usize, dt: f64) -> Result<Code> {
    BuiltinCode::Agrawal.code(len as f64 * dt / THESIS_CODE_LEN as f64)
}

/// The best (by the search model) of `trials` random binary codes with `open` open slots,
/// code `i` drawn from stream `(seed, 1_000_000 + i)`.
///
/// ```
/// use photonlab_flutter::constrained::best_random_binary;
/// use photonlab_flutter::{ExpectedNoiseModel, VelocityDensity};
/// let m = ExpectedNoiseModel::new(&VelocityDensity::uniform(1.0)?, 8, 0.2)?;
/// let b = best_random_binary(&m, 5, 20, 7);
/// assert_eq!(b.len(), 8);
/// assert_eq!(b.iter().filter(|&&o| o).count(), 5); // exactly `open` open slots
/// assert_eq!(best_random_binary(&m, 5, 20, 7), b); // deterministic for a seed
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn best_random_binary(
    model: &ExpectedNoiseModel,
    open: usize,
    trials: usize,
    seed: u64,
) -> Vec<bool> {
    let len = model.len();
    let open = open.clamp(1, len);
    let (bits, _) = (0..trials)
        .into_par_iter()
        .map(|i| {
            let mut rng = chunk_rng(seed, 1_000_000 + i as u64);
            let mut idx: Vec<usize> = (0..len).collect();
            for j in 0..open {
                let r = rng.random_range(j..len);
                idx.swap(j, r);
            }
            let mut bits = vec![false; len];
            for &k in &idx[..open] {
                bits[k] = true;
            }
            let v = BinaryState::new(model, bits.clone()).value;
            (bits, v)
        })
        .collect::<Vec<_>>()
        .into_iter()
        .fold((Vec::new(), f64::INFINITY), |a, b| {
            if b.1 < a.1 || a.0.is_empty() {
                b
            } else {
                a
            }
        });
    bits
}

/// The starts of the binary local search: the projection, the Agrawal code (when `L = 52`)
/// and `random` seeded random codes.
pub(super) fn binary_starts(
    projection: &[bool],
    len: usize,
    seed: u64,
    random: u64,
) -> Result<Vec<Vec<bool>>> {
    let mut starts = vec![projection.to_vec()];
    if len == THESIS_CODE_LEN {
        starts.push(
            BuiltinCode::Agrawal
                .coeffs()?
                .iter()
                .map(|&a| a > 0.5)
                .collect(),
        );
    }
    for i in 0..random {
        let mut rng = chunk_rng(seed, i);
        let p: f64 = rng.random_range(0.2..0.8);
        let mut bits: Vec<bool> = (0..len).map(|_| rng.random_bool(p)).collect();
        if !bits.iter().any(|&b| b) {
            bits[len / 2] = true;
        }
        starts.push(bits);
    }
    Ok(starts)
}

/// The optimal binary code at the numerical design's time step (same exposure budget `L Δt`):
/// at least as good (accurate expected noise) as the projection, as the Agrawal code when
/// `L = 52`, and as the best random code with as many open slots (reported in `baselines`).
///
/// Best-improvement bit flips, then first-improvement swaps (one slot closed, one opened), on
/// the search model [`ExpectedNoiseModel`], from the best thresholding of the numerical
/// optimum, the Agrawal code (when `L = 52`) and seeded random starts; compared with the
/// Agrawal code at the same exposure budget and with the best of
/// [`RANDOM_BASELINE_TRIALS`] random codes with as many open slots. Deterministic: random
/// starts and baselines draw from ChaCha8 streams keyed by the seed and the start's index
/// ([`chunk_rng`]), never by a thread.
///
/// ```
/// use photonlab_flutter::constrained::design_binary;
/// use photonlab_flutter::{
///     best_snapshot_on_average, evaluate, numerical_code, ShutterKind, VelocityDensity,
/// };
/// let rho = VelocityDensity::uniform(1.0)?;
/// let snap = best_snapshot_on_average(&rho)?;
/// let numerical = numerical_code(&rho, 8, snap.best_exposure / 8.0)?;
/// let d = design_binary(&rho, &snap, &numerical, 0)?;
/// assert_eq!(d.code.len(), 8);
/// assert!(d.code.coeffs().iter().all(|&a| a == 0.0 || a == 1.0));
/// // At least as good as the projection and every baseline.
/// let noise = evaluate(&d.code, ShutterKind::Numerical, &rho, &snap)?.expected_noise;
/// assert!(noise <= d.projection.performance.expected_noise);
/// assert!(d.baselines.iter().all(|b| noise <= b.performance.expected_noise));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn design_binary(
    density: &VelocityDensity,
    snapshot: &SnapshotOnAverage,
    numerical: &Code,
    seed: u64,
) -> Result<ConstrainedDesign> {
    let kind = ShutterKind::Numerical;
    let (len, dt) = (numerical.len(), numerical.dt());
    let model = ExpectedNoiseModel::new(density, len, dt)?;
    let proj_bits = binary_projection(&model, numerical)?;
    let descend = |bits: Vec<bool>| {
        let mut st = BinaryState::new(&model, bits);
        st.descend();
        (st.bits, st.value)
    };
    let starts = binary_starts(&proj_bits, len, seed, 12)?;
    let mut runs: Vec<(Vec<bool>, f64)> = starts.into_par_iter().map(descend).collect();
    runs.sort_by(|a, b| a.1.total_cmp(&b.1));
    let proj_ref = accurate(
        "projection of the numerical optimum",
        bits_to_code(&proj_bits, dt)?,
        kind,
        density,
        snapshot,
    )?;
    let mut candidates = vec![proj_ref.clone()];
    for (bits, _) in runs.into_iter().take(3) {
        candidates.push(accurate(
            "binary",
            bits_to_code(&bits, dt)?,
            kind,
            density,
            snapshot,
        )?);
    }
    let mut best = best_accurate(candidates, &model, kind)?;
    let agrawal = accurate(
        "agrawal (52 slots, same exposure budget)",
        agrawal_at_budget(len, dt)?,
        kind,
        density,
        snapshot,
    )?;
    // The random baseline has as many open slots as the result; if it were better, polish it
    // and compare again with a baseline for the new number of open slots.
    let mut random = None;
    for _round in 0..3 {
        let open = best.code.coeffs().iter().filter(|&&a| a > 0.5).count();
        let rb = best_random_binary(&model, open, RANDOM_BASELINE_TRIALS, seed);
        let r = accurate(
            &format!("best of {RANDOM_BASELINE_TRIALS} random codes with {open} open slots"),
            bits_to_code(&rb, dt)?,
            kind,
            density,
            snapshot,
        )?;
        if r.performance.expected_noise < best.performance.expected_noise {
            let (bits, _) = descend(rb);
            best = best_accurate(
                vec![
                    best,
                    accurate("binary", bits_to_code(&bits, dt)?, kind, density, snapshot)?,
                    r.clone(),
                ],
                &model,
                kind,
            )?;
            random = Some(r);
            continue;
        }
        random = Some(r);
        break;
    }
    let mut baselines = vec![agrawal];
    baselines.extend(random);
    Ok(ConstrainedDesign {
        code: best.code,
        projection: proj_ref,
        baselines,
    })
}
