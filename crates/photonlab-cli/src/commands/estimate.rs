//! `photonlab estimate-velocity`: read the motion off a coded image (thesis VIII §4): the blur
//! axis, the speed and the sign, or one speed per band of lines (the data a velocity density
//! is learned from, ch. VII).

use crate::common::{closed, code_input, direction_parser, load_image, parse_range, DURATION};
use crate::error::CliResult;
use crate::print::{print_json, print_table};
use photonlab_app::output::{Kind, Outputs};
use photonlab_flutter::estimate::{
    estimate_motion, estimate_velocity_per_line, histogram_text, velocity_histogram,
    EstimateOptions, LineVelocity, MIN_CONTRAST,
};
use photonlab_flutter::{resolve_code, Direction};
use serde::Serialize;
use std::path::PathBuf;

/// `photonlab estimate-velocity`.
#[derive(Debug, clap::Args)]
#[command(
    after_help = "The code must oscillate in frequency (agrawal, random, accumulation, binary designs); smooth \
codes (sinc, mip, snapshot) are refused.

Without --direction both axes are scored and the one whose score curve has the clearer minimum
wins; the sign is read from the phase (the wrong sign scatters edges into the code's echoes and
raises the total variation). The confidence is the contrast of the minimum (the relative rise of
the score away from it); a curve with no clear minimum is an error, not a number.

--per-line FILE estimates one |v| per band of --lines-per-region lines along the axis
(--direction, default rows) and writes their histogram (bins of --bin-width, bands of contrast
below --min-contrast left out) as a density file `design --density file:FILE` reads.

Examples:
  photonlab simulate --code agrawal --velocity 1.3 --out sim
  photonlab estimate-velocity --input sim/acquired.png --code agrawal
  photonlab estimate-velocity --input sim/acquired.tiff --code agrawal --range 0.2:2 --json
  photonlab estimate-velocity --input sim/acquired.tiff --code agrawal --direction rows
  photonlab estimate-velocity --input sim/acquired.tiff --code agrawal --per-line lines.csv
  photonlab design --density file:lines.csv --exposure-factor 5"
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
    /// Blur direction [default: estimated from the image].
    #[arg(long, value_parser = direction_parser())]
    pub direction: Option<Direction>,
    /// Estimate one |v| per band of lines and write their histogram (velocity,weight) here.
    #[arg(long, value_name = "FILE")]
    pub per_line: Option<PathBuf>,
    /// Lines per band of --per-line, 1 to 100000 [default: 16].
    #[arg(long, requires = "per_line", value_parser = clap::value_parser!(u32).range(1..=100_000))]
    pub lines_per_region: Option<u32>,
    /// Histogram bin of --per-line, in [1e-6, 1e6] pixels per time unit [default: 0.05].
    #[arg(long, requires = "per_line", value_parser = closed(1e-6, 1e6))]
    pub bin_width: Option<f64>,
    /// Least contrast of a band kept by --per-line, in [0, 1] [default: 0.004].
    #[arg(long, requires = "per_line", value_parser = closed(0.0, 1.0))]
    pub min_contrast: Option<f64>,
    /// Print JSON (velocity, speed, direction, contrast, sign, spread, lines_used, curve; with
    /// --per-line: bands, histogram).
    #[arg(long)]
    pub json: bool,
}

#[derive(Serialize)]
struct MotionJson<'a> {
    /// Signed velocity along `direction`.
    velocity: f64,
    /// |v|.
    speed: f64,
    direction: Direction,
    direction_estimated: bool,
    contrast: f64,
    other_contrast: Option<f64>,
    sign_contrast: f64,
    sign_determined: bool,
    spread: f64,
    lines_used: usize,
    curve: &'a [[f64; 2]],
}

/// The `--per-line --json` output.
#[derive(Serialize)]
struct PerLineJson<'a> {
    direction: Direction,
    lines_per_region: u32,
    bin_width: f64,
    min_contrast: f64,
    bands: &'a [LineVelocity],
    histogram: Vec<[f64; 2]>,
    density_file: String,
}

/// Runs `photonlab estimate-velocity`.
pub fn run(a: EstimateArgs) -> CliResult {
    let mut outputs = Outputs::new();
    code_input(&mut outputs, &a.code);
    crate::common::input_file(&mut outputs, "input", &a.input)?;
    let per_line_out = a
        .per_line
        .as_ref()
        .map(|p| outputs.file("per_line", p, Kind::Text))
        .transpose()?;
    let named = resolve_code(&a.code, a.dt)?;
    let (img, _) = load_image("--input", &a.input, None)?;
    if let (Some(f), Some(path)) = (per_line_out, &a.per_line) {
        let lines_per_region = a.lines_per_region.unwrap_or(16);
        let bin_width = a.bin_width.unwrap_or(0.05);
        let min_contrast = a.min_contrast.unwrap_or(MIN_CONTRAST);
        let dir = a.direction.unwrap_or(Direction::Rows);
        let rows = dir.along_rows(img);
        let bands = estimate_velocity_per_line(
            &rows,
            &named.code,
            EstimateOptions::with_range(a.range.0, a.range.1),
            lines_per_region as usize,
        )?;
        let hist = velocity_histogram(&bands, bin_width, min_contrast)?;
        outputs.write(f, histogram_text(&hist).as_bytes())?;
        outputs.commit()?;
        if a.json {
            return print_json(&PerLineJson {
                direction: dir,
                lines_per_region,
                bin_width,
                min_contrast,
                bands: &bands,
                histogram: hist.iter().map(|&(v, w)| [v, w]).collect(),
                density_file: path.display().to_string(),
            });
        }
        println!(
            "|v| per band of {} lines along the {} ({} bands; contrast = confidence)",
            lines_per_region,
            dir.name(),
            bands.len()
        );
        let cells: Vec<Vec<String>> = bands
            .iter()
            .map(|b| {
                vec![
                    b.first_line.to_string(),
                    b.lines.to_string(),
                    b.lines_used.to_string(),
                    format!("{:.4}", b.velocity),
                    format!("{:.4}", b.contrast),
                ]
            })
            .collect();
        print_table(&["first line", "lines", "used", "|v|", "contrast"], &cells);
        println!(
            "histogram ({} bins of {}, bands with contrast >= {}) written to {}: use it with \
             `photonlab design --density file:{}`",
            hist.len(),
            bin_width,
            min_contrast,
            path.display(),
            path.display()
        );
        return Ok(());
    }
    outputs.commit()?;
    let e = estimate_motion(
        &img,
        &named.code,
        EstimateOptions::with_range(a.range.0, a.range.1),
        a.direction,
    )?;
    if a.json {
        return print_json(&MotionJson {
            velocity: e.velocity,
            speed: e.speed.velocity,
            direction: e.direction,
            direction_estimated: a.direction.is_none(),
            contrast: e.contrast,
            other_contrast: e.other_contrast,
            sign_contrast: e.sign_contrast,
            sign_determined: e.sign_determined,
            spread: e.speed.spread,
            lines_used: e.speed.lines_used,
            curve: &e.speed.curve,
        });
    }
    println!(
        "velocity {:.4} px/unit time (spread of per-line estimates {:.4}, {} lines)",
        e.speed.velocity, e.speed.spread, e.speed.lines_used
    );
    println!(
        "direction {} ({}), contrast {:.4}{}",
        e.direction.name(),
        if a.direction.is_none() {
            "estimated"
        } else {
            "given"
        },
        e.contrast,
        e.other_contrast
            .map_or_else(String::new, |c| format!(" (other axis {c:.4})"))
    );
    println!(
        "signed velocity {:+.4} ({}; sign contrast {:.4})",
        e.velocity,
        if e.sign_determined {
            "sign determined"
        } else {
            "sign undetermined: the code blurs +v and -v alike"
        },
        e.sign_contrast
    );
    Ok(())
}
