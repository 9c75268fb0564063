//! Prints every number of `docs/flutter/fidelity.md`: the thesis' printed figures of the flutter
//! chapters (theorems and Tables V.A.1, VI.A.2, VIII.A.1–A.4) next to photonlab's.
//!
//! `cargo run --release -p photonlab-experiments --bin thesis_tables -- [section]`, sections
//! `snapshot`, `codes`, `rmse`, `blur`, `tables`, `risk`, `trimodal`, `mip`, `burst`
//! (default: all).

use photonlab_flutter::code_eval::{evaluate_code_against, snapshot_on_average_at, CodeTiming};
use photonlab_flutter::design::{
    best_snapshot_on_average, design, design_time_step, efficiency_at, efficiency_curve, evaluate,
    numerical_code, snapshot_noise, Constraint, DesignConfig, SnapshotOnAverage,
};
use photonlab_flutter::discretize::{discretize, mip_ideal_beta_hat};
use photonlab_flutter::mip_analytic::{
    mip_camera_table, MipTableParametrisation, THESIS_MIP_EXPOSURES, THESIS_MIP_RATIOS,
    THESIS_TABLE_V_A_1,
};
use photonlab_flutter::paradox::truncated_sinc_gain;
use photonlab_flutter::real_gain::design_real;
use photonlab_flutter::{
    best_snapshot, burst_report, compare_still_mixture, mip_camera_report, snr_report,
    still_scene_report, BuiltinCode, Burst, Code, MipCamera, ShutterKind, SlotPhase,
    VelocityDensity,
};
use std::error::Error;
use std::f64::consts::PI;

type R<T> = std::result::Result<T, Box<dyn Error>>;

const USAGE: &str =
    "usage: thesis_tables [all|snapshot|codes|rmse|blur|tables|risk|trimodal|mip|burst]";

/// A section of the report.
type Section = (&'static str, fn() -> R<()>);

fn pct(ours: f64, thesis: f64) -> String {
    format!("{:+.2}%", 100.0 * (ours / thesis - 1.0))
}

fn section(name: &str) {
    println!("\n== {name} ==");
}

fn snapshot_section() -> R<()> {
    section("best snapshot (Thm V.1.2, Cor VI.1.7, Cor VI.1.8)");
    let b = best_snapshot(1.0)?;
    println!(
        "best blur |v|dt*           thesis 1.0909   photonlab {:.4}   ({})",
        b.best_blur,
        pct(b.best_blur, 1.0909)
    );
    println!(
        "SNR constant C             thesis 0.1359   photonlab {:.5}",
        b.snr_constant
    );
    println!(
        "ideal gain 1/(2 pi C)      thesis 1.171    photonlab {:.4}",
        b.ideal_flutter_gain
    );
    // The thesis' C = 0.1359 rounded, used as 1/(2π·0.1359).
    println!(
        "  1/(2 pi 0.1359) = {:.4} (the thesis' 1.171 from its rounded C)",
        1.0 / (2.0 * PI * 0.1359)
    );
    let g = truncated_sinc_gain(b.best_blur)?;
    println!(
        "Cor VI.1.8 truncated sinc  thesis 1.04     photonlab {g:.4}   (squared ratio {:.4})",
        g * g
    );
    // The printed 1.0909 against coarse rules for ∫dξ/sinc²(ξb/2π) (Simpson, n intervals).
    for n in [8usize, 16, 20, 50] {
        let mut best = (0.0, f64::INFINITY);
        for i in 9000..13000 {
            let blur = i as f64 * 1e-4;
            let e = simpson(
                &|xi: f64| photonlab_flutter::spectrum::sinc(xi * blur / (2.0 * PI)).powi(-2),
                -PI,
                PI,
                n,
            ) / blur;
            if e < best.1 {
                best = (blur, e);
            }
        }
        println!(
            "  Simpson with {n:>2} intervals in xi: best blur {:.4}",
            best.0
        );
    }
    let e1 = snapshot_noise(1.0, 1.0)?;
    println!(
        "E(1) = 4 pi ln 2           {:.6} vs {:.6}",
        e1,
        4.0 * PI * 2f64.ln()
    );
    Ok(())
}

fn gain(code: &Code, kind: ShutterKind) -> R<Option<f64>> {
    Ok(snr_report(code, 1.0, kind)?.gain_vs_best_snapshot)
}

fn codes_section() -> R<()> {
    section("codes at v = 1, dt = 1 (snr --all; Table VI.A.2)");
    println!(
        "{:>12} {:>3} {:>10} {:>10} {:>9} {:>9} {:>10} {:>8} {:>8}",
        "code", "L", "invertible", "min|FT|", "l1", "l2^2", "noise N", "gain", "analog"
    );
    for b in BuiltinCode::ALL {
        let c = b.code(1.0)?;
        let r = snr_report(&c, 1.0, ShutterKind::Numerical)?;
        let analog = if c.is_analog() {
            gain(&c, ShutterKind::Analog)?.map_or("-".into(), |g| format!("{g:.4}"))
        } else {
            "-".into()
        };
        println!(
            "{:>12} {:>3} {:>10} {:>10.4} {:>9.4} {:>9.4} {:>10} {:>8} {:>8}",
            b.name(),
            c.len(),
            if r.invertible { "yes" } else { "no" },
            r.min_abs_ft,
            r.l1_norm,
            r.l2_norm_sq,
            r.noise_integral.map_or("-".into(), |n| format!("{n:.4}")),
            r.gain_vs_best_snapshot
                .map_or("-".into(), |g| format!("{g:.4}")),
            analog
        );
    }
    let mut printed = BuiltinCode::Mip.coeffs()?;
    printed.remove(26);
    let old = Code::new(printed, 1.0)?;
    let r = snr_report(&old, 1.0, ShutterKind::Numerical)?;
    println!(
        "{:>12} {:>3} {:>10} {:>10.4} {:>9.4} {:>9.4} {:>10.4} {:>8.4}  (the 51 printed values alone)",
        "mip-51",
        old.len(),
        "yes",
        r.min_abs_ft,
        r.l1_norm,
        r.l2_norm_sq,
        r.noise_integral.unwrap_or(f64::NAN),
        r.gain_vs_best_snapshot.unwrap_or(f64::NAN)
    );
    // Thm III.2.1 with the half-slot phase kept reproduces the printed code.
    let d = discretize(mip_ideal_beta_hat(1.0), 1.0, 1.0, 52, SlotPhase::Keep)?;
    let m = BuiltinCode::Mip.coeffs()?;
    let dev = d
        .coeffs()
        .iter()
        .zip(&m)
        .map(|(a, b)| (a / d.coeffs()[26] - b).abs())
        .fold(0.0, f64::max);
    println!(
        "Thm III.2.1 (phase kept, k = -26..25) / tap k=0 vs the 52-tap mip: max |diff| {dev:.2e}"
    );
    let agr = gain(&BuiltinCode::Agrawal.code(1.0)?, ShutterKind::Numerical)?.unwrap_or(0.0);
    let mip = gain(&BuiltinCode::Mip.code(1.0)?, ShutterKind::Numerical)?.unwrap_or(0.0);
    println!(
        "Table VI.A.2 Agrawal       thesis 0.5636   photonlab {agr:.4}   ({})",
        pct(agr, 0.5636)
    );
    println!(
        "Table VI.A.2 MIP (a, T=1)  thesis 0.6233   coded mip (52) {mip:.4} ({}), mip-ideal {:.4}",
        pct(mip, 0.6233),
        gain(&BuiltinCode::MipIdeal.code(1.0)?, ShutterKind::Numerical)?.unwrap_or(0.0)
    );
    // 1000-point Riemann sums of both noise integrals (the thesis' Algorithm 2, step 5).
    let mip_code = BuiltinCode::Mip.code(1.0)?;
    let b = best_snapshot(1.0)?;
    for (label, nodes) in [
        ("midpoints", 1000usize),
        ("1001 nodes with both ends", 1001),
    ] {
        let h = 2.0 * PI / 1000.0;
        let xs: Vec<f64> = (0..nodes)
            .map(|i| {
                if nodes == 1000 {
                    -PI + (i as f64 + 0.5) * h
                } else {
                    -PI + i as f64 * h
                }
            })
            .collect();
        let n_code: f64 = mip_code.l2_norm_sq()
            * xs.iter()
                .map(|&x| h / photonlab_flutter::abs_alpha_hat(&mip_code, x).powi(2))
                .sum::<f64>();
        let n_snap: f64 = xs
            .iter()
            .map(|&x| {
                h / (b.best_exposure
                    * photonlab_flutter::spectrum::sinc(x * b.best_blur / (2.0 * PI)).powi(2))
            })
            .sum();
        println!(
            "  coded mip, 1000-point Riemann sums ({label}): {:.4}",
            (n_snap / n_code).sqrt()
        );
    }
    let cam = mip_camera_report(&MipCamera::new(1.0, 1.0, 1.0)?, 1.0)?;
    println!(
        "  accelerating camera a = 1, T = 1, v = 1: {:.4}",
        cam.gain_vs_best_snapshot.unwrap_or(0.0)
    );
    let acc = still_scene_report(&BuiltinCode::Agrawal.code(1.0)?, ShutterKind::Numerical)?;
    println!(
        "ch. III 1.1: Agrawal at v = 0 loses sqrt 2: SNR ratio to accumulation {:.4} (1/sqrt 2 = {:.4})",
        acc.gain_vs_accumulation.unwrap_or(0.0),
        0.5f64.sqrt()
    );
    Ok(())
}

fn rmse_section() -> R<()> {
    section("Table VIII.A.1 (RMSE at v = 1, SNR 100): ratios to the snapshot");
    // For an unbiased estimator RMSE ∝ √N (Prop II.4.1, Thm III.1.3): the ratios of RMSEs
    // between codes do not depend on the image.
    let snap = snr_report(
        &BuiltinCode::Snapshot.code(1.0)?,
        1.0,
        ShutterKind::Numerical,
    )?
    .noise_integral
    .unwrap_or(f64::NAN);
    let boat = [
        ("agrawal", 2.54),
        ("random", 2.25),
        ("mip", 2.31),
        ("sinc", 1.46),
    ];
    let house = [2.34, 2.01, 2.11, 1.33];
    for ((name, b), h) in boat.iter().zip(house) {
        let c = BuiltinCode::from_name(name).ok_or("code")?.code(1.0)?;
        let n = snr_report(&c, 1.0, ShutterKind::Numerical)?
            .noise_integral
            .unwrap_or(f64::NAN);
        println!(
            "{name:>8}: theory sqrt(N/N_snap) {:.3}   boat {:.3}   house {:.3}",
            (n / snap).sqrt(),
            b / 1.47,
            h / 1.34
        );
    }
    let mut printed = BuiltinCode::Mip.coeffs()?;
    printed.remove(26);
    let n51 = snr_report(&Code::new(printed, 1.0)?, 1.0, ShutterKind::Numerical)?
        .noise_integral
        .unwrap_or(f64::NAN);
    println!("  mip-51 (printed values only): {:.3}", (n51 / snap).sqrt());
    Ok(())
}

fn simpson(f: &dyn Fn(f64) -> f64, a: f64, b: f64, n: usize) -> f64 {
    let h = (b - a) / n as f64;
    let mut s = f(a) + f(b);
    for j in 1..n {
        s += f(a + j as f64 * h) * if j % 2 == 1 { 4.0 } else { 2.0 };
    }
    s * h / 3.0
}

fn blur_section() -> R<()> {
    section("best blur on average (Cor VII.3.2)");
    let g = VelocityDensity::gaussian(0.25)?;
    let u = VelocityDensity::uniform(1.0)?;
    let gs = best_snapshot_on_average(&g)?;
    let us = best_snapshot_on_average(&u)?;
    println!(
        "uniform   thesis 1.44   photonlab {:.4}   ({})",
        us.best_blur_on_average,
        pct(us.best_blur_on_average, 1.44)
    );
    println!(
        "gaussian  thesis 1.96   photonlab {:.4}   ({})",
        gs.best_blur_on_average,
        pct(gs.best_blur_on_average, 1.96)
    );
    // The thesis scans dt in steps of 0.001 v_max; a 5-point Simpson rule in v (4
    // intervals on [-v_max, v_max]) over the exact inner integral gives its printed values.
    for (name, rho) in [
        (
            "uniform",
            Box::new(|_v: f64| 1.0) as Box<dyn Fn(f64) -> f64>,
        ),
        (
            "gaussian",
            Box::new(|v: f64| (-v * v / (2.0 * 0.0625)).exp()),
        ),
    ] {
        for n in [4usize, 8, 100] {
            let mut best = (0.0, f64::INFINITY);
            for i in 1000..1999 {
                let dt = i as f64 * 1e-3;
                let e = simpson(
                    &|v: f64| rho(v) * snapshot_noise(v, dt).unwrap_or(f64::INFINITY),
                    -1.0,
                    1.0,
                    n,
                );
                if e < best.1 {
                    best = (dt, e);
                }
            }
            println!(
                "  {name:>8}: Simpson with {n:>3} intervals in v: best blur {:.3}",
                best.0
            );
        }
    }
    Ok(())
}

fn table_rows(
    d: &VelocityDensity,
    snap: &SnapshotOnAverage,
    factors: &[f64],
) -> R<Vec<(f64, f64, f64)>> {
    let mut out = Vec::new();
    for &c in factors {
        let dt = design_time_step(snap, 52, c)?;
        let cf = numerical_code(d, 52, dt)?;
        let p = evaluate(&cf, ShutterKind::Numerical, d, snap)?;
        out.push((p.average_gain, p.risk, p.variance()));
    }
    Ok(out)
}

/// What `design` returns (numerical, L = 52): gain, variance and the method kept.
fn design_rows(d: &VelocityDensity, factors: &[f64]) -> R<Vec<(f64, f64, &'static str)>> {
    let mut out = Vec::new();
    for &c in factors {
        let des = design(
            d,
            &DesignConfig {
                length: 52,
                exposure_factor: c,
                constraint: Constraint::Numerical,
                seed: 0,
            },
        )?;
        let method = des.numerical_method.map_or("-", |m| m.name());
        out.push((
            des.performance.average_gain,
            des.performance.variance(),
            method,
        ));
    }
    Ok(out)
}

fn tables_section() -> R<()> {
    section("Tables VIII.A.2 (truncated Gaussian sigma = 1/4) and VIII.A.3 (uniform on [-1, 1]), L = 52");
    let factors = [1.0, 2.0, 5.0, 10.0];
    let cases = [
        (
            "gaussian",
            VelocityDensity::gaussian(0.25)?,
            [0.9899, 1.1737, 1.2554, 1.2705],
            [0.0003, 0.0062, 0.0290, 0.0392],
            1.96,
        ),
        (
            "uniform",
            VelocityDensity::uniform(1.0)?,
            [1.01162, 1.0584, 1.0798, 1.0846],
            [0.0015, 0.00142, 0.0036, 0.0036],
            1.44,
        ),
    ];
    for (name, d, gains, risks, thesis_blur) in cases {
        let ours = best_snapshot_on_average(&d)?;
        let theirs = snapshot_on_average_at(&d, thesis_blur / d.v_max())?;
        let a = table_rows(&d, &ours, &factors)?;
        let b = table_rows(&d, &theirs, &factors)?;
        let o = design_rows(&d, &factors)?;
        println!(
            "{name}: best blur photonlab {:.4}, thesis {thesis_blur}",
            ours.best_blur_on_average
        );
        for (i, c) in factors.iter().enumerate() {
            println!(
                "  c = {c:>2}: thesis gain {:.4} risk {:.4} | closed form, dt* ours: gain {:.4} ({}) std {:.4} var {:.5} | closed form, thesis dt*: gain {:.4} ({}) std {:.4} var {:.5} ({}) | design(): gain {:.4} var {:.5} ({})",
                gains[i],
                risks[i],
                a[i].0,
                pct(a[i].0, gains[i]),
                a[i].1,
                a[i].2,
                b[i].0,
                pct(b[i].0, gains[i]),
                b[i].1,
                b[i].2,
                pct(b[i].2, risks[i]),
                o[i].0,
                o[i].1,
                o[i].2
            );
        }
    }
    Ok(())
}

fn risk_section() -> R<()> {
    section("risk definitions against the printed columns (closed-form codes, thesis dt*)");
    let cases = [
        (
            "gaussian",
            VelocityDensity::gaussian(0.25)?,
            [0.0003, 0.0062, 0.0290, 0.0392],
            1.96,
        ),
        (
            "uniform",
            VelocityDensity::uniform(1.0)?,
            [0.0015, 0.00142, 0.0036, 0.0036],
            1.44,
        ),
    ];
    for (name, d, risks, thesis_blur) in cases {
        for (label, snap) in [
            ("thesis dt*", snapshot_on_average_at(&d, thesis_blur)?),
            ("photonlab dt*", best_snapshot_on_average(&d)?),
        ] {
            println!("{name}, {label}:");
            for (i, c) in [1.0, 2.0, 5.0, 10.0].iter().enumerate() {
                let dt = design_time_step(&snap, 52, *c)?;
                let code = numerical_code(&d, 52, dt)?;
                let e = evaluate_code_against(
                    &code,
                    ShutterKind::Numerical,
                    &d,
                    &snap,
                    CodeTiming::AsGiven,
                    2001,
                )?;
                let m = e.performance.average_gain;
                // Variants over the 2001-point grid (Riemann weights ρ(v_i)).
                let w: f64 = e.curve.iter().map(|p| p.density).sum();
                let mad = e
                    .curve
                    .iter()
                    .map(|p| (p.efficiency - m).abs() * p.density)
                    .sum::<f64>()
                    / w;
                let n = e.curve.len() as f64;
                let um = e.curve.iter().map(|p| p.efficiency).sum::<f64>() / n;
                let ustd = (e
                    .curve
                    .iter()
                    .map(|p| (p.efficiency - um).powi(2))
                    .sum::<f64>()
                    / n)
                    .sqrt();
                println!(
                    "  c = {c:>2}: printed {:.5} | std (VIII.3) {:.5} | variance {:.5} | std/mean {:.5} | mean abs dev {:.5} | unweighted std on the support {:.5}",
                    risks[i],
                    e.performance.risk,
                    e.variance,
                    e.performance.risk / m,
                    mad,
                    ustd
                );
            }
        }
    }
    Ok(())
}

fn trimodal_section() -> R<()> {
    section("Table VIII.A.4: rho = 0.99 delta_0 + 0.005 (delta_15 + delta_-15), L = 52");
    let d = VelocityDensity::trimodal(0.99, 15.0)?;
    let snap = best_snapshot_on_average(&d)?;
    println!(
        "best blur on average {:.4} px (dt* = {:.6})",
        snap.best_blur_on_average, snap.best_exposure
    );
    for (c, g, r) in [(9.0, 2.7360, 0.0437), (25.0, 3.8404, 0.0766)] {
        let dt = design_time_step(&snap, 52, c)?;
        let cf = numerical_code(&d, 52, dt)?;
        let rd = design_real(&d, &snap, &cf, 0)?;
        let r0 = |code: &Code| efficiency_at(code, ShutterKind::Numerical, snap.best_exposure, 0.0);
        let r15 =
            |code: &Code| efficiency_at(code, ShutterKind::Numerical, snap.best_exposure, 15.0);
        println!("c = {c}: thesis gain {g} risk {r}");
        println!(
            "  closed form (Cor VII.1.2): gain {:.4} ({}) std {:.4} var {:.4}",
            rd.closed_form.average_gain,
            pct(rd.closed_form.average_gain, g),
            rd.closed_form.risk,
            rd.closed_form.variance()
        );
        println!(
            "  optimised (min expected noise): gain {:.4} ({}) std {:.4} var {:.4}  R(0) {:.4} R(15) {:.4}  expected-noise gain {:.4} (closed form {:.4})",
            rd.optimised.average_gain,
            pct(rd.optimised.average_gain, g),
            rd.optimised.risk,
            rd.optimised.variance(),
            r0(&rd.code)?.0,
            r15(&rd.code)?.0,
            rd.optimised.expected_noise_gain,
            rd.closed_form.expected_noise_gain
        );
        for kind in [Constraint::Analog, Constraint::Binary] {
            let des = design(
                &d,
                &DesignConfig {
                    length: 52,
                    exposure_factor: c,
                    constraint: kind,
                    seed: 0,
                },
            )?;
            println!(
                "  {} design: gain {:.4} std {:.4} var {:.4}",
                kind.name(),
                des.performance.average_gain,
                des.performance.risk,
                des.performance.variance()
            );
        }
        // The closed form plus a constant (the DC term a spike of w^{1/4} at 0 would add),
        // tuned to the printed gain: the variance it then has.
        let with_dc = |k: f64| -> R<photonlab_flutter::Performance> {
            let code = Code::new(cf.coeffs().iter().map(|a| a + k).collect(), dt)?;
            Ok(evaluate(&code, ShutterKind::Numerical, &d, &snap)?)
        };
        let (mut lo, mut hi) = (0.0, 50.0);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if with_dc(mid)?.average_gain < g {
                lo = mid
            } else {
                hi = mid
            }
        }
        let p = with_dc(lo)?;
        println!(
            "  closed form + {lo:.4} (tuned to the printed gain): gain {:.4} std {:.4} var {:.4}",
            p.average_gain,
            p.risk,
            p.variance()
        );
        println!(
            "  supremum of the average gain (the accumulation limit, R(15) -> 0): 0.99 sqrt(c) = {:.4}",
            0.99 * c.sqrt()
        );
        // The still mass as a narrow box of w, height 0.99/eps on |xi| <= pi eps, discretised
        // with the rest of w^{1/4} (layer cake, Thm III.2.1): the best gain over eps.
        let mut best = (0.0, 0.0);
        for i in 0..=35 {
            let eps = 10f64.powf(-6.0 + i as f64 * 0.2);
            if eps * dt > 1.0 {
                break;
            }
            let hs = (0.99 / eps + 0.01 / 15.0).powf(0.25) - (0.01f64 / 15.0).powf(0.25);
            let hb = (0.01f64 / 15.0).powf(0.25);
            let a = discretize(
                photonlab_flutter::discretize::sinc_beta_hat(eps),
                eps,
                dt,
                52,
                SlotPhase::Drop,
            )?;
            let bx = discretize(
                photonlab_flutter::discretize::sinc_beta_hat(15.0),
                15.0,
                dt,
                52,
                SlotPhase::Drop,
            )?;
            let code = Code::new(
                a.coeffs()
                    .iter()
                    .zip(bx.coeffs())
                    .map(|(x, y)| hs * x + hb * y)
                    .collect(),
                dt,
            )?;
            let g = evaluate(&code, ShutterKind::Numerical, &d, &snap)?.average_gain;
            if g > best.1 {
                best = (eps, g);
            }
        }
        println!(
            "  still mass as a box of w of half-width pi eps: best gain {:.4} at eps = {:.3}",
            best.1, best.0
        );
    }
    Ok(())
}

fn mip_section() -> R<()> {
    section("Table V.A.1: accelerating camera, gain over the best snapshot at |v|");
    let asym = |t: f64, r: f64| -> R<f64> {
        // Large-T limit: |K̂|² → 2π/(|a|ξ), N → T|a|π/2, gain → √(2 N*(v)/(π T |a|)).
        Ok((2.0 * best_snapshot(1.0)?.noise_integral * r / (PI * t)).sqrt())
    };
    // Thm V.2.1's kernel assumes T/2 ≥ |v/a|; applied at T = 1, |v/a| = 1 (a = v = 1) it is
    // the kernel of p(s) = s²/2 on s ∈ [-1/2, 3/2]: a camera a = 1, T = 2, v = 1/2 (mass 2).
    let h1 = mip_camera_report(&MipCamera::new(1.0, 2.0, 0.5)?, 1.0)?
        .gain_vs_best_snapshot
        .unwrap_or(0.0);
    println!(
        "T = 1, |v/a| = 1 with Thm V.2.1 beyond its validity: {h1:.4} (with ||K||_1 taken as T = 1: {:.4}); printed 0.6233",
        h1 * 2f64.sqrt()
    );
    for (label, par) in [
        (
            "v = 1, a = 1/ratio",
            MipTableParametrisation::FixedVelocity { velocity: 1.0 },
        ),
        (
            "a = 1, v = ratio",
            MipTableParametrisation::FixedAccel { accel: 1.0 },
        ),
    ] {
        let t = mip_camera_table(&THESIS_MIP_EXPOSURES, &THESIS_MIP_RATIOS, par)?;
        println!("{label}: computed (printed) [asymptotic 2.3431 sqrt(ratio/T)]");
        for (i, row) in t.iter().enumerate() {
            let cells: Vec<String> = row
                .iter()
                .enumerate()
                .map(|(j, c)| {
                    format!(
                        "{:.4e} ({:.4e}) [{:.4e}]",
                        c.report.gain_vs_best_snapshot.unwrap_or(0.0),
                        THESIS_TABLE_V_A_1[i][j],
                        asym(c.exposure, c.ratio).unwrap_or(f64::NAN)
                    )
                })
                .collect();
            println!("  T = {:>5}: {}", THESIS_MIP_EXPOSURES[i], cells.join("  "));
        }
    }
    Ok(())
}

fn burst_section() -> R<()> {
    section("burst (Thm II.7.1), still scene (Thm II.5.1), still background + moving fraction");
    for l in [1usize, 4, 16, 52] {
        let r = burst_report(&Burst::best_for(l, 1.0)?, 1.0)?;
        println!(
            "burst of {l:>2} best snapshots at v = 1: gain {:.6} (sqrt L = {:.6})",
            r.gain_vs_best_snapshot.unwrap_or(0.0),
            (l as f64).sqrt()
        );
    }
    let s = still_scene_report(
        &BuiltinCode::Accumulation.code(1.0)?,
        ShutterKind::Numerical,
    )?;
    println!(
        "v = 0, accumulation of 52: SNR/sqrt(u) {:.4}, gain vs best snapshot {:?}",
        s.snr_per_sqrt_intensity.unwrap_or(0.0),
        s.gain_vs_best_snapshot
    );
    for (eps, v0, c) in [(0.01, 15.0, 9.0), (0.01, 15.0, 25.0), (0.1, 1.0, 5.0)] {
        let m = compare_still_mixture(eps, v0, 52, c, 0)?;
        println!(
            "eps {eps}, v0 {v0}, c {c}: flutter {:.4} [R(0) {:.4}, R(v0) {:.4}, expected noise {:.4}] | burst registered {:.4} [R(v0) {:.4}, expected noise {:.4}] | burst on the background {:.4} [R(v0) {:.4}, expected noise {}]",
            m.flutter_average_gain,
            m.flutter_still,
            m.flutter_moving,
            m.flutter.performance.expected_noise,
            m.burst_average_gain_registered,
            m.burst_moving_registered,
            m.burst_expected_noise_registered,
            m.burst_average_gain_blurred,
            m.burst_moving_blurred,
            m.burst_expected_noise_blurred
        );
    }
    let agr = evaluate_code_against(
        &BuiltinCode::Agrawal.code(1.0)?,
        ShutterKind::Numerical,
        &VelocityDensity::gaussian(0.25)?,
        &best_snapshot_on_average(&VelocityDensity::gaussian(0.25)?)?,
        CodeTiming::ExposureFactor(5.0),
        101,
    )?;
    let curve = efficiency_curve(
        &agr.code,
        ShutterKind::Numerical,
        &VelocityDensity::gaussian(0.25)?,
        &agr.snapshot,
        5,
    )?;
    println!(
        "Agrawal at c = 5 on the Gaussian: average gain {:.4}, risk {:.4}, R(v) at v = -1, -0.5, 0, 0.5, 1: {:?}",
        agr.performance.average_gain,
        agr.performance.risk,
        curve
            .iter()
            .map(|p| (p.efficiency * 1e4).round() / 1e4)
            .collect::<Vec<_>>()
    );
    Ok(())
}

fn main() -> R<()> {
    let which = photonlab_experiments::args(USAGE)
        .into_iter()
        .next()
        .unwrap_or_else(|| "all".into());
    let all = which == "all";
    let run: [Section; 9] = [
        ("snapshot", snapshot_section),
        ("codes", codes_section),
        ("rmse", rmse_section),
        ("blur", blur_section),
        ("tables", tables_section),
        ("risk", risk_section),
        ("trimodal", trimodal_section),
        ("mip", mip_section),
        ("burst", burst_section),
    ];
    let mut any = false;
    for (name, f) in run {
        if all || which == name {
            f()?;
            any = true;
        }
    }
    if !any {
        return Err(format!("unknown section `{which}`").into());
    }
    Ok(())
}
