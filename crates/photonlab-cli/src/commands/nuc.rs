//! `photonlab nuc mire|admire|tvline|colstats|simulate|sigma|stripes|video`: single-frame
//! infrared non-uniformity correction (thesis Part II), its simulator, the no-reference
//! measures (noise σ, stripe index), and video NUC.

use crate::common::frame::IoArgs;
use crate::common::thermal::{
    corrected_temperatures, TemperatureReport, ThermalArgs, ThermalInput,
};
use crate::common::{
    closed, library, library_message, load_image, load_image_page, open_closed, COHERENCE, MARGIN,
};
use crate::error::{CliError, CliResult};
use crate::folder::is_batch;
use crate::print::{print_json, print_table};
use clap::Args;
use photonlab_app::output::{Kind, Outputs};
use photonlab_core::Image;
use photonlab_io::RawSpec;
use photonlab_nuc::admire::{parse_cap_factor, AdmireOverrides, PatchAlong};
use photonlab_nuc::mire::{ScaleChoice, DEFAULT_S_MAX, DEFAULT_S_STEP, MAX_SCALE};
use photonlab_nuc::{
    admire, baseline_reported, estimate_noise, estimate_sigma_mad, mire, simulate_nu_family,
    stripe_index, tv_line, AdmireConfig, AdmireResult, AdmireRule, Anchor, Axis, BaselineMethod,
    MireConfig, NoiseConfig, NoiseEstimate, NuFamily, Scale, SimulationConfig,
};
use serde::Serialize;
use serde_json::Value;
use std::path::{Path, PathBuf};

/// Corrects `image` with `correct` (which also returns the method's report); with
/// `thermal`, corrects the counts and returns their temperatures.
fn correct_frame<R>(
    image: &Image,
    thermal: Option<&ThermalInput>,
    correct: impl FnOnce(&Image) -> photonlab_nuc::Result<(Image, R)>,
) -> CliResult<(Image, R, Option<TemperatureReport>)> {
    let mut report = None;
    let run = |c: &Image| {
        let (out, r) = correct(c)?;
        report = Some(r);
        Ok(out)
    };
    let (out, t) = match thermal {
        Some(th) => {
            let (img, t) = corrected_temperatures(image, th, run)?;
            (img, Some(t))
        }
        None => (run(image)?, None),
    };
    let r = report.ok_or_else(|| CliError::Failed("the correction returned no report".into()))?;
    Ok((out, r, t))
}

/// A correction's JSON: its report with `method`, and `temperature` when converted.
fn report_value<T: Serialize>(
    method: &'static str,
    result: &T,
    temperature: Option<&TemperatureReport>,
) -> CliResult<Value> {
    let mut v = serde_json::to_value(WithMethod { method, result })?;
    if let (Some(t), Some(map)) = (temperature, v.as_object_mut()) {
        map.insert("temperature".into(), serde_json::to_value(t)?);
    }
    Ok(v)
}

/// Scale flags of MIRE and ADMIRE.
#[derive(Debug, Args)]
pub struct ScaleArgs {
    /// `auto` (scan 0, s-step, …, s-max and keep the least TV-line) or a fixed scale in lines,
    /// 0 to 1024.
    #[arg(long, default_value_t = ScaleChoice::default(), value_parser = library::<ScaleChoice>, value_name = "auto|S")]
    pub s: ScaleChoice,
    /// Largest scale of the automatic scan, in (0, 1024] lines.
    #[arg(long, default_value_t = DEFAULT_S_MAX, value_parser = open_closed(0.0, MAX_SCALE))]
    pub s_max: f64,
    /// Step of the automatic scan, in (0, 1024] lines (at most 1000 scales).
    #[arg(long, default_value_t = DEFAULT_S_STEP, value_parser = open_closed(0.0, MAX_SCALE))]
    pub s_step: f64,
}

impl ScaleArgs {
    /// The library's scale choice.
    pub fn scale(&self) -> Scale {
        self.s.scale(self.s_max, self.s_step)
    }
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
    /// Relative TV-line decrease the automatic scan needs to leave the identity (s = 0),
    /// in [0, 0.99]; 0 is the thesis' literal argmin.
    #[arg(long, default_value_t = photonlab_nuc::mire::DEFAULT_MARGIN, value_parser = MARGIN)]
    pub margin: f64,
    /// Least line coherence (the column pattern repeating along the columns, as stripes do and
    /// vertical objects do not) the automatic scan needs to leave the identity, in [0, 0.99];
    /// 0 turns the test off (the thesis' rule). The JSON reports the input's `line_coherence`.
    #[arg(long, default_value_t = photonlab_nuc::metrics::DEFAULT_COHERENCE, value_parser = COHERENCE)]
    pub coherence: f64,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub thermal: ThermalArgs,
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
    /// Noise standard deviation for the denoiser, in the data's units, in [0, 1e9]
    /// (default: estimated).
    #[arg(long, value_parser = closed(0.0, 1e9))]
    pub sigma: Option<f64>,
    /// Stripe-threshold multiplier γ of the anisotropic denoiser (T_j = γ·3σ), in [1e-6, 1000].
    #[arg(long, default_value_t = f64::from(photonlab_nuc::admire::DEFAULT_GAMMA), value_parser = closed(1e-6, 1000.0))]
    pub gamma: f64,
    /// The adaptive rule: `column-strip` (strips 32 lines wide and as long as the lines,
    /// scales s ≤ s*, s* kept unless another scale lowers the strip's TV-line by 2%), `thesis`
    /// (§5.1 as written: 8x8 patches, every scale, least patch TV-line, no margins) or `patch`
    /// (8x8 patches, s ≤ s*, the identity unless a 5% decrease). The flags below override the
    /// rule's values.
    #[arg(long, value_enum, default_value_t = AdmireRule::default())]
    pub rule: AdmireRule,
    /// Patch side of the adaptive step across the lines, 2 to 256 pixels (default: the
    /// rule's, 32 for column-strip, 8 otherwise).
    #[arg(long, value_parser = clap::value_parser!(u32).range(2..=256))]
    pub patch: Option<u32>,
    /// Patch extent along the lines: `full` (strips as long as the lines), `square` (the
    /// patch side) or 2 to 1000000 pixels (default: the rule's, full for column-strip).
    #[arg(long, value_parser = library::<PatchAlong>, value_name = "full|square|N")]
    pub patch_along: Option<PatchAlong>,
    /// The scale a patch keeps unless another lowers its TV-line by --margin: `global` (the
    /// global s*) or `identity` (s = 0) (default: the rule's, global for column-strip).
    #[arg(long, value_enum)]
    pub anchor: Option<Anchor>,
    /// Step between patch positions of the adaptive step, 1 to the patch side (larger is
    /// faster, 1 is best; a larger step would leave pixels uncovered).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=256))]
    pub stride: u32,
    /// Skip the denoising step (adaptive MIRE only).
    #[arg(long)]
    pub no_denoise: bool,
    /// Patches choose among scales up to this multiple of the global s*, in [0, 1e6] or `inf`
    /// (every scale, which alters clean images) (default: the rule's, 1 except for thesis).
    #[arg(long, value_parser = |s: &str| parse_cap_factor(s).map_err(|e| library_message(&e)))]
    pub cap_factor: Option<f64>,
    /// Relative TV-line decrease a patch needs before it leaves its anchor, in [0, 0.99]
    /// (default: the rule's, 0.02 for column-strip).
    #[arg(long, value_parser = MARGIN)]
    pub margin: Option<f64>,
    /// Relative TV-line decrease the global scan needs to leave the identity (as `nuc mire
    /// --margin`), in [0, 0.99]; 0 is the thesis' literal argmin (default: the rule's, 0.005
    /// except for thesis).
    #[arg(long, value_parser = MARGIN)]
    pub scan_margin: Option<f64>,
    /// Least line coherence the global scan needs to leave the identity (as `nuc mire
    /// --coherence`), in [0, 0.99]; 0 turns the test off (default: the rule's, 0.12 except
    /// for thesis).
    #[arg(long, value_parser = COHERENCE)]
    pub scan_coherence: Option<f64>,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub thermal: ThermalArgs,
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
    /// Strength of the non-uniformity, in [0, 10] (0 = none, 1 = clearly visible).
    #[arg(long, default_value_t = 1.0, value_parser = closed(0.0, 10.0))]
    pub strength: f64,
    /// Random seed.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Gaussian noise standard deviation, in grey levels, in [0, 1e6].
    #[arg(long, default_value_t = 0.0, value_parser = closed(0.0, 1e6))]
    pub noise: f64,
    /// Poisson shot noise with this many photons per grey level, in (0, 1e9] (the brightest
    /// pixel's mean count must stay below 1e12).
    #[arg(long, value_parser = open_closed(0.0, 1e9))]
    pub photons: Option<f64>,
    /// Correlation of the transfer functions of neighbouring lines, in [0, 0.99].
    #[arg(long, default_value_t = 0.0, value_parser = closed(0.0, 0.99))]
    pub correlation: f64,
    /// Which lines get their own transfer function.
    #[arg(long, value_enum, default_value = "columns")]
    pub axis: Axis,
    /// The family of transfer functions: `bowed` (gain, offset and a gamma-like bowing),
    /// `offset`, `gain-offset`, `gamma` (per-line gamma fixing black and white) or `drift`
    /// (slow gain and offset drift across the lines).
    #[arg(long, value_enum, default_value = "bowed")]
    pub family: NuFamily,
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

/// Input flags of the measures (no output image).
#[derive(Debug, Args)]
pub struct MeasureInput {
    /// Input frame: .png, .tif/.tiff, .pgm, .fff (FLIR raw thermal block), .img (MegaWave), or any
    /// file with --raw.
    #[arg(long)]
    pub input: PathBuf,
    /// Read --input as a headerless raw frame WIDTHxHEIGHT:u8|u16le|u16be|f32le.
    #[arg(long, value_name = "WxH:TYPE")]
    pub raw: Option<RawSpec>,
    /// The page of a multi-page TIFF --input, counted from 0.
    #[arg(long, value_name = "N", conflicts_with = "raw")]
    pub page: Option<usize>,
    /// Print JSON instead of a summary.
    #[arg(long)]
    pub json: bool,
}

impl MeasureInput {
    fn load(&self) -> CliResult<Image> {
        Ok(load_image_page("--input", &self.input, self.raw, self.page)?.0)
    }
}

/// `photonlab nuc sigma`.
#[derive(Debug, Args)]
pub struct SigmaArgs {
    #[command(flatten)]
    #[allow(missing_docs)]
    pub input: MeasureInput,
    /// Patch side N of the estimator, 3 to 16 pixels.
    #[arg(long, default_value_t = 6, value_parser = clap::value_parser!(u32).range(3..=16))]
    pub patch: u32,
    /// Step between patch positions, 1 to 64 (it grows on large frames so that at most
    /// 20000 patches are examined).
    #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u32).range(1..=64))]
    pub step: u32,
    /// Quantile of the pure-noise gradient energy above which a patch counts as textured, in
    /// [0.51, 0.999].
    #[arg(long, default_value_t = 0.95, value_parser = closed(0.51, 0.999))]
    pub confidence: f64,
}

/// `photonlab nuc stripes`.
#[derive(Debug, Args)]
pub struct StripesArgs {
    #[command(flatten)]
    #[allow(missing_docs)]
    pub input: MeasureInput,
    /// Which lines carry their own transfer function.
    #[arg(long, value_enum, default_value = "columns")]
    pub axis: Axis,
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

/// A library result with the method that produced it (every `nuc` JSON has `method`).
#[derive(Serialize)]
struct WithMethod<'a, T: Serialize> {
    method: &'static str,
    #[serde(flatten)]
    result: &'a T,
}

pub fn run_mire(a: MireArgs) -> CliResult {
    let thermal = a.thermal.options()?;
    let cfg = MireConfig {
        axis: a.io.axis,
        scale: a.scale.scale(),
        margin: a.margin,
        coherence: a.coherence,
    };
    let one = |image: &Image, th: Option<&ThermalInput>| {
        correct_frame(image, th, |c| {
            let mut r = mire(c, &cfg)?;
            Ok((r.image.take(), r))
        })
    };
    if is_batch(&a.io.input) {
        return a.io.run_batch("mire", thermal, |image, th| {
            let (out, r, t) = one(image, th)?;
            Ok((out, report_value("mire", &r, t.as_ref())?))
        });
    }
    let (image, planned) = a.io.open(thermal.as_ref())?;
    let (out, r, t) = one(&image, planned.thermal.as_ref())?;
    planned.write(&out)?;
    if a.io.json {
        return print_json(&report_value("mire", &r, t.as_ref())?);
    }
    println!(
        "MIRE along {} on {}x{}: s* = {}, TV-line {:.1} -> {:.1}",
        r.axis, r.width, r.height, r.s_star, r.tv_before, r.tv_after
    );
    print_scan(&r.tv_by_s, r.s_star);
    print_coherence(r.line_coherence, cfg.coherence);
    print_temperature(t.as_ref());
    println!("wrote {}", a.io.out.display());
    Ok(())
}

/// The line-coherence line of an automatic scan (nothing when it was not measured).
fn print_coherence(measured: Option<f64>, least: f64) {
    if let Some(c) = measured {
        if c < least {
            println!(
                "line coherence {c:.3} < {least}: no stripes repeating along the lines, the identity is kept (--coherence 0 turns the test off)"
            );
        } else {
            println!("line coherence {c:.3} (least {least})");
        }
    }
}

/// The temperature line of a `--temperature` run.
fn print_temperature(t: Option<&TemperatureReport>) {
    if let Some(t) = t {
        println!(
            "temperatures of the corrected counts: {} .. {} {} (emissivity {}, distance {} m){}",
            crate::print::opt(t.min, 3),
            crate::print::opt(t.max, 3),
            t.unit,
            t.parameters.emissivity,
            t.parameters.object_distance,
            crate::common::thermal::undefined_note(t.undefined_pixels)
        );
    }
}

pub fn run_admire(a: AdmireArgs) -> CliResult {
    let thermal = a.thermal.options()?;
    let overrides = AdmireOverrides {
        patch: a.patch.map(|p| p as usize),
        patch_along: a.patch_along,
        anchor: a.anchor,
        stride: Some(a.stride as usize),
        cap_factor: a.cap_factor,
        margin: a.margin,
        scan_margin: a.scan_margin,
        scan_coherence: a.scan_coherence,
        denoise: Some(!a.no_denoise),
        sigma: a.sigma,
        gamma: Some(a.gamma),
    };
    let cfg = AdmireConfig {
        axis: a.io.axis,
        scale: a.scale.scale(),
        ..overrides.apply(a.rule.config())
    };
    // The JSON: the rule actually run (the patch in pixels, clamped to the frame as the
    // library does), then the library's result, then the temperatures with --temperature.
    let rule = a.rule.name();
    let value = |r: &AdmireResult, t: Option<&TemperatureReport>| -> CliResult<Value> {
        let (patch, patch_along) = cfg.patch_extent(r.width, r.height);
        let report = AdmireReport {
            method: "admire",
            rule,
            patch,
            patch_along,
            anchor: cfg.anchor,
            margin: cfg.margin,
            cap_factor: cfg.cap_factor.is_finite().then_some(cfg.cap_factor),
            result: r,
        };
        let mut v = serde_json::to_value(report)?;
        if let (Some(t), Some(map)) = (t, v.as_object_mut()) {
            map.insert("temperature".into(), serde_json::to_value(t)?);
        }
        Ok(v)
    };
    let one = |image: &Image, th: Option<&ThermalInput>| {
        correct_frame(image, th, |c| {
            let mut r = admire(c, &cfg)?;
            Ok((r.image.take(), r))
        })
    };
    if is_batch(&a.io.input) {
        return a.io.run_batch("admire", thermal, |image, th| {
            let (out, r, t) = one(image, th)?;
            Ok((out, value(&r, t.as_ref())?))
        });
    }
    let (image, planned) = a.io.open(thermal.as_ref())?;
    let (out, r, t) = one(&image, planned.thermal.as_ref())?;
    planned.write(&out)?;
    if a.io.json {
        return print_json(&value(&r, t.as_ref())?);
    }
    println!(
        "ADMIRE along {} on {}x{}: global s* = {}, TV-line {:.1} -> {:.1}",
        r.axis, r.width, r.height, r.s_star, r.tv_before, r.tv_after
    );
    print_coherence(r.line_coherence, cfg.scan_coherence);
    let (patch, patch_along) = cfg.patch_extent(r.width, r.height);
    println!(
        "adaptive rule {}: {}x{} patches (across x along the lines), anchor {}, margin {}",
        rule,
        patch,
        patch_along,
        match cfg.anchor {
            Anchor::Global => "s*",
            Anchor::Identity => "s = 0",
        },
        cfg.margin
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
    print_temperature(t.as_ref());
    println!("wrote {}", a.io.out.display());
    Ok(())
}

/// The JSON of `nuc admire`: the rule actually run, then the library's result.
#[derive(Serialize)]
struct AdmireReport<'a> {
    method: &'static str,
    rule: &'static str,
    /// Patch side across the lines, in pixels (clamped to the frame).
    patch: usize,
    /// Patch extent along the lines, in pixels (clamped to the frame).
    patch_along: usize,
    anchor: Anchor,
    margin: f64,
    /// `null`: no cap (every scale).
    cap_factor: Option<f64>,
    #[serde(flatten)]
    result: &'a AdmireResult,
}

pub fn run_baseline(b: BaselineArgs, method: BaselineMethod) -> CliResult {
    let axis = b.io.axis;
    if is_batch(&b.io.input) {
        return b.io.run_batch(method.name(), None, |image, _| {
            let (out, r) = baseline_reported(image, method, axis)?;
            Ok((out, serde_json::to_value(&r)?))
        });
    }
    let (image, planned) = b.io.open(None)?;
    let (out, r) = baseline_reported(&image, method, axis)?;
    planned.write(&out)?;
    if b.io.json {
        return print_json(&r);
    }
    println!(
        "{} along {} on {}x{}: TV-line {:.1} -> {:.1}; wrote {}",
        r.method.name(),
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

pub fn run_simulate(a: SimulateArgs) -> CliResult {
    let mut outputs = Outputs::new();
    crate::common::input_file(&mut outputs, "input", &a.input)?;
    let truth = a.truth.clone().unwrap_or_else(|| truth_path(&a.out));
    let out = outputs.file("out", &a.out, Kind::Image)?;
    let truth_out = outputs.file("truth", &truth, Kind::Image)?;
    let (image, format) = load_image("--input", &a.input, a.raw)?;
    crate::common::check_holds("--out", &a.out, image.channels(), format)?;
    crate::common::check_holds("--truth", &truth, image.channels(), format)?;
    let cfg = SimulationConfig {
        strength: a.strength,
        seed: a.seed,
        axis: a.axis,
        noise_sigma: a.noise,
        photons_per_level: a.photons,
        correlation: a.correlation,
    };
    let family: NuFamily = a.family;
    let sim = simulate_nu_family(&image, format, &cfg, family)?;
    outputs.write_image(out, &sim.corrupted, format)?;
    outputs.write_image(truth_out, &sim.truth, format)?;
    outputs.commit()?;
    #[derive(Serialize)]
    struct Report<'a> {
        corrupted: &'a Path,
        truth: &'a Path,
        strength: f64,
        seed: u64,
        noise: f64,
        axis: Axis,
        family: &'static str,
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
        family: family.name(),
        clipped: sim.clipped,
        width: image.width(),
        height: image.height(),
    };
    if a.json {
        return print_json(&r);
    }
    println!(
        "simulated {} NU (strength {}, seed {}, noise {}) along {}: wrote {} and ground truth {} ({} samples clipped)",
        r.family,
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

pub fn run_sigma(a: SigmaArgs) -> CliResult {
    let image = a.input.load()?;
    let cfg = NoiseConfig {
        patch: a.patch as usize,
        step: a.step as usize,
        confidence: a.confidence,
        ..NoiseConfig::default()
    };
    let e = estimate_noise(&image, &cfg)?;
    #[derive(Serialize)]
    struct Report {
        method: &'static str,
        #[serde(flatten)]
        estimate: NoiseEstimate,
        /// The wavelet MAD estimator (median |HH| / 0.6745), which reads texture as noise.
        sigma_mad: f64,
        width: usize,
        height: usize,
        channels: usize,
    }
    let r = Report {
        method: "sigma",
        estimate: e,
        sigma_mad: estimate_sigma_mad(&image),
        width: image.width(),
        height: image.height(),
        channels: image.channels(),
    };
    if a.input.json {
        return print_json(&r);
    }
    println!(
        "noise sigma = {:.4} on {}x{} ({} of {} patches texture-free, {} iterations); \
         median |HH| / 0.6745 gives {:.4}",
        e.sigma, r.width, r.height, e.selected, e.patches, e.iterations, r.sigma_mad
    );
    Ok(())
}

pub fn run_stripes(a: StripesArgs) -> CliResult {
    let image = a.input.load()?;
    let axis = a.axis;
    let index = stripe_index(&image, axis)?;
    let coherence = photonlab_nuc::metrics::line_coherence(&image, axis)?;
    #[derive(Serialize)]
    struct Report {
        method: &'static str,
        axis: Axis,
        /// The spectral stripe ratio, dB (≈ 0 without stripes).
        stripe_index_db: f64,
        /// The line coherence (≈ 0 without stripes; `null`: frame too small).
        line_coherence: Option<f64>,
        tv_line: f64,
        width: usize,
        height: usize,
    }
    let r = Report {
        method: "stripes",
        axis,
        stripe_index_db: index,
        line_coherence: coherence,
        tv_line: tv_line(&image, axis),
        width: image.width(),
        height: image.height(),
    };
    if a.input.json {
        return print_json(&r);
    }
    println!(
        "stripes along {} on {}x{}: stripe index {:.2} dB (about 0 without stripes), line coherence {} (about 0 without stripes), TV-line {:.1}",
        r.axis,
        r.width,
        r.height,
        r.stripe_index_db,
        crate::print::opt(r.line_coherence, 3),
        r.tv_line
    );
    Ok(())
}
