//! The top level of the command line: the global flags, the list of subcommands (each
//! defines its own flags in `commands/<name>.rs`), and how clap is configured.

use crate::commands;
use crate::error::CliResult;
use clap::{CommandFactory, Parser, Subcommand};

/// photonlab: photon-limited imaging. Flutter-shutter (coded exposure) SNR theory, code
/// design, camera simulation and velocity estimation; infrared non-uniformity correction.
#[derive(Debug, Parser)]
#[command(name = "photonlab", version, about, long_about = None, propagate_version = true)]
pub struct Cli {
    /// Number of worker threads, 1 to 4 per available core (results are identical whatever
    /// the number) [default: one per core].
    #[arg(long, global = true, value_name = "N", value_parser = crate::common::parse_threads)]
    pub threads: Option<usize>,

    /// The subcommand to run.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Flutter-shutter codes: list the built-in ones, or show one with its spectrum.
    Code(commands::code::CodeArgs),
    /// SNR of a flutter-shutter code after deconvolution, relative to the best snapshot.
    Snr(commands::snr::SnrArgs),
    /// The best snapshot (Thm V.1.2): optimal exposure, SNR constant, ideal flutter gain.
    Snapshot(commands::snapshot::SnapshotArgs),
    /// A motion-invariant (accelerating) camera, analysed as an analog flutter shutter.
    MipCamera(commands::mip_camera::MipCameraArgs),
    /// Infrared non-uniformity correction from one frame: MIRE, ADMIRE, baselines, simulator.
    Nuc(crate::nuc_group::NucArgs),
    /// Thermal cameras: a FLIR file's calibration, and its counts as temperatures.
    Ir(commands::ir::IrArgs),
    /// Image denoising: sliding-patch DCT thresholding.
    Denoise(commands::denoise::DenoiseArgs),
    /// Simulate a flutter-shutter camera (exact Poisson photons), deconvolve, measure the error.
    Simulate(commands::simulate::SimulateArgs),
    /// RMSE, PSNR and contrast-invariant RMSE^CI / PSNR^CI between two images.
    Metrics(commands::metrics::MetricsArgs),
    /// Estimate the velocity from a coded image (thesis VIII §4).
    EstimateVelocity(commands::estimate::EstimateArgs),
    /// Deblur a coded image, estimating the velocity if asked.
    Deblur(commands::deblur::DeblurArgs),
    /// The optimal code for a velocity density (numerical, analog or binary), its gain and risk.
    Design(commands::design::DesignArgs),
    /// Reverse engineering: the velocity density a code is optimal for (Algorithm 1).
    Reverse(commands::reverse::ReverseArgs),
    /// The tour: everything above on the bundled data, as an offline HTML report with figures.
    Demo(crate::demo::DemoArgs),
}

/// Runs one subcommand.
pub fn run(command: Command) -> CliResult {
    match command {
        Command::Code(a) => commands::code::run(a),
        Command::Snr(a) => commands::snr::run(a),
        Command::Snapshot(a) => commands::snapshot::run(a),
        Command::MipCamera(a) => commands::mip_camera::run(a),
        Command::Nuc(a) => crate::nuc_group::run(a),
        Command::Ir(a) => commands::ir::run(a),
        Command::Denoise(a) => commands::denoise::run(a),
        Command::Simulate(a) => commands::simulate::run(a),
        Command::Metrics(a) => commands::metrics::run(a),
        Command::EstimateVelocity(a) => commands::estimate::run(a),
        Command::Deblur(a) => commands::deblur::run(a),
        Command::Design(a) => commands::design::run(a),
        Command::Reverse(a) => commands::reverse::run(a),
        Command::Demo(a) => crate::demo::run(a),
    }
}

/// Lets every flag that takes a value accept a negative number after a space (`--s -1`),
/// so that a bad value is refused by its range check, not misread as an unknown flag.
fn negative_numbers(cmd: clap::Command) -> clap::Command {
    cmd.mut_args(|a| {
        if a.get_action().takes_values() {
            a.allow_negative_numbers(true)
        } else {
            a
        }
    })
    .mut_subcommands(negative_numbers)
}

/// The clap command as photonlab runs it: negative numbers allowed, and help printed with
/// its source line breaks (never re-wrapped, so a pasted example stays one command).
pub fn command() -> clap::Command {
    negative_numbers(Cli::command()).term_width(0)
}

/// The subcommand path the arguments name (`photonlab nuc mire`), for the help pointer.
fn command_path(args: &[String]) -> (String, clap::Command) {
    let mut cmd = command();
    let mut path = vec!["photonlab".to_string()];
    for a in args.iter().skip(1) {
        let next = cmd.find_subcommand(a).cloned();
        match next {
            Some(sub) => {
                path.push(a.clone());
                cmd = sub;
            }
            None if a.starts_with('-') => continue,
            None => {}
        }
    }
    (path.join(" "), cmd)
}

/// A clap error as one line: what is wrong, clap's tip if any, and which `--help` to read.
pub fn one_line(e: &clap::Error, args: &[String]) -> String {
    let (path, cmd) = command_path(args);
    if e.kind() == clap::error::ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
        let names: Vec<&str> = cmd
            .get_subcommands()
            .map(clap::Command::get_name)
            .filter(|n| *n != "help")
            .collect();
        return format!(
            "`{path}` needs a subcommand: {} (see `{path} --help`)",
            names.join(", ")
        );
    }
    let rendered = e.render().to_string();
    let mut parts = Vec::new();
    for line in rendered.lines() {
        let line = line.trim();
        if line.starts_with("Usage:") {
            break;
        }
        if line.is_empty() || line.starts_with("For more information") {
            continue;
        }
        parts.push(line.strip_prefix("error: ").unwrap_or(line).to_string());
    }
    let mut text = parts.join(" ");
    if text.ends_with(':') {
        text.pop();
    }
    format!("{text} (see `{path} --help`)")
}
