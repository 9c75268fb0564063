//! Quantile functions, weighted midway histograms and histogram specification.
//!
//! The midway of n histograms (Delon) is the histogram whose quantile function is the
//! weighted mean of theirs: for images of equal size, the sorted samples averaged rank by
//! rank. Specifying an image onto a target quantile function gives the pixel of rank r the
//! r-th target value. These are the shared bricks of the contrast-invariant RMSE
//! (thesis VIII §1.5), MIRE (Part II §4.3) and the temporal midway of video NUC.
//! No binning anywhere: 16-bit and float data keep their full precision.

use crate::error::{CoreError, Result};

/// How pixels with equal values share target values during specification.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ties {
    /// Tied pixels get the mean of the targets of their tied ranks, so the result does not
    /// depend on the order of the pixels (MIRE on integer raw data).
    Average,
    /// Tied pixels are ranked by position (a stable sort), so every pixel gets one target
    /// value and the output is exactly the target histogram (contrast-invariant metrics).
    ByPosition,
}

/// The ranking of a set of samples: their stable sort order and sorted values.
///
/// Computing it is the expensive part of a specification (a sort); it does not depend on the
/// target, so callers that try several targets (MIRE's scale scan) rank once.
#[derive(Clone, Debug)]
pub struct Ranking {
    order: Vec<u32>,
    sorted: Vec<f32>,
}

impl Ranking {
    /// Ranks `values` (NaN sorts last, as `f32::total_cmp` orders it).
    ///
    /// ```
    /// use photonlab_core::midway::Ranking;
    /// let r = Ranking::new(&[3.0, 1.0, 2.0]);
    /// assert_eq!(r.sorted(), &[1.0, 2.0, 3.0]);
    /// assert_eq!(r.order(), &[1, 2, 0]); // the sample of rank 0 is at position 1
    /// ```
    pub fn new(values: &[f32]) -> Self {
        Self::from_iter(values.iter().copied())
    }

    /// Ranks the `n` samples `values[start + i * stride]`, for columns of a row-major plane.
    ///
    /// ```
    /// use photonlab_core::midway::Ranking;
    /// // Column 1 of a 2-wide, 3-high plane: samples 1, 3, 5.
    /// let plane = [0.0, 9.0, 0.0, 7.0, 0.0, 8.0];
    /// assert_eq!(Ranking::strided(&plane, 1, 2, 3).sorted(), &[7.0, 8.0, 9.0]);
    /// ```
    pub fn strided(values: &[f32], start: usize, stride: usize, n: usize) -> Self {
        Self::from_iter((0..n).map(|i| values[start + i * stride]))
    }

    fn from_iter(it: impl Iterator<Item = f32>) -> Self {
        let mut pairs: Vec<(f32, u32)> = it.enumerate().map(|(i, v)| (v, i as u32)).collect();
        // Sorting (value, index) pairs with the index as tie-breaker is a stable sort and lets
        // the unstable (faster) algorithm be used.
        pairs.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let (sorted, order) = pairs.into_iter().unzip();
        Ranking { order, sorted }
    }

    /// Number of ranked samples.
    ///
    /// ```
    /// use photonlab_core::midway::Ranking;
    /// assert_eq!(Ranking::new(&[3.0, 1.0, 2.0]).len(), 3);
    /// ```
    pub fn len(&self) -> usize {
        self.order.len()
    }

    /// True when no sample was ranked.
    ///
    /// ```
    /// use photonlab_core::midway::Ranking;
    /// assert!(Ranking::new(&[]).is_empty());
    /// assert!(!Ranking::new(&[0.0]).is_empty());
    /// ```
    pub fn is_empty(&self) -> bool {
        self.order.is_empty()
    }

    /// The sorted values (the empirical quantile function).
    ///
    /// ```
    /// use photonlab_core::midway::Ranking;
    /// assert_eq!(Ranking::new(&[2.0, -1.0, 2.0, 0.5]).sorted(), &[-1.0, 0.5, 2.0, 2.0]);
    /// ```
    pub fn sorted(&self) -> &[f32] {
        &self.sorted
    }

    /// `order()[r]` is the position of the sample of rank `r`.
    ///
    /// ```
    /// use photonlab_core::midway::Ranking;
    /// // Ties keep their order of appearance (a stable ranking).
    /// let r = Ranking::new(&[5.0, 1.0, 5.0]);
    /// assert_eq!(r.order(), &[1, 0, 2]);
    /// assert!(r.order().iter().zip(r.sorted()).all(|(&p, &v)| [5.0, 1.0, 5.0][p as usize] == v));
    /// ```
    pub fn order(&self) -> &[u32] {
        &self.order
    }

    /// Specification onto `target` (sorted, same length): calls `put(position, value)` once per
    /// sample with its new value.
    ///
    /// ```
    /// use photonlab_core::midway::{Ranking, Ties};
    /// let r = Ranking::new(&[30.0, 10.0, 20.0]);
    /// let mut out = [0.0; 3];
    /// r.specify_with(&[1.0, 2.0, 3.0], Ties::ByPosition, |i, v| out[i] = v)?;
    /// assert_eq!(out, [3.0, 1.0, 2.0]); // the order is kept, the values are the target's
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn specify_with(
        &self,
        target: &[f32],
        ties: Ties,
        mut put: impl FnMut(usize, f32),
    ) -> Result<()> {
        if target.len() != self.len() {
            return Err(CoreError::param(
                "target",
                format!("{} target values for {} samples", target.len(), self.len()),
            ));
        }
        match ties {
            Ties::ByPosition => {
                for (r, &pos) in self.order.iter().enumerate() {
                    put(pos as usize, target[r]);
                }
            }
            Ties::Average => {
                let n = self.len();
                let mut r0 = 0;
                while r0 < n {
                    let mut r1 = r0 + 1;
                    while r1 < n && self.sorted[r1] == self.sorted[r0] {
                        r1 += 1;
                    }
                    let value = if r1 - r0 == 1 {
                        target[r0]
                    } else {
                        (target[r0..r1].iter().map(|&t| f64::from(t)).sum::<f64>()
                            / (r1 - r0) as f64) as f32
                    };
                    for &pos in &self.order[r0..r1] {
                        put(pos as usize, value);
                    }
                    r0 = r1;
                }
            }
        }
        Ok(())
    }

    /// Specification onto `target` into a new vector indexed like the ranked samples.
    ///
    /// ```
    /// use photonlab_core::midway::{Ranking, Ties};
    /// // Two tied samples: by position they get ranks 0 and 1; averaged, both get the mean target.
    /// let r = Ranking::new(&[5.0, 5.0, 9.0]);
    /// assert_eq!(r.specify(&[0.0, 2.0, 4.0], Ties::ByPosition)?, vec![0.0, 2.0, 4.0]);
    /// assert_eq!(r.specify(&[0.0, 2.0, 4.0], Ties::Average)?, vec![1.0, 1.0, 4.0]);
    /// assert!(r.specify(&[0.0], Ties::Average).is_err()); // the target has the wrong length
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn specify(&self, target: &[f32], ties: Ties) -> Result<Vec<f32>> {
        let mut out = vec![0.0; self.len()];
        self.specify_with(target, ties, |i, v| out[i] = v)?;
        Ok(out)
    }
}

/// The sorted copy of `values` (the empirical quantile function).
///
/// ```
/// use photonlab_core::midway::quantiles;
/// assert_eq!(quantiles(&[2.0, -1.0, 5.0]), vec![-1.0, 2.0, 5.0]);
/// ```
pub fn quantiles(values: &[f32]) -> Vec<f32> {
    let mut q = values.to_vec();
    q.sort_unstable_by(f32::total_cmp);
    q
}

/// Resamples a quantile function to `n` values (linear interpolation at rank centres), so
/// that histograms of different sizes can be averaged.
///
/// ```
/// use photonlab_core::midway::resample_quantiles;
/// let q = [0.0, 1.0, 4.0, 9.0];
/// assert_eq!(resample_quantiles(&q, 4)?, q.to_vec()); // same size: unchanged
/// let r = resample_quantiles(&[0.0, 10.0], 3)?;
/// assert_eq!((r.len(), r[1]), (3, 5.0)); // the median of [0, 10]
/// assert!(resample_quantiles(&[], 3).is_err());
/// # Ok::<(), photonlab_core::CoreError>(())
/// ```
pub fn resample_quantiles(q: &[f32], n: usize) -> Result<Vec<f32>> {
    if q.is_empty() || n == 0 {
        return Err(CoreError::param(
            "quantiles",
            "cannot resample an empty quantile function",
        ));
    }
    if q.len() == n {
        return Ok(q.to_vec());
    }
    let m = q.len();
    Ok((0..n)
        .map(|r| {
            // Rank centre r + 1/2 of n maps to position (r + 1/2) m / n - 1/2 in q.
            let t = ((r as f64 + 0.5) * m as f64 / n as f64 - 0.5).clamp(0.0, (m - 1) as f64);
            let i = t.floor() as usize;
            let f = t - i as f64;
            if i + 1 < m {
                ((1.0 - f) * f64::from(q[i]) + f * f64::from(q[i + 1])) as f32
            } else {
                q[m - 1]
            }
        })
        .collect())
}

/// The weighted midway of quantile functions of equal length: Σ w_i q_i / Σ w_i, rank by rank.
///
/// ```
/// use photonlab_core::midway::{quantiles, weighted_midway};
/// // The midway of two histograms averages their quantile functions (thesis Part II §3).
/// let a = quantiles(&[0.0, 2.0, 4.0]);
/// let b = quantiles(&[10.0, 12.0, 14.0]);
/// assert_eq!(weighted_midway(&[&a, &b], &[1.0, 1.0]).unwrap(), vec![5.0, 7.0, 9.0]);
/// ```
pub fn weighted_midway(quantile_functions: &[&[f32]], weights: &[f64]) -> Result<Vec<f32>> {
    if quantile_functions.is_empty() || quantile_functions.len() != weights.len() {
        return Err(CoreError::param(
            "weights",
            format!(
                "{} quantile functions and {} weights: need one weight per histogram, at least one",
                quantile_functions.len(),
                weights.len()
            ),
        ));
    }
    let n = quantile_functions[0].len();
    if quantile_functions.iter().any(|q| q.len() != n) {
        return Err(CoreError::param(
            "quantiles",
            "quantile functions differ in length: resample them first",
        ));
    }
    let total: f64 = weights.iter().sum();
    let valid = total > 0.0 && weights.iter().all(|w| *w >= 0.0);
    if !valid {
        return Err(CoreError::param(
            "weights",
            "weights must be non-negative with a positive sum",
        ));
    }
    let mut acc = vec![0.0f64; n];
    for (q, &w) in quantile_functions.iter().zip(weights) {
        let w = w / total;
        for (a, &v) in acc.iter_mut().zip(q.iter()) {
            *a += w * f64::from(v);
        }
    }
    Ok(acc.into_iter().map(|v| v as f32).collect())
}

/// Midway equalisation of two equal-size sample sets: both get the mean of their quantile
/// functions, ties broken by position so the result is deterministic (thesis VIII §1.5).
///
/// ```
/// use photonlab_core::midway::midway_pair;
/// // Both sets get the mean of the two quantile functions, each in its own order.
/// let (a, b) = midway_pair(&[0.0, 2.0], &[14.0, 10.0])?;
/// assert_eq!(a, vec![5.0, 8.0]);
/// assert_eq!(b, vec![8.0, 5.0]);
/// # Ok::<(), photonlab_core::CoreError>(())
/// ```
pub fn midway_pair(a: &[f32], b: &[f32]) -> Result<(Vec<f32>, Vec<f32>)> {
    if a.len() != b.len() || a.is_empty() {
        return Err(CoreError::param(
            "images",
            format!(
                "midway needs two non-empty sets of equal size, got {} and {}",
                a.len(),
                b.len()
            ),
        ));
    }
    let ra = Ranking::new(a);
    let rb = Ranking::new(b);
    let target = weighted_midway(&[ra.sorted(), rb.sorted()], &[1.0, 1.0])?;
    Ok((
        ra.specify(&target, Ties::ByPosition)?,
        rb.specify(&target, Ties::ByPosition)?,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn specification_and_ties() {
        let r = Ranking::new(&[3.0, 1.0, 3.0, 2.0]);
        assert_eq!(r.sorted(), &[1.0, 2.0, 3.0, 3.0]);
        assert_eq!(r.order(), &[1, 3, 0, 2]);
        let t = [10.0, 20.0, 30.0, 50.0];
        assert_eq!(
            r.specify(&t, Ties::ByPosition).unwrap(),
            vec![30.0, 10.0, 50.0, 20.0]
        );
        assert_eq!(
            r.specify(&t, Ties::Average).unwrap(),
            vec![40.0, 10.0, 40.0, 20.0]
        );
        assert!(r.specify(&t[..3], Ties::Average).is_err());
    }

    #[test]
    fn strided_ranking_of_a_column() {
        // 2x3 plane, column 1 = [1, 4, 0].
        let plane = [5.0, 1.0, 9.0, 4.0, 7.0, 0.0];
        let r = Ranking::strided(&plane, 1, 2, 3);
        assert_eq!(r.sorted(), &[0.0, 1.0, 4.0]);
        assert_eq!(r.order(), &[2, 0, 1]);
    }

    #[test]
    fn midway_weights_and_resampling() {
        let m = weighted_midway(&[&[0.0, 2.0], &[2.0, 6.0]], &[3.0, 1.0]).unwrap();
        assert_eq!(m, vec![0.5, 3.0]);
        assert!(weighted_midway(&[&[0.0], &[1.0, 2.0]], &[1.0, 1.0]).is_err());
        assert!(weighted_midway(&[&[0.0]], &[0.0]).is_err());
        let q = resample_quantiles(&[0.0, 1.0, 2.0, 3.0], 2).unwrap();
        assert_eq!(q, vec![0.5, 2.5]);
        let q = resample_quantiles(&[0.0, 10.0], 4).unwrap();
        assert_eq!(q, vec![0.0, 2.5, 7.5, 10.0]);
    }

    proptest! {
        #[test]
        fn midway_of_an_image_with_itself_is_identity(v in proptest::collection::vec(-1e3f32..1e3, 1..200)) {
            let (a, b) = midway_pair(&v, &v).unwrap();
            prop_assert_eq!(&a, &v);
            prop_assert_eq!(&b, &v);
        }

        #[test]
        fn specification_yields_target_histogram(v in proptest::collection::vec(0u16..20, 1..200)) {
            let v: Vec<f32> = v.into_iter().map(f32::from).collect();
            let target: Vec<f32> = (0..v.len()).map(|i| i as f32 * 0.5).collect();
            let out = Ranking::new(&v).specify(&target, Ties::ByPosition).unwrap();
            prop_assert_eq!(quantiles(&out), target.clone());
            // With averaged ties, the mean is preserved and equal inputs get equal outputs.
            let avg = Ranking::new(&v).specify(&target, Ties::Average).unwrap();
            let mean = |x: &[f32]| x.iter().map(|&a| f64::from(a)).sum::<f64>() / x.len() as f64;
            prop_assert!((mean(&avg) - mean(&target)).abs() < 1e-3);
            for i in 0..v.len() { for j in 0..v.len() { if v[i] == v[j] { prop_assert_eq!(avg[i], avg[j]); } } }
        }
    }
}
