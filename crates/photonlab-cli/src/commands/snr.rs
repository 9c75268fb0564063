//! `photonlab snr`: SNR of the deconvolved image for one code or every built-in code,
//! relative to the best snapshot (Thm III.1.3, IV.1.2, V.1.2).

use crate::common::{code_input, DURATION, VELOCITY};
use crate::error::{CliError, CliResult};
use crate::output::{Kind, Outputs};
use crate::print::{print_json, print_table, spectrum_csv};
use photonlab_flutter::snr::check_analog;
use photonlab_flutter::spectrum::{abs_spectrum, check_slot_blur, invertibility};
use photonlab_flutter::{best_snapshot, resolve_code, snr_report, BuiltinCode, Code, ShutterKind};
use serde::Serialize;
use std::path::PathBuf;

/// `photonlab snr`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Examples:
  photonlab snr --all --velocity 1 --dt 1
  photonlab snr --code agrawal --analog --json
  photonlab snr --code my_code.txt --dt 0.5 --spectrum spectrum.csv

The gain is sqrt(N_best_snapshot(v) / N(code, v)), N the noise integral of the deconvolved
image (Thm III.1.3 numerical, Thm IV.1.2 analog); above 1 the code beats the best snapshot.")]
pub struct SnrArgs {
    /// A built-in name, a text file of numbers, or an inline list `1,0,1,1` (at most 4096 slots).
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
    /// Velocity v, pixels per time unit, 0 < |v| <= 1e6.
    #[arg(long, default_value_t = 1.0, value_parser = VELOCITY)]
    pub velocity: f64,
    /// Slot length dt, in (0, 1e6] time units; |v| dt must be below 2.
    #[arg(long, default_value_t = 1.0, value_parser = DURATION)]
    pub dt: f64,
    /// Analog shutter (gains in [0, 1], noise factor ||alpha||_1) instead of numerical.
    #[arg(long)]
    pub analog: bool,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
    /// Write |alpha_hat(v xi)| on [-pi, pi] as CSV (columns xi,abs_ft).
    #[arg(long, value_name = "FILE", conflicts_with = "all")]
    pub spectrum: Option<PathBuf>,
}

/// One row of the output (JSON field names fixed by the issue).
#[derive(Serialize)]
struct Row {
    code: String,
    length: usize,
    dt: f64,
    velocity: f64,
    kind: ShutterKind,
    invertible: bool,
    min_abs_ft: f64,
    l1_norm: f64,
    l2_norm_sq: f64,
    noise_integral: Option<f64>,
    gain_vs_best_snapshot: Option<f64>,
    /// Why the gain is missing (table only).
    #[serde(skip)]
    note: Option<&'static str>,
}

fn row(name: &str, code: &Code, velocity: f64, kind: ShutterKind) -> CliResult<Row> {
    if kind == ShutterKind::Analog && check_analog(code).is_err() {
        // Not applicable: the invertibility is still reported, the gain is not.
        let inv = invertibility(code, velocity)?;
        return Ok(Row {
            code: name.to_string(),
            length: code.len(),
            dt: code.dt(),
            velocity,
            kind,
            invertible: inv.invertible,
            min_abs_ft: inv.min_abs_ft,
            l1_norm: code.l1_norm(),
            l2_norm_sq: code.l2_norm_sq(),
            noise_integral: None,
            gain_vs_best_snapshot: None,
            note: Some("n/a: gains outside [0, 1]"),
        });
    }
    let r = snr_report(code, velocity, kind)?;
    Ok(Row {
        code: name.to_string(),
        length: code.len(),
        dt: code.dt(),
        velocity,
        kind,
        invertible: r.invertible,
        min_abs_ft: r.min_abs_ft,
        l1_norm: r.l1_norm,
        l2_norm_sq: r.l2_norm_sq,
        noise_integral: r.noise_integral,
        gain_vs_best_snapshot: r.gain_vs_best_snapshot,
        note: (!r.invertible).then_some("not invertible: zeros on the band"),
    })
}

/// Runs `photonlab snr`.
pub fn run(a: SnrArgs) -> CliResult {
    let kind = if a.analog {
        ShutterKind::Analog
    } else {
        ShutterKind::Numerical
    };
    check_slot_blur(a.velocity, a.dt)?;
    if a.all {
        return run_all(&a, kind);
    }
    let spec = a.code.as_deref().unwrap_or_default();
    let mut outputs = Outputs::new();
    code_input(&mut outputs, spec);
    let spectrum_out = a
        .spectrum
        .as_ref()
        .map(|p| outputs.file("--spectrum", p, Kind::Text))
        .transpose()?;
    let named = resolve_code(spec, a.dt)?;
    if kind == ShutterKind::Analog {
        check_analog(&named.code)
            .map_err(|e| CliError::usage(format!("code `{}` cannot be analog: {e}", named.name)))?;
    }
    let r = row(&named.name, &named.code, a.velocity, kind)?;
    if !r.invertible {
        return Err(CliError::usage(format!(
            "code `{}` is not invertible at v = {}, dt = {}: min |alpha_hat(v xi)| = {:.2e} on \
             [-pi, pi] (the SNR is zero); change --dt or the code",
            r.code, a.velocity, a.dt, r.min_abs_ft
        )));
    }
    // Written only for an answer: a refused code leaves no file behind.
    if let Some(f) = spectrum_out {
        outputs.write(
            f,
            spectrum_csv(&abs_spectrum(&named.code, a.velocity, 513)?).as_bytes(),
        )?;
    }
    outputs.commit()?;
    if a.json {
        return print_json(&r);
    }
    print_rows(&[r], a.velocity, a.dt, kind)
}

fn run_all(a: &SnrArgs, kind: ShutterKind) -> CliResult {
    let mut rows = Vec::new();
    for b in BuiltinCode::ALL {
        let code = b.code(a.dt)?;
        rows.push(row(b.name(), &code, a.velocity, kind)?);
    }
    if a.json {
        return print_json(&rows);
    }
    print_rows(&rows, a.velocity, a.dt, kind)
}

fn num(x: f64) -> String {
    if x == 0.0 {
        "0".into()
    } else if x.abs() < 1e-3 || x.abs() >= 1e5 {
        format!("{x:.2e}")
    } else {
        format!("{x:.4}")
    }
}

fn print_rows(rows: &[Row], velocity: f64, dt: f64, kind: ShutterKind) -> CliResult {
    let best = best_snapshot(velocity)?;
    let theorem = match kind {
        ShutterKind::Numerical => "numerical flutter shutter, Thm III.1.3",
        ShutterKind::Analog => "analog flutter shutter, Thm IV.1.2",
    };
    println!("SNR after deconvolution at v = {velocity} px per time unit, dt = {dt} ({theorem})");
    println!(
        "gain = SNR / SNR of the best snapshot (blur |v|dt* = {:.4} px); > 1 beats it",
        best.best_blur
    );
    println!("min |FT| = min of |alpha_hat(v xi)| on [-pi, pi]; SNR ~ 1/sqrt(noise N)");
    println!();
    let header = [
        "code",
        "L",
        "invertible",
        "min |FT|",
        "‖α‖₁",
        "‖α‖₂²",
        "noise N",
        "gain",
    ];
    let cells: Vec<Vec<String>> = rows
        .iter()
        .map(|r| {
            vec![
                r.code.clone(),
                r.length.to_string(),
                if r.invertible { "yes" } else { "no" }.to_string(),
                num(r.min_abs_ft),
                num(r.l1_norm),
                num(r.l2_norm_sq),
                r.noise_integral.map_or_else(|| "-".into(), num),
                r.gain_vs_best_snapshot
                    .map_or_else(|| "-".into(), |g| format!("{g:.4}")),
            ]
        })
        .collect();
    print_table(&header, &cells);
    let notes: Vec<String> = rows
        .iter()
        .filter_map(|r| r.note.map(|n| format!("  {}: {n}", r.code)))
        .collect();
    if !notes.is_empty() {
        println!();
        for n in notes {
            println!("{n}");
        }
    }
    println!();
    println!(
        "ideal flutter shutter alpha*(t) = sinc(tv) (Cor VI.1.7): gain {:.4}",
        best.ideal_flutter_gain
    );
    Ok(())
}
