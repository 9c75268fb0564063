//! Command-line flags (clap derive). Each subcommand's raw flags live here; the matching
//! `commands/*.rs` file validates them into one configuration and runs it.

use clap::{Parser, Subcommand};

/// photonlab: photon-limited imaging. Flutter-shutter (coded exposure) SNR theory, code
/// design, camera simulation and velocity estimation; infrared non-uniformity correction.
#[derive(Debug, Parser)]
#[command(name = "photonlab", version, about, long_about = None, propagate_version = true)]
pub struct Cli {
    /// Number of worker threads (results are identical whatever the number).
    #[arg(long, global = true)]
    pub threads: Option<usize>,

    /// The subcommand to run.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Flutter-shutter codes: list the built-in ones, or show one with its spectrum.
    Code(CodeArgs),
    /// SNR of a flutter-shutter code after deconvolution, relative to the best snapshot.
    Snr(SnrArgs),
    /// The best snapshot (Thm V.1.2): optimal exposure, SNR constant, ideal flutter gain.
    Snapshot(SnapshotArgs),
    /// A motion-invariant (accelerating) camera, analysed as an analog flutter shutter.
    MipCamera(MipCameraArgs),
    /// Infrared non-uniformity correction from one frame: MIRE, ADMIRE, baselines, simulator.
    Nuc(crate::commands::nuc::NucArgs),
    /// Image denoising: sliding-patch DCT thresholding.
    Denoise(crate::commands::denoise::DenoiseArgs),
    /// Simulate a flutter-shutter camera (exact Poisson photons), deconvolve, measure the error.
    Simulate(crate::commands::simulate::SimulateArgs),
    /// RMSE, PSNR and contrast-invariant RMSE^CI / PSNR^CI between two images.
    Metrics(crate::commands::metrics::MetricsArgs),
    /// Estimate the velocity from a coded image (thesis VIII §4).
    EstimateVelocity(crate::commands::estimate::EstimateArgs),
    /// Deblur a coded image, estimating the velocity if asked.
    Deblur(crate::commands::estimate::DeblurArgs),
    /// The optimal code for a velocity density (numerical, analog or binary), its gain and risk.
    Design(crate::commands::design::DesignArgs),
    /// Reverse engineering: the velocity density a code is optimal for (Algorithm 1).
    Reverse(crate::commands::reverse::ReverseArgs),
    /// The tour: everything above on the bundled data, as an offline HTML report with figures.
    Demo(DemoArgs),
}

// ---- the demo (issue 8) ----

/// `photonlab demo`.
#[derive(Debug, clap::Args)]
#[command(
    after_help = "Runs every part of photonlab on the bundled data (assets/) and writes:
  DIR/report.html   the visual report, readable offline (its figures are PNG files beside it)
  DIR/summary.json  its numbers: codes, simulations, designs, velocity_estimate, infrared

Sections: 1 codes and SNR, 2 simulator, 3 code design, 4 velocity estimation, 5 infrared NUC.
An existing DIR is replaced whole, so it must be empty or a previous photonlab output.

Examples:
  cargo run --release -- demo                  # from the repository; then open demo-out/report.html
  photonlab demo --quick --out /tmp/demo       # a 256x256 velocity crop, fewer designs: ~2 s
  photonlab demo --json > summary.json         # the numbers only, no progress bar
  photonlab demo --assets ~/photonlab/assets   # when run outside the repository"
)]
pub struct DemoArgs {
    /// Output directory (written atomically: it appears complete or not at all).
    #[arg(long, value_name = "DIR", default_value = "demo-out")]
    pub out: std::path::PathBuf,
    /// A 256x256 crop for the velocity estimation and fewer design cases; every section is
    /// still there.
    #[arg(long)]
    pub quick: bool,
    /// Print summary.json's content on standard output (and hide the progress bar).
    #[arg(long)]
    pub json: bool,
    /// The bundled data directory [default: the nearest assets/ with a LICENSES.md above the
    /// current directory, else the source tree's].
    #[arg(long, value_name = "DIR")]
    pub assets: Option<std::path::PathBuf>,
}

// ---- flutter shutter: code, snr, snapshot, mip-camera (issue 2) ----

/// `photonlab code`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Examples:
  photonlab code list
  photonlab code show agrawal --plot agrawal.png --spectrum agrawal.csv
  photonlab code show 1,0,1,1,0,1 --dt 0.5 --velocity 2 --json")]
pub struct CodeArgs {
    /// What to do.
    #[command(subcommand)]
    pub action: CodeAction,
}

/// `photonlab code list|show`.
#[derive(Debug, Subcommand)]
pub enum CodeAction {
    /// List the built-in codes (name, length, description).
    List {
        /// Print JSON instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// Show a code: coefficients, norms and |alpha_hat(v xi)| on [-pi, pi].
    Show(CodeShowArgs),
}

/// `photonlab code show`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Examples:
  photonlab code show sinc --plot sinc.svg
  photonlab code show my_code.txt --dt 0.5 --spectrum spectrum.csv
  photonlab code show 1,0,1,1 --json")]
pub struct CodeShowArgs {
    /// A built-in name (see `code list`), a text file of numbers, or an inline list `1,0,1,1`.
    #[arg(value_name = "NAME|FILE|LIST", allow_hyphen_values = true)]
    pub code: String,
    /// Slot length dt (time units).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub dt: f64,
    /// Velocity v (pixels per time unit) at which the spectrum |alpha_hat(v xi)| is shown.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub velocity: f64,
    /// Write a plot of the code and of its spectrum (.png or .svg).
    #[arg(long, value_name = "FILE")]
    pub plot: Option<std::path::PathBuf>,
    /// Write the spectrum as CSV (columns xi,abs_ft).
    #[arg(long, value_name = "FILE")]
    pub spectrum: Option<std::path::PathBuf>,
    /// Number of spectrum samples on [-pi, pi].
    #[arg(long, default_value_t = 513)]
    pub points: usize,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// `photonlab snr`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Examples:
  photonlab snr --all --velocity 1 --dt 1
  photonlab snr --code agrawal --analog --json
  photonlab snr --code my_code.txt --dt 0.5 --spectrum spectrum.csv

The gain is sqrt(N_best_snapshot(v) / N(code, v)), N the noise integral of the deconvolved
image (Thm III.1.3 numerical, Thm IV.1.2 analog); above 1 the code beats the best snapshot.")]
pub struct SnrArgs {
    /// A built-in name, a text file of numbers, or an inline list `1,0,1,1`.
    #[arg(
        long,
        value_name = "NAME|FILE|LIST",
        allow_hyphen_values = true,
        required_unless_present = "all",
        conflicts_with = "all"
    )]
    pub code: Option<String>,
    /// A table of every built-in code.
    #[arg(long)]
    pub all: bool,
    /// Velocity v (pixels per time unit).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub velocity: f64,
    /// Slot length dt (time units).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub dt: f64,
    /// Analog shutter (gains in [0, 1], noise factor ||alpha||_1) instead of numerical.
    #[arg(long)]
    pub analog: bool,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
    /// Write |alpha_hat(v xi)| on [-pi, pi] as CSV (columns xi,abs_ft).
    #[arg(long, value_name = "FILE", conflicts_with = "all")]
    pub spectrum: Option<std::path::PathBuf>,
}

/// `photonlab snapshot`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Examples:
  photonlab snapshot
  photonlab snapshot --velocity 2.5 --json")]
pub struct SnapshotArgs {
    /// Velocity v (pixels per time unit).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub velocity: f64,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// `photonlab mip-camera`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Examples:
  photonlab mip-camera --accel 1 --exposure 1 --velocity 1
  photonlab mip-camera --accel 10 --exposure 1 --velocity 1 --json
  photonlab mip-camera --accel 2 --exposure 3 --reference-velocity 1")]
pub struct MipCameraArgs {
    /// Camera acceleration a (pixels per time unit squared).
    #[arg(long, allow_negative_numbers = true)]
    pub accel: f64,
    /// Exposure time T.
    #[arg(long, allow_negative_numbers = true)]
    pub exposure: f64,
    /// Landscape velocity v at mid-exposure (pixels per time unit).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub velocity: f64,
    /// Speed the best snapshot is tuned for [default: |v|, or 1 when v = 0].
    #[arg(long, allow_negative_numbers = true)]
    pub reference_velocity: Option<f64>,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}
