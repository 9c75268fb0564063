//! Section 2: the camera simulator (exact Poisson photons) and the deconvolution of the
//! bundled image for each invertible built-in code; measured errors beside the theory's.

use super::codes::{DT, VELOCITY};
use super::html::{self, num, Section};
use super::Ctx;
use crate::error::CliResult;
use photonlab_core::Image;
use photonlab_flutter::simulate::{evaluate, simulate, SimulationConfig};
use photonlab_flutter::spectrum::invertibility;
use photonlab_flutter::{acquired_view, BuiltinCode};
use serde::Serialize;

/// Progress steps: one per built-in code (the non-invertible ones are skipped at once).
pub const STEPS: u64 = BuiltinCode::ALL.len() as u64;

/// `--snr`: a grey level 100 seen for one time unit has SNR 100 (the simulate default).
const SNR: f64 = 100.0;

/// The residual is shown as mid-grey + this factor × (restored − truth), the same for every
/// code so that the pictures compare (a per-image stretch would hide the differences).
const RESIDUAL_GAIN: f32 = 4.0;

/// One simulation in summary.json.
#[derive(Serialize)]
pub struct SimRow {
    pub code: &'static str,
    pub width: usize,
    pub height: usize,
    pub snr: f64,
    pub rmse: f64,
    pub rmse_ci: f64,
    pub predicted_rmse: f64,
    /// The photon-noise part of the error (restored noisy − restored noiseless), which the
    /// prediction describes.
    pub noise_rmse: f64,
    pub bias_rmse: f64,
}

/// Runs the section on `camera` (grey, the whole image even in quick mode: on a crop the
/// measured interior is a narrow strip where the boundary bias dominates the RMSE).
pub fn run(ctx: &Ctx, camera: &Image) -> CliResult<(Vec<SimRow>, Section)> {
    let mut rows = Vec::new();
    let mut blocks = String::new();
    let landscape = ctx.image(
        "landscape.png",
        camera,
        "the bundled camera image, the landscape of the simulation",
        format!(
            "the landscape: assets/images/camera.png ({}x{})",
            camera.width(),
            camera.height()
        ),
    )?;
    let mut skipped = Vec::new();
    let mut highlights = Vec::new();
    for b in BuiltinCode::ALL {
        ctx.step(format!("simulate {}", b.name()));
        let code = b.code(DT)?;
        if !invertibility(&code, VELOCITY)?.invertible {
            skipped.push(b.name());
            ctx.done();
            continue;
        }
        // Numerical shutter, seed 0, rows, the default boundary and the inverse filter.
        let cfg = SimulationConfig::new(code.clone(), VELOCITY).with_snr(SNR);
        let sim = simulate(camera, &cfg)?;
        let m = evaluate(&sim, &cfg)?;
        let name = b.name();
        let res = sim
            .residual()?
            .map_planes(|p| p.iter().map(|&r| 127.5 + RESIDUAL_GAIN * r).collect())?;
        // The acquisition shown on the restored window, so the three pictures align.
        let acquired = acquired_view(&sim.acquired, &code)?.crop(
            sim.margin,
            0,
            sim.restored.width(),
            sim.restored.height(),
        )?;
        let figs = [
            ctx.image(
                &format!("sim_{name}_acquired.png"),
                &acquired,
                format!("acquired image with the {name} code"),
                "acquired (blurred, coded, Poisson photons)",
            )?,
            ctx.image(
                &format!("sim_{name}_restored.png"),
                &sim.restored,
                format!("restored image with the {name} code"),
                format!(
                    "restored ({} px cropped on each side along the blur)",
                    sim.margin
                ),
            )?,
            ctx.image(
                &format!("sim_{name}_residual.png"),
                &res,
                format!("residual of the restoration with the {name} code"),
                format!("residual: grey + {RESIDUAL_GAIN}×(restored − truth)"),
            )?,
        ];
        let label = format!(
            "<h3>{}</h3><p>RMSE {}</p><p>RMSE^CI {}</p><p>predicted {}</p><p>photon noise {}</p>",
            html::esc(name),
            num(m.rmse),
            num(m.rmse_ci),
            num(m.predicted_rmse),
            num(m.noise_rmse)
        );
        blocks.push_str(&html::labelled_row(&label, &figs));
        if b == BuiltinCode::Agrawal {
            highlights.push(figs[0].titled("2. simulated Agrawal acquisition"));
            highlights.push(figs[1].titled("2. … deconvolved"));
        }
        rows.push(SimRow {
            code: name,
            width: camera.width(),
            height: camera.height(),
            snr: SNR,
            rmse: m.rmse,
            rmse_ci: m.rmse_ci,
            predicted_rmse: m.predicted_rmse,
            noise_rmse: m.noise_rmse,
            bias_rmse: m.bias_rmse,
        });
        ctx.done();
    }
    let cells: Vec<Vec<String>> = rows
        .iter()
        .map(|r| {
            vec![
                r.code.to_string(),
                num(r.rmse),
                num(r.rmse_ci),
                num(r.noise_rmse),
                num(r.predicted_rmse),
                num(r.bias_rmse),
            ]
        })
        .collect();
    let table = html::table(
        &format!(
            "errors on the measured interior, grey levels (SNR {SNR} at grey 100, v = {VELOCITY})"
        ),
        &[
            "code",
            "RMSE",
            "RMSE^CI",
            "photon noise",
            "predicted RMSE",
            "bias",
        ],
        &cells,
    );
    let mut body = html::lead(
        "The simulator takes the bundled image as a landscape moving at v = 1 px per time unit, \
         counts every photon of every open slot as an exact Poisson draw, and deconvolves with the \
         inverse filter and the least-squares boundary (the default; the thesis' mirror extension \
         is `--boundary mirror`). The theory predicts the RMSE of the photon noise in the restored \
         image (the ‘photon noise’ column should match ‘predicted RMSE’); RMSE adds the small \
         boundary bias that remains, so it matches the prediction too, and RMSE^CI first \
         equalises the histograms so a contrast change costs nothing.",
        "Thm III.1.3 (prediction), ch. VIII §1.5–1.7 (protocol and RMSE^CI).",
    );
    let mut note = String::new();
    if !skipped.is_empty() {
        note.push_str(&html::p(&format!(
            "Not simulated (not invertible at v = {VELOCITY}): {}.",
            skipped.join(", ")
        )));
    }
    body.push_str(&html::side_by_side(
        &format!("{table}{note}"),
        &html::figure(&landscape),
    ));
    body.push_str(&blocks);
    Ok((
        rows,
        Section {
            id: "simulator",
            title: "2. Simulator".into(),
            body,
            highlights,
        },
    ))
}
