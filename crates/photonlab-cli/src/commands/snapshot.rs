//! `photonlab snapshot`: the best snapshot (Thm V.1.2), the ideal flutter gain (Cor VI.1.7) and
//! the snapshot blur sweep of Fig. V.A.2 measured on an image.

use crate::common::{closed, load_image, VELOCITY};
use crate::error::CliResult;
use crate::figures::{write_plot, Panel, Series};
use crate::print::{print_json, print_table};
use photonlab_app::output::{Kind, Outputs};
use photonlab_flutter::snapshot::blur_range;
use photonlab_flutter::snapshot_sweep::{snapshot_blur_sweep, BlurSweepPoint};
use photonlab_flutter::{best_snapshot, BestSnapshot};
use photonlab_io::{decode_image, DecodeLimits};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// The bundled default landscape (scikit-image's `camera`, CC0; see assets/LICENSES.md).
const DEFAULT_IMAGE: &[u8] = include_bytes!("../../../../assets/images/camera.png");

/// `photonlab snapshot`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Examples:
  photonlab snapshot
  photonlab snapshot --velocity 2.5 --json
  photonlab snapshot --sweep 0.3:1.8 --points 6
  photonlab snapshot --sweep 0.3:1.8 --input assets/images/moon.png --plot sweep.png --json

--sweep BMIN:BMAX simulates, at each of --points blurs b = |v|dt in [BMIN, BMAX], a snapshot of
exposure b/|v| on the image (Poisson photons at --snr, inverse filter, mirror boundary) and
prints the measured RMSE beside E(b) (Fig. V.A.2) and the theory's RMSE: a longer exposure
gathers more light but blurs more, and the RMSE is least near b* = 1.09 px (Thm V.1.2).")]
pub struct SnapshotArgs {
    /// Velocity v, pixels per time unit, 0 < |v| <= 1e6.
    #[arg(long, default_value_t = 1.0, value_parser = VELOCITY)]
    pub velocity: f64,
    /// Blur sweep BMIN:BMAX (pixels, 0 < BMIN < BMAX < 2) measured on --input.
    #[arg(long, value_name = "BMIN:BMAX", value_parser = parse_sweep)]
    pub sweep: Option<(f64, f64)>,
    /// Blurs of the sweep, 2 to 200 [default: 16].
    #[arg(long, requires = "sweep", value_parser = clap::value_parser!(u32).range(2..=200))]
    pub points: Option<u32>,
    /// Landscape of the sweep (PNG, TIFF, PGM). Default: the bundled camera image.
    #[arg(long, requires = "sweep")]
    pub input: Option<PathBuf>,
    /// SNR of a grey level 100 seen during one unit of time, in [1e-6, 1e9] (sweep only)
    /// [default: 100].
    #[arg(long, requires = "sweep", value_parser = closed(1e-6, 1e9))]
    pub snr: Option<f64>,
    /// Seed of the photon noise, the same at every blur (sweep only) [default: 0].
    #[arg(long, requires = "sweep")]
    pub seed: Option<u64>,
    /// Plot the measured and predicted RMSE and E(b) against the blur (.png or .svg).
    #[arg(long, value_name = "FILE", requires = "sweep")]
    pub plot: Option<PathBuf>,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// `--sweep BMIN:BMAX`.
fn parse_sweep(s: &str) -> Result<(f64, f64), String> {
    let bad = || "expected BMIN:BMAX with 0 < BMIN < BMAX < 2 pixels, e.g. 0.3:1.8".to_string();
    let (a, b) = s.split_once(':').ok_or_else(bad)?;
    let a: f64 = a.trim().parse().map_err(|_| bad())?;
    let b: f64 = b.trim().parse().map_err(|_| bad())?;
    if a > 0.0 && b > a && b < 2.0 {
        Ok((a, b))
    } else {
        Err(bad())
    }
}

/// The `--sweep --json` output.
#[derive(Serialize)]
struct SweepJson<'a> {
    input: String,
    velocity: f64,
    snr: f64,
    seed: u64,
    best: &'a BestSnapshot,
    points: &'a [BlurSweepPoint],
}

/// Runs `photonlab snapshot`.
pub fn run(a: SnapshotArgs) -> CliResult {
    if let Some(range) = a.sweep {
        return run_sweep(&a, range);
    }
    let b = best_snapshot(a.velocity)?;
    if a.json {
        return print_json(&b);
    }
    println!(
        "best snapshot at v = {} pixels per time unit (Thm V.1.2)",
        b.velocity
    );
    println!("  best blur |v|dt*      = {:.4} pixels", b.best_blur);
    println!("  best exposure dt*     = {:.6}", b.best_exposure);
    println!("  noise integral N*     = {:.6}", b.noise_integral);
    println!(
        "  SNR constant          = {:.4}  (SNR = C * int|u_hat| / sqrt(|v| ||u||_1))",
        b.snr_constant
    );
    println!(
        "  ideal flutter gain    = {:.4}  (alpha*(t) = sinc(tv), Cor VI.1.7; = 1/(2 pi C))",
        b.ideal_flutter_gain
    );
    Ok(())
}

fn run_sweep(a: &SnapshotArgs, (b_min, b_max): (f64, f64)) -> CliResult {
    let (points, snr, seed) = (
        a.points.unwrap_or(16),
        a.snr.unwrap_or(100.0),
        a.seed.unwrap_or(0),
    );
    let mut outputs = Outputs::new();
    if let Some(p) = &a.input {
        crate::common::input_file(&mut outputs, "input", p)?;
    }
    let plot_out = a
        .plot
        .as_ref()
        .map(|p| outputs.file("plot", p, Kind::Plot))
        .transpose()?;
    let (u, input) = match &a.input {
        Some(p) => (load_image("--input", p, None)?.0, p.display().to_string()),
        None => (
            decode_image(
                Path::new("camera.png"),
                DEFAULT_IMAGE,
                DecodeLimits::default(),
            )?
            .image,
            "bundled:camera.png".to_string(),
        ),
    };
    let best = best_snapshot(a.velocity)?;
    let blurs = blur_range(b_min, b_max, points as usize)?;
    let points = snapshot_blur_sweep(&u, &blurs, a.velocity, snr, seed)?;
    if let (Some(f), Some(p)) = (plot_out, &a.plot) {
        let xy = |g: fn(&BlurSweepPoint) -> f64| -> Vec<(f64, f64)> {
            points.iter().map(|q| (q.blur, g(q))).collect()
        };
        let rmse = Panel::new(
            format!(
                "snapshot RMSE on {input}, v = {}, SNR {} (best blur {:.3} px)",
                a.velocity, snr, best.best_blur
            ),
            "blur |v| dt (pixels)",
            "RMSE",
        )
        .with_zero()
        .with(Series::line("measured RMSE", xy(|q| q.rmse)))
        .with(Series::line("measured photon noise", xy(|q| q.noise_rmse)))
        .with(Series::line(
            "theory (Thm III.1.3)",
            xy(|q| q.predicted_rmse),
        ));
        let e = Panel::new(
            "E(b): the snapshot noise at unit speed (Fig. V.A.2)",
            "blur b (pixels)",
            "E(b)",
        )
        .with(Series::line("E(b)", xy(|q| q.noise_at_unit_speed)));
        write_plot(&outputs, f, p, &[rmse, e], (800, 320))?;
    }
    outputs.commit()?;
    if a.json {
        return print_json(&SweepJson {
            input,
            velocity: a.velocity,
            snr,
            seed,
            best: &best,
            points: &points,
        });
    }
    println!(
        "snapshot blur sweep on {input} at v = {}, SNR {}, seed {} (Fig. V.A.2; best blur {:.4} px)",
        a.velocity, snr, seed, best.best_blur
    );
    let cells: Vec<Vec<String>> = points
        .iter()
        .map(|q| {
            vec![
                format!("{:.4}", q.blur),
                format!("{:.4}", q.noise_at_unit_speed),
                format!("{:.3}", q.predicted_rmse),
                format!("{:.3}", q.rmse),
                format!("{:.3}", q.noise_rmse),
                format!("{:.3}", q.bias_rmse),
            ]
        })
        .collect();
    print_table(
        &[
            "blur",
            "E(b)",
            "theory RMSE",
            "RMSE",
            "photon noise",
            "bias",
        ],
        &cells,
    );
    if let Some(q) = points.iter().min_by(|x, y| x.rmse.total_cmp(&y.rmse)) {
        println!("least measured RMSE {:.3} at blur {:.4} px", q.rmse, q.blur);
    }
    if let Some(p) = &a.plot {
        println!("plot written to {}", p.display());
    }
    Ok(())
}
