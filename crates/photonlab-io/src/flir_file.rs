//! FLIR thermal files as a whole: counts, metadata and visible photo of an `.fff` frame or a
//! radiometric JPEG ([`read_flir`]); which files are FLIR frames or sequences
//! ([`FlirKind`]). A sequence's frames are read through [`crate::flir::FlirSequence`].

use super::flir_meta::{
    decode_embedded_image_record, decode_raw_record, has_fff_magic, parse_camera_info,
    parse_fff_directory, raw_subtype, CameraInfo, FffRecord, RawEncoding, RECORD_CAMERA_INFO,
    RECORD_EMBEDDED_IMAGE, RECORD_RAW,
};
use super::{rjpeg, DecodeLimits, Loaded};
use crate::radiometry::{counts_to_temperature, Calibration, TemperatureOptions, Temperatures};
use photonlab_core::error::{CoreError, Result};
use photonlab_core::image::{Image, SampleFormat};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// The container a FLIR frame came in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FlirContainer {
    /// A bare FFF file (`.fff`).
    Fff,
    /// A radiometric JPEG: the FFF carried in APP1 `FLIR` segments.
    RadiometricJpeg,
    /// One frame of a `.seq` or `.csq` sequence.
    SeqFrame,
}

/// Everything known about a FLIR frame besides its pixels.
#[derive(Clone, Debug, Serialize)]
pub struct FlirMetadata {
    /// The container the frame came in.
    pub container: FlirContainer,
    /// Index of the frame in its `.seq` (0-based), `None` outside sequences.
    pub frame_index: Option<usize>,
    /// Creator string of the FFF header (e.g. `ResearchIR`, `FLIR`).
    pub creator: String,
    /// FFF format version.
    pub fff_version: u32,
    /// True when the FFF header and directory are big-endian.
    pub big_endian: bool,
    /// Width of the thermal image, in pixels.
    pub width: usize,
    /// Height of the thermal image, in pixels.
    pub height: usize,
    /// How the raw thermal record stored the counts.
    pub raw_encoding: RawEncoding,
    /// The camera-info record (calibration, camera, lens, date), if the file has one.
    pub camera: Option<CameraInfo>,
    /// The FFF record directory.
    pub records: Vec<FffRecord>,
}

impl FlirMetadata {
    /// The calibration, if the file carries one.
    ///
    /// ```
    /// let f = photonlab_io::flir::read_flir(std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/infrared/flir_t420.fff")))?;
    /// assert_eq!(f.metadata.calibration().unwrap().planck_o, -5588.0);
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn calibration(&self) -> Option<&Calibration> {
        self.camera.as_ref().and_then(|c| c.calibration.as_ref())
    }
}

/// A FLIR frame: raw counts, metadata and the embedded visible photo.
#[derive(Clone, Debug)]
pub struct FlirFile {
    /// The file it was read from.
    pub path: PathBuf,
    /// One plane of raw thermal counts (u16 values as `f32`).
    pub counts: Image,
    /// Metadata: container, calibration, camera, lens, date.
    pub metadata: FlirMetadata,
    /// The embedded visible photo (FFF record type 14), when it is a JPEG or PNG.
    pub visible: Option<Image>,
}

impl FlirFile {
    /// The calibration, or [`CoreError::NoCalibration`] naming the file.
    ///
    /// ```
    /// let f = photonlab_io::flir::read_flir(std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/infrared/flir_t420.fff")))?;
    /// assert!(f.calibration()?.planck_r1 > 0.0);
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn calibration(&self) -> Result<&Calibration> {
        match &self.metadata.camera {
            None => Err(CoreError::NoCalibration {
                path: self.path.clone(),
                reason: "the FFF has no camera-info record (type 32)".into(),
            }),
            Some(c) => c
                .calibration
                .as_ref()
                .ok_or_else(|| CoreError::NoCalibration {
                    path: self.path.clone(),
                    reason: "the camera-info record is too short to hold the Planck constants"
                        .into(),
                }),
        }
    }

    /// The object temperatures of this frame with its own calibration and the overrides of
    /// `opts` ([`counts_to_temperature`]).
    ///
    /// ```
    /// use photonlab_io::radiometry::TemperatureOptions;
    /// let f = photonlab_io::flir::read_flir(std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/infrared/flir_t420.fff")))?;
    /// let t = f.temperatures(&TemperatureOptions::default())?;
    /// let (lo, hi) = t.image.min_max();
    /// assert!((lo - 22.942).abs() < 1e-3 && (hi - 29.497).abs() < 1e-3);
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn temperatures(&self, opts: &TemperatureOptions) -> Result<Temperatures> {
        counts_to_temperature(&self.counts, self.calibration()?, opts)
            .map_err(|e| e.in_file(&self.path, self.metadata.frame_index))
    }
}

/// What to decode besides the counts.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(crate) enum Visible {
    Decode,
    Skip,
}

/// Decodes an FFF held in memory (a `.fff` file, the payload of an R-JPEG, a `.seq` frame).
pub(crate) fn decode_fff_bytes(
    path: &Path,
    bytes: &[u8],
    container: FlirContainer,
    visible: Visible,
    limits: DecodeLimits,
) -> Result<FlirFile> {
    let dir = parse_fff_directory(path, bytes)?;
    let camera = match dir.find(RECORD_CAMERA_INFO) {
        Some(r) => Some(parse_camera_info(path, dir.data(bytes, r))?),
        None => None,
    };
    let raw = dir.find(RECORD_RAW).ok_or_else(|| {
        CoreError::decoding(
            path,
            "the FLIR FFF has no raw thermal image record (type 1)",
        )
    })?;
    let hint = camera.as_ref().and_then(|c| c.raw_value_median);
    let data = dir.data(bytes, raw);
    if raw.subtype == raw_subtype(RawEncoding::JpegLs)
        && data.get(FFF_RAW_HEADER_LEN..FFF_RAW_HEADER_LEN + 2) != Some(&[0xFF, 0xD8][..])
    {
        // Read as raw samples, a JPEG-LS record would give noise of the right size.
        return Err(CoreError::decoding(
            path,
            "FLIR raw thermal record of subtype 4 (JPEG-LS) holds no JPEG-LS stream \
             (no FF D8 after its 32-byte header)",
        ));
    }
    let thermal = decode_raw_record(path, data, hint, limits)?;
    let visible = match (visible, dir.find(RECORD_EMBEDDED_IMAGE)) {
        (Visible::Decode, Some(r)) => {
            decode_embedded_image_record(path, dir.data(bytes, r), limits)?
        }
        _ => None,
    };
    Ok(FlirFile {
        path: path.to_path_buf(),
        metadata: FlirMetadata {
            container,
            frame_index: None,
            creator: dir.creator.clone(),
            fff_version: dir.version,
            big_endian: dir.big_endian,
            width: thermal.counts.width(),
            height: thermal.counts.height(),
            raw_encoding: thermal.encoding,
            camera,
            records: dir.records,
        },
        counts: thermal.counts,
        visible,
    })
}

/// Decodes a FLIR frame held in memory, by content: an FFF (`FFF\0`) or a radiometric JPEG
/// (`FF D8`). `path` only names errors.
///
/// ```
/// use photonlab_io::{flir::decode_flir, DecodeLimits};
/// let p = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/infrared/flir_t420.fff"));
/// let f = decode_flir(p, &std::fs::read(p)?, DecodeLimits::default())?;
/// assert_eq!((f.metadata.width, f.metadata.height), (320, 240));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn decode_flir(path: &Path, bytes: &[u8], limits: DecodeLimits) -> Result<FlirFile> {
    if let Some(e) = super::refused_format(path, bytes) {
        return Err(e);
    }
    if has_fff_magic(bytes) {
        decode_fff_bytes(path, bytes, FlirContainer::Fff, Visible::Decode, limits)
    } else if bytes.starts_with(&[0xFF, 0xD8]) {
        let fff = rjpeg::extract_fff(path, bytes)?;
        decode_fff_bytes(
            path,
            &fff,
            FlirContainer::RadiometricJpeg,
            Visible::Decode,
            limits,
        )
    } else {
        Err(CoreError::decoding(
            path,
            "neither a FLIR FFF file (FFF\\0) nor a JPEG (FF D8)",
        ))
    }
}

/// What a FLIR file holds, told by its extension: the one place that knows which files are
/// FLIR's.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FlirKind {
    /// One frame: `.fff`, a radiometric `.jpg`/`.jpeg` ([`read_flir`]).
    Frame,
    /// Frames back to back: `.seq`, or `.csq` with JPEG-LS frames
    /// ([`crate::flir::FlirSequence`]).
    Sequence,
}

/// The extensions of single FLIR frames.
pub const FLIR_FRAME_EXTENSIONS: [&str; 3] = ["fff", "jpg", "jpeg"];
/// The extensions of FLIR sequences.
pub const FLIR_SEQUENCE_EXTENSIONS: [&str; 2] = ["seq", "csq"];

impl FlirKind {
    /// The kind of `path` by its extension (any case); any other file is refused
    /// ([`CoreError::Unsupported`]), with the words of [`crate::refused_format`] for the
    /// radiometric formats photonlab recognises but does not read.
    ///
    /// ```
    /// use photonlab_io::flir::FlirKind;
    /// assert_eq!(FlirKind::of("a/run.CSQ".as_ref())?, FlirKind::Sequence);
    /// assert_eq!(FlirKind::of("t420.fff".as_ref())?, FlirKind::Frame);
    /// let e = FlirKind::of("camera.png".as_ref()).unwrap_err().to_string();
    /// assert!(e.contains("not a FLIR file") && e.contains(".csq"), "{e}");
    /// assert!(FlirKind::of("x.ats".as_ref()).unwrap_err().to_string().contains(".ats"));
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn of(path: &Path) -> Result<FlirKind> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .unwrap_or_default();
        if FLIR_FRAME_EXTENSIONS.contains(&ext.as_str()) {
            return Ok(FlirKind::Frame);
        }
        if FLIR_SEQUENCE_EXTENSIONS.contains(&ext.as_str()) {
            return Ok(FlirKind::Sequence);
        }
        if let Some(e) = super::refused_format(path, &[]) {
            return Err(e);
        }
        Err(CoreError::Unsupported(format!(
            "{}: not a FLIR file; use .fff, a radiometric .jpg, .seq or .csq",
            path.display()
        )))
    }
}

/// Reads a FLIR frame (`.fff`, or a radiometric `.jpg`) with its metadata and visible photo.
/// A `.seq`/`.csq` holds many frames: read it with [`crate::flir::FlirSequence`].
///
/// ```
/// let f = photonlab_io::flir::read_flir(std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/infrared/flir_t420.fff")))?;
/// let cam = f.metadata.camera.as_ref().unwrap();
/// assert_eq!(cam.camera_model.as_deref(), Some("FLIR T420 (with SC"));
/// assert_eq!(f.counts.min_max(), (17899.0, 19192.0));
/// # Ok::<(), photonlab_core::CoreError>(())
/// ```
pub fn read_flir(path: &Path) -> Result<FlirFile> {
    read_flir_with(path, DecodeLimits::default())
}

/// [`read_flir`] under `limits`.
///
/// ```
/// use photonlab_io::{flir::read_flir_with, DecodeLimits};
/// let p = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/infrared/flir_t420.fff"));
/// let tight = DecodeLimits { max_dimension: 100, max_bytes: 1 << 20 };
/// assert!(read_flir_with(p, tight).is_err());
/// ```
pub fn read_flir_with(path: &Path, limits: DecodeLimits) -> Result<FlirFile> {
    if FlirKind::of(path).ok() == Some(FlirKind::Sequence) {
        return Err(CoreError::Unsupported(format!(
            "{}: a FLIR sequence holds many frames; read it with FlirSequence",
            path.display()
        )));
    }
    // A missing path or a directory is the user's mistake, before anything is read.
    let meta = super::check_input_file(path)?;
    if meta.len() > limits.max_bytes {
        return Err(CoreError::Limits(format!(
            "{}: {} bytes exceed the decoding limit of {}",
            path.display(),
            meta.len(),
            limits.max_bytes
        )));
    }
    let bytes = std::fs::read(path).map_err(|e| CoreError::io(path, e))?;
    decode_flir(path, &bytes, limits)
}

/// `decode_image` for `.jpg`/`.jpeg`: the thermal counts (16-bit) of a radiometric JPEG, or the
/// 8-bit image of a plain JPEG.
pub(crate) fn decode_jpeg(path: &Path, bytes: &[u8], limits: DecodeLimits) -> Result<Loaded> {
    match rjpeg::classify(path, bytes)? {
        rjpeg::JpegContent::Fff(fff) => {
            let f = decode_fff_bytes(
                path,
                &fff,
                FlirContainer::RadiometricJpeg,
                Visible::Skip,
                limits,
            )?;
            Ok(Loaded {
                image: f.counts,
                format: SampleFormat::U16,
            })
        }
        rjpeg::JpegContent::Photo => {
            super::photo::decode_with_image_crate(path, bytes, image::ImageFormat::Jpeg, limits)
        }
    }
}

/// The counts of a `.fff` file for [`super::decode_image`]: the reader of every FLIR
/// container ([`decode_fff_bytes`]: uncompressed records in either byte order and PNG
/// records), without the visible photo, plus the refusal the first `.fff` reader
/// ([`super::flir::decode_fff`]) made of an uncompressed record longer than its samples (the
/// width or height would be wrong and the image read with its rows shifted).
pub(crate) fn decode_fff_counts(path: &Path, bytes: &[u8], limits: DecodeLimits) -> Result<Loaded> {
    let f = decode_fff_bytes(path, bytes, FlirContainer::Fff, Visible::Skip, limits)?;
    if matches!(
        f.metadata.raw_encoding,
        RawEncoding::U16Le | RawEncoding::U16Be
    ) {
        let dir = parse_fff_directory(path, bytes)?;
        if let Some(r) = dir.find(RECORD_RAW) {
            let len = dir.data(bytes, r).len();
            let (w, h) = (f.counts.width(), f.counts.height());
            let needed = FFF_RAW_HEADER_LEN + w * h * 2;
            if len != needed {
                return Err(CoreError::decoding(
                    path,
                    format!(
                        "raw record announces {w}x{h} ({FFF_RAW_HEADER_LEN} + {} bytes = {needed}) \
                         but is {len} bytes long",
                        w * h * 2
                    ),
                ));
            }
        }
    }
    Ok(Loaded {
        image: f.counts,
        format: SampleFormat::U16,
    })
}

/// The header of a raw thermal record, before its samples.
const FFF_RAW_HEADER_LEN: usize = 32;

#[cfg(test)]
mod tests {
    use super::super::flir_meta::{
        build_fff, encode_camera_info, encode_raw_record, raw_subtype, FffRecordData,
    };
    use super::*;
    use crate::radiometry::TemperatureUnit;

    fn t420_path() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/infrared/flir_t420.fff")
    }

    /// An FFF frame with a given calibration and counts.
    fn frame(cal: Option<Calibration>, counts: &Image, enc: RawEncoding, big: bool) -> Vec<u8> {
        let mut records = Vec::new();
        if let Some(cal) = cal {
            let info = CameraInfo::from_calibration(cal, counts.width(), counts.height());
            records.push(FffRecordData {
                record_type: RECORD_CAMERA_INFO,
                subtype: 1,
                version: 100,
                data: encode_camera_info(&info, big).unwrap(),
            });
        }
        records.push(FffRecordData {
            record_type: RECORD_RAW,
            subtype: raw_subtype(enc),
            version: 100,
            data: encode_raw_record(counts, enc).unwrap(),
        });
        build_fff("photonlab", big, &records).unwrap()
    }

    #[test]
    fn reads_the_t420_frame_with_its_metadata() {
        let f = read_flir(&t420_path()).unwrap();
        assert_eq!(f.metadata.container, FlirContainer::Fff);
        assert_eq!(f.metadata.raw_encoding, RawEncoding::U16Le);
        assert_eq!((f.counts.width(), f.counts.height()), (320, 240));
        assert_eq!(f.counts.min_max(), (17899.0, 19192.0));
        assert!(f.visible.is_none());
        // Same counts as the established .fff reader.
        let bytes = std::fs::read(t420_path()).unwrap();
        let old = super::super::decode_fff(&t420_path(), &bytes, DecodeLimits::default()).unwrap();
        assert_eq!(old.image, f.counts);
        let t = f.temperatures(&TemperatureOptions::default()).unwrap();
        // FORMATS.md: 22.94..29.50 °C, mean 23.576 °C (flirpy's reading, whose 273.14
        // conversion lowers it by 5e-4); with the file's values exactly: 23.576966 °C
        // (tests/flirpy_reference.rs).
        let (lo, hi) = t.image.min_max();
        assert!((lo - 22.94).abs() < 0.005 && (hi - 29.50).abs() < 0.005);
        assert!(
            (t.image.mean(0) - 23.576966).abs() < 1e-5,
            "{}",
            t.image.mean(0)
        );
    }

    #[test]
    fn decode_image_reads_fff_counts_like_both_readers() {
        let bytes = std::fs::read(t420_path()).unwrap();
        let old = super::super::decode_fff(&t420_path(), &bytes, DecodeLimits::default()).unwrap();
        let new =
            super::super::decode_image(&t420_path(), &bytes, DecodeLimits::default()).unwrap();
        assert_eq!((new.image, new.format), (old.image, old.format));
        // Records the first reader refused are read now: big-endian and PNG counts (as FLIR
        // cameras write them, byte-swapped; the plain order needs the camera's median hint).
        let counts = Image::from_u16(
            5,
            3,
            1,
            &(0..15).map(|i| 18000 + 7 * i).collect::<Vec<u16>>(),
        )
        .unwrap();
        for enc in [RawEncoding::U16Be, RawEncoding::PngSwapped] {
            let b = frame(Some(Calibration::example_t420()), &counts, enc, false);
            let l = super::super::decode_image(Path::new("x.fff"), &b, DecodeLimits::default())
                .unwrap();
            assert_eq!(l.image, counts, "{enc:?}");
            assert_eq!(l.format, SampleFormat::U16);
        }
    }

    #[test]
    fn a_file_without_calibration_says_so() {
        let counts = Image::from_u16(4, 3, 1, &[18000; 12]).unwrap();
        let b = frame(None, &counts, RawEncoding::U16Le, false);
        let f = decode_flir(Path::new("nocal.fff"), &b, DecodeLimits::default()).unwrap();
        let e = f.temperatures(&TemperatureOptions::default()).unwrap_err();
        assert!(matches!(e, CoreError::NoCalibration { .. }), "{e}");
        assert!(e.to_string().contains("nocal.fff"));
    }

    #[test]
    fn seq_frames_keep_their_own_calibration() {
        let counts = Image::from_u16(
            5,
            4,
            1,
            &(0..20).map(|i| 18000 + i * 10).collect::<Vec<u16>>(),
        )
        .unwrap();
        let base = Calibration::example_t420();
        let mut hot = base.clone();
        hot.emissivity = 0.7;
        hot.object_distance = 20.0;
        let frames = [
            frame(Some(base.clone()), &counts, RawEncoding::U16Le, false),
            frame(Some(hot.clone()), &counts, RawEncoding::U16Be, true),
            frame(Some(base.clone()), &counts, RawEncoding::PngSwapped, true),
        ];
        let seq = frames.concat();
        let read = |b: &[u8]| {
            crate::flir::FlirSequence::from_bytes("s.seq".as_ref(), b.to_vec(), Default::default())
                .unwrap()
                .frames(Default::default())
                .unwrap()
        };
        let got: Vec<FlirFile> = read(&seq).collect::<std::result::Result<_, _>>().unwrap();
        assert_eq!(got.len(), 3);
        let opts = TemperatureOptions {
            unit: TemperatureUnit::Kelvin,
            ..Default::default()
        };
        for (i, (f, cal)) in got.iter().zip([&base, &hot, &base]).enumerate() {
            assert_eq!(f.metadata.frame_index, Some(i));
            assert_eq!(f.counts, counts);
            let want = counts_to_temperature(&counts, cal, &opts).unwrap();
            let t = f.temperatures(&opts).unwrap();
            // The calibration went through f32 storage: equal to f32 rounding of the inputs.
            let d = t
                .image
                .plane(0)
                .iter()
                .zip(want.image.plane(0))
                .map(|(a, b)| (a - b).abs())
                .fold(0.0f32, f32::max);
            assert!(d < 1e-3, "frame {i}: {d}");
        }
        assert!(
            got[1].temperatures(&opts).unwrap().image.mean(0)
                != got[0].temperatures(&opts).unwrap().image.mean(0)
        );
        // A truncated sequence delivers the complete frames, then one error.
        let cut = &seq[..seq.len() - 7];
        let mut r = read(cut);
        assert!(r.next().unwrap().is_ok());
        assert!(r.next().unwrap().is_ok());
        let e = r.next().unwrap().unwrap_err();
        assert!(e.to_string().contains("truncated"), "{e}");
        assert!(r.next().is_none());
    }

    #[test]
    fn seq_reader_ignores_the_magic_inside_pixels() {
        // Counts spelling "FFF\0" (0x4646, 0x0046 little-endian) inside the raw data.
        let counts = Image::from_u16(4, 1, 1, &[0x4646, 0x0046, 0x4646, 0x0046]).unwrap();
        let one = frame(
            Some(Calibration::example_t420()),
            &counts,
            RawEncoding::U16Le,
            false,
        );
        let seq = [one.clone(), one].concat();
        let got: Vec<FlirFile> =
            crate::flir::FlirSequence::from_bytes("m.seq".as_ref(), seq, Default::default())
                .unwrap()
                .frames(Default::default())
                .unwrap()
                .collect::<std::result::Result<_, _>>()
                .unwrap();
        assert_eq!(got.len(), 2);
        assert_eq!(got[1].counts, counts);
    }

    #[test]
    fn a_sequence_file_is_read_frame_by_frame() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("two.seq");
        let one = std::fs::read(t420_path()).unwrap();
        std::fs::write(&p, [one.clone(), one].concat()).unwrap();
        let frames: Vec<FlirFile> = crate::flir::FlirSequence::open(&p)
            .unwrap()
            .frames(Default::default())
            .unwrap()
            .collect::<std::result::Result<_, _>>()
            .unwrap();
        assert_eq!(frames.len(), 2);
        assert_eq!(frames[1].metadata.container, FlirContainer::SeqFrame);
        assert_eq!(frames[1].counts.min_max(), (17899.0, 19192.0));
    }

    #[test]
    fn metadata_serialises_with_snake_case_names() {
        let f = read_flir(&t420_path()).unwrap();
        let v = serde_json::to_value(&f.metadata).unwrap();
        assert_eq!(v["container"], "fff");
        assert_eq!(v["raw_encoding"], "u16_le");
        assert_eq!(v["camera"]["camera_model"], "FLIR T420 (with SC");
        assert_eq!(v["camera"]["calibration"]["planck_o"], -5588.0);
        assert_eq!(
            v["camera"]["date_time_original"]["iso8601"],
            "2024-08-23T14:29:24.092+00:00"
        );
        let t = f.temperatures(&TemperatureOptions::default()).unwrap();
        let p = serde_json::to_value(&t.parameters).unwrap();
        assert_eq!(p["atmospheric_transmission"], 1.0);
        assert_eq!(
            serde_json::to_value(TemperatureUnit::Fahrenheit).unwrap(),
            "F"
        );
    }

    #[test]
    fn read_flir_sends_sequences_to_the_sequence_reader() {
        for p in ["x.seq", "x.csq"] {
            assert!(matches!(
                read_flir(Path::new(p)),
                Err(CoreError::Unsupported(_))
            ));
        }
        assert!(decode_flir(Path::new("x"), b"GIF89a", DecodeLimits::default()).is_err());
    }
}
