//! `photonlab deblur`: deconvolve a coded image exactly as the simulator does, at a given or
//! an estimated velocity.

use crate::common::{
    boundary_parser, check_holds, closed, code_input, direction_parser, load_image, parse_range,
    DURATION, VELOCITY,
};
use crate::error::{CliError, CliResult};
use crate::print::print_json;
use photonlab_app::output::{Kind, Outputs};
use photonlab_core::SampleFormat;
use photonlab_flutter::deconvolve::{Boundary, Filter};
use photonlab_flutter::estimate::{estimate_velocity, EstimateOptions};
use photonlab_flutter::{deblur, resolve_code, DeblurConfig, Direction};
use serde::Serialize;
use std::path::PathBuf;

/// `photonlab deblur`.
#[derive(Debug, clap::Args)]
#[command(
    after_help = "The restored image is the valid window: ⌈L|v|Δt⌉ pixels are cropped on each side along \
the blur (the FFT periodises), exactly as `photonlab simulate` does, with the same default boundary
(lsq; --boundary mirror is the thesis' mirror extension).

Examples:
  photonlab deblur --input sim/acquired.png --code agrawal --out restored.png
  photonlab deblur --input sim/acquired.tiff --code agrawal --velocity 1.3 --wiener 1e-4 --out restored.tiff --json
  photonlab deblur --input sim/acquired.tiff --code agrawal --boundary mirror --out restored_mirror.png"
)]
pub struct DeblurArgs {
    /// The acquired image divided by ∫α (as `simulate` writes acquired.tiff / acquired.png).
    #[arg(long)]
    pub input: PathBuf,
    /// The code the camera used.
    #[arg(long, allow_hyphen_values = true)]
    pub code: String,
    /// Slot length Δt, in (0, 1e6] time units.
    #[arg(long, default_value_t = 1.0, value_parser = DURATION)]
    pub dt: f64,
    /// `auto` (estimate it first) or a velocity in pixels per unit time, 0 < |v| <= 1e6 (|v|Δt
    /// must be below 2).
    #[arg(long, default_value = "auto", value_parser = parse_velocity, value_name = "auto|V")]
    pub velocity: VelocityArg,
    /// Search range for `--velocity auto`, VMIN:VMAX.
    #[arg(long, default_value = "0.1:3", value_parser = parse_range, value_name = "VMIN:VMAX")]
    pub range: (f64, f64),
    /// Wiener regularisation K in [0, 1e6] instead of the inverse filter.
    #[arg(long, value_parser = closed(0.0, 1e6))]
    pub wiener: Option<f64>,
    /// Blur direction.
    #[arg(long, default_value = "rows", value_parser = direction_parser())]
    pub direction: Direction,
    /// Boundary treatment of the deconvolution.
    #[arg(long, default_value = "lsq", value_parser = boundary_parser())]
    pub boundary: Boundary,
    /// Output image (same bit depth as the input for integer formats; .tiff keeps floats).
    #[arg(long)]
    pub out: PathBuf,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

/// `--velocity auto|V`.
#[derive(Clone, Copy, Debug)]
pub enum VelocityArg {
    /// Estimate it from the image.
    Auto,
    /// This velocity.
    Given(f64),
}

fn parse_velocity(s: &str) -> Result<VelocityArg, String> {
    if s.trim() == "auto" {
        return Ok(VelocityArg::Auto);
    }
    let v: f64 = s
        .trim()
        .parse()
        .map_err(|_| "expected `auto` or a velocity, 0 < |v| <= 1e6".to_string())?;
    VELOCITY
        .check(v)
        .map(VelocityArg::Given)
        .map_err(|e| format!("`auto` or {e}"))
}

#[derive(Serialize)]
struct DeblurReport {
    velocity: f64,
    estimated: bool,
    margin: usize,
    width: usize,
    height: usize,
    out: String,
}

/// Runs `photonlab deblur`.
pub fn run(a: DeblurArgs) -> CliResult {
    let mut outputs = Outputs::new();
    crate::common::input_file(&mut outputs, "input", &a.input)?;
    code_input(&mut outputs, &a.code);
    let out = outputs.file("out", &a.out, Kind::Image)?;
    let named = resolve_code(&a.code, a.dt)?;
    let (img, input_format) = load_image("--input", &a.input, None)?;
    let format = match photonlab_io::extension(&a.out)?.as_str() {
        "tif" | "tiff" => SampleFormat::F32,
        _ if input_format == SampleFormat::F32 => SampleFormat::U16,
        _ => input_format,
    };
    check_holds("--out", &a.out, img.channels(), format)?;
    let (velocity, estimated) = match a.velocity {
        VelocityArg::Given(v) => (v, false),
        VelocityArg::Auto => {
            let rows = a.direction.along_rows(img.clone());
            (
                estimate_velocity(
                    &rows,
                    &named.code,
                    EstimateOptions::with_range(a.range.0, a.range.1),
                )?
                .velocity,
                true,
            )
        }
    };
    let mut cfg = DeblurConfig::new(named.code.clone(), velocity);
    cfg.direction = a.direction;
    cfg.filter = a.wiener.map_or(Filter::Inverse, Filter::Wiener);
    cfg.boundary = a.boundary;
    let restored = deblur(&img, &cfg).map_err(|e| match e {
        photonlab_flutter::FlutterError::Parameter {
            name: "velocity",
            reason,
        } if estimated => {
            CliError::usage(format!("the estimated velocity cannot be used: {reason}"))
        }
        other => other.into(),
    })?;
    outputs.write_image(out, &restored.image, format)?;
    outputs.commit()?;
    let report = DeblurReport {
        velocity,
        estimated,
        margin: restored.margin,
        width: restored.image.width(),
        height: restored.image.height(),
        out: a.out.display().to_string(),
    };
    if a.json {
        print_json(&report)?;
    } else {
        println!(
            "deblurred at v = {velocity:.4}{} ({} px cropped on each side); wrote {}",
            if estimated { " (estimated)" } else { "" },
            restored.margin,
            report.out
        );
    }
    Ok(())
}
