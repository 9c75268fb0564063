//! `photonlab metrics`: RMSE, PSNR and their contrast-invariant versions between two images.

use crate::common::{load_image, open_closed};
use crate::error::{CliError, CliResult};
use crate::print::print_json;
use photonlab_core::metrics::compare;
use std::path::PathBuf;

/// `photonlab metrics`.
#[derive(Debug, clap::Args)]
#[command(
    after_help = "RMSE^CI (thesis VIII §1.5) first equalises both images onto their midway histogram, so a \
global contrast change costs nothing.

Examples:
  photonlab metrics --reference assets/images/camera.png --estimate nu.png
  photonlab metrics --reference sim/restored.tiff --estimate sim/restored.png --border 16 --json"
)]
pub struct MetricsArgs {
    /// The reference (ground truth) image.
    #[arg(long)]
    pub reference: PathBuf,
    /// The image to evaluate (same size and channels).
    #[arg(long)]
    pub estimate: PathBuf,
    /// Pixels excluded on each side (less than half the smaller side).
    #[arg(long, default_value_t = 0)]
    pub border: usize,
    /// Peak value of the PSNR, in (0, 1e12] (255 for 8-bit data, 65535 for 16-bit).
    #[arg(long, default_value_t = 255.0, value_parser = open_closed(0.0, 1e12))]
    pub peak: f64,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

/// Runs `photonlab metrics`.
pub fn run(a: MetricsArgs) -> CliResult {
    let (r, _) = load_image("--reference", &a.reference, None)?;
    let (e, _) = load_image("--estimate", &a.estimate, None)?;
    if (r.width(), r.height()) != (e.width(), e.height()) {
        // The likeliest cause: a restoration cropped by the blur margin (simulate, deblur).
        return Err(CliError::usage(format!(
            "--reference {} is {}x{} but --estimate {} is {}x{}; compare images of the same \
             size (simulate and deblur crop their margin on each side along the blur: compare \
             with the matching crop, e.g. simulate's restored.tiff and restored.png)",
            a.reference.display(),
            r.width(),
            r.height(),
            a.estimate.display(),
            e.width(),
            e.height()
        )));
    }
    let m = compare(&r, &e, a.border, a.peak)?;
    if a.json {
        print_json(&m)?;
    } else {
        println!(
            "RMSE {:.4}  PSNR {:.2} dB  RMSE^CI {:.4}  PSNR^CI {:.2} dB",
            m.rmse, m.psnr, m.rmse_ci, m.psnr_ci
        );
    }
    Ok(())
}
