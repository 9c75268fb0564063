//! `photonlab estimate-velocity`: read the velocity off a coded image (thesis VIII §4).

use crate::common::{code_input, load_image, DirectionArg, DURATION};
use crate::error::CliResult;
use crate::output::Outputs;
use crate::print::print_json;
use photonlab_flutter::estimate::{estimate_velocity, EstimateOptions};
use photonlab_flutter::resolve_code;
use std::path::PathBuf;

/// `photonlab estimate-velocity`.
#[derive(Debug, clap::Args)]
#[command(
    after_help = "The code must oscillate in frequency (agrawal, random, accumulation, binary designs); smooth \
codes (sinc, mip, snapshot) are refused.

Examples:
  photonlab simulate --code agrawal --velocity 1.3 --out sim
  photonlab estimate-velocity --input sim/acquired.png --code agrawal
  photonlab estimate-velocity --input sim/acquired.tiff --code agrawal --range 0.2:2 --json"
)]
pub struct EstimateArgs {
    /// The acquired (blurred, coded) image.
    #[arg(long)]
    pub input: PathBuf,
    /// The code the camera used: built-in name, file, or inline list.
    #[arg(long, allow_hyphen_values = true)]
    pub code: String,
    /// Slot length Δt, in (0, 1e6] time units.
    #[arg(long, default_value_t = 1.0, value_parser = DURATION)]
    pub dt: f64,
    /// Search range of |v|, VMIN:VMAX with 0 < VMIN < VMAX; the longest blur L·VMAX·Δt may
    /// not exceed the image along the blur.
    #[arg(long, default_value = "0.1:3", value_parser = parse_range, value_name = "VMIN:VMAX")]
    pub range: (f64, f64),
    /// Blur direction.
    #[arg(long, value_enum, default_value = "rows")]
    pub direction: DirectionArg,
    /// Print JSON (velocity, spread, lines_used, curve).
    #[arg(long)]
    pub json: bool,
}

/// `--range VMIN:VMAX`.
pub fn parse_range(s: &str) -> Result<(f64, f64), String> {
    let bad = || "expected VMIN:VMAX with 0 < VMIN < VMAX <= 1e6, e.g. 0.1:3".to_string();
    let (a, b) = s.split_once(':').ok_or_else(bad)?;
    let (a, b): (f64, f64) = (
        a.trim().parse().map_err(|_| bad())?,
        b.trim().parse().map_err(|_| bad())?,
    );
    if a > 0.0 && b > a && b <= crate::common::MAX_SPEED {
        Ok((a, b))
    } else {
        Err(bad())
    }
}

/// The estimator's options for `--range`.
pub fn options(range: (f64, f64)) -> EstimateOptions {
    EstimateOptions {
        v_min: range.0,
        v_max: range.1,
        ..Default::default()
    }
}

/// Runs `photonlab estimate-velocity`.
pub fn run(a: EstimateArgs) -> CliResult {
    let mut outputs = Outputs::new();
    code_input(&mut outputs, &a.code);
    let named = resolve_code(&a.code, a.dt)?;
    let (img, _) = load_image("--input", &a.input, None)?;
    let img = a.direction.along_rows(img);
    let e = estimate_velocity(&img, &named.code, options(a.range))?;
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
