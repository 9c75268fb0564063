//! `photonlab simulate`: a flutter-shutter acquisition of an image with exact Poisson photons,
//! its deconvolution, and the error measured against the truth and the theory.

use crate::common::{
    boundary_parser, closed, code_input, direction_parser, load_image, DURATION, VELOCITY,
};
use crate::error::{CliError, CliResult};
use crate::print::{as_written, print_json};
use photonlab_app::output::Outputs;
use photonlab_core::{Image, SampleFormat};
use photonlab_flutter::deconvolve::{Boundary, Filter};
use photonlab_flutter::simulate::{
    acquire, simulate_runs, Direction, SimulationConfig, SimulationMetrics,
};
use photonlab_flutter::{acquired_view, resolve_code, ShutterKind};
use photonlab_io::{decode_image, encode_image, DecodeLimits};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// The bundled default landscape (scikit-image's `camera`, CC0; see assets/LICENSES.md).
const DEFAULT_IMAGE: &[u8] = include_bytes!("../../../../assets/images/camera.png");

/// `photonlab simulate`.
#[derive(Debug, clap::Args)]
#[command(
    after_help = "Margins: the FFT periodises, so ⌈L|v|Δt⌉ pixels (or --margin) are cropped on each side \
along the blur before deconvolution; errors are then measured on the interior, a further --interior pixels \
(default: the margin) away from each side. Both are reported in report.json (margin, interior_margin).

The default boundary is lsq: the rows are restored by least squares on the window they see, so the
RMSE is the photon noise of the theory (Thm III.1.3, `predicted_rmse`); --boundary mirror is the
thesis' half-sample mirror extension, whose boundary bias adds to it.

--acquire-only writes the acquisition alone (acquired.png, acquired.tiff, expected.tiff and
report.json) for any code, invertible or not: the accumulation companion of the two-image
scheme (ch. VIII §4) included.

Examples:
  photonlab simulate --code agrawal --velocity 1 --out sim/
  photonlab simulate --input assets/images/moon.png --code random --snr 50 --out sim --json
  photonlab simulate --code agrawal --boundary mirror --out sim
  photonlab simulate --code agrawal --analog --runs 5 --seed 10 --out sim
  photonlab simulate --code accumulation --acquire-only --out acc"
)]
pub struct SimulateArgs {
    /// Landscape image (PNG, TIFF, PGM; grey or RGB; 8/16-bit or float). Default: the bundled
    /// camera image.
    #[arg(long)]
    pub input: Option<PathBuf>,
    /// A built-in code name, a text file of numbers, or an inline list `1,0,1,1` (at most 4096
    /// slots).
    #[arg(long, allow_hyphen_values = true)]
    pub code: String,
    /// Velocity v in pixels per unit time, 0 < |v| <= 1e6 (the sign gives the direction of
    /// motion; |v| dt must be below 2).
    #[arg(long, default_value_t = 1.0, value_parser = VELOCITY)]
    pub velocity: f64,
    /// Slot length Δt, in (0, 1e6] time units.
    #[arg(long, default_value_t = 1.0, value_parser = DURATION)]
    pub dt: f64,
    /// SNR of a grey level 100 seen during one unit of time (photon scale λ² = K²/100), in
    /// [1e-6, 1e9]; the brightest pixel may collect at most 1e12 photons.
    #[arg(long, default_value_t = 100.0, value_parser = closed(1e-6, 1e9))]
    pub snr: f64,
    /// Analog flutter shutter (gains in [0, 1], one Poisson draw per pixel) instead of numerical.
    #[arg(long)]
    pub analog: bool,
    /// Blur direction.
    #[arg(long, default_value = "rows", value_parser = direction_parser())]
    pub direction: Direction,
    /// Seed of the photon noise (the output is identical for a seed, whatever --threads).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Wiener regularisation K (relative to ‖α‖₁²), in [0, 1e6], instead of the plain inverse
    /// filter.
    #[arg(long, value_parser = closed(0.0, 1e6))]
    pub wiener: Option<f64>,
    /// Boundary treatment of the deconvolution.
    #[arg(long, default_value = "lsq", value_parser = boundary_parser())]
    pub boundary: Boundary,
    /// Pixels cropped on each side along the blur (at least ⌈L|v|Δt⌉, the default; the image
    /// must keep 8 pixels plus the interior margins).
    #[arg(long)]
    pub margin: Option<usize>,
    /// Further pixels excluded from the error measurement on each side (default: the margin).
    #[arg(long)]
    pub interior: Option<usize>,
    /// Repeat with seeds seed..seed+N−1, 1 to 10000 runs, and report the mean and standard
    /// deviation.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..=10_000))]
    pub runs: u64,
    /// Simulate the acquisition only (no deconvolution): any code, e.g. accumulation.
    #[arg(long, conflicts_with_all = ["wiener", "margin", "interior", "boundary"])]
    pub acquire_only: bool,
    /// Output directory (written atomically: it appears complete or not at all).
    #[arg(long)]
    pub out: PathBuf,
    /// Print the report as JSON.
    #[arg(long)]
    pub json: bool,
}

#[derive(Serialize)]
struct Report {
    input: String,
    width: usize,
    height: usize,
    code: String,
    kind: ShutterKind,
    velocity: f64,
    dt: f64,
    snr: f64,
    seed: u64,
    rmse: f64,
    psnr: f64,
    rmse_ci: f64,
    psnr_ci: f64,
    predicted_rmse: f64,
    noise_rmse: f64,
    bias_rmse: f64,
    boundary: Boundary,
    margin: usize,
    interior_margin: usize,
    runs: u64,
    /// Standard deviations over the runs (present when --runs > 1).
    #[serde(skip_serializing_if = "Option::is_none")]
    std: Option<SimulationMetrics>,
}

fn load_input(input: &Option<PathBuf>) -> CliResult<(Image, SampleFormat, String)> {
    match input {
        Some(p) => {
            let (image, format) = load_image("--input", p, None)?;
            Ok((image, format, p.display().to_string()))
        }
        None => {
            let l = decode_image(
                Path::new("camera.png"),
                DEFAULT_IMAGE,
                DecodeLimits::default(),
            )?;
            Ok((l.image, l.format, "bundled:camera.png".to_string()))
        }
    }
}

/// The PNG depth of the views: the input's (8 or 16 bits; a float landscape as 16-bit).
fn png_format(format: SampleFormat) -> SampleFormat {
    match format {
        SampleFormat::U8 => SampleFormat::U8,
        SampleFormat::U16 | SampleFormat::F32 => SampleFormat::U16,
    }
}

/// `--acquire-only`: one library call ([`acquire`]).
#[allow(clippy::too_many_arguments)]
fn run_acquire(
    a: &SimulateArgs,
    cfg: &SimulationConfig,
    u: &Image,
    format: SampleFormat,
    input: String,
    outputs: Outputs,
    out: photonlab_app::output::OutDir,
    code_name: String,
) -> CliResult {
    if a.runs > 1 {
        return Err(CliError::usage(
            "--runs with --acquire-only: the runs average error metrics, which an acquisition \
             alone has none of; pass --seed for another draw",
        ));
    }
    cfg.check_photon_scale(f64::from(u.min_max().1))?;
    let acq = acquire(u, cfg)?;
    let dir = outputs.dir_path(out).to_path_buf();
    let put = |name: &str, img: &Image, fmt: SampleFormat| -> CliResult {
        let p = dir.join(name);
        let bytes = encode_image(&p, img, fmt)?;
        std::fs::write(&p, bytes).map_err(|e| CliError::Failed(format!("{}: {e}", p.display())))
    };
    let view = acquired_view(&acq.acquired, &cfg.code)?;
    put("acquired.png", &view, png_format(format))?;
    put("acquired.tiff", &view, SampleFormat::F32)?;
    put(
        "expected.tiff",
        &acquired_view(&acq.expected, &cfg.code)?,
        SampleFormat::F32,
    )?;
    let report = AcquireReport {
        input,
        width: u.width(),
        height: u.height(),
        code: code_name,
        kind: cfg.kind,
        velocity: a.velocity,
        dt: a.dt,
        snr: a.snr,
        seed: a.seed,
        direction: cfg.direction,
        acquire_only: true,
        alpha_integral: cfg.code.integral(),
    };
    std::fs::write(
        dir.join("report.json"),
        serde_json::to_string_pretty(&report)?.as_bytes(),
    )
    .map_err(|e| CliError::Failed(format!("report.json: {e}")))?;
    outputs.commit()?;
    if a.json {
        return print_json(&report);
    }
    println!(
        "{} ({}) v={} dt={} SNR {}: acquisition only (no deconvolution); wrote {} \
         (acquired.png, acquired.tiff, expected.tiff, report.json)",
        report.code,
        report.kind.name(),
        as_written(report.velocity),
        as_written(report.dt),
        report.snr,
        a.out.display()
    );
    Ok(())
}

/// `report.json` of `--acquire-only`.
#[derive(Serialize)]
struct AcquireReport {
    input: String,
    width: usize,
    height: usize,
    code: String,
    kind: ShutterKind,
    velocity: f64,
    dt: f64,
    snr: f64,
    seed: u64,
    direction: Direction,
    acquire_only: bool,
    /// ∫α = Δt Σ α_k: the acquired view is the acquisition divided by it.
    alpha_integral: f64,
}

/// Runs `photonlab simulate`.
pub fn run(a: SimulateArgs) -> CliResult {
    let mut outputs = Outputs::new();
    if let Some(p) = &a.input {
        crate::common::input_file(&mut outputs, "input", p)?;
    }
    code_input(&mut outputs, &a.code);
    let out = outputs.dir("out", &a.out)?;
    let named = resolve_code(&a.code, a.dt)?;
    let (u, format, input) = load_input(&a.input)?;
    let cfg = SimulationConfig {
        code: named.code.clone(),
        velocity: a.velocity,
        kind: if a.analog {
            ShutterKind::Analog
        } else {
            ShutterKind::Numerical
        },
        snr: a.snr,
        seed: a.seed,
        direction: a.direction,
        boundary: a.boundary,
        filter: a.wiener.map_or(Filter::Inverse, Filter::Wiener),
        margin: a.margin,
        interior: a.interior,
    };
    if a.acquire_only {
        return run_acquire(&a, &cfg, &u, format, input, outputs, out, named.name);
    }
    // Refuse everything the theory or the image size forbids before any work or any file.
    cfg.validate(u.width(), u.height())?;
    cfg.check_photon_scale(f64::from(u.min_max().1))?;
    let bar = (a.runs > 1).then(|| crate::progress::bar(a.runs, "simulating"));
    let tick = |done: u64| {
        if let Some(b) = &bar {
            b.set_position(done);
        }
    };
    let stats = simulate_runs(&u, &cfg, a.runs, Some(&tick))?;
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let sim = &stats.first;
    // PNG views at the input's depth: a 16-bit landscape keeps 16-bit pictures (8-bit PNGs
    // would clip it to 255); a float landscape is shown as 16-bit.
    let png = png_format(format);
    let dir = outputs.dir_path(out).to_path_buf();
    let put = |name: &str, img: &Image, fmt: SampleFormat| -> CliResult {
        let p = dir.join(name);
        let bytes = encode_image(&p, img, fmt)?;
        std::fs::write(&p, bytes).map_err(|e| CliError::Failed(format!("{}: {e}", p.display())))
    };
    let acquired_view = acquired_view(&sim.acquired, &named.code)?;
    put("acquired.png", &acquired_view, png)?;
    // The same, unquantised: the input `photonlab deblur` and `estimate-velocity` expect.
    put("acquired.tiff", &acquired_view, SampleFormat::F32)?;
    put("restored.png", &sim.restored, png)?;
    let residual = sim.residual()?;
    put(
        "residual.png",
        &residual.stretched_to_u8_range(),
        SampleFormat::U8,
    )?;
    put("restored.tiff", &sim.restored, SampleFormat::F32)?;
    let (mean, std) = (stats.mean, stats.std);
    let report = Report {
        input,
        width: u.width(),
        height: u.height(),
        code: named.name,
        kind: cfg.kind,
        velocity: a.velocity,
        dt: a.dt,
        snr: a.snr,
        seed: a.seed,
        rmse: mean.rmse,
        psnr: mean.psnr,
        rmse_ci: mean.rmse_ci,
        psnr_ci: mean.psnr_ci,
        predicted_rmse: mean.predicted_rmse,
        noise_rmse: mean.noise_rmse,
        bias_rmse: mean.bias_rmse,
        boundary: cfg.boundary,
        margin: sim.margin,
        interior_margin: sim.interior,
        runs: a.runs,
        std: (a.runs > 1).then_some(std),
    };
    std::fs::write(
        dir.join("report.json"),
        serde_json::to_string_pretty(&report)?.as_bytes(),
    )
    .map_err(|e| CliError::Failed(format!("report.json: {e}")))?;
    outputs.commit()?;
    let dir = &a.out;
    if a.json {
        print_json(&report)?;
    } else if let Some(sd) = &report.std {
        println!(
            "{} ({}) v={} dt={} SNR {}, mean ± standard deviation over {} runs (seeds {}..{}): RMSE {:.3} ± {:.3} (PSNR {:.2} ± {:.2} dB), RMSE^CI {:.3} ± {:.3}; photon noise {:.3} ± {:.3} vs theory {:.3}; bias {:.3} ± {:.3}",
            report.code, report.kind.name(), as_written(report.velocity), as_written(report.dt), report.snr, report.runs,
            a.seed, a.seed.wrapping_add(a.runs - 1),
            report.rmse, sd.rmse, report.psnr, sd.psnr, report.rmse_ci, sd.rmse_ci,
            report.noise_rmse, sd.noise_rmse, report.predicted_rmse, report.bias_rmse, sd.bias_rmse
        );
    } else {
        println!(
            "{} ({}) v={} dt={} SNR {}: RMSE {:.3} (PSNR {:.2} dB), RMSE^CI {:.3}; photon noise {:.3} vs theory {:.3}; bias {:.3}",
            report.code, report.kind.name(), as_written(report.velocity), as_written(report.dt), report.snr,
            report.rmse, report.psnr, report.rmse_ci, report.noise_rmse, report.predicted_rmse, report.bias_rmse
        );
        println!(
            "margins: {} px cropped, {} px interior border; wrote {}{}",
            report.margin,
            report.interior_margin,
            dir.display(),
            if a.runs > 1 {
                " (the images are those of the first run)"
            } else {
                ""
            }
        );
    }
    Ok(())
}
