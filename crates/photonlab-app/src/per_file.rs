//! The per-file work of a batch of corrections: read one input keeping its
//! sample format, correct it, write the result by the output rules ([`crate::output`]); or, for temperatures, read a FLIR
//! frame's counts and calibration, correct the counts and write float32 temperatures
//! ([`crate::thermal::correct_then_temperature`]: the correction works on counts, never on
//! temperatures).
//!
//! The folder itself (which files, where their outputs go, the parallel runner) is
//! [`crate::folder`]; a front end (the Python package) passes [`correct_file`] or
//! [`temperature_file`] to [`crate::folder::run_batch`] as the per-file closure.

use crate::folder::read_frame;
use crate::output::{Kind, OutFile, Outputs};
use crate::thermal::{correct_then_temperature, TemperatureReport};
use photonlab_core::{Image, SampleFormat};
use photonlab_io::flir::{read_flir, FlirFile, FlirKind, FlirSequence};
use photonlab_io::radiometry::TemperatureOptions;
use photonlab_io::stream::{FrameSink, StreamError};
use photonlab_io::FrameRange;
use photonlab_nuc::{NucError, Result};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// What a batch of corrections reads and writes.
#[derive(Clone, Debug, PartialEq)]
pub enum FileMode {
    /// Images in, the corrected images out in the input's sample format (float32 when
    /// `float`).
    Image {
        /// Write 32-bit float samples instead of the input's depth.
        float: bool,
    },
    /// FLIR frames in (`.fff`, radiometric `.jpg`): the counts are corrected, then written as
    /// float32 temperatures with the frame's calibration and these overrides.
    Temperature(TemperatureOptions),
}

impl FileMode {
    /// The extensions of the inputs collected from a directory.
    ///
    /// ```
    /// use photonlab_app::per_file::FileMode;
    /// assert!(FileMode::Image { float: false }.inputs().contains(&"png"));
    /// let t = FileMode::Temperature(Default::default());
    /// assert!(t.inputs().contains(&"fff") && !t.inputs().contains(&"png"));
    /// ```
    pub fn inputs(&self) -> &'static [&'static str] {
        match self {
            FileMode::Image { .. } => &crate::folder::IMAGE_INPUTS,
            FileMode::Temperature(_) => &crate::folder::RADIOMETRIC_INPUTS,
        }
    }

    /// The output extension that replaces the input's own (TIFF for temperatures).
    ///
    /// ```
    /// use photonlab_app::per_file::FileMode;
    /// assert_eq!(FileMode::Image { float: true }.fixed_format(), None); // the input's own type
    /// assert_eq!(FileMode::Temperature(Default::default()).fixed_format(), Some("tiff"));
    /// ```
    pub fn fixed_format(&self) -> Option<&'static str> {
        match self {
            FileMode::Image { .. } => None,
            FileMode::Temperature(_) => Some("tiff"),
        }
    }
}

/// The result of one corrected file.
#[derive(Clone, Debug)]
pub struct CorrectedFile<R> {
    /// The correction's own report.
    pub report: R,
    /// With [`FileMode::Temperature`]: what the temperatures written hold.
    pub temperature: Option<TemperatureReport>,
}

/// A FLIR frame with its calibration, or the error a user understands when the file cannot
/// hold one (by extension: `.fff` and `.jpg`/`.jpeg` only).
///
/// ```
/// use photonlab_app::per_file::read_radiometric;
/// let t420 = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/infrared/flir_t420.fff");
/// let f = read_radiometric(t420.as_ref())?;
/// assert!(f.calibration().is_ok());
/// let png = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/images/camera.png");
/// let e = read_radiometric(png.as_ref()).unwrap_err();
/// assert!(e.to_string().contains("a .png file has none"), "{e}");
/// # Ok::<(), photonlab_nuc::NucError>(())
/// ```
pub fn read_radiometric(input: &Path) -> Result<FlirFile> {
    if !is_radiometric_frame(input) {
        return Err(NucError::param(
            "input",
            format!(
                "{}: temperatures need a FLIR file with its calibration (.fff or radiometric \
                 .jpg); a .{} file has none",
                input.display(),
                lowercase_extension(input)
            ),
        ));
    }
    Ok(read_flir(input)?)
}

/// Whether `path` names a single FLIR frame that carries its calibration, by extension
/// (`.fff`, `.jpg`, `.jpeg`, any case): the files [`read_radiometric`] reads.
///
/// ```
/// use photonlab_app::per_file::is_radiometric_frame;
/// use std::path::Path;
/// assert!(is_radiometric_frame(Path::new("a/flight_01.JPG")));
/// assert!(is_radiometric_frame(Path::new("t420.fff")));
/// assert!(!is_radiometric_frame(Path::new("frame.png")));
/// assert!(!is_radiometric_frame(Path::new("run.seq"))); // a sequence, frame by frame
/// ```
pub fn is_radiometric_frame(path: &Path) -> bool {
    matches!(lowercase_extension(path).as_str(), "fff" | "jpg" | "jpeg")
}

fn lowercase_extension(path: &Path) -> String {
    path.extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .unwrap_or_default()
}

/// Reads `input`, corrects it with `correct` (which returns the corrected image and its
/// report) and writes `output` as `mode` says, through an [`Outputs`] plan (never onto the
/// input, a device or a directory; nothing left behind on failure). The output's file type is
/// checked against the samples to write before the correction runs, so an impossible output
/// (float temperatures as PNG) fails at once.
///
/// ```
/// use photonlab_app::per_file::{correct_file, FileMode};
/// use photonlab_nuc::{tv_line_correction, Axis};
/// let d = tempfile::tempdir()?;
/// let input = d.path().join("in.tiff");
/// let img = photonlab_core::Image::grey(4, 2, vec![10., 20., 10., 20., 11., 21., 11., 21.])?;
/// photonlab_io::write_image(&input, &img, photonlab_core::SampleFormat::U16)?;
/// let out = d.path().join("out.tiff");
/// let r = correct_file(&input, &out, &FileMode::Image { float: false }, |c| {
///     Ok((tv_line_correction(c, Axis::Columns)?, "tvline"))
/// })?;
/// assert_eq!(r.report, "tvline");
/// let back = photonlab_io::read_image(&out)?;
/// assert_eq!(back.format, photonlab_core::SampleFormat::U16); // the input's depth
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn correct_file<R, F>(
    input: &Path,
    output: &Path,
    mode: &FileMode,
    correct: F,
) -> Result<CorrectedFile<R>>
where
    F: FnOnce(&Image) -> Result<(Image, R)>,
{
    let mut plan = Outputs::new();
    plan.input("input", input);
    let f = plan.file("out", output, Kind::Image)?;
    let done = match mode {
        FileMode::Image { float } => {
            let loaded = read_frame(input)?;
            let format = if *float {
                SampleFormat::F32
            } else {
                loaded.format
            };
            photonlab_io::check_encodable(output, loaded.image.channels(), format)?;
            let (out, report) = correct(&loaded.image)?;
            plan.write_image(f, &out, format)?;
            CorrectedFile {
                report,
                temperature: None,
            }
        }
        FileMode::Temperature(opts) => {
            let file = read_radiometric(input)?;
            let cal = file.calibration()?;
            photonlab_io::check_encodable(output, 1, SampleFormat::F32)?;
            let mut report = None;
            let r = correct_then_temperature(&file.counts, cal, opts, |c| {
                let (out, rep) = correct(c)?;
                report = Some(rep);
                Ok(out)
            })
            .map_err(|e| crate::thermal::in_file(e, &file.path, None))?;
            let report = report
                .ok_or_else(|| NucError::param("correct", "the correction returned no report"))?;
            plan.write_image(f, &r.temperatures.image, SampleFormat::F32)?;
            CorrectedFile {
                report,
                temperature: Some(TemperatureReport::of(&r.temperatures)),
            }
        }
    };
    plan.commit()?;
    Ok(done)
}

/// The inputs of a batch of temperature conversions: FLIR frames and `.seq`/`.csq` sequences.
pub const TEMPERATURE_INPUTS: [&str; 5] = ["fff", "jpg", "jpeg", "seq", "csq"];

/// One FLIR file converted to temperatures (the JSON of `photonlab ir temperature`).
#[derive(Clone, Debug, Serialize)]
pub struct FileTemperatures {
    /// The FLIR file.
    pub input: PathBuf,
    /// The float32 temperatures written.
    pub output: PathBuf,
    /// Frame width.
    pub width: usize,
    /// Frame height.
    pub height: usize,
    /// Frames converted (1 for a single frame).
    pub frames: usize,
    /// One report per frame.
    pub per_frame: Vec<TemperatureReport>,
}

/// Whether `path` names a FLIR sequence (`.seq`, `.csq`, any case), whose frames go to one
/// multi-page TIFF.
///
/// ```
/// use photonlab_app::per_file::is_sequence;
/// assert!(is_sequence("run.CSQ".as_ref()) && is_sequence("run.seq".as_ref()));
/// assert!(!is_sequence("t420.fff".as_ref()));
/// ```
pub fn is_sequence(path: &Path) -> bool {
    FlirKind::of(path).ok() == Some(FlirKind::Sequence)
}

/// Converts one FLIR file's counts to float32 temperatures in `output` (written atomically):
/// a frame (`.fff`, radiometric `.jpg`) with its calibration, or every frame of a
/// `.seq`/`.csq`, each with its own calibration, into a multi-page TIFF
/// ([`temperature_frames`] of all frames).
///
/// ```
/// use photonlab_app::per_file::temperature_file;
/// let input = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/infrared/flir_t420.fff"));
/// let d = tempfile::tempdir()?;
/// let r = temperature_file(input, &d.path().join("t.tiff"), &Default::default())?;
/// assert_eq!((r.width, r.height, r.frames), (320, 240, 1));
/// assert!((r.per_frame[0].min.unwrap() - 22.942).abs() < 1e-3);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn temperature_file(
    input: &Path,
    output: &Path,
    opts: &TemperatureOptions,
) -> Result<FileTemperatures> {
    temperature_frames(input, output, opts, FrameRange::ALL)
}

/// [`temperature_file`] of the frames of `frames` only: a `.seq`/`.csq` reads them at random
/// through its index and decodes them in parallel (on the current rayon pool), one page per
/// frame in order; a single frame accepts a range holding frame 0 (`0`, `0:`, all).
/// [`temperature_frames_into`] with a plan of its own, committed on success.
///
/// ```
/// use photonlab_app::per_file::temperature_frames;
/// let t420 = std::fs::read(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/infrared/flir_t420.fff"))?;
/// let d = tempfile::tempdir()?;
/// let seq = d.path().join("four.seq");
/// std::fs::write(&seq, t420.repeat(4))?;
/// let r = temperature_frames(&seq, &d.path().join("t.tiff"), &Default::default(), "1::2".parse()?)?;
/// assert_eq!(r.frames, 2);
/// assert_eq!(photonlab_io::count_tiff_pages(&d.path().join("t.tiff"))?, 2);
/// let e = temperature_frames(&seq, &d.path().join("u.tiff"), &Default::default(), "3:9".parse()?);
/// assert!(e.unwrap_err().to_string().contains("holds 4 frames"));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn temperature_frames(
    input: &Path,
    output: &Path,
    opts: &TemperatureOptions,
    frames: FrameRange,
) -> Result<FileTemperatures> {
    let mut plan = Outputs::new();
    plan.input("input", input);
    let f = plan.file("out", output, Kind::Image)?;
    let r = temperature_frames_into(input, &plan, f, opts, frames)?;
    plan.commit()?;
    Ok(r)
}

/// [`temperature_file`] into the planned file `file` of a caller's [`Outputs`] plan, which
/// the caller commits with its other outputs: the one conversion behind `photonlab ir
/// temperature` (file and folder), `photonlab.batch.temperature` and [`temperature_file`]. Errors say which file they concern ([`NucError::Within`]
/// `input`, `input frame N` of a sequence, or `out`); a refused parameter names itself.
///
/// ```
/// use photonlab_app::output::{Kind, Outputs};
/// use photonlab_app::per_file::temperature_into;
/// let input = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/infrared/flir_t420.fff"));
/// let d = tempfile::tempdir()?;
/// let target = d.path().join("t.tiff");
/// let mut plan = Outputs::new();
/// plan.input("input", input);
/// let f = plan.file("out", &target, Kind::Image)?;
/// let r = temperature_into(input, &plan, f, &Default::default())?;
/// assert_eq!(r.output, target);
/// assert!(!target.exists()); // until the caller commits
/// plan.commit()?;
/// assert!(std::fs::metadata(&target)?.len() > 320 * 240 * 4);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn temperature_into(
    input: &Path,
    plan: &Outputs,
    file: OutFile,
    opts: &TemperatureOptions,
) -> Result<FileTemperatures> {
    temperature_frames_into(input, plan, file, opts, FrameRange::ALL)
}

/// [`temperature_into`] of the frames of `frames` only ([`temperature_frames`]).
///
/// ```
/// use photonlab_app::output::{Kind, Outputs};
/// use photonlab_app::per_file::temperature_frames_into;
/// let input = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/infrared/flir_t420.fff"));
/// let d = tempfile::tempdir()?;
/// let mut plan = Outputs::new();
/// plan.input("input", input);
/// let f = plan.file("out", &d.path().join("t.tiff"), Kind::Image)?;
/// // A single frame is frame 0 of a range.
/// let r = temperature_frames_into(input, &plan, f, &Default::default(), "0:".parse()?)?;
/// assert_eq!(r.frames, 1);
/// let g = plan.file("out", &d.path().join("u.tiff"), Kind::Image)?;
/// assert!(temperature_frames_into(input, &plan, g, &Default::default(), "1:".parse()?).is_err());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn temperature_frames_into(
    input: &Path,
    plan: &Outputs,
    file: OutFile,
    opts: &TemperatureOptions,
    frames: FrameRange,
) -> Result<FileTemperatures> {
    let output = plan.target(file);
    let out = |e: NucError| e.within("out", None);
    let inp = |e: NucError| e.within("input", None);
    photonlab_io::check_encodable(output, 1, SampleFormat::F32).map_err(|e| out(e.into()))?;
    if !is_sequence(input) {
        if !is_radiometric_frame(input) {
            return Err(NucError::param(
                "input",
                format!(
                    "{}: temperatures need a FLIR file with its calibration (.fff, radiometric \
                     .jpg, .seq or .csq); a .{} file has none",
                    input.display(),
                    lowercase_extension(input)
                ),
            ));
        }
        // A single frame is a sequence of one.
        frames.check(1)?;
        let flir = read_radiometric(input).map_err(inp)?;
        // The frame's own conversion: a bad calibration value names the file.
        let t = flir.temperatures(opts).map_err(|e| inp(e.into()))?;
        plan.write_image(file, &t.image, SampleFormat::F32)
            .map_err(|e| out(e.into()))?;
        return Ok(FileTemperatures {
            input: input.to_path_buf(),
            output: output.to_path_buf(),
            width: t.image.width(),
            height: t.image.height(),
            frames: 1,
            per_frame: vec![TemperatureReport::of(&t)],
        });
    }
    let tiff = matches!(
        photonlab_io::extension(output).as_deref(),
        Ok("tif" | "tiff")
    );
    if !tiff {
        return Err(NucError::param(
            "out",
            format!(
                "{}: a FLIR sequence holds many frames; write them to a multi-page .tif/.tiff",
                output.display()
            ),
        ));
    }
    let seq = FlirSequence::open(input).map_err(|e| inp(e.into()))?;
    // A range outside the sequence names `frames` before anything is decoded.
    let decoded = seq.frames(frames)?;
    // The number of pages to come is `decoded.remaining()`: the one place to tell the
    // multi-page TIFF sink, once it takes the length of what it will hold.
    let mut sink = FrameSink::create_staged(output, plan.staging(file), SampleFormat::F32, "tiff")
        .map_err(|e| out(e.into()))?;
    let mut per_frame = Vec::new();
    let (mut w, mut h) = (0, 0);
    for frame in decoded {
        // A cut or corrupt frame fails the file (all outputs or none), naming the frame.
        let frame = frame.map_err(|e| inp(stream_error(input, e)))?;
        let index = frame.metadata.frame_index.unwrap_or(per_frame.len());
        // Each frame carries its own calibration (the camera may re-calibrate mid-flight).
        let t = frame.temperatures(opts).map_err(|e| match e {
            // Already placed in its file and frame.
            e @ photonlab_core::CoreError::BadCalibration { .. } => {
                NucError::from(e).within("input", None)
            }
            e => NucError::from(e).within("input", Some(format!("frame {index}"))),
        })?;
        (w, h) = (t.image.width(), t.image.height());
        sink.push(&t.image).map_err(|e| out(e.into()))?;
        per_frame.push(TemperatureReport::of(&t));
    }
    sink.finish().map_err(|e| out(e.into()))?;
    Ok(FileTemperatures {
        input: input.to_path_buf(),
        output: output.to_path_buf(),
        width: w,
        height: h,
        frames: per_frame.len(),
        per_frame,
    })
}

/// A stream's end as a library error: a cut frame is the input's fault, by its index.
fn stream_error(input: &Path, e: StreamError) -> NucError {
    match e {
        StreamError::Core(e) => e.into(),
        t @ StreamError::Truncated { .. } => {
            photonlab_core::CoreError::decoding(input, t.to_string()).into()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use photonlab_io::radiometry::counts_to_temperature;
    use photonlab_nuc::{mire, tv_line_correction, Axis, MireConfig};

    fn flir_path() -> PathBuf {
        Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../assets/infrared/flir_t420.fff"
        ))
        .to_path_buf()
    }

    #[test]
    fn temperature_mode_equals_correcting_then_converting() {
        let d = tempfile::tempdir().unwrap();
        let out = d.path().join("t.tiff");
        let opts = TemperatureOptions {
            emissivity: Some(0.9),
            ..Default::default()
        };
        let cfg = MireConfig::default();
        let r = correct_file(
            &flir_path(),
            &out,
            &FileMode::Temperature(opts.clone()),
            |c| {
                let m = mire(c, &cfg)?;
                Ok((m.image.clone(), m.s_star))
            },
        )
        .unwrap();
        // The same chain by hand: MIRE of the counts, then the model.
        let file = read_flir(&flir_path()).unwrap();
        let corrected = mire(&file.counts, &cfg).unwrap();
        let want =
            counts_to_temperature(&corrected.image, file.calibration().unwrap(), &opts).unwrap();
        let got = photonlab_io::read_image(&out).unwrap();
        assert_eq!(got.format, SampleFormat::F32);
        assert_eq!(got.image, want.image);
        assert_eq!(r.report, corrected.s_star);
        let t = r.temperature.unwrap();
        assert_eq!(t.parameters.emissivity, 0.9);
        assert_eq!(t, TemperatureReport::of(&want));
    }

    #[test]
    fn image_mode_keeps_depth_or_writes_float_and_refuses_impossible_outputs() {
        let d = tempfile::tempdir().unwrap();
        let tvl = |c: &Image| Ok((tv_line_correction(c, Axis::Columns)?, ()));
        let out = d.path().join("a.tiff");
        correct_file(&flir_path(), &out, &FileMode::Image { float: false }, tvl).unwrap();
        let counts = read_flir(&flir_path()).unwrap().counts;
        let want = tv_line_correction(&counts, Axis::Columns).unwrap();
        let got = photonlab_io::read_image(&out).unwrap();
        assert_eq!(got.format, SampleFormat::U16);
        for (a, b) in got.image.plane(0).iter().zip(want.plane(0)) {
            assert_eq!(*a, b.round().clamp(0.0, 65535.0));
        }
        let fout = d.path().join("f.tiff");
        correct_file(&flir_path(), &fout, &FileMode::Image { float: true }, tvl).unwrap();
        assert_eq!(photonlab_io::read_image(&fout).unwrap().image, want);
        // Float samples cannot go to PNG: refused before the correction runs.
        let mut ran = false;
        let e = correct_file(
            &flir_path(),
            &d.path().join("f.png"),
            &FileMode::Image { float: true },
            |c| {
                ran = true;
                Ok((c.clone(), ()))
            },
        )
        .unwrap_err();
        assert!(!ran && e.to_string().contains("integers"), "{e}");
        // A non-FLIR file has no calibration.
        let png = d.path().join("p.png");
        photonlab_io::write_image(&png, &counts, SampleFormat::U16).unwrap();
        let e = correct_file(
            &png,
            &d.path().join("p.tiff"),
            &FileMode::Temperature(TemperatureOptions::default()),
            tvl,
        )
        .unwrap_err();
        assert!(e.to_string().contains("calibration"), "{e}");
        assert!(!d.path().join("p.tiff").exists());
    }

    /// A `.seq` of the T420 frame twice, in `dir`.
    fn two_frame_seq(dir: &Path) -> PathBuf {
        let bytes = std::fs::read(flir_path()).unwrap();
        let seq = dir.join("two.seq");
        std::fs::write(&seq, [bytes.clone(), bytes].concat()).unwrap();
        seq
    }

    #[test]
    fn a_seq_is_converted_frame_by_frame() {
        let d = tempfile::tempdir().unwrap();
        let seq = two_frame_seq(d.path());
        let out = d.path().join("t.tiff");
        let r = temperature_file(&seq, &out, &TemperatureOptions::default()).unwrap();
        assert_eq!(r.frames, 2);
        let single = temperature_file(
            &flir_path(),
            &d.path().join("one.tiff"),
            &TemperatureOptions::default(),
        )
        .unwrap();
        assert_eq!(r.per_frame[1], single.per_frame[0]);
        assert_eq!(photonlab_io::count_tiff_pages(&out).unwrap(), 2);
        let e = temperature_file(&seq, &d.path().join("t.raw"), &Default::default()).unwrap_err();
        assert!(e.to_string().contains("multi-page"), "{e}");
    }

    /// The T420 frame without its camera-info record: counts, no calibration.
    fn uncalibrated_fff() -> Vec<u8> {
        use photonlab_io::flir_meta::{build_fff, parse_fff_directory, FffRecordData, RECORD_RAW};
        let bytes = std::fs::read(flir_path()).unwrap();
        let dir = parse_fff_directory(&flir_path(), &bytes).unwrap();
        let raw = dir.find(RECORD_RAW).unwrap();
        let rec = FffRecordData {
            record_type: RECORD_RAW,
            subtype: raw.subtype,
            version: raw.version,
            data: dir.data(&bytes, raw).to_vec(),
        };
        build_fff("photonlab", false, &[rec]).unwrap()
    }

    #[test]
    fn a_callers_plan_gets_the_bytes_of_temperature_file() {
        let d = tempfile::tempdir().unwrap();
        let seq = two_frame_seq(d.path());
        for (k, input) in [flir_path(), seq].into_iter().enumerate() {
            let alone = d.path().join(format!("a{k}.tiff"));
            let target = d.path().join(format!("s{k}.tiff"));
            let opts = TemperatureOptions::default();
            let a = temperature_file(&input, &alone, &opts).unwrap();
            let mut plan = Outputs::new();
            plan.input("input", &input);
            let f = plan.file("out", &target, Kind::Image).unwrap();
            let s = temperature_into(&input, &plan, f, &opts).unwrap();
            assert!(!target.exists(), "the caller commits it");
            plan.commit().unwrap();
            assert_eq!(
                std::fs::read(&alone).unwrap(),
                std::fs::read(&target).unwrap()
            );
            assert_eq!(
                (s.output, s.frames, s.per_frame),
                (target, a.frames, a.per_frame)
            );
        }
    }

    #[test]
    fn errors_say_which_file_and_frame_and_keep_their_fault() {
        let d = tempfile::tempdir().unwrap();
        let out = d.path().join("t.tiff");
        let opts = TemperatureOptions::default();
        let bare = d.path().join("bare.fff");
        std::fs::write(&bare, uncalibrated_fff()).unwrap();
        let e = temperature_file(&bare, &out, &opts).unwrap_err();
        assert!(
            matches!(
                e,
                NucError::Within {
                    name: "input",
                    at: None,
                    ..
                }
            ),
            "{e:?}"
        );
        assert!(
            e.is_input_error() && e.to_string().starts_with("input: "),
            "{e}"
        );
        // A sequence whose second frame lacks the calibration: that frame is named.
        let good = std::fs::read(flir_path()).unwrap();
        let seq = d.path().join("mixed.seq");
        std::fs::write(&seq, [good, uncalibrated_fff()].concat()).unwrap();
        let e = temperature_file(&seq, &out, &opts).unwrap_err();
        match &e {
            NucError::Within {
                name: "input",
                at: Some(at),
                ..
            } => assert_eq!(at, "frame 1"),
            other => panic!("{other:?}"),
        }
        assert!(!out.exists(), "nothing half-written");
        // A refused parameter names itself, unwrapped.
        let opts = TemperatureOptions {
            emissivity: Some(3.0),
            ..Default::default()
        };
        let e = temperature_file(&flir_path(), &out, &opts).unwrap_err();
        assert!(e.to_string().starts_with("invalid emissivity"), "{e}");
        // An output the file type cannot hold, and a folder that does not exist: `out`.
        let e = temperature_file(&flir_path(), &d.path().join("t.png"), &Default::default())
            .unwrap_err();
        assert!(
            e.to_string().contains("png") || e.to_string().contains("PNG"),
            "{e}"
        );
        let e = temperature_file(
            &flir_path(),
            &d.path().join("no/t.tiff"),
            &Default::default(),
        )
        .unwrap_err();
        assert!(
            matches!(e.root(), NucError::Core(_)) && e.to_string().starts_with("out"),
            "{e}"
        );
        let png = d.path().join("x.png");
        std::fs::write(&png, b"").unwrap();
        let e = temperature_file(&png, &out, &Default::default()).unwrap_err();
        assert!(e.to_string().contains(".seq"), "{e}");
    }
}
