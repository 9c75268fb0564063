//! `photonlab reverse`: the velocity density a code is optimal for (thesis VII §2,
//! Algorithm 1 with (VII.5)).

use crate::common::{code_input, open_closed, DURATION, MAX_SPEED};
use crate::error::{CliError, CliResult};
use crate::figures::{density_panels, write_plot};
use crate::print::print_json;
use clap::Args;
use photonlab_app::output::{Kind, Outputs};
use photonlab_flutter::{resolve_code, reverse_engineer};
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
    /// Slot length dt, in (0, 1e6] time units.
    #[arg(long, default_value_t = 1.0, value_parser = DURATION)]
    pub dt: f64,
    /// Analysed velocities |v| <= vmax, with 0 < vmax <= 2/dt (beyond it no code is
    /// invertible) [default: 2/dt].
    #[arg(long, value_parser = open_closed(0.0, MAX_SPEED))]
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

/// Runs `photonlab reverse`.
pub fn run(a: ReverseArgs) -> CliResult {
    if let Some(v) = a.vmax {
        if v * a.dt > 2.0 {
            return Err(CliError::usage(format!(
                "invalid --vmax {v}: above 2/dt = {} no code is invertible (the slot blur |v|dt \
                 reaches 2); use --vmax <= {}",
                2.0 / a.dt,
                2.0 / a.dt
            )));
        }
    }
    let mut outputs = Outputs::new();
    code_input(&mut outputs, &a.code);
    let density_out = a
        .out
        .as_ref()
        .map(|p| outputs.file("out", p, Kind::Text))
        .transpose()?;
    let plot_out = a
        .plot
        .as_ref()
        .map(|p| outputs.file("plot", p, Kind::Plot))
        .transpose()?;
    let named = resolve_code(&a.code, a.dt)?;
    let r = reverse_engineer(&named.code, a.vmax)?;
    if !r.density.iter().all(|d| d.is_finite()) {
        return Err(CliError::Failed("non-finite density".into()));
    }
    if let Some(f) = density_out {
        let mut text = String::with_capacity(40 * r.velocities.len() + 8);
        text.push_str("v,rho\n");
        for (v, d) in r.velocities.iter().zip(&r.density) {
            text.push_str(&format!("{v:.12e},{d:.12e}\n"));
        }
        outputs.write(f, text.as_bytes())?;
    }
    if let (Some(f), Some(p)) = (plot_out, &a.plot) {
        write_plot(
            &outputs,
            f,
            p,
            &density_panels(&named.name, a.dt, &r),
            (900, 340),
        )?;
    }
    outputs.commit()?;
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
