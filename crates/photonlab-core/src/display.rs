//! Views of an image for people: affine contrast stretches onto 0..=255 and the display
//! ranges they use. Data outputs are never stretched (bit depth and range are kept); these
//! are for `--display` pictures, the demo's figures and video previews.

use crate::image::Image;

/// An affine display stretch of every plane mapping `lo..hi` onto 0..=255. Values outside are
/// left outside (the 8-bit writers clamp them); an empty range (`hi <= lo`) maps to 0.
///
/// ```
/// use photonlab_core::{display::stretch, Image};
/// let img = Image::grey(3, 1, vec![10.0, 20.0, 30.0])?;
/// assert_eq!(stretch(&img, 10.0, 30.0).plane(0), &[0.0, 127.5, 255.0]);
/// # Ok::<(), photonlab_core::CoreError>(())
/// ```
pub fn stretch(img: &Image, lo: f32, hi: f32) -> Image {
    let k = if hi > lo { 255.0 / (hi - lo) } else { 0.0 };
    let planes = img
        .planes()
        .iter()
        .map(|p| p.iter().map(|&v| (v - lo) * k).collect())
        .collect();
    Image::from_planes_unchecked(img.width(), img.height(), planes)
}

/// The full range of all samples, `(min, max)`: the plain min–max stretch.
///
/// ```
/// use photonlab_core::{display::min_max_range, Image};
/// let img = Image::grey(2, 1, vec![3.0, -1.0])?;
/// assert_eq!(min_max_range(&img), (-1.0, 3.0));
/// # Ok::<(), photonlab_core::CoreError>(())
/// ```
pub fn min_max_range(img: &Image) -> (f32, f32) {
    img.min_max()
}

/// The `q` and `1 − q` quantiles of all samples (`0 ≤ q < 0.5`): a display range that a few
/// hot or dead pixels cannot flatten (raw infrared counts span a narrow band with outliers).
///
/// ```
/// use photonlab_core::{display::robust_range, Image};
/// let mut v: Vec<f32> = (0..100).map(|i| i as f32).collect();
/// v[0] = -1e6; // a dead pixel
/// let img = Image::grey(100, 1, v)?;
/// assert_eq!(robust_range(&img, 0.01), (1.0, 98.0));
/// # Ok::<(), photonlab_core::CoreError>(())
/// ```
pub fn robust_range(img: &Image, q: f64) -> (f32, f32) {
    let mut v: Vec<f32> = img.planes().iter().flatten().copied().collect();
    if v.is_empty() {
        return (0.0, 1.0);
    }
    v.sort_by(f32::total_cmp);
    let q = if q.is_finite() {
        q.clamp(0.0, 0.5)
    } else {
        0.0
    };
    let at = |p: f64| v[((v.len() - 1) as f64 * p).round() as usize];
    (at(q), at(1.0 - q))
}

/// The min–max stretch onto 0..=255 of all planes jointly.
///
/// ```
/// use photonlab_core::{display::stretch_full, Image};
/// let img = Image::grey(2, 1, vec![100.0, 300.0])?;
/// assert_eq!(stretch_full(&img).plane(0), &[0.0, 255.0]);
/// # Ok::<(), photonlab_core::CoreError>(())
/// ```
pub fn stretch_full(img: &Image) -> Image {
    let (lo, hi) = img.min_max();
    stretch(img, lo, hi)
}

impl Image {
    /// An affine contrast stretch of all planes jointly onto 0..=255 (for display only):
    /// [`stretch_full`]. Defined here, not in `image.rs`, so that the image type stays below
    /// the display views (no import loop).
    ///
    /// ```
    /// use photonlab_core::Image;
    /// let img = Image::grey(3, 1, vec![-2.0, 0.0, 2.0])?;
    /// assert_eq!(img.stretched_to_u8_range().plane(0), &[0.0, 127.5, 255.0]);
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn stretched_to_u8_range(&self) -> Image {
        stretch_full(self)
    }
}

/// Interleaved 8-bit RGBA bytes of the grey version of `img` under the stretch `lo..hi`
/// (rounded, clamped): one frame of an animated preview.
///
/// ```
/// use photonlab_core::{display::grey_rgba, Image};
/// let img = Image::grey(2, 1, vec![0.0, 10.0])?;
/// assert_eq!(grey_rgba(&img, 0.0, 10.0), vec![0, 0, 0, 255, 255, 255, 255, 255]);
/// # Ok::<(), photonlab_core::CoreError>(())
/// ```
pub fn grey_rgba(img: &Image, lo: f32, hi: f32) -> Vec<u8> {
    let k = if hi > lo { 255.0 / (hi - lo) } else { 0.0 };
    img.to_grey()
        .plane(0)
        .iter()
        .flat_map(|&v| {
            let g = ((v - lo) * k).round().clamp(0.0, 255.0) as u8;
            [g, g, g, 255]
        })
        .collect()
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn stretches_agree_and_keep_colour_planes_together() {
        let img = Image::new(2, 1, vec![vec![0.0, 50.0], vec![100.0, 25.0]]).unwrap();
        let s = stretch_full(&img);
        assert_eq!(s.plane(0), &[0.0, 127.5]);
        assert_eq!(s.plane(1), &[255.0, 63.75]);
        assert_eq!(s, img.stretched_to_u8_range());
        let flat = Image::constant(3, 2, 7.0).unwrap();
        assert!(stretch_full(&flat).plane(0).iter().all(|&v| v == 0.0));
        assert_eq!(robust_range(&flat, 0.2), (7.0, 7.0));
        assert_eq!(robust_range(&img, f64::NAN), (0.0, 100.0));
    }
}
