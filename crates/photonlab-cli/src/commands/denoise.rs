//! `photonlab denoise dct`: sliding-patch DCT hard thresholding (Yu & Sapiro), optionally
//! anisotropic for stripe residues (thesis Part II §5.2). Flags live here, referenced from
//! `args.rs`.

use crate::commands::nuc::{load_input, write_outputs, IoArgs};
use crate::error::CliResult;
use crate::output::print_json;
use clap::{Args, Subcommand};
use photonlab_nuc::{dct_denoise, estimate_sigma, Axis, DctConfig};

/// `photonlab denoise`.
#[derive(Debug, Args)]
#[command(after_help = "Examples:
  photonlab denoise dct --sigma 20 --input noisy.png --out denoised.png
  photonlab denoise dct --sigma 6 --patch 16 --input noisy.tiff --out denoised.tiff --json
  photonlab denoise dct --anisotropic 2 --axis columns --input mire.png --out clean.png   (sigma estimated)")]
pub struct DenoiseArgs {
    /// The denoiser.
    #[command(subcommand)]
    pub action: DenoiseAction,
}

/// The `denoise` subcommands.
#[derive(Debug, Subcommand)]
pub enum DenoiseAction {
    /// Sliding-patch DCT hard thresholding at 3σ (colour through the orthonormal 3-point transform).
    Dct(DctArgs),
}

/// `photonlab denoise dct`.
#[derive(Debug, Args)]
pub struct DctArgs {
    /// Noise standard deviation in the data's units (default: estimated, median |HH| / 0.6745).
    #[arg(long)]
    pub sigma: Option<f64>,
    /// Patch side.
    #[arg(long, default_value_t = 8, value_name = "8|16")]
    pub patch: usize,
    /// Stripe-threshold multiplier γ: coefficients varying only across --axis get γ·3σ.
    #[arg(long, value_name = "GAMMA")]
    pub anisotropic: Option<f32>,
    /// Input, output and axis flags, shared with `photonlab nuc` (the axis is the stripe
    /// direction for --anisotropic).
    #[command(flatten)]
    pub io: IoArgs,
}

/// Runs `photonlab denoise …`.
pub fn run(a: DenoiseArgs) -> CliResult {
    match a.action {
        DenoiseAction::Dct(d) => run_dct(d),
    }
}

fn run_dct(a: DctArgs) -> CliResult {
    let (image, format) = load_input(&a.io.input, a.io.raw)?;
    let (sigma, estimated) = match a.sigma {
        Some(s) => (s, false),
        None => (estimate_sigma(&image), true),
    };
    let axis: Axis = a.io.axis.into();
    let cfg = DctConfig {
        sigma: sigma as f32,
        patch: a.patch,
        anisotropy: a.anisotropic.map(|g| (axis, g)),
        ..DctConfig::new(sigma as f32)
    };
    let out = dct_denoise(&image, &cfg)?;
    write_outputs(&out, format, &a.io)?;
    #[derive(serde::Serialize)]
    struct Report {
        sigma: f64,
        sigma_estimated: bool,
        threshold: f64,
        patch: usize,
        anisotropic: Option<f32>,
        axis: Option<Axis>,
        width: usize,
        height: usize,
        channels: usize,
    }
    let r = Report {
        sigma,
        sigma_estimated: estimated,
        threshold: 3.0 * sigma,
        patch: a.patch,
        anisotropic: a.anisotropic,
        axis: a.anisotropic.map(|_| axis),
        width: image.width(),
        height: image.height(),
        channels: image.channels(),
    };
    if a.io.json {
        return print_json(&r);
    }
    println!(
        "DCT denoising {}x{} ({} plane(s)), {}x{} patches, sigma = {:.3} ({}), threshold {:.3}{}; wrote {}",
        r.width,
        r.height,
        r.channels,
        a.patch,
        a.patch,
        sigma,
        if estimated { "estimated" } else { "given" },
        r.threshold,
        a.anisotropic
            .map_or_else(String::new, |g| format!(", stripes along {axis} x{g}")),
        a.io.out.display()
    );
    Ok(())
}
