//! `photonlab metrics`: RMSE, PSNR and their contrast-invariant versions between two images.

use crate::error::CliResult;
use crate::output::print_json;
use photonlab_core::io::read_image;
use photonlab_core::metrics::compare;
use std::path::PathBuf;

/// `photonlab metrics`.
#[derive(Debug, clap::Args)]
#[command(
    after_help = "RMSE^CI (thesis VIII §1.5) first equalises both images onto their midway histogram, so a \
global contrast change costs nothing.

Examples:
  photonlab metrics --reference clean.png --estimate restored.png
  photonlab metrics --reference a.tiff --estimate b.tiff --border 16 --peak 65535 --json"
)]
pub struct MetricsArgs {
    /// The reference (ground truth) image.
    #[arg(long)]
    pub reference: PathBuf,
    /// The image to evaluate (same size and channels).
    #[arg(long)]
    pub estimate: PathBuf,
    /// Pixels excluded on each side.
    #[arg(long, default_value_t = 0)]
    pub border: usize,
    /// Peak value of the PSNR.
    #[arg(long, default_value_t = 255.0)]
    pub peak: f64,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

/// Runs `photonlab metrics`.
pub fn run(a: MetricsArgs) -> CliResult {
    let r = read_image(&a.reference)?.image;
    let e = read_image(&a.estimate)?.image;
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
