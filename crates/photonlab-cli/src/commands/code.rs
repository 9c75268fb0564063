//! `photonlab code list|show`: the built-in codes; one code's coefficients, norms and spectrum.

use crate::common::{code_input, DURATION, VELOCITY};
use crate::error::{CliError, CliResult};
use crate::figures::{code_panels, write_plot};
use crate::print::{print_json, print_table, spectrum_csv};
use clap::Subcommand;
use photonlab_app::output::{Kind, OutFile, Outputs};
use photonlab_flutter::spectrum::{abs_spectrum, invertibility};
use photonlab_flutter::{resolve_code, BuiltinCode};
use serde::Serialize;
use std::path::PathBuf;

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
    #[command(after_help = "Examples:
  photonlab code list
  photonlab code list --json")]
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
    /// A built-in name (see `code list`), a text file of numbers, or an inline list `1,0,1,1`
    /// (at most 4096 slots).
    #[arg(value_name = "NAME|FILE|LIST", allow_hyphen_values = true)]
    pub code: String,
    /// Slot length dt, in (0, 1e6] time units.
    #[arg(long, default_value_t = 1.0, value_parser = DURATION)]
    pub dt: f64,
    /// Velocity v at which the spectrum |alpha_hat(v xi)| is shown, pixels per time unit,
    /// 0 < |v| <= 1e6.
    #[arg(long, default_value_t = 1.0, value_parser = VELOCITY)]
    pub velocity: f64,
    /// Write a plot of the code and of its spectrum (.png or .svg).
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
    /// Write the spectrum as CSV (columns xi,abs_ft).
    #[arg(long, value_name = "FILE")]
    pub spectrum: Option<PathBuf>,
    /// Number of spectrum samples on [-pi, pi], 2 to 1000000.
    #[arg(long, default_value_t = 513, value_parser = clap::value_parser!(u32).range(2..=1_000_000))]
    pub points: u32,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Runs `photonlab code`.
pub fn run(args: CodeArgs) -> CliResult {
    match args.action {
        CodeAction::List { json } => list(json),
        CodeAction::Show(a) => show(a),
    }
}

#[derive(Serialize)]
struct ListRow {
    name: &'static str,
    length: usize,
    description: &'static str,
}

fn list(json: bool) -> CliResult {
    let mut rows = Vec::new();
    for b in BuiltinCode::ALL {
        rows.push(ListRow {
            name: b.name(),
            length: b.coeffs()?.len(),
            description: b.description(),
        });
    }
    if json {
        return print_json(&rows);
    }
    let cells: Vec<Vec<String>> = rows
        .iter()
        .map(|r| {
            vec![
                r.name.to_string(),
                r.length.to_string(),
                r.description.to_string(),
            ]
        })
        .collect();
    print_left_table(&["name", "L", "description"], &cells);
    Ok(())
}

/// A table whose first and last columns are left-aligned (names and prose).
fn print_left_table(header: &[&str], rows: &[Vec<String>]) {
    let w0 = rows
        .iter()
        .map(|r| r[0].chars().count())
        .chain([header[0].len()])
        .max()
        .unwrap_or(0);
    let w1 = rows
        .iter()
        .map(|r| r[1].chars().count())
        .chain([header[1].len()])
        .max()
        .unwrap_or(0);
    println!("{:<w0$}  {:>w1$}  {}", header[0], header[1], header[2]);
    for r in rows {
        println!("{:<w0$}  {:>w1$}  {}", r[0], r[1], r[2]);
    }
}

#[derive(Serialize)]
struct SpectrumPoint {
    xi: f64,
    abs_ft: f64,
}

#[derive(Serialize)]
struct ShowJson<'a> {
    code: &'a str,
    length: usize,
    dt: f64,
    velocity: f64,
    coefficients: &'a [f64],
    l1_norm: f64,
    l2_norm_sq: f64,
    invertible: bool,
    min_abs_ft: f64,
    spectrum: Vec<SpectrumPoint>,
}

fn show(a: CodeShowArgs) -> CliResult {
    let mut outputs = Outputs::new();
    code_input(&mut outputs, &a.code);
    let spectrum_out: Option<OutFile> = a
        .spectrum
        .as_ref()
        .map(|p| outputs.file("spectrum", p, Kind::Text))
        .transpose()?;
    let plot_out: Option<OutFile> = a
        .plot
        .as_ref()
        .map(|p| outputs.file("plot", p, Kind::Plot))
        .transpose()?;
    // The code is the positional argument here, not --code.
    let named = resolve_code(&a.code, a.dt).map_err(|e| match e {
        photonlab_flutter::FlutterError::Parameter {
            name: "code",
            reason,
        } => CliError::usage(format!("invalid NAME|FILE|LIST: {reason}")),
        other => other.into(),
    })?;
    let code = &named.code;
    let inv = invertibility(code, a.velocity)?;
    let spectrum = abs_spectrum(code, a.velocity, a.points as usize)?;
    if let Some(f) = spectrum_out {
        outputs.write(f, spectrum_csv(&spectrum).as_bytes())?;
    }
    if let (Some(f), Some(p)) = (plot_out, &a.plot) {
        write_plot(
            &outputs,
            f,
            p,
            &code_panels(&named.name, code, a.velocity, &spectrum),
            (900, 380),
        )?;
    }
    outputs.commit()?;
    if a.json {
        return print_json(&ShowJson {
            code: &named.name,
            length: code.len(),
            dt: code.dt(),
            velocity: a.velocity,
            coefficients: code.coeffs(),
            l1_norm: code.l1_norm(),
            l2_norm_sq: code.l2_norm_sq(),
            invertible: inv.invertible,
            min_abs_ft: inv.min_abs_ft,
            spectrum: spectrum
                .iter()
                .map(|&(xi, abs_ft)| SpectrumPoint { xi, abs_ft })
                .collect(),
        });
    }
    println!(
        "code {}: L = {}, dt = {}, velocity = {}",
        named.name,
        code.len(),
        code.dt(),
        a.velocity
    );
    println!("  ||alpha||_1   = {:.6}", code.l1_norm());
    println!("  ||alpha||_2^2 = {:.6}", code.l2_norm_sq());
    println!(
        "  min |alpha_hat(v xi)| on [-pi, pi] = {:.6e} at xi = ±{:.6}: {}",
        inv.min_abs_ft,
        inv.argmin_xi,
        if inv.invertible {
            "invertible"
        } else {
            "NOT invertible"
        }
    );
    println!("coefficients:");
    let rows: Vec<Vec<String>> = code
        .coeffs()
        .chunks(8)
        .enumerate()
        .map(|(i, ch)| {
            let mut r = vec![format!("{}:", i * 8)];
            r.extend(ch.iter().map(|c| format!("{c:.6}")));
            r
        })
        .collect();
    let header: Vec<&str> = vec![""; rows.first().map_or(1, Vec::len)];
    print_table(&header, &rows);
    if let Some(p) = &a.spectrum {
        println!(
            "spectrum ({} points) written to {}",
            spectrum.len(),
            p.display()
        );
    }
    if let Some(p) = &a.plot {
        println!("plot written to {}", p.display());
    }
    Ok(())
}
