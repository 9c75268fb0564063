//! Headerless raw frames: `WIDTHxHEIGHT:u8|u16le|u16be|f32le`, samples row by row.
//!
//! Raw dumps carry no header, so the caller states the geometry and sample type; the reader
//! then insists that the file holds exactly `width * height` samples (a truncated or padded
//! dump is refused with both sizes in the message) and that float samples are finite.

use super::{DecodeLimits, Loaded};
use photonlab_core::error::{CoreError, Result};
use photonlab_core::image::{check_size, Image, SampleFormat};
use std::path::Path;

/// The sample type of a raw frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RawSample {
    /// Unsigned 8-bit.
    U8,
    /// Unsigned 16-bit, little-endian.
    U16Le,
    /// Unsigned 16-bit, big-endian.
    U16Be,
    /// IEEE 32-bit float, little-endian.
    F32Le,
}

impl RawSample {
    /// Bytes per sample.
    ///
    /// ```
    /// use photonlab_io::RawSample;
    /// assert_eq!((RawSample::U8.bytes(), RawSample::U16Be.bytes(), RawSample::F32Le.bytes()), (1, 2, 4));
    /// ```
    pub fn bytes(self) -> usize {
        match self {
            RawSample::U8 => 1,
            RawSample::U16Le | RawSample::U16Be => 2,
            RawSample::F32Le => 4,
        }
    }

    /// The [`SampleFormat`] the decoded image keeps.
    ///
    /// ```
    /// use photonlab_core::SampleFormat;
    /// use photonlab_io::RawSample;
    /// assert_eq!(RawSample::U16Le.format(), SampleFormat::U16);
    /// ```
    pub fn format(self) -> SampleFormat {
        match self {
            RawSample::U8 => SampleFormat::U8,
            RawSample::U16Le | RawSample::U16Be => SampleFormat::U16,
            RawSample::F32Le => SampleFormat::F32,
        }
    }

    /// The natural raw sample type for a [`SampleFormat`] (little-endian).
    ///
    /// ```
    /// use photonlab_core::SampleFormat;
    /// use photonlab_io::RawSample;
    /// assert_eq!(RawSample::for_format(SampleFormat::F32), RawSample::F32Le);
    /// ```
    pub fn for_format(format: SampleFormat) -> Self {
        match format {
            SampleFormat::U8 => RawSample::U8,
            SampleFormat::U16 => RawSample::U16Le,
            SampleFormat::F32 => RawSample::F32Le,
        }
    }

    /// The name used on the command line.
    ///
    /// ```
    /// use photonlab_io::RawSample;
    /// assert_eq!(RawSample::U16Be.name(), "u16be");
    /// ```
    pub fn name(self) -> &'static str {
        match self {
            RawSample::U8 => "u8",
            RawSample::U16Le => "u16le",
            RawSample::U16Be => "u16be",
            RawSample::F32Le => "f32le",
        }
    }
}

/// The geometry and sample type of a headerless raw frame (one grey plane).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RawSpec {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// Sample type.
    pub sample: RawSample,
}

impl RawSpec {
    /// The exact file size this spec describes, or `None` on overflow.
    ///
    /// ```
    /// use photonlab_io::RawSpec;
    /// let spec: RawSpec = "640x512:u16le".parse()?;
    /// assert_eq!(spec.byte_len(), Some(640 * 512 * 2));
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn byte_len(&self) -> Option<usize> {
        self.width
            .checked_mul(self.height)?
            .checked_mul(self.sample.bytes())
    }
}

impl std::fmt::Display for RawSpec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}x{}:{}", self.width, self.height, self.sample.name())
    }
}

impl std::str::FromStr for RawSpec {
    type Err = CoreError;

    /// Parses `WIDTHxHEIGHT:TYPE`, e.g. `640x512:u16le`.
    fn from_str(s: &str) -> Result<Self> {
        let bad = |why: &str| {
            CoreError::param(
                "raw",
                format!(
                    "{s:?}: {why}; expected WIDTHxHEIGHT:u8|u16le|u16be|f32le, e.g. 640x512:u16le"
                ),
            )
        };
        let (dims, ty) = s.split_once(':').ok_or_else(|| bad("missing ':TYPE'"))?;
        let (w, h) = dims
            .split_once(['x', 'X'])
            .ok_or_else(|| bad("missing 'x' between width and height"))?;
        let width: usize = w
            .trim()
            .parse()
            .map_err(|_| bad("width is not a positive integer"))?;
        let height: usize = h
            .trim()
            .parse()
            .map_err(|_| bad("height is not a positive integer"))?;
        let sample = match ty.trim().to_ascii_lowercase().as_str() {
            "u8" => RawSample::U8,
            "u16le" | "u16" => RawSample::U16Le,
            "u16be" => RawSample::U16Be,
            "f32le" | "f32" => RawSample::F32Le,
            _ => return Err(bad("unknown sample type")),
        };
        if width == 0 || height == 0 {
            return Err(bad("width and height must be positive"));
        }
        Ok(RawSpec {
            width,
            height,
            sample,
        })
    }
}

/// Decodes a raw frame held in memory; `path` only names errors.
///
/// ```
/// use photonlab_io::{decode_raw, DecodeLimits, RawSpec};
/// let spec: RawSpec = "2x1:u16be".parse()?;
/// let l = decode_raw("f.raw".as_ref(), &[0x01, 0x02, 0xff, 0xff], spec, DecodeLimits::default())?;
/// assert_eq!(l.image.plane(0), &[258.0, 65535.0]);
/// // A file whose size does not match the spec is refused.
/// assert!(decode_raw("f.raw".as_ref(), &[0x01], spec, DecodeLimits::default()).is_err());
/// # Ok::<(), photonlab_core::CoreError>(())
/// ```
pub fn decode_raw(
    path: &Path,
    bytes: &[u8],
    spec: RawSpec,
    limits: DecodeLimits,
) -> Result<Loaded> {
    let too_big = || {
        CoreError::Limits(format!(
            "{}: a {spec} frame exceeds the decoding limits ({} pixels per side, {} bytes)",
            path.display(),
            limits.max_dimension,
            limits.max_bytes
        ))
    };
    if spec.width > limits.max_dimension as usize || spec.height > limits.max_dimension as usize {
        return Err(too_big());
    }
    let expected = spec.byte_len().ok_or_else(too_big)?;
    // The decoded planes are f32: four bytes per pixel, whatever the raw sample size.
    if (spec.width * spec.height) as u64 * 4 > limits.max_bytes {
        return Err(too_big());
    }
    check_size(spec.width, spec.height)?;
    if bytes.len() != expected {
        let what = if bytes.len() < expected {
            "truncated"
        } else {
            "too long"
        };
        return Err(CoreError::decoding(
            path,
            format!(
                "wrong size for a {spec} raw frame ({what}): expected {expected} bytes, the file has {}",
                bytes.len()
            ),
        ));
    }
    let data: Vec<f32> = match spec.sample {
        RawSample::U8 => bytes.iter().map(|&b| f32::from(b)).collect(),
        RawSample::U16Le => bytes
            .chunks_exact(2)
            .map(|c| f32::from(u16::from_le_bytes([c[0], c[1]])))
            .collect(),
        RawSample::U16Be => bytes
            .chunks_exact(2)
            .map(|c| f32::from(u16::from_be_bytes([c[0], c[1]])))
            .collect(),
        RawSample::F32Le => bytes
            .chunks_exact(4)
            .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect(),
    };
    if let Some(i) = data.iter().position(|v| !v.is_finite()) {
        return Err(CoreError::decoding(
            path,
            format!(
                "sample at x={}, y={} is {} (NaN/Inf are not valid intensities)",
                i % spec.width,
                i / spec.width,
                data[i]
            ),
        ));
    }
    Ok(Loaded {
        image: Image::grey(spec.width, spec.height, data)?,
        format: spec.sample.format(),
    })
}

/// Reads a raw frame from disk under the default limits (the file size is checked against the
/// spec before the file is read; a missing path, a directory or a device is refused as in
/// [`super::check_input_file`]).
///
/// ```
/// use photonlab_io::{raw::encode_raw, read_raw, RawSample, RawSpec};
/// use photonlab_core::Image;
/// let dir = tempfile::tempdir().unwrap();
/// let p = dir.path().join("frame.raw");
/// let img = Image::grey(2, 2, vec![1.0, 2.0, 3.0, 4.0])?;
/// std::fs::write(&p, encode_raw(&img, RawSample::U8)?).unwrap();
/// assert_eq!(read_raw(&p, "2x2:u8".parse::<RawSpec>()?)?.image.plane(0), img.plane(0));
/// # Ok::<(), photonlab_core::CoreError>(())
/// ```
pub fn read_raw(path: &Path, spec: RawSpec) -> Result<Loaded> {
    let limits = DecodeLimits::default();
    let meta = super::check_input_file(path)?;
    if let Some(expected) = spec.byte_len() {
        if meta.len() != expected as u64 {
            return Err(CoreError::decoding(
                path,
                format!(
                    "wrong size for a {spec} raw frame: expected {expected} bytes, the file has {}",
                    meta.len()
                ),
            ));
        }
    }
    let bytes = super::read_input_file(path, limits.max_bytes)?;
    decode_raw(path, &bytes, spec, limits)
}

/// Encodes the first plane of `image` as a raw frame of `sample` type (integers are rounded
/// and clamped, as the other writers do).
///
/// ```
/// use photonlab_io::{raw::encode_raw, RawSample};
/// use photonlab_core::Image;
/// let img = Image::grey(2, 1, vec![258.0, 1.0])?;
/// assert_eq!(encode_raw(&img, RawSample::U16Le)?, vec![0x02, 0x01, 0x01, 0x00]);
/// # Ok::<(), photonlab_core::CoreError>(())
/// ```
pub fn encode_raw(image: &Image, sample: RawSample) -> Result<Vec<u8>> {
    if image.channels() != 1 {
        return Err(CoreError::Unsupported(format!(
            "raw frames hold one grey plane, this image has {}",
            image.channels()
        )));
    }
    let p = image.plane(0);
    let mut out = Vec::with_capacity(p.len() * sample.bytes());
    for &v in p {
        match sample {
            RawSample::U8 => out.push(v.round().clamp(0.0, 255.0) as u8),
            RawSample::U16Le => out.extend((v.round().clamp(0.0, 65535.0) as u16).to_le_bytes()),
            RawSample::U16Be => out.extend((v.round().clamp(0.0, 65535.0) as u16).to_be_bytes()),
            RawSample::F32Le => out.extend(v.to_le_bytes()),
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn parses_specs() {
        let s: RawSpec = "640x512:u16le".parse().unwrap();
        assert_eq!((s.width, s.height, s.sample), (640, 512, RawSample::U16Le));
        assert_eq!(s.to_string(), "640x512:u16le");
        assert_eq!(
            "3X2:F32LE".parse::<RawSpec>().unwrap().sample,
            RawSample::F32Le
        );
        for bad in [
            "640x512",
            "640:u16le",
            "0x5:u8",
            "ax5:u8",
            "4x4:u32",
            "-1x4:u8",
        ] {
            assert!(bad.parse::<RawSpec>().is_err(), "{bad}");
        }
    }

    #[test]
    fn round_trips_and_byte_orders() {
        let im = Image::grey(3, 2, vec![0.0, 1.0, 258.0, 65535.0, 7.0, 300.0]).unwrap();
        for sample in [RawSample::U16Le, RawSample::U16Be, RawSample::F32Le] {
            let spec = RawSpec {
                width: 3,
                height: 2,
                sample,
            };
            let bytes = encode_raw(&im, sample).unwrap();
            let back =
                decode_raw(Path::new("x.raw"), &bytes, spec, DecodeLimits::default()).unwrap();
            assert_eq!(back.image, im);
            assert_eq!(back.format, sample.format());
        }
        let be = encode_raw(&im, RawSample::U16Be).unwrap();
        assert_eq!(&be[4..6], &[1, 2]); // 258 = 0x0102, big-endian
    }

    #[test]
    fn refuses_wrong_sizes_and_non_finite() {
        let spec: RawSpec = "4x4:u16le".parse().unwrap();
        let l = DecodeLimits::default();
        let e = decode_raw(Path::new("x.raw"), &[0; 31], spec, l).unwrap_err();
        assert!(
            e.to_string().contains("truncated") && e.to_string().contains("32"),
            "{e}"
        );
        assert!(decode_raw(Path::new("x.raw"), &[0; 33], spec, l).is_err());
        let mut f = vec![0u8; 16];
        f[4..8].copy_from_slice(&f32::NAN.to_le_bytes());
        let spec: RawSpec = "2x2:f32le".parse().unwrap();
        let e = decode_raw(Path::new("x.raw"), &f, spec, l).unwrap_err();
        assert!(e.to_string().contains("NaN"), "{e}");
        // A forged geometry is refused before anything is allocated.
        let huge: RawSpec = "100000x100000:u16le".parse().unwrap();
        assert!(matches!(
            decode_raw(Path::new("x.raw"), &[], huge, l),
            Err(CoreError::Limits(_))
        ));
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(300))]
        // Fuzz target: no panic and no unbounded allocation, whatever the bytes and the spec.
        #[test]
        fn raw_reader_never_panics(bytes in proptest::collection::vec(any::<u8>(), 0..600),
                                   w in 0usize..1 << 20, h in 0usize..1 << 20, t in 0usize..4) {
            let sample = [RawSample::U8, RawSample::U16Le, RawSample::U16Be, RawSample::F32Le][t];
            let spec = RawSpec { width: w, height: h, sample };
            let _ = decode_raw(Path::new("f.raw"), &bytes, spec, DecodeLimits::default());
            let _ = format!("{w}x{h}:{}", sample.name()).parse::<RawSpec>();
        }
    }
}
