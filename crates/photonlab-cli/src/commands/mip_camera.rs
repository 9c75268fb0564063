//! `photonlab mip-camera`: a motion-invariant camera as an analog flutter shutter (Thm V.2.1),
//! one camera or the grid of Table V.A.1.

use crate::common::{closed, library_enum, open_closed, DURATION, MAX_SPEED, VELOCITY};
use crate::error::{CliError, CliResult};
use crate::print::{opt, print_json, print_table};
use photonlab_flutter::mip_analytic::{
    THESIS_MIP_EXPOSURES, THESIS_MIP_RATIOS, THESIS_TABLE_V_A_1,
};
use photonlab_flutter::{
    mip_camera_report, mip_camera_table, MipCamera, MipIntegration, MipTableFixed,
};
use serde::Serialize;

/// `photonlab mip-camera`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Examples:
  photonlab mip-camera --accel 1 --exposure 1 --velocity 1
  photonlab mip-camera --accel 10 --exposure 1 --velocity 1 --json
  photonlab mip-camera --accel 2 --exposure 3 --reference-velocity 1
  photonlab mip-camera --table
  photonlab mip-camera --table --fixed accel --json

--table computes the 5x5 grid of Table V.A.1 (rows T = 1 .. 1e4, columns |v/a| = 1 .. 1e-4) from
the closed-form (Fresnel) kernel, whatever the sweep length, and prints each cell beside the
thesis' printed value. --fixed velocity keeps v = 1 (a = 1/ratio), --fixed accel keeps a = 1
(v = ratio); neither reproduces the printed grid (docs/flutter/fidelity.md).")]
pub struct MipCameraArgs {
    /// Camera acceleration a, pixels per time unit squared, 0 < |a| <= 1e6.
    #[arg(long, value_parser = VELOCITY, required_unless_present = "table", conflicts_with = "table")]
    pub accel: Option<f64>,
    /// Exposure time T, in (0, 1e6] time units.
    #[arg(long, value_parser = DURATION, required_unless_present = "table", conflicts_with = "table")]
    pub exposure: Option<f64>,
    /// Landscape velocity v at mid-exposure, pixels per time unit, |v| <= 1e6.
    #[arg(long, default_value_t = 0.0, value_parser = closed(-MAX_SPEED, MAX_SPEED))]
    pub velocity: f64,
    /// Speed the best snapshot is tuned for, in (0, 1e6] [default: |v|, or 1 when v = 0].
    #[arg(long, value_parser = open_closed(0.0, MAX_SPEED), conflicts_with = "table")]
    pub reference_velocity: Option<f64>,
    /// The 5x5 grid of Table V.A.1 beside the printed values.
    #[arg(long)]
    pub table: bool,
    /// Which of v and a the table keeps at 1 [default: velocity].
    #[arg(long, value_parser = library_enum::<MipTableFixed>(MipTableFixed::ALL.map(|f| (f.name(), f.description()))))]
    pub fixed: Option<MipTableFixed>,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// One cell of `--table --json`.
#[derive(Serialize)]
struct CellJson {
    exposure: f64,
    ratio: f64,
    accel: f64,
    velocity: f64,
    gain_vs_best_snapshot: Option<f64>,
    thesis_gain: f64,
    min_abs_ft: f64,
    path_length: f64,
    integration: MipIntegration,
}

/// Runs `photonlab mip-camera`.
pub fn run(a: MipCameraArgs) -> CliResult {
    if a.table {
        return run_table(&a);
    }
    if let Some(f) = a.fixed {
        return Err(CliError::usage(format!(
            "--fixed {} is a parameter of --table (the 5x5 grid); one camera takes --accel, \
             --exposure and --velocity",
            f.name()
        )));
    }
    let (Some(accel), Some(exposure)) = (a.accel, a.exposure) else {
        return Err(CliError::usage(
            "--accel and --exposure are needed without --table",
        ));
    };
    let cam = MipCamera::new(accel, exposure, a.velocity)?;
    let reference = a.reference_velocity.unwrap_or(if a.velocity != 0.0 {
        a.velocity.abs()
    } else {
        1.0
    });
    let r = mip_camera_report(&cam, reference)?;
    if a.json {
        return print_json(&r);
    }
    println!(
        "motion-invariant camera: a = {}, T = {}, v = {} (kernel of p(t) = a t^2/2 + v t)",
        cam.accel, cam.exposure, cam.velocity
    );
    println!(
        "  min |K_hat(xi)| on [-pi, pi] = {:.6e}: {}",
        r.min_abs_ft,
        if r.invertible {
            "invertible"
        } else {
            "NOT invertible"
        }
    );
    println!(
        "  noise integral (analog, ||K||_1 = T) = {}",
        opt(r.noise_integral, 6)
    );
    println!(
        "  gain vs best snapshot at |v| = {}: {}",
        r.reference_velocity,
        opt(r.gain_vs_best_snapshot, 4)
    );
    Ok(())
}

fn run_table(a: &MipCameraArgs) -> CliResult {
    if a.velocity != 0.0 {
        return Err(CliError::usage(
            "--velocity with --table: the table keeps v = 1 or a = 1 (choose with --fixed)",
        ));
    }
    let fixed = a.fixed.unwrap_or(MipTableFixed::Velocity);
    let param = fixed.parametrisation();
    let grid = mip_camera_table(&THESIS_MIP_EXPOSURES, &THESIS_MIP_RATIOS, param)?;
    if a.json {
        let cells: Vec<CellJson> = grid
            .iter()
            .zip(THESIS_TABLE_V_A_1)
            .flat_map(|(row, printed)| {
                row.iter().zip(printed).map(|(c, p)| CellJson {
                    exposure: c.exposure,
                    ratio: c.ratio,
                    accel: c.report.camera.accel,
                    velocity: c.report.camera.velocity,
                    gain_vs_best_snapshot: c.report.gain_vs_best_snapshot,
                    thesis_gain: p,
                    min_abs_ft: c.report.min_abs_ft,
                    path_length: c.path_length,
                    integration: c.integration,
                })
            })
            .collect();
        return print_json(&cells);
    }
    println!(
        "Table V.A.1: gain of the accelerating camera over the best snapshot at |v| ({}), \
         photonlab (thesis)",
        fixed.description()
    );
    let mut header = vec!["T \\ |v/a|".to_string()];
    header.extend(THESIS_MIP_RATIOS.iter().map(|r| format!("{r}")));
    let header: Vec<&str> = header.iter().map(String::as_str).collect();
    let g = |x: f64| {
        if x.abs() < 1e-3 {
            format!("{x:.4e}")
        } else {
            format!("{x:.5}")
        }
    };
    let rows: Vec<Vec<String>> = grid
        .iter()
        .zip(THESIS_TABLE_V_A_1)
        .map(|(row, printed)| {
            let mut r = vec![format!("{}", row.first().map_or(0.0, |c| c.exposure))];
            r.extend(row.iter().zip(printed).map(|(c, p)| {
                format!(
                    "{} ({})",
                    c.report.gain_vs_best_snapshot.map_or_else(|| "-".into(), g),
                    g(p)
                )
            }));
            r
        })
        .collect();
    print_table(&header, &rows);
    println!();
    println!(
        "long sweeps follow the ideal motion-invariant law 2.3431 sqrt(|v/a|/T) (Lemma V.2.3); \
         the printed grid does not (docs/flutter/fidelity.md)"
    );
    Ok(())
}
