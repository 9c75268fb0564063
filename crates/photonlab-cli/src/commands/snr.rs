//! `photonlab snr`: SNR of the deconvolved image for one code or every built-in code,
//! relative to the best snapshot (Thm III.1.3, IV.1.2, V.1.2).

use crate::common::{closed, code_input, DURATION, MAX_SPEED};
use crate::error::{CliError, CliResult};
use crate::print::{as_written, print_json, print_table, spectrum_csv};
use photonlab_app::output::{Kind, Outputs};
use photonlab_core::number::Num;
use photonlab_flutter::burst::MAX_FRAMES;
use photonlab_flutter::snr::check_analog;
use photonlab_flutter::spectrum::{abs_spectrum, check_slot_blur, invertibility};
use photonlab_flutter::{
    best_snapshot, burst_report, resolve_code, snr_report, still_scene_report, BuiltinCode, Burst,
    Code, ShutterKind,
};
use serde::Serialize;
use std::path::PathBuf;

/// `photonlab snr`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Examples:
  photonlab snr --all --velocity 1 --dt 1
  photonlab snr --code agrawal --analog --json
  photonlab snr --code my_code.txt --dt 0.5 --spectrum spectrum.csv
  photonlab snr --burst 16 --velocity 1
  photonlab snr --code agrawal --velocity 0
  photonlab snr --all --velocity 0 --json

The gain is sqrt(N_best_snapshot(v) / N(code, v)), N the noise integral of the deconvolved
image (Thm III.1.3 numerical, Thm IV.1.2 analog); above 1 the code beats the best snapshot.
--burst L: L registered exposures, each the best snapshot, fused (Thm II.7.1): sqrt(L) over
the best snapshot when the registration is perfect. --velocity 0 (a still scene, Thm II.5.1)
reports the pixel SNR per sqrt(intensity) against the accumulation of the same exposure; the
gain over the best snapshot is undefined there (its exposure is unbounded at v = 0).")]
pub struct SnrArgs {
    /// A built-in name, a text file of numbers, or an inline list `1,0,1,1` (at most 4096 slots).
    #[arg(
        long,
        value_name = "NAME|FILE|LIST",
        allow_hyphen_values = true,
        required_unless_present_any = ["all", "burst"],
        conflicts_with_all = ["all", "burst"]
    )]
    pub code: Option<String>,
    /// A table of every built-in code.
    #[arg(long, conflicts_with = "burst")]
    pub all: bool,
    /// A burst of L registered best snapshots fused (Thm II.7.1), 1 <= L <= 1048576.
    #[arg(long, value_name = "L", value_parser = parse_frames, conflicts_with_all = ["analog", "spectrum"])]
    pub burst: Option<usize>,
    /// Velocity v, pixels per time unit, |v| <= 1e6; 0 is a still scene (Thm II.5.1).
    #[arg(long, default_value_t = 1.0, value_parser = closed(-MAX_SPEED, MAX_SPEED))]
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

/// `--burst L`: a whole number of frames in 1..=MAX_FRAMES.
fn parse_frames(s: &str) -> Result<usize, String> {
    match s.trim().parse::<usize>() {
        Ok(n) if (1..=MAX_FRAMES).contains(&n) => Ok(n),
        _ => Err(format!(
            "expected a whole number of frames in 1..={MAX_FRAMES}"
        )),
    }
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
    if let Some(frames) = a.burst {
        return run_burst(&a, frames);
    }
    if a.velocity == 0.0 {
        return run_still(&a, kind);
    }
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
        .map(|p| outputs.file("spectrum", p, Kind::Text))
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
            r.code,
            as_written(a.velocity),
            as_written(a.dt),
            r.min_abs_ft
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

/// `--burst L` (Thm II.7.1): one library call; at v = 0 the frames are unit exposures.
fn run_burst(a: &SnrArgs, frames: usize) -> CliResult {
    let burst = if a.velocity == 0.0 {
        Burst::new(frames, a.dt)?
    } else {
        Burst::best_for(frames, a.velocity)?
    };
    let r = burst_report(&burst, a.velocity)?;
    if a.json {
        return print_json(&r);
    }
    println!(
        "burst of L = {} registered exposures fused (Thm II.7.1) at v = {} px per time unit",
        r.burst.frames(),
        r.velocity
    );
    println!(
        "  frame exposure dt_f   = {:.6} ({})",
        r.burst.frame_exposure(),
        if a.velocity == 0.0 {
            "--dt: the best snapshot is unbounded at v = 0"
        } else {
            "each frame the best snapshot, Thm V.1.2"
        }
    );
    println!("  frame blur |v| dt_f   = {:.4} pixels", r.frame_blur);
    println!(
        "  noise N (one frame)   = {}",
        r.frame_noise_integral.map_or_else(|| "-".into(), num)
    );
    println!(
        "  noise N (fused, N/L)  = {}",
        r.noise_integral.map_or_else(|| "-".into(), num)
    );
    println!("  gain vs one frame     = {:.4} (sqrt L)", r.gain_vs_frame);
    println!(
        "  gain vs best snapshot = {}",
        r.gain_vs_best_snapshot.map_or_else(
            || "undefined (no best snapshot at v = 0)".into(),
            |g| format!("{g:.4}")
        )
    );
    Ok(())
}

/// One row of the still-scene table.
#[derive(Serialize)]
struct StillRow {
    code: String,
    length: usize,
    dt: f64,
    velocity: f64,
    #[serde(flatten)]
    report: photonlab_flutter::StillSceneReport,
}

/// `--velocity 0` (Thm II.5.1): the still-photography SNR of one code or every built-in one.
fn run_still(a: &SnrArgs, kind: ShutterKind) -> CliResult {
    let mut rows = Vec::new();
    if a.all {
        for b in BuiltinCode::ALL {
            let code = b.code(a.dt)?;
            // A code outside [0, 1] has no analog still report: left out of an analog table.
            if kind == ShutterKind::Analog && check_analog(&code).is_err() {
                continue;
            }
            rows.push(still_row(b.name(), &code, kind)?);
        }
    } else {
        let spec = a.code.as_deref().unwrap_or_default();
        if a.spectrum.is_some() {
            return Err(CliError::usage(
                "--spectrum at --velocity 0: a still scene is not blurred (alpha_hat(0 xi) is                  constant); give a non-zero --velocity",
            ));
        }
        let named = resolve_code(spec, a.dt)?;
        if kind == ShutterKind::Analog {
            check_analog(&named.code).map_err(|e| {
                CliError::usage(format!("code `{}` cannot be analog: {e}", named.name))
            })?;
        }
        rows.push(still_row(&named.name, &named.code, kind)?);
    }
    if a.json {
        return if a.all {
            print_json(&rows)
        } else {
            print_json(&rows[0])
        };
    }
    println!(
        "still scene v = 0, dt = {} (Thm II.5.1, {} shutter): SNR(x) = s sqrt(u(x))",
        a.dt,
        kind.name()
    );
    println!(
        "s = sqrt(dt (sum alpha)^2 / sum alpha^2) numerical, sqrt(dt sum alpha) analog; the accumulation of the same exposure L dt has s = sqrt(L dt)"
    );
    println!();
    let header = [
        "code",
        "L",
        "alpha_hat(0)",
        "noise N",
        "s",
        "accumulation s",
        "gain vs accumulation",
    ];
    let dash = |x: Option<f64>| x.map_or_else(|| "-".into(), num);
    let cells: Vec<Vec<String>> = rows
        .iter()
        .map(|r| {
            vec![
                r.code.clone(),
                r.length.to_string(),
                num(r.report.alpha_hat_zero),
                dash(r.report.noise_integral),
                dash(r.report.snr_per_sqrt_intensity),
                num(r.report.accumulation_snr_per_sqrt_intensity),
                dash(r.report.gain_vs_accumulation),
            ]
        })
        .collect();
    print_table(&header, &cells);
    println!();
    println!(
        "undefined at v = 0: the best snapshot's exposure (unbounded: its noise 2 pi / dt falls without limit) and hence every gain vs the best snapshot; '-': the code sums to 0 and cancels a still scene"
    );
    Ok(())
}

fn still_row(name: &str, code: &Code, kind: ShutterKind) -> CliResult<StillRow> {
    Ok(StillRow {
        code: name.to_string(),
        length: code.len(),
        dt: code.dt(),
        velocity: 0.0,
        report: still_scene_report(code, kind)?,
    })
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
    println!(
        "SNR after deconvolution at v = {} px per time unit, dt = {} ({theorem})",
        Num(velocity),
        Num(dt)
    );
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
