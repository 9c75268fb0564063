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
}
