//! One module per subcommand: its own clap flags, then validate, call the library, print or
//! write.

use crate::cli::Command;
use crate::error::CliResult;

pub mod code;
pub mod deblur;
pub mod denoise;
pub mod design;
pub mod estimate;
pub mod ir;
pub mod metrics;
pub mod mip_camera;
pub mod nuc;
pub mod nuc_video;
pub mod reverse;
pub mod simulate;
pub mod snapshot;
pub mod snr;

/// Runs one subcommand.
pub fn run(command: Command) -> CliResult {
    match command {
        Command::Code(a) => code::run(a),
        Command::Snr(a) => snr::run(a),
        Command::Snapshot(a) => snapshot::run(a),
        Command::MipCamera(a) => mip_camera::run(a),
        Command::Nuc(a) => nuc::run(a),
        Command::Ir(a) => ir::run(a),
        Command::Denoise(a) => denoise::run(a),
        Command::Simulate(a) => simulate::run(a),
        Command::Metrics(a) => metrics::run(a),
        Command::EstimateVelocity(a) => estimate::run(a),
        Command::Deblur(a) => deblur::run(a),
        Command::Design(a) => design::run(a),
        Command::Reverse(a) => reverse::run(a),
        Command::Demo(a) => crate::demo::run(a),
    }
}
