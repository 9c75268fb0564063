//! Section 4: the velocity read off a simulated coded acquisition (ch. VIII §4), and the
//! blind deblurring with it.

use super::html::{self, num, Section};
use super::Ctx;
use crate::error::CliResult;
use crate::figures::{Panel, Series};
use photonlab_core::Image;
use photonlab_flutter::deconvolve::Boundary;
use photonlab_flutter::estimate::{estimate_velocity, EstimateOptions};
use photonlab_flutter::simulate::{simulate, SimulationConfig};
use photonlab_flutter::{acquired_view, BuiltinCode};
use serde::Serialize;

/// The true velocity of the simulated acquisition (not 1, the velocity of the other sections,
/// so that the estimator visibly does not simply return the default).
const TRUE_VELOCITY: f64 = 1.3;

/// The velocity estimate in summary.json.
#[derive(Serialize)]
pub struct VelocityRow {
    pub code: &'static str,
    pub true_velocity: f64,
    pub estimated_velocity: f64,
    pub relative_error: f64,
    pub spread: f64,
    pub lines_used: usize,
}

/// Runs the section on `camera`.
pub fn run(ctx: &Ctx, camera: &Image) -> CliResult<(VelocityRow, Section)> {
    ctx.step("velocity estimation");
    let b = BuiltinCode::Agrawal;
    let code = b.code(1.0)?;
    // Numerical shutter, SNR 100, rows, the inverse filter, the minimal margin.
    let mut cfg = SimulationConfig::new(code.clone(), TRUE_VELOCITY)
        .with_seed(1)
        .with_boundary(Boundary::Mirror);
    // Nothing is measured against the truth here: no interior border is needed, which
    // keeps the 256-pixel crop of --quick wide enough at this velocity.
    cfg.interior = Some(0);
    let sim = simulate(camera, &cfg)?;
    let acquired = acquired_view(&sim.acquired, &code)?;
    let opts = EstimateOptions::default();
    let e = estimate_velocity(&acquired, &code, opts)?;
    let restored = photonlab_flutter::deblur(
        &acquired,
        &photonlab_flutter::DeblurConfig::new(code.clone(), e.velocity),
    )?;
    let (deblurred, margin) = (restored.image, restored.margin);

    let curve: Vec<(f64, f64)> = e.curve.iter().map(|p| (p[0], p[1])).collect();
    // Vertical marker lines spanning the curve (stems from 0 would flatten it).
    let (lo, hi) = curve
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.1), b.max(p.1))
        });
    let panel = Panel::new(
        "velocity estimation: score of each candidate velocity (lower is better)",
        "candidate |v| (pixels per time unit)",
        "mean total variation per line",
    )
    .with(Series::line("score", curve.clone()))
    .with(Series::line(
        format!("true v = {TRUE_VELOCITY}"),
        vec![(TRUE_VELOCITY, lo), (TRUE_VELOCITY, hi)],
    ))
    .with(Series::line(
        format!("estimate {:.4}", e.velocity),
        vec![(e.velocity, lo), (e.velocity, hi)],
    ));
    let plot = ctx.plot(
        "velocity_curve.png",
        &[panel],
        (620, 330),
        "the estimator's score against the candidate velocity, true and estimated velocities marked",
        format!(
            "the estimate is the minimum of the score over [{}, {}]",
            opts.v_min, opts.v_max
        ),
    )?;
    let figs = [
        ctx.image(
            "velocity_acquired.png",
            &acquired,
            "coded acquisition at an unknown velocity",
            format!(
                "acquired with the agrawal code at v = {TRUE_VELOCITY} (unknown to the estimator)"
            ),
        )?,
        ctx.image(
            "velocity_deblurred.png",
            &deblurred,
            "the acquisition deblurred with the estimated velocity",
            format!(
                "deblurred at the estimated v = {} ({margin} px cropped on each side)",
                num(e.velocity)
            ),
        )?,
    ];
    ctx.done();
    let row = VelocityRow {
        code: b.name(),
        true_velocity: TRUE_VELOCITY,
        estimated_velocity: e.velocity,
        relative_error: (e.velocity - TRUE_VELOCITY).abs() / TRUE_VELOCITY,
        spread: e.spread,
        lines_used: e.lines_used,
    };
    let table = html::table(
        "velocity from one coded image",
        &["quantity", "value"],
        &[
            vec!["code".into(), row.code.into()],
            vec!["true velocity".into(), num(row.true_velocity)],
            vec!["estimated velocity".into(), num(row.estimated_velocity)],
            vec!["relative error".into(), num(row.relative_error)],
            vec!["spread of per-line estimates".into(), num(row.spread)],
            vec!["lines used".into(), row.lines_used.to_string()],
        ],
    );
    let mut body = html::lead(
        "An oscillating code leaves its fingerprint in the blurred image: deconvolving with a wrong \
         velocity creates ripples. The estimator tries candidate velocities on every image line and \
         keeps the one whose deconvolution has the least total variation; the image is then \
         deblurred with it, with no knowledge of the true motion.",
        "ch. VIII §4 (velocity estimation and blind deblurring).",
    );
    body.push_str(&html::side_by_side(&table, &html::figure(&plot)));
    body.push_str(&html::grid(&figs, 2));
    Ok((
        row,
        Section {
            id: "velocity",
            title: "4. Velocity estimation".into(),
            body,
            highlights: vec![plot.titled("4. velocity read off a coded image")],
        },
    ))
}
