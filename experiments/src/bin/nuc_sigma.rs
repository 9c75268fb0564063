//! The noise estimator against the true σ (the noise each frame holds) on every benchmark
//! scene, σ = 1..10, without non-uniformity, with it (raw input) and after MIRE, the old MAD
//! estimator beside it (docs/nuc/noise.md); `--sweep`: the estimator's parameters swept.
//!
//! `cargo run --release -p photonlab-experiments --bin nuc_sigma -- [--sweep]`

use photonlab_core::{Image, SampleFormat};
use photonlab_experiments::nuc_bench::{scenes, simulate, Family, FAMILIES};
use photonlab_experiments::Res;
use photonlab_nuc::{
    estimate_noise, estimate_sigma_mad, mire, simulate_nu_family, MireConfig, NoiseConfig,
    SimulationConfig,
};
use std::time::Instant;

const USAGE: &str = "usage: nuc_sigma [--sweep]";

fn main() -> Res<()> {
    let a = photonlab_experiments::args(USAGE);
    match a.first().map(String::as_str) {
        Some("--sweep") => sigma_sweep(),
        None => sigma_table(),
        Some(other) => Err(format!("unknown option {other}; {USAGE}").into()),
    }
}

/// The standard deviation of `a − b`, sample by sample.
fn sd_of_difference(a: &[f32], b: &[f32]) -> f64 {
    standard_deviation(a.iter().zip(b).map(|(&x, &y)| f64::from(x) - f64::from(y)))
}

/// The population standard deviation of some values.
fn standard_deviation(values: impl Iterator<Item = f64>) -> f64 {
    let d: Vec<f64> = values.collect();
    let m = d.iter().sum::<f64>() / d.len() as f64;
    (d.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / d.len() as f64).sqrt()
}

/// MIRE's column maps as lines: per column, the least-squares slope of MIRE's output against
/// its input, times the noise the column held (`noisy − free`); the σ of that. MIRE's maps are
/// monotone and, on the bowed NU, near-linear per column: mostly the inverse of the NU's gain.
fn noise_through_column_gains(noisy: &Image, output: &Image, free: &Image) -> f64 {
    let (w, h) = (noisy.width(), noisy.height());
    let (x, y, f) = (noisy.plane(0), output.plane(0), free.plane(0));
    let mut scaled = Vec::with_capacity(w * h);
    for c in 0..w {
        let col = |p: &[f32]| -> Vec<f64> { (0..h).map(|r| f64::from(p[r * w + c])).collect() };
        let (xc, yc, fc) = (col(x), col(y), col(f));
        let (mx, my) = (
            xc.iter().sum::<f64>() / h as f64,
            yc.iter().sum::<f64>() / h as f64,
        );
        let sxy: f64 = xc.iter().zip(&yc).map(|(a, b)| (a - mx) * (b - my)).sum();
        let sxx: f64 = xc.iter().map(|a| (a - mx) * (a - mx)).sum();
        let gain = if sxx > 0.0 { sxy / sxx } else { 1.0 };
        scaled.extend(xc.iter().zip(&fc).map(|(a, b)| gain * (a - b)));
    }
    standard_deviation(scaled.into_iter())
}

/// One input of the σ table and the σ of the noise it holds, from the same simulation without
/// the added noise and without rounding (`free`: same seed, so the same transfer functions).
/// The simulation adds the noise before each column's transfer function and rounds to 8 bits,
/// so the noise in a raw frame, the σ of `noisy − free`, is the added σ times the transfers'
/// slopes with the rounding's 1/12 grey level² on top (white at σ ≳ 0.5), less where the
/// frame clips. After MIRE it is that noise times MIRE's per-column gain
/// ([`noise_through_column_gains`]), the first-order effect of a monotone column map on it.
fn sigma_input(
    clean: &Image,
    nu: Option<(Family, f64)>,
    corrected: bool,
    s: f64,
) -> Res<(Image, f64)> {
    let (f, x) = nu.unwrap_or((FAMILIES[3], 0.0));
    let noisy = simulate(clean, f, x, 1, s)?;
    // Unrounded: the 8-bit rounding of the noisy frame is part of its noise, the rounding of
    // a noise-free frame would not be in it (the scenes' grey levels are not all integers).
    let cfg = SimulationConfig {
        strength: x,
        seed: 1,
        noise_sigma: 0.0,
        axis: f.axis,
        ..SimulationConfig::default()
    };
    let free = simulate_nu_family(clean, SampleFormat::F32, &cfg, f.family)?.corrupted;
    // Clipped as the 8-bit frame is.
    let top = SampleFormat::U8.max_value().unwrap_or(f32::MAX);
    let free = Image::grey(
        free.width(),
        free.height(),
        free.plane(0).iter().map(|v| v.clamp(0.0, top)).collect(),
    )?;
    if !corrected {
        let t = sd_of_difference(noisy.plane(0), free.plane(0));
        return Ok((noisy, t));
    }
    let out = mire(&noisy, &MireConfig::default())?.image;
    let t = noise_through_column_gains(&noisy, &out, &free);
    Ok((out, t))
}

/// The estimator's table: estimate / true σ on every scene, σ = 1, 2, 4, 6, 10, for the clean
/// scene plus noise, the same with NU (bowed, strength 1, and gain-offset, strength 2, raw
/// input) and after MIRE; the old MAD estimator on the first two. Seed 1. The true σ is the
/// noise the frame holds ([`sigma_input`]), not the σ the simulation added before the
/// transfer functions and the 8-bit rounding; the second table gives their ratio.
fn sigma_table() -> Res<()> {
    let sigmas = [1.0, 2.0, 4.0, 6.0, 10.0];
    let cfg = NoiseConfig::default();
    println!(
        "estimate / true σ, the true σ being the noise the frame holds (✗: more than 20% off); \
         σ = 0 column: the estimate itself\n"
    );
    println!(
        "| scene | input | {} | σ = 0 |",
        sigmas.map(|s| format!("σ = {s}")).join(" | ")
    );
    println!("|---|---|{}---|", "---|".repeat(sigmas.len()));
    let mut worst = (0.0f64, String::new());
    let mut total = (0usize, 0usize);
    let mut floored = 0usize;
    let bowed = FAMILIES[3];
    let gain = FAMILIES[1];
    // (label, NU family and strength, estimate after MIRE, old MAD estimator)
    type SigmaRow = (&'static str, Option<(Family, f64)>, bool, bool);
    let rows: [SigmaRow; 6] = [
        ("clean + noise", None, false, false),
        ("NU bowed 1, raw", Some((bowed, 1.0)), false, false),
        ("NU gain-offset 2, raw", Some((gain, 2.0)), false, false),
        ("NU bowed 1, after MIRE", Some((bowed, 1.0)), true, false),
        ("MAD, clean + noise", None, false, true),
        ("MAD, NU bowed 1, raw", Some((bowed, 1.0)), false, true),
    ];
    // true σ / added σ per input kind and σ, over the scenes: (min, max).
    let mut truth = vec![vec![(f64::INFINITY, 0.0f64); sigmas.len()]; 4];
    for sc in scenes()? {
        for (row, &(label, nu, corrected, mad)) in rows.iter().enumerate() {
            let estimate = |input: &Image| -> Res<f64> {
                Ok(if mad {
                    estimate_sigma_mad(input)
                } else {
                    estimate_noise(input, &cfg)?.sigma
                })
            };
            // The same input without added noise: what texture (and the photograph's own
            // noise) reads as. Where even its sum in quadrature with the true σ t,
            // sqrt(t² + e0²), is more than 20% above t, an estimate more than 20% above t is
            // the scene's floor ("✗ floor").
            let e0 = estimate(&sigma_input(&sc.image, nu, corrected, 0.0)?.0)?;
            let mut cells = Vec::new();
            for (k, &s) in sigmas.iter().enumerate() {
                let (input, t) = sigma_input(&sc.image, nu, corrected, s)?;
                if row < 4 {
                    let r = &mut truth[row][k];
                    *r = (r.0.min(t / s), r.1.max(t / s));
                }
                let r = estimate(&input)? / t;
                let ok = (r - 1.0).abs() <= 0.2;
                // Texture only adds: an estimate below 0.8 t is never the floor's.
                let floor = r > 1.2 && (t * t + e0 * e0).sqrt() / t > 1.2;
                if !mad {
                    total.1 += 1;
                    total.0 += usize::from(ok);
                    floored += usize::from(!ok && floor);
                    if (r - 1.0).abs() > (worst.0 - 1.0).abs() {
                        worst = (r, format!("{} {label} σ = {s}", sc.name));
                    }
                }
                let mark = match (ok, floor) {
                    (true, _) => "",
                    (false, true) => " ✗ floor",
                    (false, false) => " ✗",
                };
                cells.push(format!("{r:.2}{mark}"));
            }
            cells.push(format!("{e0:.2}"));
            println!(
                "| {} ({}) | {label} | {} |",
                sc.name,
                sc.kind,
                cells.join(" | ")
            );
        }
    }
    println!(
        "\nnew estimator: {}/{} cells within 20%; of the {} misses, {floored} at the scene's floor \
         (sqrt(t² + e0²) / t > 1.2, t the true σ, e0 the σ = 0 reading); worst {:.2} ({})",
        total.0,
        total.1,
        total.1 - total.0,
        worst.0,
        worst.1
    );
    println!("\ntrue σ / added σ, lowest and highest over the 9 scenes\n");
    println!(
        "| input | {} |",
        sigmas.map(|s| format!("σ = {s}")).join(" | ")
    );
    println!("|---|{}", "---|".repeat(sigmas.len()));
    for (row, t) in truth.iter().enumerate() {
        let cells: Vec<String> = t.iter().map(|(a, b)| format!("{a:.3}–{b:.3}")).collect();
        println!("| {} | {} |", rows[row].0, cells.join(" | "));
    }
    Ok(())
}

/// The estimator's parameters swept: share of cells within 20% (σ 1..10 on every scene,
/// clean + noise and bowed NU strength 1), mean |log(estimate / σ)|, time per estimate.
fn sigma_sweep() -> Res<()> {
    let scenes = scenes()?;
    let mut inputs = Vec::new();
    for sc in &scenes {
        for s in [1.0, 2.0, 4.0, 6.0, 10.0] {
            for nu in [None, Some((FAMILIES[3], 1.0))] {
                let (input, t) = sigma_input(&sc.image, nu, false, s)?;
                inputs.push((sc.kind, t, input));
            }
        }
    }
    println!("| patch | step | confidence | within 20% (all / smooth+man-made) | mean abs log ratio | ms per estimate |");
    println!("|---|---|---|---|---|---|");
    for (patch, step, confidence) in [
        (7, 2, 0.99),
        (7, 2, 0.95),
        (7, 2, 0.9),
        (7, 2, 0.8),
        (8, 2, 0.95),
        (8, 2, 0.9),
        (6, 2, 0.95),
        (7, 3, 0.95),
        (7, 1, 0.95),
    ] {
        let cfg = NoiseConfig {
            patch,
            step,
            confidence,
            ..NoiseConfig::default()
        };
        let (mut ok, mut ok_s, mut n_s, mut err) = (0usize, 0usize, 0usize, 0.0f64);
        let t = Instant::now();
        for (kind, s, im) in &inputs {
            let e = estimate_noise(im, &cfg)?.sigma;
            let good = (e / s - 1.0).abs() <= 0.2;
            ok += usize::from(good);
            if *kind != "textured" {
                n_s += 1;
                ok_s += usize::from(good);
            }
            err += (e / s).ln().abs();
        }
        let ms = t.elapsed().as_secs_f64() * 1e3 / inputs.len() as f64;
        println!(
            "| {patch} | {step} | {confidence} | {ok}/{} / {ok_s}/{n_s} | {:.3} | {ms:.1} |",
            inputs.len(),
            err / inputs.len() as f64
        );
    }
    Ok(())
}
