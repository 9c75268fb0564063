//! Image-quality metrics: RMSE and PSNR on the interior, and their contrast-invariant
//! versions RMSE^CI / PSNR^CI (thesis VIII §1.5), which first equalise both images onto their
//! midway histogram so that a global contrast change costs nothing.
//!
//! For colour images every metric is computed per plane and the RMSEs averaged over planes.

use crate::error::{CoreError, Result};
use crate::image::Image;
use crate::midway::midway_pair;

fn check_pair(a: &Image, b: &Image, border: usize) -> Result<()> {
    if a.width() != b.width() || a.height() != b.height() || a.channels() != b.channels() {
        return Err(CoreError::param(
            "images",
            format!(
                "reference is {}x{}x{}, estimate is {}x{}x{}: they must have the same size and channels",
                a.width(),
                a.height(),
                a.channels(),
                b.width(),
                b.height(),
                b.channels()
            ),
        ));
    }
    let twice = border.saturating_mul(2);
    if twice >= a.width() || twice >= a.height() {
        return Err(CoreError::param(
            "border",
            format!(
                "a border of {border} pixels leaves no interior in a {}x{} image",
                a.width(),
                a.height()
            ),
        ));
    }
    Ok(())
}

/// The interior samples (a `border`-pixel frame removed) of plane `c`.
///
/// ```
/// use photonlab_core::{metrics::interior, Image};
/// let img = Image::grey(3, 3, (0..9).map(|v| v as f32).collect())?;
/// assert_eq!(interior(&img, 0, 1), vec![4.0]); // the centre pixel
/// assert_eq!(interior(&img, 0, 0).len(), 9);
/// # Ok::<(), photonlab_core::CoreError>(())
/// ```
pub fn interior(image: &Image, c: usize, border: usize) -> Vec<f32> {
    let (w, h) = (image.width(), image.height());
    let p = image.plane(c);
    (border..h - border)
        .flat_map(|y| p[y * w + border..y * w + w - border].iter().copied())
        .collect()
}

fn rmse_samples(a: &[f32], b: &[f32]) -> f64 {
    let s: f64 = a
        .iter()
        .zip(b)
        .map(|(&x, &y)| {
            let d = f64::from(x) - f64::from(y);
            d * d
        })
        .sum();
    (s / a.len() as f64).sqrt()
}

/// Root mean square error between `reference` and `estimate` on the interior (a frame of
/// `border` pixels excluded), averaged over planes.
///
/// ```
/// use photonlab_core::{metrics::rmse, Image};
/// let a = Image::grey(2, 2, vec![0.0, 0.0, 0.0, 0.0]).unwrap();
/// let b = Image::grey(2, 2, vec![1.0, -1.0, 1.0, -1.0]).unwrap();
/// assert_eq!(rmse(&a, &b, 0).unwrap(), 1.0);
/// ```
pub fn rmse(reference: &Image, estimate: &Image, border: usize) -> Result<f64> {
    check_pair(reference, estimate, border)?;
    let total: f64 = (0..reference.channels())
        .map(|c| {
            rmse_samples(
                &interior(reference, c, border),
                &interior(estimate, c, border),
            )
        })
        .sum();
    Ok(total / reference.channels() as f64)
}

/// Peak signal-to-noise ratio in dB, 20·log10(peak / RMSE) (infinite for identical images).
///
/// ```
/// use photonlab_core::metrics::psnr_from_rmse;
/// assert!((psnr_from_rmse(2.55, 255.0) - 40.0).abs() < 1e-12); // 20 log10(100)
/// assert_eq!(psnr_from_rmse(0.0, 255.0), f64::INFINITY);
/// ```
pub fn psnr_from_rmse(rmse: f64, peak: f64) -> f64 {
    20.0 * (peak / rmse).log10()
}

/// PSNR on the interior with the given peak (255 for 8-bit data).
///
/// ```
/// use photonlab_core::{metrics::psnr, Image};
/// let a = Image::grey(2, 1, vec![0.0, 0.0]).unwrap();
/// let b = Image::grey(2, 1, vec![2.55, -2.55]).unwrap();
/// // RMSE 2.55 against a peak of 255: 20 log10(100) = 40 dB.
/// assert!((psnr(&a, &b, 0, 255.0).unwrap() - 40.0).abs() < 1e-5); // 2.55 is not exact in f32
/// ```
pub fn psnr(reference: &Image, estimate: &Image, border: usize, peak: f64) -> Result<f64> {
    Ok(psnr_from_rmse(rmse(reference, estimate, border)?, peak))
}

/// Contrast-invariant RMSE (thesis VIII §1.5): on the interior of each plane, both images are
/// specified onto their midway histogram (ties broken by position), then compared.
///
/// ```
/// use photonlab_core::{metrics::rmse_ci, Image};
/// // A contrast change is not an error for RMSE^CI: both images get the same histogram first.
/// let a = Image::grey(3, 1, vec![0.0, 1.0, 2.0]).unwrap();
/// let b = Image::grey(3, 1, vec![10.0, 30.0, 50.0]).unwrap();
/// assert!(rmse_ci(&a, &b, 0).unwrap() < 1e-6);
/// ```
pub fn rmse_ci(reference: &Image, estimate: &Image, border: usize) -> Result<f64> {
    check_pair(reference, estimate, border)?;
    let mut total = 0.0;
    for c in 0..reference.channels() {
        let (a, b) = midway_pair(
            &interior(reference, c, border),
            &interior(estimate, c, border),
        )?;
        total += rmse_samples(&a, &b);
    }
    Ok(total / reference.channels() as f64)
}

/// Contrast-invariant PSNR, from [`rmse_ci`].
///
/// ```
/// use photonlab_core::{metrics::psnr_ci, Image};
/// // A monotone contrast change has zero RMSE^CI: infinite PSNR^CI.
/// let a = Image::grey(3, 1, vec![0.0, 1.0, 2.0])?;
/// let b = Image::grey(3, 1, vec![5.0, 9.0, 40.0])?;
/// assert_eq!(psnr_ci(&a, &b, 0, 255.0)?, f64::INFINITY);
/// # Ok::<(), photonlab_core::CoreError>(())
/// ```
pub fn psnr_ci(reference: &Image, estimate: &Image, border: usize, peak: f64) -> Result<f64> {
    Ok(psnr_from_rmse(rmse_ci(reference, estimate, border)?, peak))
}

/// All four metrics at once.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct Metrics {
    /// RMSE on the interior.
    pub rmse: f64,
    /// PSNR in dB.
    pub psnr: f64,
    /// Contrast-invariant RMSE.
    pub rmse_ci: f64,
    /// Contrast-invariant PSNR in dB.
    pub psnr_ci: f64,
}

/// Computes [`Metrics`] on the interior with the given peak.
///
/// ```
/// use photonlab_core::{metrics::compare, Image};
/// let a = Image::grey(2, 1, vec![0.0, 0.0])?;
/// let b = Image::grey(2, 1, vec![3.0, -3.0])?;
/// let m = compare(&a, &b, 0, 255.0)?;
/// assert!((m.rmse - 3.0).abs() < 1e-12);
/// assert!((m.psnr - 20.0 * (255.0f64 / 3.0).log10()).abs() < 1e-12);
/// assert!(compare(&a, &b, 0, 0.0).is_err()); // the peak must be positive
/// # Ok::<(), photonlab_core::CoreError>(())
/// ```
pub fn compare(reference: &Image, estimate: &Image, border: usize, peak: f64) -> Result<Metrics> {
    if !(peak.is_finite() && peak > 0.0) {
        return Err(CoreError::param(
            "peak",
            format!("{peak}: the PSNR peak must be a positive number (255 for 8-bit data)"),
        ));
    }
    // A NaN or an infinity would make every metric NaN: refuse it, naming the pixel.
    check_pair(reference, estimate, border)?;
    reference.check_finite()?;
    estimate.check_finite()?;
    let rmse = rmse(reference, estimate, border)?;
    let rmse_ci = rmse_ci(reference, estimate, border)?;
    Ok(Metrics {
        rmse,
        psnr: psnr_from_rmse(rmse, peak),
        rmse_ci,
        psnr_ci: psnr_from_rmse(rmse_ci, peak),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn img(w: usize, h: usize, f: impl Fn(usize, usize) -> f32) -> Image {
        Image::grey(w, h, (0..w * h).map(|i| f(i % w, i / w)).collect()).unwrap()
    }

    #[test]
    fn rmse_and_psnr_closed_forms() {
        let a = img(6, 5, |x, y| (x + y) as f32);
        let b = img(6, 5, |x, y| (x + y) as f32 + 2.0);
        assert!((rmse(&a, &b, 0).unwrap() - 2.0).abs() < 1e-12);
        assert!((psnr(&a, &b, 1, 255.0).unwrap() - 20.0 * (127.5f64).log10()).abs() < 1e-9);
        // Border excludes an outlier on the frame.
        let mut c = a.clone();
        c.plane_mut(0)[0] = 1000.0;
        assert_eq!(rmse(&a, &c, 1).unwrap(), 0.0);
        assert!(rmse(&a, &c, 0).unwrap() > 100.0);
        assert!(rmse(&a, &c, 3).is_err());
        assert!(rmse(&a, &img(5, 5, |_, _| 0.0), 0).is_err());
    }

    #[test]
    fn compare_refuses_bad_peaks_non_finite_samples_and_huge_borders() {
        let a = img(6, 5, |x, y| (x + y) as f32);
        for peak in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(compare(&a, &a, 0, peak).is_err(), "{peak}");
        }
        let mut b = a.clone();
        b.plane_mut(0)[7] = f32::NAN;
        let e = compare(&a, &b, 0, 255.0).unwrap_err();
        assert!(e.to_string().contains("x=1, y=1"), "{e}");
        assert!(compare(&a, &a, usize::MAX, 255.0).is_err());
        assert_eq!(compare(&a, &a, 0, 255.0).unwrap().rmse, 0.0);
    }

    #[test]
    fn contrast_invariance() {
        let a = img(16, 16, |x, y| ((x * 7 + y * 13) % 31) as f32);
        // A monotone contrast change: RMSE large, RMSE^CI zero up to rounding.
        let b = a
            .map_planes(|p| p.iter().map(|&v| 3.0 * v.sqrt() + 10.0).collect())
            .unwrap();
        assert!(rmse(&a, &b, 0).unwrap() > 5.0);
        // Both become the same midway histogram, rank by rank.
        assert!(rmse_ci(&a, &b, 0).unwrap() < 1e-4);
        let m = compare(&a, &a, 0, 255.0).unwrap();
        assert_eq!(m.rmse_ci, 0.0);
        assert!(m.psnr.is_infinite());
    }

    proptest! {
        #[test]
        fn rmse_ci_ignores_increasing_contrast_changes(v in proptest::collection::vec(0f32..255.0, 64), g in 0.1f32..5.0, o in -50f32..50.0) {
            let a = Image::grey(8, 8, v.clone()).unwrap();
            let b = a.map_planes(|p| p.iter().map(|&x| g * x + o).collect()).unwrap();
            prop_assert!(rmse_ci(&a, &b, 0).unwrap() < 1e-3 * (1.0 + g as f64) * 255.0 / 255.0 + 1e-3);
        }

        #[test]
        fn rmse_ci_is_symmetric(v in proptest::collection::vec(0f32..255.0, 64), d in proptest::collection::vec(-20f32..20.0, 64)) {
            let a = Image::grey(8, 8, v.clone()).unwrap();
            let b = Image::grey(8, 8, v.iter().zip(&d).map(|(x, y)| x + y).collect()).unwrap();
            let (ab, ba) = (rmse_ci(&a, &b, 0).unwrap(), rmse_ci(&b, &a, 0).unwrap());
            prop_assert!((ab - ba).abs() < 1e-9);
        }
    }
}
