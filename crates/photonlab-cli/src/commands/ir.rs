//! `photonlab ir info|temperature`: what a FLIR file says about itself (calibration, object
//! parameters, camera, lens, date), and its raw counts as object temperatures.

use crate::common::library;
use crate::common::thermal::RadiometryArgs;
use crate::error::{CliError, CliResult};
use crate::folder::{is_batch, Batch, BatchArgs};
use crate::print::{opt, print_json};
use clap::{Args, Subcommand};
use photonlab_app::per_file::{
    is_sequence, temperature_file, temperature_frames, TEMPERATURE_INPUTS,
};
use photonlab_io::flir::{read_flir, FlirKind, FlirSequence, FrameInfo, SequenceEnd};
use photonlab_io::FrameRange;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// `photonlab ir`.
#[derive(Debug, Args)]
#[command(after_help = "Examples:
  photonlab ir info --input assets/infrared/flir_t420.fff
  photonlab ir temperature --input assets/infrared/flir_t420.fff --out t420_celsius.tiff --json
  photonlab ir temperature --input assets/infrared/flir_t420.fff --out t420_k.tiff --unit K --emissivity 0.9 --distance 3")]
pub struct IrArgs {
    /// What to do with the thermal file.
    #[command(subcommand)]
    pub action: IrAction,
}

/// The `ir` subcommands.
#[derive(Debug, Subcommand)]
pub enum IrAction {
    /// Every calibration and object parameter of a FLIR file, camera, lens, frame size, date;
    /// for a .seq/.csq, its frames and their timestamps.
    #[command(after_help = "Examples:
  photonlab ir info --input assets/infrared/flir_t420.fff
  photonlab ir info --input assets/infrared/flir_t420.fff --json
  photonlab ir info --input flight.seq --frames 0:2 --json

A .seq/.csq is indexed from its frame headers without decoding its frames: the first
frame of --frames is described in full, and every frame of --frames is listed with its
offset, timestamp and, where it differs from the first's, calibration (JSON `frames_info`).
--frames takes A:B[:STEP] (frames A to B-1, counted from 0, every STEP-th), A: (A to the
end), :B or A (that frame alone).")]
    Info(InfoArgs),
    /// Raw counts to object temperatures (float32), with the file's calibration and overrides.
    #[command(after_help = "Examples:
  photonlab ir temperature --input assets/infrared/flir_t420.fff --out t420_celsius.tiff --json
  photonlab ir temperature --input assets/infrared/flir_t420.fff --out t420_f.tiff --unit F --emissivity 0.9 --distance 3 --humidity 0.6
  photonlab ir temperature --input 'assets/infrared/*.fff' --out temperatures --jobs 2
  photonlab ir temperature --input flight.seq --frames 0::2 --out part.tiff
  photonlab ir temperature --input flight.seq --out flight_celsius.zarr

A .seq/.csq is converted frame by frame, each with its own calibration, into a multi-page
float TIFF (frames decoded in parallel, pages in order; a BigTIFF when it would pass 4 GiB) or
a Zarr v3 store (.zarr: [t, y, x] float32, one chunk per frame, the calibration and each
frame's timestamp, calibration and parameters as attributes; an existing store is replaced
only if photonlab wrote it). A cut or corrupt frame fails the file (exit 2, naming the frame)
and nothing is written. --frames A:B[:STEP] converts frames A to B-1 (counted from 0), every
STEP-th; A: to the end; A alone. Overriding temperatures (--reflected, --atmosphere, --window-temperature) are
in degrees Celsius whatever --unit is; --humidity is a fraction (0.5 = 50 %).")]
    Temperature(TemperatureArgs),
}

/// `photonlab ir info`.
#[derive(Debug, Args)]
pub struct InfoArgs {
    /// A FLIR file: .fff, radiometric .jpg, or a .seq/.csq sequence (its first frame of
    /// --frames is described, every frame of --frames listed).
    #[arg(long)]
    pub input: PathBuf,
    /// The frames of a .seq/.csq to list: A:B, A:B:STEP, A:, :B or A (all by default).
    #[arg(long, value_parser = library::<FrameRange>, value_name = "A:B[:STEP]")]
    pub frames: Option<FrameRange>,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// `photonlab ir temperature`.
#[derive(Debug, Args)]
pub struct TemperatureArgs {
    /// A FLIR file (.fff, radiometric .jpg, .seq, .csq), or a folder of them (a directory, or
    /// a pattern such as 'flight/*.jpg').
    #[arg(long)]
    pub input: PathBuf,
    /// Output: a float32 .tif/.tiff or .raw, or a Zarr v3 store .zarr (a .seq/.csq needs
    /// .tif/.tiff, one page per frame, or .zarr, one chunk per frame); with a folder --input, a
    /// directory.
    #[arg(long)]
    pub out: PathBuf,
    /// The frames of a .seq/.csq to convert: A:B, A:B:STEP, A:, :B or A (all by default; a
    /// single frame is frame 0). Not with a folder --input.
    #[arg(long, value_parser = library::<FrameRange>, value_name = "A:B[:STEP]")]
    pub frames: Option<FrameRange>,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub radiometry: RadiometryArgs,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub batch: BatchArgs,
    /// Print JSON instead of a summary (one line per file with a folder --input).
    #[arg(long)]
    pub json: bool,
}

/// Runs `photonlab ir …`.
pub fn run(a: IrArgs) -> CliResult {
    match a.action {
        IrAction::Info(i) => run_info(i),
        IrAction::Temperature(t) => run_temperature(t),
    }
}

#[derive(Serialize)]
struct InfoReport<'a> {
    input: &'a Path,
    /// Frames of a .seq/.csq (1 for a single frame).
    frames: usize,
    #[serde(flatten)]
    metadata: &'a photonlab_io::flir::FlirMetadata,
    counts_min: f32,
    counts_max: f32,
    visible_photo: Option<(usize, usize)>,
    /// A sequence: the frames of --frames listed, how the file ends, the frame rate.
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    sequence: Option<SequenceReport>,
}

#[derive(Serialize)]
struct SequenceReport {
    /// The frames listed (`--frames`, all by default).
    selected: FrameRange,
    /// How the file ends after its last complete frame.
    end: SequenceEnd,
    /// Frames per second from the first and last timestamps listed.
    frame_rate: Option<f64>,
    frames_info: Vec<FrameInfo>,
}

fn run_info(a: InfoArgs) -> CliResult {
    let input = |e: photonlab_core::CoreError| CliError::from(e).context("--input");
    let kind = FlirKind::of(&a.input).map_err(input)?;
    let frames_arg = a.frames.unwrap_or_default();
    let (file, frames, sequence) = match kind {
        FlirKind::Sequence => {
            let seq = FlirSequence::open(&a.input).map_err(input)?;
            let frames_info = seq.frame_infos(frames_arg)?;
            // A file that does not end cleanly is the input's fault when the frames asked for
            // run to its end (a range that stops before the bad frame is listed).
            if frames_arg.stop.is_none() {
                match seq.end_error() {
                    Some(photonlab_io::stream::StreamError::Core(e)) => return Err(input(e)),
                    Some(t) => {
                        return Err(input(photonlab_core::CoreError::decoding(
                            &a.input,
                            format!(
                                "{t}; list the complete frames with --frames 0:{}",
                                seq.len()
                            ),
                        )))
                    }
                    None => {}
                }
            }
            // The first listed frame, described in full.
            let first = seq.frame(frames_info[0].index).map_err(input)?;
            let report = SequenceReport {
                selected: frames_arg,
                end: seq.end().clone(),
                frame_rate: FrameInfo::frame_rate(&frames_info),
                frames_info,
            };
            (first, seq.len(), Some(report))
        }
        FlirKind::Frame => {
            // A single frame is a sequence of one.
            frames_arg.check(1)?;
            (read_flir(&a.input).map_err(input)?, 1, None)
        }
    };
    let (counts_min, counts_max) = file.counts.min_max();
    let r = InfoReport {
        input: &a.input,
        frames,
        metadata: &file.metadata,
        counts_min,
        counts_max,
        visible_photo: file.visible.as_ref().map(|v| (v.width(), v.height())),
        sequence,
    };
    if a.json {
        return print_json(&r);
    }
    let m = &file.metadata;
    let mut rows: Vec<(&str, String)> = vec![
        ("container", format!("{:?}", m.container)),
        ("frames", frames.to_string()),
        ("size", format!("{}x{}", m.width, m.height)),
        ("raw encoding", format!("{:?}", m.raw_encoding)),
        ("counts", format!("{counts_min} .. {counts_max}")),
        ("creator", m.creator.clone()),
        (
            "visible photo",
            r.visible_photo
                .map_or_else(|| "-".into(), |(w, h)| format!("{w}x{h}")),
        ),
    ];
    let s = |v: &Option<String>| v.clone().unwrap_or_else(|| "-".into());
    match &m.camera {
        None => rows.push(("calibration", "none (no camera-info record)".into())),
        Some(c) => {
            rows.push(("camera", s(&c.camera_model)));
            rows.push(("camera serial", s(&c.camera_serial_number)));
            rows.push(("lens", s(&c.lens_model)));
            rows.push(("field of view (deg)", opt(c.field_of_view, 1)));
            rows.push((
                "date",
                c.date_time_original
                    .as_ref()
                    .map_or_else(|| "-".into(), |d| d.iso8601.clone()),
            ));
            match &c.calibration {
                None => rows.push(("calibration", "none (record too short)".into())),
                Some(k) => {
                    let num = |v: f64| format!("{v}");
                    rows.extend([
                        ("Planck R1", num(k.planck_r1)),
                        ("Planck R2", num(k.planck_r2)),
                        ("Planck B", num(k.planck_b)),
                        ("Planck F", num(k.planck_f)),
                        ("Planck O", num(k.planck_o)),
                        ("emissivity", num(k.emissivity)),
                        ("object distance (m)", num(k.object_distance)),
                        ("reflected temperature (C)", num(k.reflected_temperature)),
                        (
                            "atmospheric temperature (C)",
                            num(k.atmospheric_temperature),
                        ),
                        ("relative humidity", num(k.relative_humidity)),
                        ("IR window temperature (C)", num(k.ir_window_temperature)),
                        ("IR window transmission", num(k.ir_window_transmission)),
                        ("atm. alpha1", num(k.atmospheric_trans_alpha1)),
                        ("atm. alpha2", num(k.atmospheric_trans_alpha2)),
                        ("atm. beta1", num(k.atmospheric_trans_beta1)),
                        ("atm. beta2", num(k.atmospheric_trans_beta2)),
                        ("atm. X", num(k.atmospheric_trans_x)),
                    ]);
                }
            }
        }
    }
    if let Some(q) = &r.sequence {
        rows.extend(sequence_rows(q));
    }
    let w = rows.iter().map(|(k, _)| k.len()).max().unwrap_or(0);
    println!("{}", a.input.display());
    for (k, v) in rows {
        println!("  {k:<w$}  {v}");
    }
    Ok(())
}

/// The text summary of a sequence: the frames listed, their first and last timestamps, the
/// frame rate and how the file ends.
fn sequence_rows(q: &SequenceReport) -> Vec<(&'static str, String)> {
    let stamp = |f: Option<&FrameInfo>| {
        f.and_then(|f| f.timestamp.as_ref())
            .map_or_else(|| "-".into(), |t| t.iso8601.clone())
    };
    let recalibrated = q
        .frames_info
        .iter()
        .filter(|f| f.calibration.is_some())
        .count();
    vec![
        (
            "frames listed",
            format!("{} ({})", q.frames_info.len(), q.selected),
        ),
        ("first timestamp", stamp(q.frames_info.first())),
        ("last timestamp", stamp(q.frames_info.last())),
        ("frame rate (Hz)", opt(q.frame_rate, 3)),
        (
            "calibration changes",
            format!("{recalibrated} frame(s) unlike the first (see --json)"),
        ),
        (
            "end of file",
            match &q.end {
                SequenceEnd::Complete => "complete".into(),
                SequenceEnd::Truncated { frame, .. } => format!("cut inside frame {frame}"),
                SequenceEnd::Corrupt { frame, reason, .. } => {
                    format!("frame {frame} unreadable: {reason}")
                }
            },
        ),
    ]
}

fn run_temperature(a: TemperatureArgs) -> CliResult {
    let opts = a.radiometry.options();
    if is_batch(&a.input) {
        if a.frames.is_some() {
            return Err(CliError::usage(
                "--frames: selects frames of one .seq/.csq --input; with a folder --input, \
                 convert the sequences one by one",
            ));
        }
        if a.batch
            .format
            .as_deref()
            .is_some_and(|f| !matches!(f, "tif" | "tiff" | "raw"))
        {
            return Err(CliError::usage(
                "--format: temperatures are float32; use tiff or raw",
            ));
        }
        // A .seq becomes a multi-page TIFF, which raw cannot hold: refuse before any file runs
        // (a failure listed per file would come after the work on the others).
        if a.batch.format.as_deref() == Some("raw") {
            let inputs = photonlab_app::folder::collect_inputs(&a.input, &TEMPERATURE_INPUTS);
            if let Some(seq) = inputs.iter().flatten().find(|p| is_sequence(p)) {
                return Err(CliError::usage(format!(
                    "--format raw: {} is a FLIR sequence, whose frames go to one multi-page \
                     TIFF; use --format tiff, or leave the .seq/.csq files out of --input",
                    seq.display()
                )));
            }
        }
        return Batch {
            input: &a.input,
            out: &a.out,
            inputs: &TEMPERATURE_INPUTS,
            fixed_format: Some("tiff"),
            args: &a.batch,
            json: a.json,
            label: "temperatures",
        }
        .run(|i, o| Ok(serde_json::to_value(temperature_file(i, o, &opts)?)?));
    }
    a.batch.refuse_single()?;
    // The input's own faults (missing, a device) are named before the output's.
    photonlab_io::check_input_file(&a.input).map_err(|e| CliError::from(e).context("--input"))?;
    let r = temperature_frames(&a.input, &a.out, &opts, a.frames.unwrap_or_default())?;
    if a.json {
        return print_json(&r);
    }
    let unit = opts.unit.symbol();
    let p0 = &r.per_frame[0];
    println!(
        "{} ({}x{}, {} frame(s)) -> {} in {unit}",
        r.input.display(),
        r.width,
        r.height,
        r.frames,
        r.output.display()
    );
    let range = a.frames.unwrap_or_default();
    for (k, f) in r.per_frame.iter().enumerate() {
        // The frame's index in the input.
        let i = range.start + k * range.step;
        println!(
            "  frame {i}: {} .. {} {unit}{}",
            opt(f.min, 3),
            opt(f.max, 3),
            crate::common::thermal::undefined_note(f.undefined_pixels)
        );
    }
    let p = &p0.parameters;
    println!(
        "  emissivity {}, distance {} m, reflected {} C, atmosphere {} C, humidity {}, window {} C / {}; atmospheric transmission {:.6}{}",
        p.emissivity,
        p.object_distance,
        p.reflected_temperature,
        p.atmospheric_temperature,
        p.relative_humidity,
        p.ir_window_temperature,
        p.ir_window_transmission,
        p.atmospheric_transmission,
        if p.overridden.is_empty() {
            String::new()
        } else {
            format!(" (overridden: {})", p.overridden.join(", "))
        }
    );
    Ok(())
}
