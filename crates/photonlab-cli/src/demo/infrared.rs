//! Section 5: infrared non-uniformity correction of the two bundled frames — MIRE, ADMIRE and
//! the TV-line baseline — with MIRE's TV-vs-s scan and its s* (Part II §4.3, §5, §6.1).

use super::html::{self, num, Section};
use super::Ctx;
use crate::error::CliResult;
use crate::figures::{Panel, Series};
use photonlab_core::display::{robust_range, stretch};
use photonlab_io::Loaded;
use photonlab_nuc::{admire, mire, tv_line, tv_line_correction, AdmireConfig, Axis, MireConfig};
use serde::Serialize;

/// Progress steps: 2 images × 3 methods.
pub const STEPS: u64 = 6;

/// Share of the darkest and brightest samples clipped by the display stretch: raw infrared
/// counts span a narrow band with a few outliers, and a min–max stretch would show grey mud.
const CLIP: f64 = 0.002;

/// One correction in summary.json.
#[derive(Serialize)]
pub struct IrRow {
    pub image: &'static str,
    pub method: &'static str,
    /// The scale chosen (MIRE; the global one of ADMIRE); null for the TV-line baseline.
    pub s_star: Option<f64>,
    pub tv_before: f64,
    pub tv_after: f64,
}

struct Frame<'a> {
    file: &'static str,
    key: &'static str,
    what: &'static str,
    axis: Axis,
    loaded: &'a Loaded,
}

/// Runs the section.
pub fn run(ctx: &Ctx, flir: &Loaded, megawave: &Loaded) -> CliResult<(Vec<IrRow>, Section)> {
    let frames = [
        Frame {
            file: "flir_t420.fff",
            key: "flir",
            what: "FLIR T420 raw 16-bit frame, column stripes",
            axis: Axis::Columns,
            loaded: flir,
        },
        Frame {
            file: "megawave_infrared.img",
            key: "megawave",
            what: "MegaWave infrared image, line (row) artefacts",
            axis: Axis::Rows,
            loaded: megawave,
        },
    ];
    let mut rows = Vec::new();
    let mut highlights = Vec::new();
    let mut body = html::lead(
        "Uncooled infrared sensors read every column (or row) through its own nonlinear, drifting \
         response, which shows as stripes. MIRE replaces each column's histogram by a \
         Gaussian-weighted midway of its neighbours' histograms, at the scale s that minimises the \
         total variation across lines (TV-line); ADMIRE adapts the scale locally and denoises; the \
         TV-line baseline subtracts one offset per column. s = 0 leaves the image unchanged.",
        "Part II §4.3 (MIRE), §5 (ADMIRE), §6.1 (TV-line baseline).",
    );
    for f in &frames {
        let img = &f.loaded.image;
        let (lo, hi) = robust_range(img, CLIP);
        ctx.step(format!("MIRE {}", f.file));
        let m = mire(
            img,
            &MireConfig {
                axis: f.axis,
                ..MireConfig::default()
            },
        )?;
        ctx.done();
        ctx.step(format!("ADMIRE {}", f.file));
        let a = admire(
            img,
            &AdmireConfig {
                axis: f.axis,
                ..AdmireConfig::default()
            },
        )?;
        ctx.done();
        ctx.step(format!("TV-line {}", f.file));
        let t = tv_line_correction(img, f.axis)?;
        let tv_before = tv_line(img, f.axis);
        let tv_t = tv_line(&t, f.axis);
        ctx.done();
        let new_rows = [
            IrRow {
                image: f.file,
                method: "mire",
                s_star: Some(m.s_star),
                tv_before: m.tv_before,
                tv_after: m.tv_after,
            },
            IrRow {
                image: f.file,
                method: "admire",
                s_star: Some(a.s_star),
                tv_before: a.tv_before,
                tv_after: a.tv_after,
            },
            IrRow {
                image: f.file,
                method: "tvline",
                s_star: None,
                tv_before,
                tv_after: tv_t,
            },
        ];
        // One display range for the four pictures of a frame, so the eye compares the
        // corrections and not four different stretches.
        let show = |name: &str, im, alt: String, cap: String| {
            ctx.image(
                &format!("ir_{}_{name}.png", f.key),
                &stretch(im, lo, hi),
                alt,
                cap,
            )
        };
        let figs = [
            show(
                "input",
                img,
                format!("{}: the input", f.file),
                format!("input ({}x{})", img.width(), img.height()),
            )?,
            show(
                "mire",
                &m.image,
                format!("{} after MIRE", f.file),
                format!("MIRE, s* = {}", m.s_star),
            )?,
            show(
                "admire",
                &a.image,
                format!("{} after ADMIRE", f.file),
                format!("ADMIRE (global s* = {}, denoised)", a.s_star),
            )?,
            show(
                "tvline",
                &t,
                format!("{} after the TV-line baseline", f.file),
                "TV-line baseline".to_string(),
            )?,
        ];
        // Relative to the input's TV-line: short axis labels, and the two frames compare.
        let rel: Vec<(f64, f64)> = m
            .tv_by_s
            .iter()
            .map(|&(s, tv)| (s, tv / m.tv_before))
            .collect();
        let (r_lo, r_hi) = rel
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                (a.min(p.1), b.max(p.1))
            });
        let panel = Panel::new(
            format!("MIRE on {}: TV-line against the scale s", f.file),
            "s (lines)",
            "TV-line(MIRE_s) / TV-line(input)",
        )
        .with(Series::line("relative TV-line", rel))
        .with(Series::line(
            format!("s* = {}", m.s_star),
            vec![(m.s_star, r_lo), (m.s_star, r_hi)],
        ));
        let scan = ctx.plot(
            &format!("ir_{}_tv_scan.png", f.key),
            &[panel],
            (560, 300),
            format!("TV-line against the MIRE scale for {}", f.file),
            format!(
                "TV-line of MIRE's output for each s; s* = {} is the minimum",
                m.s_star
            ),
        )?;
        let cells: Vec<Vec<String>> = new_rows
            .iter()
            .map(|r| {
                vec![
                    r.method.to_string(),
                    r.s_star.map_or_else(|| "–".to_string(), |s| format!("{s}")),
                    num(r.tv_before),
                    num(r.tv_after),
                    format!("{:.1}%", 100.0 * (1.0 - r.tv_after / r.tv_before)),
                ]
            })
            .collect();
        let table = html::table(
            &format!("{} ({} axis)", f.file, f.axis),
            &["method", "s*", "TV before", "TV after", "TV reduction"],
            &cells,
        );
        body.push_str(&format!(
            "<h3>{} — {}</h3>\n",
            html::esc(f.file),
            html::esc(f.what)
        ));
        body.push_str(&html::grid(&figs, 4));
        if f.key == "megawave" {
            highlights.push(figs[0].titled("5. infrared line artefacts"));
            highlights.push(figs[2].titled("5. … removed by ADMIRE"));
        }
        body.push_str(&html::side_by_side(&table, &html::figure(&scan)));
        rows.extend(new_rows);
    }
    body.push_str(&html::p(&format!(
        "Pictures: each frame's four images share one display stretch (its input's {:.1}% and \
         {:.1}% quantiles); the corrected data keep the input's range and bit depth.",
        100.0 * CLIP,
        100.0 * (1.0 - CLIP)
    )));
    Ok((
        rows,
        Section {
            id: "infrared",
            title: "5. Infrared non-uniformity correction".into(),
            body,
            highlights,
        },
    ))
}
