//! `photonlab estimate-velocity` and `photonlab deblur`: read the velocity off a coded image
//! (thesis VIII §4), then deconvolve it exactly as the simulator does.

use crate::commands::simulate::DirectionArg;
use crate::error::{CliError, CliResult};
use crate::output::print_json;
use photonlab_core::io::{read_image, write_image};
use photonlab_core::{Image, SampleFormat};
use photonlab_flutter::deconvolve::{deconvolve_rows, min_margin, Boundary, Filter};
use photonlab_flutter::estimate::{estimate_velocity, EstimateOptions, VelocityEstimate};
use photonlab_flutter::{resolve_code, Code};
use serde::Serialize;
use std::path::PathBuf;

fn parse_range(s: &str) -> CliResult<(f64, f64)> {
    let bad = || {
        CliError::usage(format!(
            "invalid --range {s}: expected VMIN:VMAX with 0 < VMIN < VMAX, e.g. 0.1:3"
        ))
    };
    let (a, b) = s.split_once(':').ok_or_else(bad)?;
    let (a, b): (f64, f64) = (
        a.trim().parse().map_err(|_| bad())?,
        b.trim().parse().map_err(|_| bad())?,
    );
    if a > 0.0 && b > a && b.is_finite() {
        Ok((a, b))
    } else {
        Err(bad())
    }
}

/// Runs the estimator over the `--range VMIN:VMAX` flag.
fn estimate(img: &Image, code: &Code, range: &str) -> CliResult<VelocityEstimate> {
    let (v_min, v_max) = parse_range(range)?;
    let opts = EstimateOptions {
        v_min,
        v_max,
        ..Default::default()
    };
    Ok(estimate_velocity(img, code, opts)?)
}

fn along_rows(img: Image, d: DirectionArg) -> Image {
    match d {
        DirectionArg::Rows => img,
        DirectionArg::Columns => img.transpose(),
    }
}

/// `photonlab estimate-velocity`.
#[derive(Debug, clap::Args)]
#[command(
    after_help = "The code must oscillate in frequency (agrawal, random, accumulation, binary designs); smooth \
codes (sinc, mip, snapshot) are refused.

Examples:
  photonlab simulate --code agrawal --velocity 1.3 --out sim
  photonlab estimate-velocity --input sim/acquired.png --code agrawal
  photonlab estimate-velocity --input frame.tiff --code random --range 0.2:2 --direction columns --json"
)]
pub struct EstimateArgs {
    /// The acquired (blurred, coded) image.
    #[arg(long)]
    pub input: PathBuf,
    /// The code the camera used: built-in name, file, or inline list.
    #[arg(long, allow_hyphen_values = true)]
    pub code: String,
    /// Slot length Δt.
    #[arg(long, default_value_t = 1.0)]
    pub dt: f64,
    /// Search range of |v|, VMIN:VMAX.
    #[arg(long, default_value = "0.1:3")]
    pub range: String,
    /// Blur direction.
    #[arg(long, value_enum, default_value = "rows")]
    pub direction: DirectionArg,
    /// Print JSON (velocity, spread, lines_used, curve).
    #[arg(long)]
    pub json: bool,
}

/// Runs `photonlab estimate-velocity`.
pub fn run_estimate(a: EstimateArgs) -> CliResult {
    let named = resolve_code(&a.code, a.dt)?;
    let img = along_rows(read_image(&a.input)?.image, a.direction);
    let e = estimate(&img, &named.code, &a.range)?;
    if a.json {
        print_json(&e)?;
    } else {
        println!(
            "velocity {:.4} px/unit time (spread of per-line estimates {:.4}, {} lines)",
            e.velocity, e.spread, e.lines_used
        );
    }
    Ok(())
}

/// `photonlab deblur`.
#[derive(Debug, clap::Args)]
#[command(
    after_help = "The restored image is the valid window: ⌈L|v|Δt⌉ pixels are cropped on each side along \
the blur (the FFT periodises), exactly as `photonlab simulate` does.

Examples:
  photonlab deblur --input sim/acquired.png --code agrawal --out restored.png
  photonlab deblur --input frame.tiff --code random --velocity 1.25 --wiener 1e-4 --out restored.tiff --json"
)]
pub struct DeblurArgs {
    /// The acquired image divided by ∫α (as `simulate` writes acquired.tiff / acquired.png).
    #[arg(long)]
    pub input: PathBuf,
    /// The code the camera used.
    #[arg(long, allow_hyphen_values = true)]
    pub code: String,
    /// Slot length Δt.
    #[arg(long, default_value_t = 1.0)]
    pub dt: f64,
    /// `auto` (estimate it first) or a velocity in pixels per unit time.
    #[arg(long, default_value = "auto", allow_hyphen_values = true)]
    pub velocity: String,
    /// Search range for `--velocity auto`.
    #[arg(long, default_value = "0.1:3")]
    pub range: String,
    /// Wiener regularisation K instead of the inverse filter.
    #[arg(long)]
    pub wiener: Option<f64>,
    /// Blur direction.
    #[arg(long, value_enum, default_value = "rows")]
    pub direction: DirectionArg,
    /// Output image (same bit depth as the input for integer formats; .tiff keeps floats).
    #[arg(long)]
    pub out: PathBuf,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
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

/// Deconvolves an acquisition blurred along rows (divided by ∫α, as `simulate` writes it) at
/// `velocity`; returns the valid window and the margin cropped on each side. Shared with the demo.
pub fn deblur_rows(
    img: &Image,
    code: &Code,
    velocity: f64,
    filter: Filter,
) -> CliResult<(Image, usize)> {
    let margin = min_margin(code, velocity);
    let (w, h) = (img.width(), img.height());
    if w < 2 * margin + 8 {
        return Err(CliError::usage(format!(
            "the image is {w} pixels along the blur; v = {velocity:.3} needs {margin} cropped on each side plus 8"
        )));
    }
    let inner = w - 2 * margin;
    // The acquisition was divided by ∫α for display: undo it so the filter sees ê = ûα̂.
    let integral: f64 = code.coeffs().iter().sum::<f64>() * code.dt();
    let scale = if integral.abs() > 1e-9 {
        integral as f32
    } else {
        1.0
    };
    let mut planes = Vec::new();
    for c in 0..img.channels() {
        let obs: Vec<f32> = img
            .plane(c)
            .chunks(w)
            .flat_map(|row| row[margin..w - margin].iter().map(|v| v * scale))
            .collect();
        planes.push(deconvolve_rows(
            &obs,
            inner,
            code,
            velocity,
            filter,
            Boundary::Mirror,
        )?);
    }
    Ok((Image::new(inner, h, planes)?, margin))
}

/// Runs `photonlab deblur`.
pub fn run_deblur(a: DeblurArgs) -> CliResult {
    let named = resolve_code(&a.code, a.dt)?;
    let loaded = read_image(&a.input)?;
    let img = along_rows(loaded.image, a.direction);
    let (velocity, estimated) = if a.velocity == "auto" {
        (estimate(&img, &named.code, &a.range)?.velocity, true)
    } else {
        let v: f64 = a.velocity.parse().map_err(|_| {
            CliError::usage(format!(
                "invalid --velocity {}: `auto` or a number",
                a.velocity
            ))
        })?;
        (v, false)
    };
    let filter = a.wiener.map_or(Filter::Inverse, Filter::Wiener);
    let (restored, margin) = deblur_rows(&img, &named.code, velocity, filter)?;
    let restored = along_rows(restored, a.direction);
    let format = match photonlab_core::io::extension(&a.out)?.as_str() {
        "tif" | "tiff" => SampleFormat::F32,
        _ if loaded.format == SampleFormat::F32 => SampleFormat::U16,
        _ => loaded.format,
    };
    write_image(&a.out, &restored, format)?;
    let report = DeblurReport {
        velocity,
        estimated,
        margin,
        width: restored.width(),
        height: restored.height(),
        out: a.out.display().to_string(),
    };
    if a.json {
        print_json(&report)?;
    } else {
        println!(
            "deblurred at v = {velocity:.4}{} ({margin} px cropped on each side); wrote {}",
            if estimated { " (estimated)" } else { "" },
            report.out
        );
    }
    Ok(())
}
