//! `photonlab snapshot`: the best snapshot (Thm V.1.2) and the ideal flutter gain (Cor VI.1.7).

use crate::common::VELOCITY;
use crate::error::CliResult;
use crate::print::print_json;
use photonlab_flutter::best_snapshot;

/// `photonlab snapshot`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Examples:
  photonlab snapshot
  photonlab snapshot --velocity 2.5 --json")]
pub struct SnapshotArgs {
    /// Velocity v, pixels per time unit, 0 < |v| <= 1e6.
    #[arg(long, default_value_t = 1.0, value_parser = VELOCITY)]
    pub velocity: f64,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Runs `photonlab snapshot`.
pub fn run(a: SnapshotArgs) -> CliResult {
    let b = best_snapshot(a.velocity)?;
    if a.json {
        return print_json(&b);
    }
    println!(
        "best snapshot at v = {} pixels per time unit (Thm V.1.2)",
        b.velocity
    );
    println!("  best blur |v|dt*      = {:.4} pixels", b.best_blur);
    println!("  best exposure dt*     = {:.6}", b.best_exposure);
    println!("  noise integral N*     = {:.6}", b.noise_integral);
    println!(
        "  SNR constant          = {:.4}  (SNR = C * int|u_hat| / sqrt(|v| ||u||_1))",
        b.snr_constant
    );
    println!(
        "  ideal flutter gain    = {:.4}  (alpha*(t) = sinc(tv), Cor VI.1.7; = 1/(2 pi C))",
        b.ideal_flutter_gain
    );
    Ok(())
}
