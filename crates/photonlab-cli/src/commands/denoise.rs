//! `photonlab denoise dct`: sliding-patch DCT hard thresholding (Yu & Sapiro), optionally
//! anisotropic for stripe residues (thesis Part II §5.2). Its flags live here; the
//! input/output flags are the shared [`IoArgs`].

use crate::common::closed;
use crate::common::frame::IoArgs;
use crate::error::CliResult;
use crate::print::print_json;
use clap::{Args, Subcommand};
use photonlab_core::Image;
use photonlab_nuc::dct::{denoise_reported, DctReport, DctRequest};

/// `photonlab denoise`.
#[derive(Debug, Args)]
#[command(after_help = "Examples:
  photonlab denoise dct --sigma 20 --input noisy.png --out denoised.png
  photonlab denoise dct --sigma 6 --patch 16 --input noisy.tiff --out denoised.tiff --json
  photonlab denoise dct --anisotropic 2 --axis columns --input nu.png --out clean.png")]
pub struct DenoiseArgs {
    /// The denoiser.
    #[command(subcommand)]
    pub action: DenoiseAction,
}

/// The `denoise` subcommands.
#[derive(Debug, Subcommand)]
pub enum DenoiseAction {
    /// Sliding-patch DCT hard thresholding at 3σ (colour through the orthonormal 3-point transform).
    #[command(after_help = "Examples:
  photonlab denoise dct --sigma 20 --input noisy.png --out denoised.png
  photonlab denoise dct --sigma 6 --patch 16 --input noisy.tiff --out denoised.tiff --json
  photonlab denoise dct --anisotropic 2 --axis columns --input nu.png --out clean.png
  photonlab denoise dct --sigma 3 --input 'frames/*.png' --out denoised --jobs 2 --json

Without --sigma the noise level is estimated from the image.")]
    Dct(DctArgs),
}

/// `photonlab denoise dct`.
#[derive(Debug, Args)]
pub struct DctArgs {
    /// Noise standard deviation in the data's units, in [0, 1e9] (default: estimated from the
    /// weak-texture patches, robust to stripes; see `photonlab nuc sigma`).
    #[arg(long, value_parser = closed(0.0, 1e9))]
    pub sigma: Option<f64>,
    /// Patch side: 8 or 16.
    #[arg(long, default_value_t = 8, value_name = "8|16", value_parser = parse_patch)]
    pub patch: usize,
    /// Stripe-threshold multiplier γ in [0, 1000]: coefficients varying only across --axis
    /// get γ·3σ.
    #[arg(long, value_name = "GAMMA", value_parser = closed(0.0, 1000.0))]
    pub anisotropic: Option<f64>,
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

fn parse_patch(s: &str) -> Result<usize, String> {
    match s.trim() {
        "8" => Ok(8),
        "16" => Ok(16),
        _ => Err("expected 8 or 16".into()),
    }
}

/// Denoises one image (σ estimated from it unless given).
fn dct_one(image: &Image, a: &DctArgs) -> CliResult<(Image, DctReport)> {
    let request = DctRequest {
        sigma: a.sigma,
        patch: a.patch,
        anisotropic: a.anisotropic,
        axis: a.io.axis,
    };
    Ok(denoise_reported(image, &request)?)
}

fn run_dct(a: DctArgs) -> CliResult {
    if crate::folder::is_batch(&a.io.input) {
        return a.io.run_batch("dct", None, |image, _| {
            let (out, r) = dct_one(image, &a)?;
            Ok((out, serde_json::to_value(&r)?))
        });
    }
    let (image, planned) = a.io.open(None)?;
    let (out, r) = dct_one(&image, &a)?;
    planned.write(&out)?;
    if a.io.json {
        return print_json(&r);
    }
    let axis = a.io.axis;
    println!(
        "DCT denoising {}x{} ({} plane(s)), {}x{} patches, sigma = {:.3} ({}), threshold {:.3}{}; wrote {}",
        r.width,
        r.height,
        r.channels,
        a.patch,
        a.patch,
        r.sigma,
        if r.sigma_estimated { "estimated" } else { "given" },
        r.threshold,
        a.anisotropic
            .map_or_else(String::new, |g| format!(", stripes along {axis} x{g}")),
        a.io.out.display()
    );
    Ok(())
}
