//! `photonlab ir info|temperature`: what a FLIR file says about itself (calibration, object
//! parameters, camera, lens, date), and its raw counts as object temperatures.

use crate::common::thermal::RadiometryArgs;
use crate::error::{CliError, CliResult};
use crate::folder::{is_batch, Batch, BatchArgs};
use crate::print::{opt, print_json};
use clap::{Args, Subcommand};
use photonlab_app::per_file::{temperature_file, TEMPERATURE_INPUTS};
use photonlab_io::flir::{read_flir, read_seq};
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
    /// Every calibration and object parameter of a FLIR file, camera, lens, frame size, date.
    #[command(after_help = "Examples:
  photonlab ir info --input assets/infrared/flir_t420.fff
  photonlab ir info --input assets/infrared/flir_t420.fff --json")]
    Info(InfoArgs),
    /// Raw counts to object temperatures (float32), with the file's calibration and overrides.
    #[command(after_help = "Examples:
  photonlab ir temperature --input assets/infrared/flir_t420.fff --out t420_celsius.tiff --json
  photonlab ir temperature --input assets/infrared/flir_t420.fff --out t420_f.tiff --unit F --emissivity 0.9 --distance 3 --humidity 0.6
  photonlab ir temperature --input 'assets/infrared/*.fff' --out temperatures --jobs 2
  photonlab ir temperature --input flight.seq --out flight_celsius.tiff
  photonlab ir temperature --input flight.seq --out flight_celsius.zarr

A .seq is converted frame by frame, each with its own calibration, into a multi-page
float TIFF (a BigTIFF when it would pass 4 GiB) or a Zarr v3 store (.zarr: [t, y, x]
float32, one chunk per frame, the calibration and each frame's timestamp, calibration and
parameters as attributes; an existing store is replaced only if photonlab wrote it). Overriding temperatures (--reflected, --atmosphere, --window-temperature) are
in degrees Celsius whatever --unit is; --humidity is a fraction (0.5 = 50 %).")]
    Temperature(TemperatureArgs),
}

/// `photonlab ir info`.
#[derive(Debug, Args)]
pub struct InfoArgs {
    /// A FLIR file: .fff, radiometric .jpg, or .seq (the first frame is described).
    #[arg(long)]
    pub input: PathBuf,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// `photonlab ir temperature`.
#[derive(Debug, Args)]
pub struct TemperatureArgs {
    /// A FLIR file (.fff, radiometric .jpg, .seq), or a folder of them (a directory, or a
    /// pattern such as 'flight/*.jpg').
    #[arg(long)]
    pub input: PathBuf,
    /// Output: a float32 .tif/.tiff or .raw, or a Zarr v3 store .zarr (a .seq needs .tif/.tiff,
    /// one page per frame, or .zarr, one chunk per frame); with a folder --input, a directory.
    #[arg(long)]
    pub out: PathBuf,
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

fn is_seq(p: &Path) -> bool {
    p.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("seq"))
}

#[derive(Serialize)]
struct InfoReport<'a> {
    input: &'a Path,
    /// Frames of a .seq (1 for a single frame).
    frames: usize,
    #[serde(flatten)]
    metadata: &'a photonlab_io::flir::FlirMetadata,
    counts_min: f32,
    counts_max: f32,
    visible_photo: Option<(usize, usize)>,
}

fn run_info(a: InfoArgs) -> CliResult {
    let (file, frames) = if is_seq(&a.input) {
        let mut first = None;
        let mut n = 0usize;
        for f in read_seq(&a.input).map_err(|e| CliError::from(e).context("--input"))? {
            let f = f.map_err(|e| CliError::from(e).context("--input"))?;
            n += 1;
            if first.is_none() {
                first = Some(f);
            }
        }
        let first = first.ok_or_else(|| {
            CliError::usage(format!(
                "--input {}: the .seq holds no frame",
                a.input.display()
            ))
        })?;
        (first, n)
    } else {
        let ext = a
            .input
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .unwrap_or_default();
        if !matches!(ext.as_str(), "fff" | "jpg" | "jpeg") {
            return Err(CliError::usage(format!(
                "--input {}: not a FLIR file; use .fff, a radiometric .jpg or .seq",
                a.input.display()
            )));
        }
        (
            read_flir(&a.input).map_err(|e| CliError::from(e).context("--input"))?,
            1,
        )
    };
    let (counts_min, counts_max) = file.counts.min_max();
    let r = InfoReport {
        input: &a.input,
        frames,
        metadata: &file.metadata,
        counts_min,
        counts_max,
        visible_photo: file.visible.as_ref().map(|v| (v.width(), v.height())),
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
    let w = rows.iter().map(|(k, _)| k.len()).max().unwrap_or(0);
    println!("{}", a.input.display());
    for (k, v) in rows {
        println!("  {k:<w$}  {v}");
    }
    Ok(())
}

fn run_temperature(a: TemperatureArgs) -> CliResult {
    let opts = a.radiometry.options();
    if is_batch(&a.input) {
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
            if let Some(seq) = inputs.iter().flatten().find(|p| is_seq(p)) {
                return Err(CliError::usage(format!(
                    "--format raw: {} is a .seq, whose frames go to one multi-page TIFF; use \
                     --format tiff, or leave the .seq files out of --input",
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
    let r = temperature_file(&a.input, &a.out, &opts)?;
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
    for (i, f) in r.per_frame.iter().enumerate() {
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
