//! Images as one or more `f32` planes, with checked sizes and bit-depth conversions.

use crate::error::{CoreError, Result};

/// The largest number of pixels photonlab accepts in one plane (protects against forged headers).
pub const MAX_PIXELS: usize = 1 << 28;

/// How the samples of an image were (or will be) stored on disk.
///
/// Readers report it and writers honour it, so data keep their range and precision:
/// a 16-bit raw infrared frame is written back as 16-bit, never rescaled to 0..255.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum SampleFormat {
    /// Unsigned 8-bit integers, 0..=255.
    U8,
    /// Unsigned 16-bit integers, 0..=65535.
    U16,
    /// 32-bit floats, any finite value.
    F32,
}

impl SampleFormat {
    /// The largest representable value for integer formats (`None` for floats).
    ///
    /// ```
    /// use photonlab_core::SampleFormat;
    /// assert_eq!(SampleFormat::U8.max_value(), Some(255.0));
    /// assert_eq!(SampleFormat::U16.max_value(), Some(65535.0));
    /// assert_eq!(SampleFormat::F32.max_value(), None);
    /// ```
    pub fn max_value(self) -> Option<f32> {
        match self {
            SampleFormat::U8 => Some(255.0),
            SampleFormat::U16 => Some(65535.0),
            SampleFormat::F32 => None,
        }
    }
}

/// A `width` x `height` image made of one plane (grey) or three planes (RGB), row-major.
///
/// Invariant (checked by every constructor): every plane holds `width * height` samples
/// and both sizes are non-zero.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    width: usize,
    height: usize,
    planes: Vec<Vec<f32>>,
}

impl Image {
    /// Builds an image from planes, checking the sizes.
    ///
    /// ```
    /// use photonlab_core::Image;
    /// let rgb = Image::new(2, 1, vec![vec![1.0, 2.0], vec![3.0, 4.0], vec![5.0, 6.0]])?;
    /// assert_eq!((rgb.width(), rgb.height(), rgb.channels()), (2, 1, 3));
    /// assert!(Image::new(2, 1, vec![vec![1.0]]).is_err()); // a plane of the wrong size
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn new(width: usize, height: usize, planes: Vec<Vec<f32>>) -> Result<Self> {
        check_size(width, height)?;
        if planes.is_empty() {
            return Err(CoreError::param(
                "planes",
                "an image needs at least one plane",
            ));
        }
        for (c, p) in planes.iter().enumerate() {
            if p.len() != width * height {
                return Err(CoreError::param(
                    "planes",
                    format!(
                        "plane {c} holds {} samples, {width}x{height} needs {}",
                        p.len(),
                        width * height
                    ),
                ));
            }
        }
        Ok(Image {
            width,
            height,
            planes,
        })
    }

    /// A one-plane (grey) image.
    ///
    /// ```
    /// use photonlab_core::Image;
    /// let img = Image::grey(2, 2, vec![1.0, 2.0, 3.0, 4.0])?;
    /// assert_eq!((img.width(), img.height(), img.channels(), img.len()), (2, 2, 1, 4));
    /// assert_eq!(img.get(0, 1, 0), 2.0); // plane 0, x = 1, y = 0
    /// assert!(Image::grey(2, 2, vec![1.0]).is_err());
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn grey(width: usize, height: usize, data: Vec<f32>) -> Result<Self> {
        Image::new(width, height, vec![data])
    }

    /// Moves the image out, leaving a 1x1 black grey image in its place: for a result that
    /// carries its image next to a report used afterwards, without copying the frame.
    ///
    /// ```
    /// use photonlab_core::Image;
    /// let mut img = Image::constant(3, 2, 7.5)?;
    /// let moved = img.take();
    /// assert_eq!((moved.width(), moved.height(), moved.plane(0)[0]), (3, 2, 7.5));
    /// assert_eq!((img.width(), img.height(), img.plane(0)), (1, 1, &[0.0][..]));
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn take(&mut self) -> Image {
        std::mem::replace(
            self,
            Image {
                width: 1,
                height: 1,
                planes: vec![vec![0.0]],
            },
        )
    }

    /// A grey image filled with `value`.
    ///
    /// ```
    /// use photonlab_core::Image;
    /// let img = Image::constant(3, 2, 7.5)?;
    /// assert!(img.plane(0).iter().all(|&v| v == 7.5));
    /// assert!(Image::constant(0, 2, 1.0).is_err());
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn constant(width: usize, height: usize, value: f32) -> Result<Self> {
        check_size(width, height)?;
        Image::grey(width, height, vec![value; width * height])
    }

    /// Builds an image from interleaved 8-bit samples with `channels` samples per pixel.
    ///
    /// ```
    /// use photonlab_core::Image;
    /// // Interleaved RGB: two pixels (10, 20, 30) and (40, 50, 60).
    /// let img = Image::from_u8(2, 1, 3, &[10, 20, 30, 40, 50, 60])?;
    /// assert_eq!(img.plane(1), &[20.0, 50.0]);
    /// assert_eq!(img.to_u8_interleaved(), vec![10, 20, 30, 40, 50, 60]);
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn from_u8(width: usize, height: usize, channels: usize, data: &[u8]) -> Result<Self> {
        Self::from_interleaved(width, height, channels, data)
    }

    /// Builds an image from interleaved 16-bit samples with `channels` samples per pixel.
    ///
    /// ```
    /// use photonlab_core::Image;
    /// let img = Image::from_u16(3, 1, 1, &[0, 16383, 65535])?;
    /// assert_eq!(img.plane(0), &[0.0, 16383.0, 65535.0]); // raw counts kept, never rescaled
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn from_u16(width: usize, height: usize, channels: usize, data: &[u16]) -> Result<Self> {
        Self::from_interleaved(width, height, channels, data)
    }

    fn from_interleaved<T: Copy + Into<f32>>(
        width: usize,
        height: usize,
        channels: usize,
        data: &[T],
    ) -> Result<Self> {
        let len = data.len();
        check_size(width, height)?;
        if channels == 0 || len != width * height * channels {
            return Err(CoreError::param(
                "samples",
                format!(
                    "{len} samples do not make a {width}x{height} image with {channels} channels"
                ),
            ));
        }
        let planes = if channels == 1 {
            // A straight conversion loop (no stride arithmetic), which the compiler
            // vectorises: video NUC converts every 16-bit frame.
            vec![data.iter().map(|&v| v.into()).collect()]
        } else {
            (0..channels)
                .map(|c| data.chunks_exact(channels).map(|px| px[c].into()).collect())
                .collect()
        };
        Image::new(width, height, planes)
    }

    /// Width in pixels.
    ///
    /// ```
    /// use photonlab_core::Image;
    /// let img = Image::constant(4, 3, 0.5)?;
    /// assert_eq!((img.width(), img.height()), (4, 3));
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn width(&self) -> usize {
        self.width
    }

    /// Height in pixels.
    ///
    /// ```
    /// use photonlab_core::Image;
    /// let img = Image::grey(2, 3, vec![0.0; 6])?;
    /// assert_eq!(img.height(), 3);
    /// assert_eq!(img.len(), img.width() * img.height());
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn height(&self) -> usize {
        self.height
    }

    /// Number of planes (1 for grey, 3 for RGB).
    ///
    /// ```
    /// use photonlab_core::Image;
    /// assert_eq!(Image::grey(2, 1, vec![1.0, 2.0])?.channels(), 1);
    /// assert_eq!(Image::from_u8(1, 1, 3, &[10, 20, 30])?.channels(), 3);
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn channels(&self) -> usize {
        self.planes.len()
    }

    /// Number of pixels of one plane.
    ///
    /// ```
    /// use photonlab_core::Image;
    /// let rgb = Image::from_u8(2, 2, 3, &[0; 12])?;
    /// assert_eq!(rgb.len(), 4); // pixels of one plane, not samples
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn len(&self) -> usize {
        self.width * self.height
    }

    /// Always false: images have at least one pixel (kept for clippy's `len_without_is_empty`).
    ///
    /// ```
    /// use photonlab_core::Image;
    /// assert!(!Image::constant(1, 1, 0.0)?.is_empty());
    /// assert!(Image::grey(0, 0, vec![]).is_err()); // an empty image cannot be built
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Plane `c`, row-major.
    ///
    /// ```
    /// use photonlab_core::Image;
    /// let rgb = Image::from_u8(2, 1, 3, &[1, 2, 3, 4, 5, 6])?;
    /// assert_eq!(rgb.plane(1), &[2.0, 5.0]); // the green samples, row-major
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn plane(&self, c: usize) -> &[f32] {
        &self.planes[c]
    }

    /// Mutable plane `c`, row-major.
    ///
    /// ```
    /// use photonlab_core::Image;
    /// let mut img = Image::grey(2, 1, vec![1.0, 2.0])?;
    /// img.plane_mut(0)[1] = 5.0;
    /// assert_eq!(img.into_planes(), vec![vec![1.0, 5.0]]);
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn plane_mut(&mut self, c: usize) -> &mut [f32] {
        &mut self.planes[c]
    }

    /// All planes.
    ///
    /// ```
    /// use photonlab_core::Image;
    /// let img = Image::from_u16(1, 2, 2, &[1, 2, 3, 4])?;
    /// assert_eq!(img.planes(), &[vec![1.0, 3.0], vec![2.0, 4.0]]);
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn planes(&self) -> &[Vec<f32>] {
        &self.planes
    }

    /// Consumes the image and returns its planes.
    ///
    /// ```
    /// use photonlab_core::Image;
    /// let img = Image::grey(3, 1, vec![1.0, 2.0, 3.0])?;
    /// assert_eq!(img.into_planes(), vec![vec![1.0, 2.0, 3.0]]);
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn into_planes(self) -> Vec<Vec<f32>> {
        self.planes
    }

    /// The sample of plane `c` at column `x`, row `y`.
    ///
    /// ```
    /// use photonlab_core::Image;
    /// let img = Image::grey(3, 2, vec![0.0, 1.0, 2.0, 10.0, 11.0, 12.0])?;
    /// assert_eq!(img.get(0, 2, 1), 12.0); // column 2 of row 1
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn get(&self, c: usize, x: usize, y: usize) -> f32 {
        self.planes[c][y * self.width + x]
    }

    /// A new image with `f` applied to every plane (same size).
    ///
    /// ```
    /// use photonlab_core::Image;
    /// let img = Image::grey(2, 1, vec![1.0, 2.0])?;
    /// let doubled = img.map_planes(|p| p.iter().map(|v| 2.0 * v).collect())?;
    /// assert_eq!(doubled.plane(0), &[2.0, 4.0]);
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn map_planes(&self, mut f: impl FnMut(&[f32]) -> Vec<f32>) -> Result<Self> {
        let planes = self.planes.iter().map(|p| f(p)).collect();
        Image::new(self.width, self.height, planes)
    }

    /// The mean of plane `c`.
    ///
    /// ```
    /// use photonlab_core::Image;
    /// assert_eq!(Image::grey(4, 1, vec![1.0, 2.0, 3.0, 6.0])?.mean(0), 3.0);
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn mean(&self, c: usize) -> f64 {
        // Eight running sums in a fixed association (so the value does not depend on the
        // machine): one sequential f64 sum waits on the add latency for every sample, ~2 ms
        // of a 1280x1024 video frame, which the reader and the writer of `nuc video` both
        // paid per frame. Sums of integer samples are exact in f64 either way.
        let p = &self.planes[c];
        let chunks = p.chunks_exact(8);
        let rest = chunks.remainder();
        let mut acc = [0.0f64; 8];
        for ch in chunks {
            for (a, &v) in acc.iter_mut().zip(ch) {
                *a += f64::from(v);
            }
        }
        let total =
            ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7]));
        rest.iter().fold(total, |t, &v| t + f64::from(v)) / self.len() as f64
    }

    /// The (min, max) of all samples.
    ///
    /// ```
    /// use photonlab_core::Image;
    /// let img = Image::new(2, 1, vec![vec![1.0, 7.0], vec![-2.0, 3.0]])?;
    /// assert_eq!(img.min_max(), (-2.0, 7.0)); // over all planes
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn min_max(&self) -> (f32, f32) {
        self.planes
            .iter()
            .flatten()
            .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), &v| {
                (lo.min(v), hi.max(v))
            })
    }

    /// Fails with a clear reason if a sample is NaN or infinite.
    ///
    /// ```
    /// use photonlab_core::Image;
    /// assert!(Image::grey(2, 1, vec![1.0, 2.0])?.check_finite().is_ok());
    /// assert!(Image::grey(2, 1, vec![1.0, f32::NAN])?.check_finite().is_err());
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn check_finite(&self) -> Result<()> {
        for (c, p) in self.planes.iter().enumerate() {
            // A branch-free scan first (the largest magnitude's bits, which vectorises); only
            // a plane holding a NaN or an infinity is searched for its first one.
            let widest = p.iter().fold(0u32, |m, v| m.max(v.to_bits() & 0x7fff_ffff));
            if widest < 0x7f80_0000 {
                continue;
            }
            if let Some(i) = p.iter().position(|v| !v.is_finite()) {
                return Err(CoreError::param(
                    "image",
                    format!(
                        "sample at x={}, y={} of plane {c} is {} (NaN/Inf are not valid intensities)",
                        i % self.width,
                        i / self.width,
                        p[i]
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Interleaved 8-bit samples, rounded and clamped to 0..=255.
    ///
    /// ```
    /// use photonlab_core::Image;
    /// assert_eq!(Image::grey(3, 1, vec![-4.0, 127.6, 300.0])?.to_u8_interleaved(), vec![0, 128, 255]);
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn to_u8_interleaved(&self) -> Vec<u8> {
        self.interleave(round_to_u8)
    }

    /// Interleaved 16-bit samples, rounded and clamped to 0..=65535.
    ///
    /// ```
    /// use photonlab_core::Image;
    /// assert_eq!(Image::grey(3, 1, vec![-1.0, 1000.4, 7e4])?.to_u16_interleaved(), vec![0, 1000, 65535]);
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn to_u16_interleaved(&self) -> Vec<u16> {
        self.interleave(round_to_u16)
    }

    fn interleave<T: Send>(&self, conv: impl Fn(f32) -> T + Sync) -> Vec<T> {
        use rayon::prelude::*;
        let n = self.len();
        let ch = self.channels();
        if ch == 1 {
            // A sample-wise map, so splitting it over threads gives the same bytes. Worth it
            // from a quarter megapixel: right after a computation the samples are out of this
            // core's cache, and the rounding of a 640x512 MIRE output inside the Python call
            // took 0.31 ms on one thread, 0.19 ms on two.
            let p = &self.planes[0];
            if n >= 1 << 18 {
                return p
                    .par_iter()
                    .with_min_len(1 << 15)
                    .map(|&v| conv(v))
                    .collect();
            }
            return p.iter().map(|&v| conv(v)).collect();
        }
        let mut out = Vec::with_capacity(n * ch);
        for i in 0..n {
            for p in &self.planes {
                out.push(conv(p[i]));
            }
        }
        out
    }

    /// An image from planes the caller has built with the right size (crate-internal: the
    /// public constructors check it).
    pub(crate) fn from_planes_unchecked(
        width: usize,
        height: usize,
        planes: Vec<Vec<f32>>,
    ) -> Image {
        debug_assert!(planes.iter().all(|p| p.len() == width * height));
        Image {
            width,
            height,
            planes,
        }
    }

    /// The grey (luminance) version: the mean of the planes.
    ///
    /// ```
    /// use photonlab_core::Image;
    /// let rgb = Image::new(1, 1, vec![vec![3.0], vec![6.0], vec![9.0]])?;
    /// assert_eq!(rgb.to_grey().plane(0), &[6.0]);
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn to_grey(&self) -> Image {
        if self.channels() == 1 {
            return self.clone();
        }
        let k = 1.0 / self.channels() as f32;
        let data = (0..self.len())
            .map(|i| self.planes.iter().map(|p| p[i]).sum::<f32>() * k)
            .collect();
        Image {
            width: self.width,
            height: self.height,
            planes: vec![data],
        }
    }

    /// The sub-image `[x0, x0+w) x [y0, y0+h)`.
    ///
    /// ```
    /// use photonlab_core::Image;
    /// let img = Image::grey(3, 2, vec![0.0, 1.0, 2.0, 3.0, 4.0, 5.0])?;
    /// assert_eq!(img.crop(1, 0, 2, 2)?.plane(0), &[1.0, 2.0, 4.0, 5.0]);
    /// assert!(img.crop(2, 0, 2, 2).is_err()); // outside the image
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn crop(&self, x0: usize, y0: usize, w: usize, h: usize) -> Result<Image> {
        if w == 0 || h == 0 || x0 + w > self.width || y0 + h > self.height {
            return Err(CoreError::param(
                "crop",
                format!(
                    "window {w}x{h} at ({x0},{y0}) does not fit in a {}x{} image",
                    self.width, self.height
                ),
            ));
        }
        let planes = self
            .planes
            .iter()
            .map(|p| {
                (y0..y0 + h)
                    .flat_map(|y| {
                        p[y * self.width + x0..y * self.width + x0 + w]
                            .iter()
                            .copied()
                    })
                    .collect()
            })
            .collect();
        Image::new(w, h, planes)
    }

    /// The transposed image (rows become columns).
    ///
    /// ```
    /// use photonlab_core::Image;
    /// let img = Image::grey(3, 1, vec![1.0, 2.0, 3.0])?;
    /// let t = img.transpose();
    /// assert_eq!((t.width(), t.height(), t.plane(0)), (1, 3, &[1.0, 2.0, 3.0][..]));
    /// assert_eq!(t.transpose().plane(0), img.plane(0));
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn transpose(&self) -> Image {
        let (w, h) = (self.width, self.height);
        let planes = self
            .planes
            .iter()
            .map(|p| {
                let mut t = vec![0.0; w * h];
                for y in 0..h {
                    for x in 0..w {
                        t[x * h + y] = p[y * w + x];
                    }
                }
                t
            })
            .collect();
        Image {
            width: h,
            height: w,
            planes,
        }
    }
}

/// Checks that a `width` x `height` plane is non-empty and below [`MAX_PIXELS`].
///
/// ```
/// use photonlab_core::image::check_size;
/// assert!(check_size(640, 512).is_ok());
/// assert!(check_size(0, 512).is_err());
/// assert!(check_size(usize::MAX, 2).is_err()); // no overflow, no allocation
/// ```
pub fn check_size(width: usize, height: usize) -> Result<()> {
    if width == 0 || height == 0 {
        return Err(CoreError::param(
            "size",
            format!("{width}x{height}: an image needs at least one row and one column"),
        ));
    }
    match width.checked_mul(height) {
        Some(n) if n <= MAX_PIXELS => Ok(()),
        _ => Err(CoreError::Limits(format!(
            "{width}x{height} exceeds the {MAX_PIXELS}-pixel limit"
        ))),
    }
}

/// `v.round().clamp(0.0, hi)` as an integer (halves away from zero, NaN to 0) for an integer
/// bound `hi` ≤ 65535, written so that it vectorises: `f32::round` is a libm `roundf` call on
/// baseline x86-64, and the saturating `as` casts block vectorisation (a 640x512 frame took
/// 0.32 ms with them, 0.38 ms with the saturating `as i32` alone). Clamped first, c lies in
/// [0, hi], so its truncation is ⌊c⌋ and fits an i32: the unchecked conversion (one
/// `cvttps2dq` per four samples) is exact, and so is the fraction c − ⌊c⌋ (for ⌊c⌋ ≥ 1,
/// ⌊c⌋ ≤ c < 2⌊c⌋, Sterbenz); ≥ 0.5 rounds halves up, as `round` does for c ≥ 0. 0.10 ms
/// for a 640x512 frame on one thread, against 0.15 ms for the earlier all-float bit trick
/// (`nuc_timing conv`). Clamping first changes nothing for integer bounds.
#[inline]
fn round_clamped(v: f32, hi: f32) -> u32 {
    debug_assert!((0.0..=65535.0).contains(&hi));
    // `v >= 0.0` is false for NaN, which thus maps to 0 like `NaN as u16`.
    let c = if v >= 0.0 { v.min(hi) } else { 0.0 };
    // SAFETY: `to_int_unchecked` needs a finite value whose truncation fits the target type;
    // c is finite and 0 ≤ c ≤ hi ≤ 65535 (NaN became 0, +∞ became hi above).
    #[allow(unsafe_code)]
    let t = unsafe { c.to_int_unchecked::<i32>() };
    (t + i32::from(c - t as f32 >= 0.5)) as u32
}

/// `v.round().clamp(0.0, 65535.0) as u16` (see [`round_clamped`]); video output writes every
/// frame through this.
#[inline]
fn round_to_u16(v: f32) -> u16 {
    round_clamped(v, 65535.0) as u16
}

/// `v.round().clamp(0.0, 255.0) as u8` (see [`round_clamped`]).
#[inline]
fn round_to_u8(v: f32) -> u8 {
    round_clamped(v, 255.0) as u8
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_eight_lane_mean_is_the_sequential_mean() {
        // Integer samples (every 16-bit frame): exact, whatever the association.
        for n in [1usize, 7, 8, 9, 1023, 1280 * 3 + 5] {
            let v: Vec<f32> = (0..n).map(|i| ((i * 7919) % 65536) as f32).collect();
            let exact = v.iter().map(|&x| f64::from(x)).sum::<f64>() / n as f64;
            assert_eq!(Image::grey(n, 1, v).unwrap().mean(0), exact, "n = {n}");
        }
        // Fractional samples: the same value to rounding, on every plane.
        let v: Vec<f32> = (0..10_001)
            .map(|i| (i as f32 * 0.731).sin() * 1e3)
            .collect();
        let seq = v.iter().map(|&x| f64::from(x)).sum::<f64>() / v.len() as f64;
        let img = Image::new(10_001, 1, vec![vec![0.5; 10_001], v]).unwrap();
        assert!((img.mean(1) - seq).abs() <= 1e-12 * seq.abs().max(1.0));
        assert_eq!(img.mean(0), 0.5);
    }

    #[test]
    fn the_threaded_conversion_of_large_planes_is_the_sample_wise_one() {
        let (w, h) = (640, 512); // above the threading threshold
        let v: Vec<f32> = (0..w * h)
            .map(|i| ((i as f32) * 0.37).sin() * 40000.0 + 20000.5)
            .collect();
        let img = Image::grey(w, h, v.clone()).unwrap();
        let serial: Vec<u16> = v.iter().map(|&x| round_to_u16(x)).collect();
        assert_eq!(img.to_u16_interleaved(), serial);
        let serial8: Vec<u8> = v
            .iter()
            .map(|&x| x.round().clamp(0.0, 255.0) as u8)
            .collect();
        assert_eq!(img.to_u8_interleaved(), serial8);
    }

    #[test]
    fn round_to_u16_is_round_then_clamp() {
        let probes = [
            -1e9,
            -70000.5,
            -1.5,
            -0.7,
            -0.5,
            -0.49999997,
            -0.0,
            0.0,
            0.49999997,
            0.5,
            0.50000006,
            1.5,
            2.5,
            17899.5,
            17899.499,
            65534.5,
            65535.0,
            65535.4,
            65535.5,
            70000.0,
            1e30,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
            f32::MIN_POSITIVE,
        ];
        let steps = (0..200_000).map(|i| i as f32 * 0.337 - 50.0);
        for v in probes.into_iter().chain(steps) {
            assert_eq!(round_to_u16(v), v.round().clamp(0.0, 65535.0) as u16, "{v}");
            assert_eq!(round_to_u8(v), v.round().clamp(0.0, 255.0) as u8, "{v}");
        }
    }

    #[test]
    fn the_roundings_agree_with_round_then_clamp_over_all_floats() {
        // Every 61st bit pattern of f32 (~70 million values: every sign, exponent, NaN and
        // infinity), and every float of [0, 70000] within 2^-7 spacing: the whole
        // exhaustive run (all 2^32 patterns) also passed when this was written.
        let sampled = (0..=u32::MAX).step_by(61).map(f32::from_bits);
        let dense = (0..70_000 * 128).map(|k| k as f32 / 128.0);
        for v in sampled.chain(dense) {
            assert_eq!(
                round_to_u16(v),
                v.round().clamp(0.0, 65535.0) as u16,
                "{v:e}"
            );
            assert_eq!(round_to_u8(v), v.round().clamp(0.0, 255.0) as u8, "{v:e}");
        }
    }

    #[test]
    fn rejects_mismatched_planes() {
        assert!(Image::new(2, 2, vec![vec![0.0; 3]]).is_err());
        assert!(Image::new(0, 2, vec![vec![]]).is_err());
        assert!(Image::new(2, 2, vec![]).is_err());
    }

    #[test]
    fn interleaved_round_trip() {
        let data: Vec<u8> = (0..24).collect();
        let im = Image::from_u8(4, 2, 3, &data).unwrap();
        assert_eq!(im.channels(), 3);
        assert_eq!(im.get(1, 1, 0), 4.0);
        assert_eq!(im.to_u8_interleaved(), data);
        let d16: Vec<u16> = (0..8).map(|v| v * 8000).collect();
        let im = Image::from_u16(4, 2, 1, &d16).unwrap();
        assert_eq!(im.to_u16_interleaved(), d16);
    }

    #[test]
    fn transpose_and_crop() {
        let im = Image::grey(3, 2, vec![0., 1., 2., 3., 4., 5.]).unwrap();
        let t = im.transpose();
        assert_eq!((t.width(), t.height()), (2, 3));
        assert_eq!(t.plane(0), &[0., 3., 1., 4., 2., 5.]);
        assert_eq!(t.transpose(), im);
        assert_eq!(im.crop(1, 1, 2, 1).unwrap().plane(0), &[4., 5.]);
        assert!(im.crop(2, 0, 2, 1).is_err());
    }

    #[test]
    fn non_finite_is_refused() {
        let im = Image::grey(2, 1, vec![0.0, f32::NAN]).unwrap();
        assert!(im.check_finite().is_err());
        // Every kind of non-finite sample, anywhere in any plane, is found and located; the
        // largest finite values (and negative zero, subnormals) pass.
        let fine = [f32::MAX, f32::MIN, -0.0, f32::MIN_POSITIVE / 4.0, 65535.0];
        for bad in [f32::NAN, -f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
            for at in [0, 17, 99] {
                let mut p: Vec<f32> = (0..100).map(|i| fine[i % fine.len()]).collect();
                let ok = Image::new(10, 10, vec![p.clone(), p.clone()]).unwrap();
                assert!(ok.check_finite().is_ok());
                p[at] = bad;
                let im = Image::new(10, 10, vec![vec![1.0; 100], p]).unwrap();
                let msg = im.check_finite().unwrap_err().to_string();
                assert!(
                    msg.contains(&format!("x={}, y={} of plane 1", at % 10, at / 10)),
                    "{msg}"
                );
            }
        }
    }

    #[test]
    fn interleaved_samples_become_planes() {
        let img = Image::from_u16(2, 2, 2, &[1, 10, 2, 20, 3, 30, 4, 40]).unwrap();
        assert_eq!(
            img.planes(),
            &[vec![1.0, 2.0, 3.0, 4.0], vec![10.0, 20.0, 30.0, 40.0]]
        );
        let grey = Image::from_u8(3, 1, 1, &[0, 128, 255]).unwrap();
        assert_eq!(grey.planes(), &[vec![0.0, 128.0, 255.0]]);
        assert!(Image::from_u16(2, 2, 1, &[1, 2, 3]).is_err());
    }
}
