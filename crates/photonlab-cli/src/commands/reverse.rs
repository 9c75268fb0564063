//! `photonlab reverse`: the velocity density a code is optimal for (thesis VII §2,
//! Algorithm 1 with (VII.5)).

use crate::error::{CliError, CliResult};
use crate::output::print_json;
use crate::plot::{write_file_atomic, write_plot, Panel, Series};
use clap::Args;
use photonlab_flutter::{resolve_code, reverse_engineer, ReverseEngineered};
use serde::Serialize;
use std::path::PathBuf;

/// `photonlab reverse`.
#[derive(Debug, Args)]
#[command(after_help = "Examples:
  photonlab reverse --code agrawal --json
  photonlab reverse --code snapshot --dt 1.0903 --plot snapshot_density.png
  photonlab reverse --code code.txt --dt 0.0384 --out density.csv

w(xi) = |alpha_hat(xi)|^4 and rho(v) = -v w'(pi v)/2 where non-negative (VII.5), normalised,
on |v| <= vmax (default 2/dt: beyond it no code can be inverted). `support` is the interval
carrying 99% of the mass, `mass_near_zero` the mass of |v| <= 0.05 vmax, and
`increasing_fraction` the fraction of 0 < xi < pi vmax where |alpha_hat| increases (0 for a
code optimal for some density, Thm VII.2.1). density.csv feeds `design --density file:`.")]
pub struct ReverseArgs {
    /// A built-in name, a text file of numbers, or an inline list `1,0,1,1`.
    #[arg(long, value_name = "NAME|FILE|LIST", allow_hyphen_values = true)]
    pub code: String,
    /// Slot length dt (time units).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub dt: f64,
    /// Analysed velocities |v| <= vmax [default: 2/dt].
    #[arg(long, allow_negative_numbers = true)]
    pub vmax: Option<f64>,
    /// Write the density as CSV (columns v,rho).
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Plot the density (.png or .svg).
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

#[derive(Serialize)]
struct ReverseJson<'a> {
    code: &'a str,
    dt: f64,
    support: [f64; 2],
    mass_near_zero: f64,
    increasing_fraction: f64,
}

/// The density plot's panels: rho(v) and log(1 + rho(v)) (thesis Fig. A.21). Shared with the demo.
pub fn density_panels(name: &str, dt: f64, r: &ReverseEngineered) -> Vec<Panel> {
    // A few thousand points draw the curve exactly; the density grid can be much finer.
    let step = (r.velocities.len() / 4000).max(1);
    let pts: Vec<(f64, f64)> = r
        .velocities
        .iter()
        .zip(&r.density)
        .step_by(step)
        .map(|(&v, &d)| (v, d))
        .collect();
    let log: Vec<(f64, f64)> = pts.iter().map(|&(v, d)| (v, d.ln_1p())).collect();
    let panel = Panel::new(
        format!("density for which {name} (dt = {dt}) is optimal (Algorithm 1, VII.5)"),
        "v (pixels per time unit)",
        "rho(v)",
    )
    .with(Series::line("rho(v)", pts));
    let log_panel = Panel::new("log(1 + rho(v)) (thesis Fig. A.21)", "v", "log(1 + rho)")
        .with(Series::line("", log));
    vec![panel, log_panel]
}

/// Runs `photonlab reverse`.
pub fn run(a: ReverseArgs) -> CliResult {
    let named = resolve_code(&a.code, a.dt)?;
    let r = reverse_engineer(&named.code, a.vmax)?;
    if let Some(p) = &a.out {
        let mut text = String::with_capacity(40 * r.velocities.len() + 8);
        text.push_str("v,rho\n");
        for (v, d) in r.velocities.iter().zip(&r.density) {
            text.push_str(&format!("{v:.12e},{d:.12e}\n"));
        }
        write_file_atomic(p, text.as_bytes())?;
    }
    if let Some(p) = &a.plot {
        write_plot(p, &density_panels(&named.name, a.dt, &r), (900, 340))?;
    }
    if !r.density.iter().all(|d| d.is_finite()) {
        return Err(CliError::Failed("non-finite density".into()));
    }
    if a.json {
        return print_json(&ReverseJson {
            code: &named.name,
            dt: r.dt,
            support: r.support,
            mass_near_zero: r.mass_near_zero,
            increasing_fraction: r.increasing_fraction,
        });
    }
    println!(
        "code {} (L = {}, dt = {}): density on |v| <= {:.6}",
        named.name,
        named.code.len(),
        r.dt,
        r.v_max
    );
    println!(
        "  99% of the mass on [{:.6}, {:.6}]",
        r.support[0], r.support[1]
    );
    println!(
        "  mass near zero (|v| <= {:.6}): {:.6}",
        0.05 * r.v_max,
        r.mass_near_zero
    );
    println!(
        "  |alpha_hat| increases on {:.2}% of (0, pi vmax) (Thm VII.2.1: 0 for an optimal code); \
         (VII.5) drops {:.2}% of |v w'(pi v)|/2",
        100.0 * r.increasing_fraction,
        100.0 * r.dropped_fraction
    );
    for (flag, p) in [("density", &a.out), ("plot", &a.plot)] {
        if let Some(p) = p {
            println!("{flag} written to {}", p.display());
        }
    }
    Ok(())
}
