//! Section 1: every built-in code at v = 1, Δt = 1 — its plot, |α̂|, gains over the best
//! snapshot (numerical Thm III.1.3, analog Thm IV.1.2), invertibility; the snapshot curve E(b).

use super::html::{self, num, opt, Section};
use super::Ctx;
use crate::error::CliResult;
use crate::figures::code_panels;
use crate::figures::{Panel, Series};
use photonlab_flutter::snapshot::{blur_range, snapshot_noise_at_unit_speed, snapshot_noise_curve};
use photonlab_flutter::snr::check_analog;
use photonlab_flutter::spectrum::abs_spectrum;
use photonlab_flutter::{best_snapshot, burst_report, snr_report, BuiltinCode, Burst, ShutterKind};
use serde::Serialize;

/// Progress steps of this section: one per code and the snapshot curve.
pub const STEPS: u64 = BuiltinCode::ALL.len() as u64 + 1;

/// The velocity and slot length of the section (and of the simulator).
pub const VELOCITY: f64 = 1.0;
/// The slot length Δt.
pub const DT: f64 = 1.0;

/// One code in summary.json.
#[derive(Serialize)]
pub struct CodeRow {
    pub code: &'static str,
    pub length: usize,
    pub invertible: bool,
    pub min_abs_ft: f64,
    /// SNR gain over the best snapshot, numerical shutter; null when not invertible.
    pub gain_numerical: Option<f64>,
    /// The same for an analog shutter; null when not invertible or gains outside [0, 1].
    pub gain_analog: Option<f64>,
}

/// The best snapshot at v = 1 in summary.json.
#[derive(Serialize)]
pub struct SnapshotRow {
    pub velocity: f64,
    pub best_blur: f64,
    pub noise_integral: f64,
    pub ideal_flutter_gain: f64,
}

/// Runs the section.
pub fn run(ctx: &Ctx) -> CliResult<(Vec<CodeRow>, SnapshotRow, Section)> {
    let mut rows = Vec::new();
    let mut figs = Vec::new();
    for b in BuiltinCode::ALL {
        ctx.step(format!("code {}", b.name()));
        let code = b.code(DT)?;
        let numerical = snr_report(&code, VELOCITY, ShutterKind::Numerical)?;
        let analog = if check_analog(&code).is_ok() {
            snr_report(&code, VELOCITY, ShutterKind::Analog)?.gain_vs_best_snapshot
        } else {
            None
        };
        let spectrum = abs_spectrum(&code, VELOCITY, 513)?;
        // |α̂| from 0, so that a nearly flat modulus (sinc) does not look like noise.
        let panels: Vec<Panel> = code_panels(b.name(), &code, VELOCITY, &spectrum);
        figs.push(ctx.plot(
            &format!("code_{}.png", b.name()),
            &panels,
            (560, 230),
            format!(
                "the {} code and the modulus of its Fourier transform",
                b.name()
            ),
            format!("{}: {}", b.name(), b.description()),
        )?);
        rows.push(CodeRow {
            code: b.name(),
            length: code.len(),
            invertible: numerical.invertible,
            min_abs_ft: numerical.min_abs_ft,
            gain_numerical: numerical.gain_vs_best_snapshot,
            gain_analog: analog,
        });
        ctx.done();
    }

    ctx.step("best snapshot");
    let best = best_snapshot(VELOCITY)?;
    let e_star = snapshot_noise_at_unit_speed(best.best_blur)?;
    // E(b) on 161 blurs from 0.3 to 1.8 px.
    let curve = snapshot_noise_curve(&blur_range(0.3, 1.8, 161)?)?;
    let panel = Panel::new(
        "best snapshot: noise E(b) of a snapshot of blur b = |v|dt",
        "blur b = |v|dt (pixels)",
        "E(b)",
    )
    .with(Series::line("E(b)", curve))
    .with(Series::stems(
        format!("minimum b* = {:.4} px, E = {:.4}", best.best_blur, e_star),
        vec![(best.best_blur, e_star)],
    ));
    let snapshot_fig = ctx.plot(
        "best_snapshot.png",
        &[panel],
        (620, 330),
        "the snapshot noise E as a function of the blur, with its minimum marked",
        format!(
            "E(b) (proof of Thm V.1.2); the minimum b* = {} px sets the best snapshot every gain is measured against.",
            num(best.best_blur)
        ),
    )?;
    ctx.done();

    let cells: Vec<Vec<String>> = rows
        .iter()
        .map(|r| {
            vec![
                r.code.to_string(),
                r.length.to_string(),
                if r.invertible { "yes" } else { "no" }.to_string(),
                if r.min_abs_ft < 1e-3 {
                    format!("{:.1e}", r.min_abs_ft)
                } else {
                    num(r.min_abs_ft)
                },
                opt(r.gain_numerical, "–"),
                match (r.invertible, r.gain_analog) {
                    (_, Some(g)) => num(g),
                    (false, None) => "–".to_string(),
                    (true, None) => "n/a".to_string(),
                },
            ]
        })
        .collect();
    // The burst strategy beside the codes (Thm II.7.1): L registered best snapshots fused.
    let mut cells = cells;
    for frames in [4, 52] {
        let burst = burst_report(&Burst::best_for(frames, VELOCITY)?, VELOCITY)?;
        let gain = burst
            .gain_vs_best_snapshot
            .map_or_else(|| "–".to_string(), num);
        cells.push(vec![
            format!("burst of {frames} snapshots (Thm II.7.1)"),
            frames.to_string(),
            "yes".to_string(),
            "–".to_string(),
            gain.clone(),
            gain,
        ]);
    }
    let table = html::table(
        "SNR gain over the best snapshot at v = 1 px per time unit, dt = 1",
        &[
            "code",
            "L",
            "invertible",
            "min |α̂(vξ)|",
            "gain numerical",
            "gain analog",
        ],
        &cells,
    );
    let mut body = html::lead(
        "A flutter shutter opens, closes or modulates its gain during the exposure following a code \
         α₀, α₁, …: one gain per time slot of length Δt. The motion blur then stays invertible, and the SNR of the deconvolved image has a \
         closed form. The gain compares it with the best snapshot, a plain exposure of optimal \
         length: above 1 the code beats it. A numerical shutter may use any real gains; an analog \
         one only gains in [0, 1], and pays noise for ‖α‖₁ instead of ‖α‖₂².",
        "Thm III.1.3 (numerical), Thm IV.1.2 (analog), Thm V.1.2 (best snapshot), Cor VI.1.7.",
    );
    let side = format!(
        "{table}{}{}",
        html::p(
            "–: not invertible (a zero of α̂ on the band, the SNR is 0); n/a: the code has \
             negative gains, which an analog shutter cannot realise. A burst fuses L registered \
             best snapshots: √L when the registration is perfect (Thm II.7.1)."
        ),
        html::p(&format!(
            "Best snapshot at v = 1: blur |v|Δt* = {} px, noise integral {}. No flutter shutter \
             beats it by more than the ideal gain {} at a known velocity (Cor VI.1.7).",
            num(best.best_blur),
            num(best.noise_integral),
            num(best.ideal_flutter_gain)
        ))
    );
    body.push_str(&html::side_by_side(&side, &html::figure(&snapshot_fig)));
    body.push_str(
        "<h3>The codes: gain over time (top) and |α̂(vξ)| on the band [−π, π] (bottom)</h3>\n",
    );
    body.push_str(&html::p(
        "A zero of |α̂| on the band destroys the frequency: the code is not invertible \
         (accumulation). A large |α̂| everywhere means little noise amplification.",
    ));
    body.push_str(&html::grid(&figs, 3));
    Ok((
        rows,
        SnapshotRow {
            velocity: VELOCITY,
            best_blur: best.best_blur,
            noise_integral: best.noise_integral,
            ideal_flutter_gain: best.ideal_flutter_gain,
        },
        Section {
            id: "codes",
            title: "1. Codes and SNR".into(),
            body,
            highlights: std::iter::once(
                snapshot_fig.titled("1. best snapshot: noise against blur"),
            )
            .chain(
                figs.iter()
                    .filter(|f| f.src == "code_agrawal.png")
                    .map(|f| f.titled("1. the Agrawal code and |α̂|")),
            )
            .collect(),
        },
    ))
}
