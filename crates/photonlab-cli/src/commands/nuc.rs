//! `photonlab nuc mire|admire|tvline|colstats|simulate`: single-frame infrared non-uniformity
//! correction (thesis Part II) and its simulator. The flags live here (referenced from
//! `args.rs`) so that the subcommand's flags and their validation stay together.

use crate::error::{CliError, CliResult};
use crate::output::{print_json, print_table};
use clap::{Args, Subcommand, ValueEnum};
use photonlab_core::io::{read_image, read_raw, write_image, RawSpec};
use photonlab_core::{Image, SampleFormat};
use photonlab_nuc::{
    admire, column_statistics, mire, simulate_nu, tv_line, tv_line_correction, AdmireConfig, Axis,
    MireConfig, Scale, SimulationConfig,
};
use std::path::{Path, PathBuf};

/// `photonlab nuc`.
#[derive(Debug, Args)]
#[command(after_help = "Examples:
  photonlab nuc mire --input assets/infrared/flir_t420.fff --out t420_mire.png --display t420_view.png
  photonlab nuc mire --input assets/infrared/megawave_infrared.img --axis rows --out mw.png --json
  photonlab nuc mire --input frame.raw --raw 640x512:u16le --s 2.5 --out frame_mire.tiff
  photonlab nuc admire --input assets/infrared/flir_t420.fff --out t420_admire.tiff --json
  photonlab nuc tvline --input assets/infrared/flir_t420.fff --out t420_tv.png
  photonlab nuc simulate --input assets/images/camera.png --strength 1 --seed 3 --noise 6 --out nu.png")]
pub struct NucArgs {
    /// The correction or the simulator.
    #[command(subcommand)]
    pub action: NucAction,
}

/// The `nuc` subcommands.
#[derive(Debug, Subcommand)]
pub enum NucAction {
    /// MIRE (thesis §4.3): per-column midway equalisation, scale chosen by least TV-line.
    Mire(MireArgs),
    /// ADMIRE (thesis §5): locally adaptive MIRE + anisotropic DCT denoising.
    Admire(AdmireArgs),
    /// Baseline: TV-line correction (thesis §6.1, MegaWave resthline), one offset per column.
    Tvline(BaselineArgs),
    /// Baseline: constant-statistics equalisation of every column's mean and standard deviation.
    Colstats(BaselineArgs),
    /// Simulates random monotone per-column nonlinearities plus noise; writes the ground truth too.
    Simulate(SimulateArgs),
    /// Video: per-frame MIRE/ADMIRE plus a temporal midway against flicker, streamed.
    Video(crate::commands::nuc_video::VideoArgs),
}

/// Which lines have their own transfer function.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum AxisArg {
    /// Vertical stripes (column readout, most uncooled cameras).
    Columns,
    /// Horizontal stripes (line-readout sensors).
    Rows,
}

impl From<AxisArg> for Axis {
    fn from(a: AxisArg) -> Axis {
        match a {
            AxisArg::Columns => Axis::Columns,
            AxisArg::Rows => Axis::Rows,
        }
    }
}

/// Input and output flags shared by every correction.
#[derive(Debug, Args)]
pub struct IoArgs {
    /// Input frame: .png, .tif/.tiff, .pgm, .fff (FLIR raw thermal block), .img (MegaWave), or any
    /// file with --raw.
    #[arg(long)]
    pub input: PathBuf,
    /// Read --input as a headerless raw frame WIDTHxHEIGHT:u8|u16le|u16be|f32le.
    #[arg(long, value_name = "WxH:TYPE")]
    pub raw: Option<RawSpec>,
    /// Output file (.png, .tif/.tiff, .pgm, .raw), written with the input's bit depth and range.
    #[arg(long)]
    pub out: PathBuf,
    /// Write 32-bit float samples (TIFF or raw) instead of the input's integer depth.
    #[arg(long)]
    pub float: bool,
    /// Also write a contrast-stretched 8-bit view for people (PNG).
    #[arg(long, value_name = "FILE")]
    pub display: Option<PathBuf>,
    /// Which lines carry their own transfer function.
    #[arg(long, value_enum, default_value = "columns")]
    pub axis: AxisArg,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// Scale flags of MIRE and ADMIRE.
#[derive(Debug, Args)]
pub struct ScaleArgs {
    /// `auto` (scan 0, s-step, …, s-max and keep the least TV-line) or a fixed scale in lines.
    #[arg(long, default_value = "auto", value_parser = parse_scale, value_name = "auto|S")]
    pub s: ScaleValue,
    /// Largest scale of the automatic scan.
    #[arg(long, default_value_t = 8.0)]
    pub s_max: f64,
    /// Step of the automatic scan.
    #[arg(long, default_value_t = 0.5)]
    pub s_step: f64,
}

impl ScaleArgs {
    fn scale(&self) -> Scale {
        match self.s {
            ScaleValue::Fixed(v) => Scale::Fixed(v),
            ScaleValue::Auto => Scale::Auto {
                s_max: self.s_max,
                s_step: self.s_step,
            },
        }
    }
}

/// The value of `--s`.
#[derive(Clone, Copy, Debug)]
pub enum ScaleValue {
    /// Automatic scan.
    Auto,
    /// A fixed scale in lines.
    Fixed(f64),
}

fn parse_scale(s: &str) -> Result<ScaleValue, String> {
    if s.eq_ignore_ascii_case("auto") {
        return Ok(ScaleValue::Auto);
    }
    s.parse::<f64>()
        .map(ScaleValue::Fixed)
        .map_err(|_| format!("{s:?}: use `auto` or a scale in lines, e.g. 2.5"))
}

/// `photonlab nuc mire`.
#[derive(Debug, Args)]
pub struct MireArgs {
    #[command(flatten)]
    #[allow(missing_docs)]
    pub io: IoArgs,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub scale: ScaleArgs,
    /// Relative TV-line decrease the automatic scan needs to leave the identity (s = 0);
    /// 0 is the thesis' literal argmin.
    #[arg(long, default_value_t = photonlab_nuc::mire::DEFAULT_MARGIN)]
    pub margin: f64,
}

/// `photonlab nuc admire`.
#[derive(Debug, Args)]
pub struct AdmireArgs {
    #[command(flatten)]
    #[allow(missing_docs)]
    pub io: IoArgs,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub scale: ScaleArgs,
    /// Noise standard deviation for the denoiser, in the data's units (default: estimated).
    #[arg(long)]
    pub sigma: Option<f64>,
    /// Stripe-threshold multiplier γ of the anisotropic denoiser (T_j = γ·3σ).
    #[arg(long, default_value_t = photonlab_nuc::admire::DEFAULT_GAMMA)]
    pub gamma: f32,
    /// Patch side of the adaptive step.
    #[arg(long, default_value_t = 8)]
    pub patch: usize,
    /// Step between patch positions of the adaptive step (larger is faster, 1 is best).
    #[arg(long, default_value_t = 1)]
    pub stride: usize,
    /// Skip the denoising step (adaptive MIRE only).
    #[arg(long)]
    pub no_denoise: bool,
    /// Patches choose among scales up to this multiple of the global s* ("inf": every scale,
    /// the thesis' literal rule, which alters clean images).
    #[arg(long, default_value_t = photonlab_nuc::admire::DEFAULT_CAP_FACTOR)]
    pub cap_factor: f64,
    /// Relative TV-line decrease a patch needs before it leaves the identity (s = 0).
    #[arg(long, default_value_t = photonlab_nuc::admire::DEFAULT_MARGIN)]
    pub margin: f64,
    /// Relative TV-line decrease the global scan needs to leave the identity (as `nuc mire
    /// --margin`; 0 is the thesis' literal argmin).
    #[arg(long, default_value_t = photonlab_nuc::mire::DEFAULT_MARGIN)]
    pub scan_margin: f64,
}

/// `photonlab nuc tvline|colstats`.
#[derive(Debug, Args)]
pub struct BaselineArgs {
    #[command(flatten)]
    #[allow(missing_docs)]
    pub io: IoArgs,
}

/// `photonlab nuc simulate`.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// The clean image (the ground truth).
    #[arg(long)]
    pub input: PathBuf,
    /// Read --input as a headerless raw frame WIDTHxHEIGHT:u8|u16le|u16be|f32le.
    #[arg(long, value_name = "WxH:TYPE")]
    pub raw: Option<RawSpec>,
    /// Strength of the non-uniformity (0 = none, 1 = clearly visible).
    #[arg(long, default_value_t = 1.0)]
    pub strength: f64,
    /// Random seed.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Gaussian noise standard deviation, in grey levels.
    #[arg(long, default_value_t = 0.0)]
    pub noise: f64,
    /// Poisson shot noise with this many photons per grey level.
    #[arg(long)]
    pub photons: Option<f64>,
    /// Correlation of the transfer functions of neighbouring lines, in [0, 1).
    #[arg(long, default_value_t = 0.0)]
    pub correlation: f64,
    /// Which lines get their own transfer function.
    #[arg(long, value_enum, default_value = "columns")]
    pub axis: AxisArg,
    /// The corrupted frame (quantised to the input's bit depth).
    #[arg(long)]
    pub out: PathBuf,
    /// Where to write the ground truth (default: OUT's name with `_truth` appended).
    #[arg(long)]
    pub truth: Option<PathBuf>,
    /// Print JSON instead of a summary.
    #[arg(long)]
    pub json: bool,
}

/// Runs `photonlab nuc …`.
pub fn run(a: NucArgs) -> CliResult {
    match a.action {
        NucAction::Mire(m) => run_mire(m),
        NucAction::Admire(m) => run_admire(m),
        NucAction::Tvline(b) => run_baseline(b, "tvline"),
        NucAction::Colstats(b) => run_baseline(b, "colstats"),
        NucAction::Simulate(s) => run_simulate(s),
        NucAction::Video(v) => crate::commands::nuc_video::run(v),
    }
}

/// Reads `--input` (by extension, or raw with `--raw`) and refuses NaN/Inf samples.
pub fn load_input(input: &Path, raw: Option<RawSpec>) -> CliResult<(Image, SampleFormat)> {
    let loaded = match raw {
        Some(spec) => read_raw(input, spec)?,
        None => read_image(input)?,
    };
    loaded.image.check_finite()?;
    Ok((loaded.image, loaded.format))
}

/// Writes the result with the input's depth (or f32 with `--float`) and the optional display view.
pub fn write_outputs(image: &Image, format: SampleFormat, io: &IoArgs) -> CliResult {
    let fmt = if io.float { SampleFormat::F32 } else { format };
    write_image(&io.out, image, fmt)?;
    if let Some(d) = &io.display {
        write_image(d, &image.stretched_to_u8_range(), SampleFormat::U8)?;
    }
    Ok(())
}

fn print_scan(tv_by_s: &[(f64, f64)], s_star: f64) {
    let rows: Vec<Vec<String>> = tv_by_s
        .iter()
        .map(|&(s, tv)| {
            vec![
                format!("{s}"),
                format!("{tv:.1}"),
                if s == s_star {
                    "<- s*".into()
                } else {
                    String::new()
                },
            ]
        })
        .collect();
    print_table(&["s", "TV-line", ""], &rows);
}

fn run_mire(a: MireArgs) -> CliResult {
    let (image, format) = load_input(&a.io.input, a.io.raw)?;
    let cfg = MireConfig {
        axis: a.io.axis.into(),
        scale: a.scale.scale(),
        margin: a.margin,
    };
    let r = mire(&image, &cfg)?;
    write_outputs(&r.image, format, &a.io)?;
    if a.io.json {
        return print_json(&r);
    }
    println!(
        "MIRE along {} on {}x{}: s* = {}, TV-line {:.1} -> {:.1}",
        r.axis, r.width, r.height, r.s_star, r.tv_before, r.tv_after
    );
    print_scan(&r.tv_by_s, r.s_star);
    println!("wrote {}", a.io.out.display());
    Ok(())
}

fn run_admire(a: AdmireArgs) -> CliResult {
    let (image, format) = load_input(&a.io.input, a.io.raw)?;
    let cfg = AdmireConfig {
        axis: a.io.axis.into(),
        scale: a.scale.scale(),
        patch: a.patch,
        stride: a.stride,
        denoise: !a.no_denoise,
        sigma: a.sigma,
        gamma: a.gamma,
        cap_factor: a.cap_factor,
        margin: a.margin,
        scan_margin: a.scan_margin,
        ..AdmireConfig::default()
    };
    let r = admire(&image, &cfg)?;
    write_outputs(&r.image, format, &a.io)?;
    if a.io.json {
        return print_json(&r);
    }
    println!(
        "ADMIRE along {} on {}x{}: global s* = {}, TV-line {:.1} -> {:.1}",
        r.axis, r.width, r.height, r.s_star, r.tv_before, r.tv_after
    );
    match r.sigma {
        Some(s) => println!(
            "denoised with sigma = {s:.3} ({}), gamma = {}",
            if r.sigma_estimated {
                "estimated"
            } else {
                "given"
            },
            cfg.gamma
        ),
        None => println!("denoising skipped"),
    }
    let rows: Vec<Vec<String>> = r
        .s_histogram
        .iter()
        .map(|&(s, n)| vec![format!("{s}"), n.to_string()])
        .collect();
    print_table(&["s", "patches"], &rows);
    println!("wrote {}", a.io.out.display());
    Ok(())
}

/// The JSON of the baselines.
#[derive(serde::Serialize)]
struct BaselineReport {
    method: &'static str,
    tv_before: f64,
    tv_after: f64,
    axis: Axis,
    width: usize,
    height: usize,
}

fn run_baseline(b: BaselineArgs, method: &'static str) -> CliResult {
    let (image, format) = load_input(&b.io.input, b.io.raw)?;
    let axis: Axis = b.io.axis.into();
    let out = match method {
        "tvline" => tv_line_correction(&image, axis)?,
        _ => column_statistics(&image, axis)?,
    };
    write_outputs(&out, format, &b.io)?;
    let r = BaselineReport {
        method,
        tv_before: tv_line(&image, axis),
        tv_after: tv_line(&out, axis),
        axis,
        width: image.width(),
        height: image.height(),
    };
    if b.io.json {
        return print_json(&r);
    }
    println!(
        "{method} along {} on {}x{}: TV-line {:.1} -> {:.1}; wrote {}",
        r.axis,
        r.width,
        r.height,
        r.tv_before,
        r.tv_after,
        b.io.out.display()
    );
    Ok(())
}

/// The default ground-truth path: `dir/stem_truth.ext`.
fn truth_path(out: &Path) -> PathBuf {
    let stem = out
        .file_stem()
        .map_or_else(|| "out".into(), |s| s.to_string_lossy().into_owned());
    let name = match out.extension() {
        Some(e) => format!("{stem}_truth.{}", e.to_string_lossy()),
        None => format!("{stem}_truth"),
    };
    out.with_file_name(name)
}

fn run_simulate(a: SimulateArgs) -> CliResult {
    let (image, format) = load_input(&a.input, a.raw)?;
    let cfg = SimulationConfig {
        strength: a.strength,
        seed: a.seed,
        axis: a.axis.into(),
        noise_sigma: a.noise,
        photons_per_level: a.photons,
        correlation: a.correlation,
    };
    let sim = simulate_nu(&image, format, &cfg)?;
    let truth = a.truth.clone().unwrap_or_else(|| truth_path(&a.out));
    if truth == a.out {
        return Err(CliError::usage("--truth must differ from --out"));
    }
    write_image(&a.out, &sim.corrupted, format)?;
    write_image(&truth, &sim.truth, format)?;
    #[derive(serde::Serialize)]
    struct Report<'a> {
        corrupted: &'a Path,
        truth: &'a Path,
        strength: f64,
        seed: u64,
        noise: f64,
        axis: Axis,
        clipped: usize,
        width: usize,
        height: usize,
    }
    let r = Report {
        corrupted: &a.out,
        truth: &truth,
        strength: a.strength,
        seed: a.seed,
        noise: a.noise,
        axis: cfg.axis,
        clipped: sim.clipped,
        width: image.width(),
        height: image.height(),
    };
    if a.json {
        return print_json(&r);
    }
    println!(
        "simulated NU (strength {}, seed {}, noise {}) along {}: wrote {} and ground truth {} ({} samples clipped)",
        a.strength,
        a.seed,
        a.noise,
        r.axis,
        a.out.display(),
        truth.display(),
        sim.clipped
    );
    Ok(())
}
