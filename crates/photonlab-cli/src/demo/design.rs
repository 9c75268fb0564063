//! Section 3: optimal codes for a velocity density (ch. VII), numerical and binary, at several
//! exposure factors; their efficiency R(v); the density the Agrawal code is optimal for
//! (Algorithm 1).

use super::html::{self, num, Section};
use super::Ctx;
use crate::error::CliResult;
use crate::figures::density_panels;
use crate::figures::{Panel, Series};
use photonlab_flutter::design::efficiency_curve;
use photonlab_flutter::{
    design, reverse_engineer, BuiltinCode, Constraint, DensityKind, Design, DesignConfig,
    VelocityDensity,
};
use serde::Serialize;

/// The code length of every design (the thesis' L).
const LENGTH: usize = 52;
/// Velocities of each efficiency curve.
const CURVE_POINTS: usize = 121;
/// R(v) is drawn on |v| ≤ this share of v_max: the Gaussian's tails beyond 3σ carry 0.3% of
/// the mass, but R(v) grows large there and would flatten the rest of the plot.
fn shown_share(density: &VelocityDensity) -> f64 {
    match density.kind() {
        DensityKind::Gaussian { .. } => 0.75,
        _ => 1.0,
    }
}

/// The exposure factor whose codes are drawn.
const SHOWN_FACTOR: f64 = 5.0;

/// One design case.
pub struct Case {
    density: usize,
    constraint: Constraint,
    factor: f64,
}

/// The two densities of the section.
fn densities() -> CliResult<Vec<(&'static str, VelocityDensity)>> {
    Ok(vec![
        ("gaussian", VelocityDensity::gaussian(0.25)?),
        ("uniform", VelocityDensity::uniform(1.0)?),
    ])
}

/// The cases run: 2 densities × {numerical, binary} × exposure factors 1, 2, 5, 10 (quick: 1, 5).
pub fn cases(quick: bool) -> Vec<Case> {
    let factors: &[f64] = if quick {
        &[1.0, 5.0]
    } else {
        &[1.0, 2.0, 5.0, 10.0]
    };
    let mut v = Vec::new();
    for density in 0..2 {
        for constraint in [Constraint::Numerical, Constraint::Binary] {
            for &factor in factors {
                v.push(Case {
                    density,
                    constraint,
                    factor,
                });
            }
        }
    }
    v
}

/// One design in summary.json.
#[derive(Serialize)]
pub struct DesignRow {
    pub density: String,
    pub constraint: &'static str,
    pub exposure_factor: f64,
    pub length: usize,
    pub dt: f64,
    pub average_gain: f64,
    pub risk: f64,
}

/// The Agrawal code's density in summary.json.
#[derive(Serialize)]
pub struct ReverseRow {
    pub code: &'static str,
    pub dt: f64,
    pub support: [f64; 2],
    pub mass_near_zero: f64,
    pub increasing_fraction: f64,
}

struct Done {
    case_density: usize,
    constraint: Constraint,
    factor: f64,
    design: Design,
    curve: Vec<(f64, f64)>,
    rho: Vec<(f64, f64)>,
}

/// Runs the section.
pub fn run(ctx: &Ctx, cases: &[Case]) -> CliResult<(Vec<DesignRow>, ReverseRow, Section)> {
    let dens = densities()?;
    let mut done = Vec::new();
    let mut rows = Vec::new();
    for c in cases {
        let (dname, density) = &dens[c.density];
        ctx.step(format!(
            "design {dname} {} c={}",
            c.constraint.name(),
            c.factor
        ));
        let d = design(
            density,
            &DesignConfig {
                length: LENGTH,
                exposure_factor: c.factor,
                constraint: c.constraint,
                seed: 0,
            },
        )?;
        let eff = efficiency_curve(
            &d.code,
            d.constraint.shutter_kind(),
            density,
            &d.snapshot,
            CURVE_POINTS,
        )?;
        rows.push(DesignRow {
            density: density.label(),
            constraint: d.constraint.name(),
            exposure_factor: c.factor,
            length: d.length,
            dt: d.dt,
            average_gain: d.performance.average_gain,
            risk: d.performance.risk,
        });
        done.push(Done {
            case_density: c.density,
            constraint: c.constraint,
            factor: c.factor,
            curve: eff.iter().map(|r| (r.v, r.efficiency)).collect(),
            rho: eff.iter().map(|r| (r.v, r.density)).collect(),
            design: d,
        });
        ctx.done();
    }

    let (mut eff_figs, mut code_figs) = (Vec::new(), Vec::new());
    for (i, (dname, density)) in dens.iter().enumerate() {
        let mine: Vec<&Done> = done.iter().filter(|d| d.case_density == i).collect();
        let vlim = shown_share(density) * density.v_max() * (1.0 + 1e-9);
        let clip = |pts: &[(f64, f64)]| -> Vec<(f64, f64)> {
            pts.iter().copied().filter(|p| p.0.abs() <= vlim).collect()
        };
        let mut eff_panels = Vec::new();
        let mut code_panels = Vec::new();
        for constraint in [Constraint::Numerical, Constraint::Binary] {
            let of: Vec<&&Done> = mine.iter().filter(|d| d.constraint == constraint).collect();
            let mut panel = Panel::new(
                format!("{} codes: efficiency R(v)", constraint.name()),
                "v (pixels per time unit)",
                "R(v)",
            );
            let rmax = of
                .iter()
                .flat_map(|d| clip(&d.curve))
                .map(|p| p.1)
                .fold(0.0_f64, f64::max);
            for d in &of {
                panel = panel.with(Series::line(format!("c = {}", d.factor), clip(&d.curve)));
            }
            if let Some(d) = of.first() {
                // The density, scaled to the plot: where it is large R(v) matters most.
                let dmax = d.rho.iter().map(|p| p.1).fold(0.0_f64, f64::max);
                let k = if dmax > 0.0 { rmax / dmax } else { 1.0 };
                panel = panel.with(Series::line(
                    "rho(v), scaled",
                    clip(&d.rho).iter().map(|&(v, r)| (v, r * k)).collect(),
                ));
            }
            eff_panels.push(panel);
            if let Some(d) = of.iter().find(|d| d.factor == SHOWN_FACTOR).or(of.last()) {
                code_panels.push(
                    Panel::new(
                        format!(
                            "{} code, c = {}, L = {}, dt = {:.4}",
                            constraint.name(),
                            d.factor,
                            d.design.length,
                            d.design.dt
                        ),
                        "slot k",
                        "alpha_k",
                    )
                    .with(Series::stems(
                        "",
                        d.design
                            .code
                            .coeffs()
                            .iter()
                            .enumerate()
                            .map(|(k, &a)| (k as f64, a))
                            .collect(),
                    )),
                );
            }
        }
        eff_figs.push(ctx.plot(
            &format!("design_{dname}_efficiency.png"),
            &eff_panels,
            (600, 260),
            format!("efficiency R(v) of the optimal codes for the {dname} density"),
            format!(
                "{}: R(v) = SNR of the code / SNR of the best snapshot on average, at each velocity{}",
                density.label(),
                if shown_share(density) < 1.0 {
                    " (shown on |v| ≤ 3σ, 99.7% of the mass)"
                } else {
                    ""
                }
            ),
        )?);
        code_figs.push(ctx.plot(
            &format!("design_{dname}_codes.png"),
            &code_panels,
            (600, 260),
            format!("optimal numerical and binary codes for the {dname} density"),
            format!("{}: the optimal codes (numerical, binary)", density.label()),
        )?);
    }

    ctx.step("reverse agrawal");
    let agrawal = BuiltinCode::Agrawal.code(1.0)?;
    let r = reverse_engineer(&agrawal, None)?;
    let reverse_fig = ctx.plot(
        "reverse_agrawal.png",
        &density_panels("agrawal", 1.0, &r),
        (600, 250),
        "the velocity density for which the Agrawal code is optimal",
        "Algorithm 1: the density that makes the Agrawal code optimal",
    )?;
    ctx.done();

    let cells: Vec<Vec<String>> = rows
        .iter()
        .map(|r| {
            vec![
                r.density.clone(),
                r.constraint.to_string(),
                format!("{}", r.exposure_factor),
                num(r.dt),
                num(r.average_gain),
                num(r.risk),
            ]
        })
        .collect();
    let table = html::table(
        &format!("average gain over the best snapshot on average (L = {LENGTH})"),
        &[
            "density",
            "constraint",
            "exposure factor c",
            "dt",
            "average gain",
            "risk",
        ],
        &cells,
    );
    let rev_table = html::table(
        "density the Agrawal code is optimal for (dt = 1)",
        &["quantity", "value"],
        &[
            vec![
                "99% of the mass on".into(),
                format!("[{}, {}]", num(r.support[0]), num(r.support[1])),
            ],
            vec!["mass near v = 0".into(), num(r.mass_near_zero)],
            vec![
                "fraction where |α̂| increases".into(),
                num(r.increasing_fraction),
            ],
        ],
    );
    let mut body = html::lead(
        "A camera rarely knows the velocity; it knows a distribution ρ(v). The code that minimises \
         the expected noise has |α̂| = w^(1/4), w built from ρ (Thm VII.1.1), discretised by Thm III.2.1; a binary \
         shutter (open/closed slots) is optimised directly. The exposure factor c says how many best \
         snapshots the code spans: longer codes gain more, on average, but at a higher risk (spread of \
         R(v)). Conversely, Algorithm 1 reads off a code the density it is optimal for.",
        "Thm VII.1.1, Cor VII.1.2, ch. VIII §2–3 (average gain, risk), Algorithm 1 with (VII.5).",
    );
    body.push_str(&html::side_by_side(&table, &html::grid(&eff_figs, 1)));
    body.push_str(&html::grid(&code_figs, 2));
    body.push_str("<h3>Reverse engineering: which velocities is the Agrawal code made for?</h3>\n");
    body.push_str(&html::side_by_side(
        &format!(
            "{rev_table}{}",
            html::p(
                "A code optimal for some density has a non-increasing |α̂| (Thm VII.2.1); the \
                 Agrawal code is not, so (VII.5) drops the increasing parts."
            )
        ),
        &html::figure(&reverse_fig),
    ));
    Ok((
        rows,
        ReverseRow {
            code: "agrawal",
            dt: r.dt,
            support: r.support,
            mass_near_zero: r.mass_near_zero,
            increasing_fraction: r.increasing_fraction,
        },
        Section {
            id: "design",
            title: "3. Code design".into(),
            body,
            highlights: vec![eff_figs[0].titled("3. efficiency R(v) of optimal codes")],
        },
    ))
}
