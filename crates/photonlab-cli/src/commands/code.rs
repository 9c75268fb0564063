//! `photonlab code list|show`: the built-in codes; one code's coefficients, norms and spectrum.

use crate::args::{CodeAction, CodeArgs, CodeShowArgs};
use crate::error::{CliError, CliResult};
use crate::output::{print_json, print_table};
use crate::plot::{write_file_atomic, write_plot, Panel, Series};
use photonlab_flutter::spectrum::{abs_spectrum, invertibility};
use photonlab_flutter::{resolve_code, BuiltinCode, Code};
use serde::Serialize;
use std::path::Path;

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

/// Writes `(xi, abs_ft)` rows as CSV.
pub fn write_spectrum_csv(path: &Path, spectrum: &[(f64, f64)]) -> CliResult {
    let mut text = String::with_capacity(32 * spectrum.len() + 16);
    text.push_str("xi,abs_ft\n");
    for (xi, m) in spectrum {
        text.push_str(&format!("{xi:.12e},{m:.12e}\n"));
    }
    write_file_atomic(path, text.as_bytes())
}

/// The two panels of a code's plot: its gain over time (steps and stems) and
/// `|alpha_hat(v xi)|` on the band (`spectrum` from [`abs_spectrum`]). Shared with the demo.
pub fn code_panels(name: &str, code: &Code, velocity: f64, spectrum: &[(f64, f64)]) -> Vec<Panel> {
    let coeffs: Vec<(f64, f64)> = code
        .coeffs()
        .iter()
        .enumerate()
        .map(|(k, &c)| (k as f64 * code.dt(), c))
        .collect();
    let code_panel = Panel::new(
        format!("code {name} (L = {}, dt = {})", code.len(), code.dt()),
        "t (time units)",
        "gain alpha(t)",
    )
    .with(Series::steps("alpha(t)", coeffs.clone()))
    .with(Series::stems(
        "alpha_k",
        coeffs
            .iter()
            .map(|&(t, c)| (t + 0.5 * code.dt(), c))
            .collect(),
    ));
    let ft_panel = Panel::new(
        format!("|alpha_hat(v xi)| at v = {velocity}"),
        "xi",
        "|alpha_hat(v xi)|",
    )
    .with(Series::line("", spectrum.to_vec()))
    // From 0: how far |α̂| stays from zero is what invertibility and the SNR depend on, and
    // an autoscaled axis makes a flat spectrum (sinc) look like noise.
    .with_zero();
    vec![code_panel, ft_panel]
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
    if a.points < 2 || a.points > 1_000_000 {
        return Err(CliError::usage(format!(
            "--points {} is out of range: use 2..=1000000 samples",
            a.points
        )));
    }
    let named = resolve_code(&a.code, a.dt)?;
    let code = &named.code;
    let inv = invertibility(code, a.velocity)?;
    let spectrum = abs_spectrum(code, a.velocity, a.points)?;
    if let Some(p) = &a.spectrum {
        write_spectrum_csv(p, &spectrum)?;
    }
    if let Some(p) = &a.plot {
        write_plot(
            p,
            &code_panels(&named.name, code, a.velocity, &spectrum),
            (900, 380),
        )?;
    }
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
