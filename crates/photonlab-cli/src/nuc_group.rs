//! The `photonlab nuc` group: its subcommands and their dispatch. The single-frame commands
//! live in `commands/nuc.rs`, the video one in `commands/nuc_video.rs`; this module joins them
//! so that neither command module imports the other.

use crate::commands::nuc::{
    run_admire, run_baseline, run_mire, run_sigma, run_simulate, run_stripes, AdmireArgs,
    BaselineArgs, MireArgs, SigmaArgs, SimulateArgs, StripesArgs,
};
use crate::commands::nuc_video::{self, VideoArgs};
use crate::error::CliResult;
use clap::{Args, Subcommand};
use photonlab_nuc::BaselineMethod;

/// `photonlab nuc`.
#[derive(Debug, Args)]
#[command(after_help = "Examples:
  photonlab nuc mire --input assets/infrared/flir_t420.fff --out t420_mire.png --display t420_view.png
  photonlab nuc mire --input assets/infrared/megawave_infrared.img --axis rows --out mw.png --json
  photonlab nuc mire --input frame.raw --raw 640x512:u16le --s 2.5 --out frame_mire.tiff
  photonlab nuc admire --input assets/infrared/flir_t420.fff --out t420_admire.tiff --json
  photonlab nuc tvline --input assets/infrared/flir_t420.fff --out t420_tv.png
  photonlab nuc simulate --input assets/images/camera.png --strength 1 --seed 3 --noise 6 --out nu.png
  photonlab nuc sigma --input nu.png --json
  photonlab nuc stripes --input assets/infrared/flir_t420.fff --json")]
pub struct NucArgs {
    /// The correction or the simulator.
    #[command(subcommand)]
    pub action: NucAction,
}

/// The `nuc` subcommands.
#[derive(Debug, Subcommand)]
pub enum NucAction {
    /// MIRE (thesis §4.3): per-column midway equalisation, scale chosen by least TV-line.
    #[command(after_help = "Examples:
  photonlab nuc mire --input assets/infrared/flir_t420.fff --out t420_mire.png --display t420_view.png
  photonlab nuc mire --input assets/infrared/megawave_infrared.img --axis rows --out mw.png --json
  photonlab nuc mire --input frame.raw --raw 640x512:u16le --s 2.5 --out frame_mire.tiff
  photonlab nuc mire --input assets/infrared/flir_t420.fff --temperature --out t420_mire_celsius.tiff
  photonlab nuc mire --input frames --out frames_mire --jobs 2

With --temperature the raw counts are corrected, then converted with the file's
calibration: stripes are a property of the counts, never destripe temperatures.
With a folder --input (a directory or a pattern), --out is a directory.")]
    Mire(MireArgs),
    /// ADMIRE (thesis §5): locally adaptive MIRE + anisotropic DCT denoising. The default
    /// adaptive rule is column-strip ADMIRE (a variant of the thesis' rule); `--rule
    /// thesis` is §5.1 as written.
    #[command(after_help = "Examples:
  photonlab nuc admire --input assets/infrared/flir_t420.fff --out t420_admire.tiff --json
  photonlab nuc admire --input nu.png --sigma 6 --out nu_admire.png --display nu_admire_view.png
  photonlab nuc admire --input assets/infrared/flir_t420.fff --no-denoise --stride 4 --out t420_fast.tiff
  photonlab nuc admire --input nu.png --rule thesis --no-denoise --out nu_thesis.png --json
  photonlab nuc admire --input nu.png --patch 48 --margin 0.01 --out nu_a48.png
  photonlab nuc admire --input assets/infrared/flir_t420.fff --temperature --unit K --emissivity 0.9 --out t420_admire_k.tiff --json")]
    Admire(AdmireArgs),
    /// Baseline: TV-line correction (thesis §6.1, MegaWave resthline), one offset per column.
    #[command(after_help = "Examples:
  photonlab nuc tvline --input assets/infrared/flir_t420.fff --out t420_tv.png
  photonlab nuc tvline --input assets/infrared/megawave_infrared.img --axis rows --out mw_tv.png --json
  photonlab nuc tvline --input 'frames/f0*.png' --out tv_frames --skip-existing --json")]
    Tvline(BaselineArgs),
    /// Baseline: constant-statistics equalisation of every column's mean and standard deviation.
    #[command(after_help = "Examples:
  photonlab nuc colstats --input assets/infrared/flir_t420.fff --out t420_cs.tiff
  photonlab nuc colstats --input nu.png --out nu_cs.png --json")]
    Colstats(BaselineArgs),
    /// Simulates random monotone per-column nonlinearities plus noise; writes the ground truth too.
    #[command(after_help = "Examples:
  photonlab nuc simulate --input assets/images/camera.png --strength 1 --seed 3 --noise 6 --out nu.png
  photonlab nuc simulate --input assets/images/moon.png --strength 0.5 --photons 20 --out moon_nu.png --truth moon_truth.png --json
  photonlab nuc simulate --input assets/images/camera.png --family drift --strength 2 --noise 4 --out nu_drift.png --json")]
    Simulate(SimulateArgs),
    /// Noise σ of one frame, robust to texture and to stripes (weak-texture patches, noise
    /// eigenvalues of their covariance, stripe directions projected out).
    #[command(after_help = "Examples:
  photonlab nuc sigma --input nu.png
  photonlab nuc sigma --input assets/infrared/flir_t420.fff --json
  photonlab nuc sigma --input noisy.png --patch 7 --confidence 0.99 --json")]
    Sigma(SigmaArgs),
    /// No-reference stripe measures of one frame: TV-line, the spectral stripe index (dB,
    /// about 0 without stripes) and the line coherence (about 0 without stripes, near 1 for
    /// strong ones; MIRE's identity test), for frames that have no ground truth.
    #[command(after_help = "Examples:
  photonlab nuc stripes --input assets/infrared/flir_t420.fff
  photonlab nuc stripes --input assets/infrared/megawave_infrared.img --axis rows --json")]
    Stripes(StripesArgs),
    /// Video: per-frame MIRE/ADMIRE plus a temporal midway against flicker, streamed.
    Video(VideoArgs),
}

/// Runs `photonlab nuc …`.
pub fn run(a: NucArgs) -> CliResult {
    match a.action {
        NucAction::Mire(m) => run_mire(m),
        NucAction::Admire(m) => run_admire(m),
        NucAction::Tvline(b) => run_baseline(b, BaselineMethod::TvLine),
        NucAction::Colstats(b) => run_baseline(b, BaselineMethod::ColumnStatistics),
        NucAction::Simulate(s) => run_simulate(s),
        NucAction::Sigma(s) => run_sigma(s),
        NucAction::Stripes(s) => run_stripes(s),
        NucAction::Video(v) => nuc_video::run(v),
    }
}
