//! Experiments behind the numbers of the NUC documentation, on the committed images:
//!
//! - `sigma`: the noise estimator against the true σ (the noise each frame holds) on every
//!   benchmark scene, σ = 1..10, without non-uniformity, with it (raw input) and after MIRE;
//!   the old MAD estimator beside it; `sigma --sweep`: the estimator's parameters;
//! - `adaptive`: why ADMIRE's adaptive step lost to MIRE, and the variants that do not
//!   (patch shapes, anchors, caps, oracle scales; RMSE^CI and the seam statistic);
//! - `quality [OUT_DIR]`: the benchmark (docs/nuc/benchmark_tables.md, bench/nuc_benchmark.csv):
//!   scenes x NU families x strengths x noise levels, every method; with `--export DIR` it
//!   also writes the corrupted arrays for the peer tools of `bench/nuc_peers.py`, and with
//!   `--peers DIR` it scores their outputs with the same RMSE^CI;
//! - `legacy`: the issue-6 quality table (four 512² images, one NU family);
//! - `gamma`: ADMIRE's stripe-threshold multiplier γ swept on simulated NU (σ = 6);
//! - `clean`: how much MIRE and ADMIRE change clean images (the safety check);
//! - `decrease`: the relative TV-line decrease at MIRE's s* on clean, simulated-NU and real
//!   infrared images (what a significance margin on the global scan must stay below);
//! - `margin`: ADMIRE's patch margin swept: change of clean images against RMSE^CI on
//!   simulated NU;
//! - `gate`: the line coherence of clean, real and simulated-NU frames, and MIRE's coherence
//!   threshold swept (`metrics::DEFAULT_COHERENCE`).
//!
//! `cargo run --release -p photonlab-nuc --example nuc_experiments -- EXPERIMENT [ARGS]`

use photonlab_io::read_image;
use photonlab_core::metrics::{rmse, rmse_ci};
use photonlab_core::{Image, SampleFormat};
use photonlab_nuc::metrics::line_coherence;
use photonlab_nuc::{
    admire, column_statistics, estimate_noise, estimate_sigma_mad, mire, mire_at, simulate_nu,
    simulate_nu_family, stripe_index, tv_line, tv_line_correction, AdmireConfig, Anchor, Axis,
    MireConfig, NoiseConfig, NuFamily, SimulationConfig,
};
use std::path::{Path, PathBuf};
use std::time::Instant;

type Res<T> = Result<T, Box<dyn std::error::Error>>;

const IMAGES: [&str; 4] = ["camera", "moon", "brick", "astronaut"];

fn asset(rel: &str) -> Res<Image> {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets")
        .join(rel);
    Ok(read_image(&p)?.image)
}

fn load(name: &str, size: usize) -> Res<Image> {
    let im = asset(&format!("images/{name}.png"))?.to_grey();
    let (x0, y0) = ((im.width() - size) / 2, (im.height() - size) / 2);
    Ok(im.crop(x0, y0, size, size)?)
}

/// One benchmark scene: a clean grey image and its class.
struct Scene {
    name: &'static str,
    kind: &'static str,
    image: Image,
}

/// The benchmark scenes (256x256 crops, text whole at 448x172), see assets/LICENSES.md.
fn scenes() -> Res<Vec<Scene>> {
    let crop = |file: &str, x: usize, y: usize| -> Res<Image> {
        let im = asset(&format!("images/{file}.png"))?.to_grey();
        Ok(im.crop(x, y, 256.min(im.width() - x), 256.min(im.height() - y))?)
    };
    Ok(vec![
        Scene {
            name: "sky",
            kind: "smooth",
            image: crop("rocket", 200, 0)?,
        },
        Scene {
            name: "moon",
            kind: "smooth",
            image: crop("moon", 128, 128)?,
        },
        Scene {
            name: "grass",
            kind: "textured",
            image: crop("grass", 0, 0)?,
        },
        Scene {
            name: "gravel",
            kind: "textured",
            image: crop("gravel", 0, 0)?,
        },
        Scene {
            name: "fabric",
            kind: "textured",
            image: crop("astronaut", 40, 256)?,
        },
        Scene {
            name: "brick",
            kind: "man-made",
            image: crop("brick", 128, 128)?,
        },
        Scene {
            name: "towers",
            kind: "man-made",
            image: crop("rocket", 0, 100)?,
        },
        Scene {
            name: "text",
            kind: "man-made",
            image: crop("text", 0, 0)?,
        },
        Scene {
            name: "camera",
            kind: "man-made",
            image: crop("camera", 128, 128)?,
        },
    ])
}

/// A benchmark NU family: a transfer-function family along an axis.
#[derive(Clone, Copy)]
struct Family {
    name: &'static str,
    family: NuFamily,
    axis: Axis,
}

const FAMILIES: [Family; 6] = [
    Family {
        name: "offset",
        family: NuFamily::Offset,
        axis: Axis::Columns,
    },
    Family {
        name: "gain-offset",
        family: NuFamily::GainOffset,
        axis: Axis::Columns,
    },
    Family {
        name: "gamma",
        family: NuFamily::Gamma,
        axis: Axis::Columns,
    },
    Family {
        name: "bowed",
        family: NuFamily::Bowed,
        axis: Axis::Columns,
    },
    Family {
        name: "drift",
        family: NuFamily::Drift,
        axis: Axis::Columns,
    },
    Family {
        name: "rows",
        family: NuFamily::Bowed,
        axis: Axis::Rows,
    },
];

/// The 8-bit simulation of `clean` for one family, strength, seed and noise level.
fn simulate(clean: &Image, f: Family, strength: f64, seed: u64, noise: f64) -> Res<Image> {
    let cfg = SimulationConfig {
        strength,
        seed,
        noise_sigma: noise,
        axis: f.axis,
        ..SimulationConfig::default()
    };
    Ok(simulate_nu_family(clean, SampleFormat::U8, &cfg, f.family)?.corrupted)
}

/// The 8-bit NU simulation of `clean` at one strength, seed and noise level (issue-6 model).
fn corrupt(
    clean: &Image,
    strength: f64,
    seed: u64,
    noise_sigma: f64,
) -> Res<photonlab_nuc::NuSimulation> {
    let cfg = SimulationConfig {
        strength,
        seed,
        noise_sigma,
        ..SimulationConfig::default()
    };
    Ok(simulate_nu(clean, SampleFormat::U8, &cfg)?)
}

fn main() -> Res<()> {
    let args: Vec<String> = std::env::args().collect();
    let what = args.get(1).map_or("quality", String::as_str);
    let rest = &args[args.len().min(2)..];
    let size = || -> Res<usize> { Ok(rest.first().map_or(Ok(512), |s| s.parse())?) };
    match what {
        "sigma" if rest.first().map(String::as_str) == Some("--sweep") => sigma_sweep(),
        "sigma" => sigma_table(),
        "adaptive" if rest.first().map(String::as_str) == Some("--grid") => adaptive_grid(),
        "adaptive" => adaptive(rest),
        "quality" => quality(rest),
        "legacy" => legacy_quality(size()?),
        "gamma" => gamma(size()?),
        "clean" => clean_images(size()?),
        "margin" => margin(size()?),
        "decrease" if rest.first().map(String::as_str) == Some("--bench") => decrease_bench(),
        "decrease" => decrease(size()?),
        "gate" => gate(),
        other => Err(format!("unknown experiment {other}").into()),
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

/// Column-order violations: the mean, over pairs of neighbours along the lines, of the part
/// of the output's difference that contradicts the input's order (the whole difference where
/// the input ties). Zero for any per-line non-decreasing map that keeps ties, as every MIRE_s
/// (and every φ_j⁻¹) is: what a blend of patches with different scales adds is an artefact,
/// a seam.
fn order_violations(input: &Image, output: &Image, axis: Axis) -> f64 {
    let (w, h) = (input.width(), input.height());
    let (a, b) = (input.plane(0), output.plane(0));
    let (mut sum, mut n) = (0.0f64, 0usize);
    let mut visit = |i: usize, k: usize| {
        let (dx, dy) = (a[k] - a[i], b[k] - b[i]);
        let bad = if dx > 0.0 {
            (-dy).max(0.0)
        } else if dx < 0.0 {
            dy.max(0.0)
        } else {
            dy.abs()
        };
        sum += f64::from(bad);
        n += 1;
    };
    match axis {
        Axis::Columns => {
            (0..h - 1).for_each(|y| (0..w).for_each(|x| visit(y * w + x, (y + 1) * w + x)))
        }
        Axis::Rows => (0..h).for_each(|y| (0..w - 1).for_each(|x| visit(y * w + x, y * w + x + 1))),
    }
    sum / n.max(1) as f64
}

/// The named adaptive-step variants of the study (denoising off).
fn variants() -> Vec<(&'static str, AdmireConfig)> {
    let base = AdmireConfig {
        denoise: false,
        ..AdmireConfig::default()
    };
    let g = |patch, along, margin, cap| AdmireConfig {
        patch,
        patch_along: along,
        margin,
        cap_factor: cap,
        anchor: Anchor::Global,
        ..base
    };
    let c = |patch, along, margin| AdmireConfig {
        cap_factor: 1.0,
        ..g(patch, along, margin, 1.0)
    };
    let col = Some(usize::MAX);
    vec![
        ("issue-6 (8x8, s<=s*, identity +5%)", base.issue6()),
        ("thesis literal (8x8, all s, no margin)", base.thesis()),
        ("8x8, all s, anchor s* +5%", g(8, None, 0.05, f64::INFINITY)),
        (
            "32 x column, all s, no margin",
            g(32, col, 0.0, f64::INFINITY),
        ),
        ("8x8, s<=s*, anchor s* +5%", c(8, None, 0.05)),
        ("32x32, s<=s*, anchor s* +2%", c(32, None, 0.02)),
        ("16 x column, s<=s*, anchor s* +2%", c(16, col, 0.02)),
        ("24 x column, s<=s*, no margin", c(24, col, 0.0)),
        ("32 x column, s<=s*, no margin", c(32, col, 0.0)),
        ("32 x column, s<=s*, anchor s* +0.5%", c(32, col, 0.005)),
        (
            "32 x column, s<=s*, anchor s* +2% (default)",
            c(32, col, 0.02),
        ),
        ("48 x column, s<=s*, no margin", c(48, col, 0.0)),
    ]
}

/// The study of the adaptive step: per variant, RMSE^CI relative to MIRE (mean, worst) and
/// the seam statistic, over scenes x {offset, gain-offset, bowed} x strengths {0.5, 1, 2} x
/// σ {0, 2, 6}, seed 1; plus two oracles that know the truth (the best single scale, and the
/// best scale per 32-column strip) bounding what any adaptive rule can gain.
fn adaptive(args: &[String]) -> Res<()> {
    let quick = args.iter().any(|a| a == "--quick");
    let vs = variants();
    let fams = FAMILIES;
    let strengths: &[f64] = if quick { &[1.0] } else { &[0.5, 1.0, 2.0] };
    let noises: &[f64] = if quick { &[0.0, 6.0] } else { &[0.0, 2.0, 6.0] };
    let mut ratio = vec![Vec::new(); vs.len() + 2];
    let mut seams = vec![0.0f64; vs.len()];
    let mut zero_share = 0.0f64;
    let mut cases = 0usize;
    let all_scenes = scenes()?;
    let per_family_n = (all_scenes.len() * strengths.len() * noises.len()) as f64;
    let mut per_family = vec![vec![0.0f64; vs.len()]; fams.len()];
    for sc in all_scenes {
        let mut per_scene = vec![0.0f64; vs.len() + 2];
        let mut n_scene = 0.0;
        for (fi, &f) in fams.iter().enumerate() {
            for &x in strengths {
                for &noise in noises {
                    let o = simulate(&sc.image, f, x, 1, noise)?;
                    let axis = f.axis;
                    let m = mire(
                        &o,
                        &MireConfig {
                            axis,
                            ..MireConfig::default()
                        },
                    )?;
                    let rm = rmse_ci(&sc.image, &m.image, 0)?;
                    for (k, (_, cfg)) in vs.iter().enumerate() {
                        let a = admire(&o, &AdmireConfig { axis, ..*cfg })?;
                        let r = rmse_ci(&sc.image, &a.image, 0)? / rm;
                        ratio[k].push(r);
                        per_family[fi][k] += r / per_family_n;
                        per_scene[k] += r;
                        seams[k] += order_violations(&o, &a.image, axis);
                        if k == 0 {
                            // The issue-6 rule: how often a patch keeps the identity.
                            let total: usize = a.s_histogram.iter().map(|h| h.1).sum();
                            zero_share += a.s_histogram[0].1 as f64 / total as f64;
                        }
                    }
                    // Oracles: the best global scale, and the best scale per 32-column strip.
                    let scales: Vec<f64> = (0..=16).map(|k| k as f64 * 0.5).collect();
                    let outs: Vec<Image> = scales
                        .iter()
                        .map(|&s| mire_at(&o, axis, s))
                        .collect::<Result<_, _>>()?;
                    let best = outs
                        .iter()
                        .map(|im| rmse_ci(&sc.image, im, 0))
                        .collect::<Result<Vec<_>, _>>()?
                        .into_iter()
                        .fold(f64::INFINITY, f64::min);
                    ratio[vs.len()].push(best / rm);
                    per_scene[vs.len()] += best / rm;
                    let strip = oracle_strips(&sc.image, &outs, 32, axis)?;
                    let r = rmse_ci(&sc.image, &strip, 0)? / rm;
                    ratio[vs.len() + 1].push(r);
                    per_scene[vs.len() + 1] += r;
                    n_scene += 1.0;
                    cases += 1;
                }
            }
        }
        eprintln!(
            "{}: {}",
            sc.name,
            per_scene
                .iter()
                .map(|v| format!("{:.3}", v / n_scene))
                .collect::<Vec<_>>()
                .join(" ")
        );
    }
    println!("{cases} cases; RMSE^CI of the adaptive step (no denoising) / MIRE's\n");
    println!("| variant | mean | worst | cases > +2% | seam statistic (grey levels) |");
    println!("|---|---|---|---|---|");
    let names: Vec<&str> = vs
        .iter()
        .map(|v| v.0)
        .chain([
            "oracle: best global s",
            "oracle: best s per 32-column strip",
        ])
        .collect();
    for (k, name) in names.iter().enumerate() {
        let r = &ratio[k];
        let mean = r.iter().sum::<f64>() / r.len() as f64;
        let worst = r.iter().copied().fold(0.0, f64::max);
        let over = r.iter().filter(|&&v| v > 1.02).count();
        let seam = if k < vs.len() {
            format!("{:.4}", seams[k] / cases as f64)
        } else {
            "—".into()
        };
        println!("| {name} | {mean:.4} | {worst:.4} | {over} | {seam} |");
    }
    println!(
        "\nissue-6 rule: {:.1}% of the patches keep s = 0 on average",
        100.0 * zero_share / cases as f64
    );
    println!("\nmean ratio per family\n");
    println!("| variant | {} |", fams.map(|f| f.name).join(" | "));
    println!("|---|{}", "---|".repeat(fams.len()));
    for (k, (name, _)) in vs.iter().enumerate() {
        println!(
            "| {name} | {} |",
            per_family
                .iter()
                .map(|r| format!("{:.4}", r[k]))
                .collect::<Vec<_>>()
                .join(" | ")
        );
    }
    Ok(())
}

/// Candidate default rules on the whole benchmark grid (every scene, family, strength,
/// noise level and seed of `quality`): RMSE^CI of the adaptive step / MIRE's, mean, worst,
/// cases above +2%.
fn adaptive_grid() -> Res<()> {
    let base = AdmireConfig {
        denoise: false,
        ..AdmireConfig::default()
    };
    let strip = |patch, margin| AdmireConfig {
        patch,
        margin,
        ..base
    };
    let vs: Vec<(String, AdmireConfig)> = vec![
        ("32 x column, +0.5%".into(), strip(32, 0.005)),
        ("32 x column, +1%".into(), strip(32, 0.01)),
        ("32 x column, +2%".into(), strip(32, 0.02)),
        ("48 x column, +1%".into(), strip(48, 0.01)),
        ("64 x column, +1%".into(), strip(64, 0.01)),
        ("64 x column, +2%".into(), strip(64, 0.02)),
        (
            "32x32, +2%".into(),
            AdmireConfig {
                patch_along: None,
                ..strip(32, 0.02)
            },
        ),
    ];
    let mut ratio = vec![Vec::new(); vs.len()];
    let mut worst = vec![(0.0f64, String::new()); vs.len()];
    for sc in scenes()? {
        for f in FAMILIES {
            for x in STRENGTHS {
                for noise in NOISES {
                    for seed in [1u64, 2] {
                        let o = simulate(&sc.image, f, x, seed, noise)?;
                        let axis = f.axis;
                        let m = mire(
                            &o,
                            &MireConfig {
                                axis,
                                ..MireConfig::default()
                            },
                        )?;
                        let rm = rmse_ci(&sc.image, &m.image, 0)?;
                        for (k, (_, cfg)) in vs.iter().enumerate() {
                            let a = admire(&o, &AdmireConfig { axis, ..*cfg })?;
                            let r = rmse_ci(&sc.image, &a.image, 0)? / rm;
                            ratio[k].push(r);
                            if r > worst[k].0 {
                                worst[k] =
                                    (r, format!("{}_{}_x{x}_n{noise}_s{seed}", sc.name, f.name));
                            }
                        }
                    }
                }
            }
        }
        eprintln!("{} done", sc.name);
    }
    println!("| rule (s <= s*, anchor s*) | mean | worst (case) | cases > +2% | cases > +1% |");
    println!("|---|---|---|---|---|");
    for (k, (name, _)) in vs.iter().enumerate() {
        let r = &ratio[k];
        println!(
            "| {name} | {:.4} | {:.4} ({}) | {} | {} |",
            r.iter().sum::<f64>() / r.len() as f64,
            worst[k].0,
            worst[k].1,
            r.iter().filter(|&&v| v > 1.02).count(),
            r.iter().filter(|&&v| v > 1.01).count()
        );
    }
    Ok(())
}

/// The truth-aware oracle: every `strip`-column strip takes the MIRE_s closest to the truth
/// (after the global contrast change that RMSE^CI forgives, estimated on the whole frame).
fn oracle_strips(truth: &Image, outs: &[Image], strip: usize, axis: Axis) -> Res<Image> {
    if axis == Axis::Rows {
        let t: Vec<Image> = outs.iter().map(Image::transpose).collect();
        return Ok(oracle_strips(&truth.transpose(), &t, strip, Axis::Columns)?.transpose());
    }
    let (w, h) = (truth.width(), truth.height());
    // Specify every output's histogram onto the truth's (the contrast change RMSE^CI ignores).
    let mut sorted_truth: Vec<f32> = truth.plane(0).to_vec();
    sorted_truth.sort_by(f32::total_cmp);
    let aligned: Vec<Vec<f32>> = outs
        .iter()
        .map(|im| {
            let p = im.plane(0);
            let mut idx: Vec<usize> = (0..p.len()).collect();
            idx.sort_by(|&a, &b| p[a].total_cmp(&p[b]));
            let mut out = vec![0.0f32; p.len()];
            for (r, &i) in idx.iter().enumerate() {
                out[i] = sorted_truth[r];
            }
            out
        })
        .collect();
    let t = truth.plane(0);
    let mut data = vec![0.0f32; w * h];
    for x0 in (0..w).step_by(strip) {
        let x1 = (x0 + strip).min(w);
        let err = |k: usize| -> f64 {
            (0..h)
                .flat_map(|y| (x0..x1).map(move |x| y * w + x))
                .map(|i| f64::from(aligned[k][i] - t[i]).powi(2))
                .sum()
        };
        let best = (0..outs.len())
            .min_by(|&a, &b| err(a).total_cmp(&err(b)))
            .unwrap_or(0);
        for y in 0..h {
            for x in x0..x1 {
                data[y * w + x] = outs[best].plane(0)[y * w + x];
            }
        }
    }
    Ok(Image::grey(w, h, data)?)
}

/// Writes a `height x width` float32 C-order `.npy` (format 1.0).
fn write_npy(path: &Path, width: usize, height: usize, data: &[f32]) -> Res<()> {
    let mut header =
        format!("{{'descr': '<f4', 'fortran_order': False, 'shape': ({height}, {width}), }}");
    // Magic (6) + version (2) + length (2) + header + '\n' is a multiple of 64.
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let mut bytes = Vec::with_capacity(10 + header.len() + 4 * data.len());
    bytes.extend_from_slice(b"\x93NUMPY\x01\x00");
    bytes.extend_from_slice(&u16::try_from(header.len())?.to_le_bytes());
    bytes.extend_from_slice(header.as_bytes());
    for v in data {
        bytes.extend_from_slice(&v.to_le_bytes());
    }
    std::fs::write(path, bytes)?;
    Ok(())
}

/// Reads a 2-D little-endian float32 or float64 C-order `.npy` as a grey image.
fn read_npy(path: &Path) -> Res<Image> {
    let b = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
    if b.len() < 10 || &b[..6] != b"\x93NUMPY" {
        return Err(format!("{}: not a .npy file", path.display()).into());
    }
    let (hlen, start) = match b[6] {
        1 => (usize::from(u16::from_le_bytes([b[8], b[9]])), 10),
        _ => (u32::from_le_bytes([b[8], b[9], b[10], b[11]]) as usize, 12),
    };
    let header = std::str::from_utf8(&b[start..start + hlen])?;
    if header.contains("'fortran_order': True") {
        return Err(format!("{}: Fortran order", path.display()).into());
    }
    let shape = header
        .split("'shape': (")
        .nth(1)
        .and_then(|r| r.split(')').next())
        .ok_or("no shape")?;
    let dims: Vec<usize> = shape
        .split(',')
        .filter(|t| !t.trim().is_empty())
        .map(|t| t.trim().parse())
        .collect::<Result<_, _>>()?;
    let [h, w] = dims[..] else {
        return Err(format!("{}: not 2-D", path.display()).into());
    };
    let raw = &b[start + hlen..];
    let data: Vec<f32> = if header.contains("'<f4'") {
        raw.chunks_exact(4)
            .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect()
    } else if header.contains("'<f8'") {
        raw.chunks_exact(8)
            .map(|c| f64::from_le_bytes([c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]]) as f32)
            .collect()
    } else {
        return Err(format!("{}: dtype is not <f4 or <f8", path.display()).into());
    };
    if data.len() != w * h {
        return Err(format!("{}: truncated", path.display()).into());
    }
    Ok(Image::grey(w, h, data)?)
}

/// A method of the benchmark: name, and how it corrects a frame along an axis.
type Run = Box<dyn Fn(&Image, Axis) -> Res<Image>>;

fn methods() -> Vec<(&'static str, Run)> {
    let ad = |cfg: AdmireConfig| -> Run {
        Box::new(move |o: &Image, axis| Ok(admire(o, &AdmireConfig { axis, ..cfg })?.image))
    };
    let no_dn = AdmireConfig {
        denoise: false,
        ..AdmireConfig::default()
    };
    vec![
        ("input", Box::new(|o: &Image, _| Ok(o.clone())) as Run),
        (
            "MIRE",
            Box::new(|o: &Image, axis| {
                Ok(mire(
                    o,
                    &MireConfig {
                        axis,
                        ..MireConfig::default()
                    },
                )?
                .image)
            }),
        ),
        ("ADMIRE", ad(AdmireConfig::default())),
        ("ADMIRE adaptive step", ad(no_dn)),
        ("thesis adaptive step", ad(AdmireConfig::thesis(no_dn))),
        ("issue-6 adaptive step", ad(AdmireConfig::issue6(no_dn))),
        (
            "TV-line",
            Box::new(|o: &Image, axis| Ok(tv_line_correction(o, axis)?)),
        ),
        (
            "column statistics",
            Box::new(|o: &Image, axis| Ok(column_statistics(o, axis)?)),
        ),
    ]
}

/// One synthetic case of the benchmark.
struct Case {
    id: String,
    scene: usize,
    family: Family,
    strength: f64,
    sigma: f64,
    seed: u64,
}

/// The options of `quality`.
struct QualityArgs {
    work: PathBuf,
    export_only: bool,
    csv: PathBuf,
    md: PathBuf,
    seeds: Vec<u64>,
    quick: bool,
    /// Run every Nth case only.
    every: usize,
}

fn quality_args(args: &[String]) -> Res<QualityArgs> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut q = QualityArgs {
        work: root.join("bench/work"),
        export_only: false,
        csv: root.join("bench/nuc_benchmark.csv"),
        md: root.join("docs/nuc/benchmark_tables.md"),
        seeds: vec![1, 2],
        quick: false,
        every: 1,
    };
    let mut it = args.iter();
    while let Some(a) = it.next() {
        let mut val = || it.next().cloned().ok_or(format!("{a} needs a value"));
        match a.as_str() {
            "--work" => q.work = PathBuf::from(val()?),
            "--export" => q.export_only = true,
            "--csv" => q.csv = PathBuf::from(val()?),
            "--md" => q.md = PathBuf::from(val()?),
            "--seeds" => {
                q.seeds = val()?
                    .split(',')
                    .map(str::parse)
                    .collect::<Result<_, _>>()?
            }
            "--quick" => q.quick = true,
            // Every Nth case only (a spot check of a stored CSV against the current code).
            "--every" => q.every = val()?.parse::<usize>()?.max(1),
            other => return Err(format!("unknown option {other}").into()),
        }
    }
    Ok(q)
}

const STRENGTHS: [f64; 4] = [0.25, 0.5, 1.0, 2.0];
const NOISES: [f64; 6] = [0.0, 1.0, 2.0, 4.0, 6.0, 10.0];

/// The real infrared frames: file, axis.
const REAL: [(&str, &str, Axis); 2] = [
    ("flir_t420", "infrared/flir_t420.fff", Axis::Columns),
    ("megawave", "infrared/megawave_infrared.img", Axis::Rows),
];

/// One scored row of the CSV.
struct Row {
    case: String,
    scene: String,
    kind: String,
    family: String,
    axis: Axis,
    strength: f64,
    sigma: f64,
    seed: u64,
    method: String,
    rmse_ci: Option<f64>,
    tv_ratio: Option<f64>,
    stripe_db: Option<f64>,
    order: Option<f64>,
    ms: Option<f64>,
}

/// The benchmark: every scene x family x strength x noise x seed, every method, RMSE^CI and
/// time; the real frames scored by TV-line and the stripe index; the peers' outputs (written
/// by `bench/nuc_peers.py` under WORK/peers/METHOD/CASE.npy) scored the same way.
fn quality(args: &[String]) -> Res<()> {
    let q = quality_args(args)?;
    let scenes = scenes()?;
    let (strengths, noises): (&[f64], &[f64]) = if q.quick {
        (&[0.5, 2.0], &[0.0, 6.0])
    } else {
        (&STRENGTHS, &NOISES)
    };
    let mut cases = Vec::new();
    for (si, sc) in scenes.iter().enumerate() {
        for f in FAMILIES {
            for &strength in strengths {
                for &sigma in noises {
                    for &seed in &q.seeds {
                        cases.push(Case {
                            id: format!("{}_{}_x{strength}_n{sigma}_s{seed}", sc.name, f.name),
                            scene: si,
                            family: f,
                            strength,
                            sigma,
                            seed,
                        });
                    }
                }
            }
        }
    }
    let cases: Vec<Case> = cases.into_iter().step_by(q.every).collect();
    let cases_dir = q.work.join("cases");
    std::fs::create_dir_all(&cases_dir)?;
    let mut manifest = String::from("case,file,axis\n");
    let mut rows: Vec<Row> = Vec::new();
    let methods = methods();
    let peers_dir = q.work.join("peers");
    let peer_names: Vec<String> = match std::fs::read_dir(&peers_dir) {
        Ok(d) => {
            let mut v: Vec<String> = d
                .filter_map(|e| e.ok())
                .filter(|e| e.path().is_dir())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect();
            v.sort();
            v
        }
        Err(_) => Vec::new(),
    };
    let peer_ms = read_peer_times(&q.work.join("peer_times.csv"))?;
    let started = Instant::now();
    for (k, c) in cases.iter().enumerate() {
        let sc = &scenes[c.scene];
        let o = simulate(&sc.image, c.family, c.strength, c.seed, c.sigma)?;
        let file = format!("{}.npy", c.id);
        write_npy(&cases_dir.join(&file), o.width(), o.height(), o.plane(0))?;
        manifest.push_str(&format!("{},{file},{}\n", c.id, c.family.axis));
        if q.export_only {
            continue;
        }
        let base = |method: &str, rmse: f64, ms: Option<f64>| Row {
            case: c.id.clone(),
            scene: sc.name.into(),
            kind: sc.kind.into(),
            family: c.family.name.into(),
            axis: c.family.axis,
            strength: c.strength,
            sigma: c.sigma,
            seed: c.seed,
            method: method.into(),
            rmse_ci: Some(rmse),
            tv_ratio: None,
            stripe_db: None,
            order: None,
            ms,
        };
        for (name, run) in &methods {
            let t = Instant::now();
            let out = run(&o, c.family.axis)?;
            let ms = t.elapsed().as_secs_f64() * 1e3;
            rows.push(base(name, rmse_ci(&sc.image, &out, 0)?, Some(ms)));
        }
        for p in &peer_names {
            let out = read_npy(&peers_dir.join(p).join(&file))?;
            let ms = peer_ms.get(&(p.clone(), c.id.clone())).copied();
            rows.push(base(p, rmse_ci(&sc.image, &out, 0)?, ms));
        }
        if k % 100 == 99 {
            eprintln!(
                "{}/{} cases, {:.0} s",
                k + 1,
                cases.len(),
                started.elapsed().as_secs_f64()
            );
        }
    }
    // The real frames.
    let mut real_rows = Vec::new();
    for (name, rel, axis) in REAL {
        let o = asset(rel)?;
        let file = format!("{name}.npy");
        write_npy(&cases_dir.join(&file), o.width(), o.height(), o.plane(0))?;
        manifest.push_str(&format!("{name},{file},{axis}\n"));
        if q.export_only {
            continue;
        }
        let tv0 = tv_line(&o, axis);
        let mut outs: Vec<(String, Image, Option<f64>)> = Vec::new();
        for (m, run) in &methods {
            let t = Instant::now();
            let out = run(&o, axis)?;
            outs.push((m.to_string(), out, Some(t.elapsed().as_secs_f64() * 1e3)));
        }
        for p in &peer_names {
            let out = read_npy(&peers_dir.join(p).join(&file))?;
            let ms = peer_ms.get(&(p.clone(), name.to_string())).copied();
            outs.push((p.clone(), out, ms));
        }
        for (m, out, ms) in outs {
            real_rows.push(Row {
                case: name.into(),
                scene: name.into(),
                kind: "real infrared".into(),
                family: "real".into(),
                axis,
                strength: f64::NAN,
                sigma: f64::NAN,
                seed: 0,
                method: m,
                rmse_ci: None,
                tv_ratio: Some(tv_line(&out, axis) / tv0),
                stripe_db: Some(stripe_index(&out, axis)?),
                order: Some(order_violations(&o, &out, axis)),
                ms,
            });
        }
    }
    std::fs::write(q.work.join("manifest.csv"), manifest)?;
    if q.export_only {
        println!(
            "wrote {} cases + {} real frames under {}",
            cases.len(),
            REAL.len(),
            cases_dir.display()
        );
        return Ok(());
    }
    let clean = clean_table(&scenes)?;
    write_csv(&q.csv, rows.iter().chain(&real_rows))?;
    let md = report(&rows, &real_rows, &clean, &q, cases.len(), &peer_names);
    if let Some(d) = q.md.parent() {
        std::fs::create_dir_all(d)?;
    }
    std::fs::write(&q.md, &md)?;
    println!("{md}");
    eprintln!("wrote {} and {}", q.csv.display(), q.md.display());
    Ok(())
}

/// `WORK/peer_times.csv` (method,case,ms) written by the peer script.
fn read_peer_times(path: &Path) -> Res<std::collections::HashMap<(String, String), f64>> {
    let mut m = std::collections::HashMap::new();
    let Ok(text) = std::fs::read_to_string(path) else {
        return Ok(m);
    };
    for line in text.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        if let [method, case, ms] = f[..] {
            m.insert((method.to_string(), case.to_string()), ms.parse()?);
        }
    }
    Ok(m)
}

fn write_csv<'a>(path: &Path, rows: impl Iterator<Item = &'a Row>) -> Res<()> {
    let opt = |v: Option<f64>, p: usize| v.map_or(String::new(), |x| format!("{x:.p$}"));
    let mut s = String::from(
        "case,scene,kind,family,axis,strength,sigma,seed,method,rmse_ci,tv_ratio,stripe_db,order_violations,ms\n",
    );
    for r in rows {
        s.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
            r.case,
            r.scene,
            r.kind,
            r.family,
            r.axis,
            if r.strength.is_nan() {
                String::new()
            } else {
                r.strength.to_string()
            },
            if r.sigma.is_nan() {
                String::new()
            } else {
                r.sigma.to_string()
            },
            r.seed,
            r.method,
            opt(r.rmse_ci, 4),
            opt(r.tv_ratio, 4),
            opt(r.stripe_db, 2),
            opt(r.order, 4),
            opt(r.ms, 2)
        ));
    }
    if let Some(d) = path.parent() {
        std::fs::create_dir_all(d)?;
    }
    std::fs::write(path, s)?;
    Ok(())
}

/// Per scene and axis: RMSE (grey levels, not CI) of MIRE, the ADMIRE adaptive step and full
/// ADMIRE on the clean scene.
/// One row of the clean-scene table: scene, axis, RMSE of [MIRE, adaptive step, ADMIRE],
/// ADMIRE's estimated σ.
type CleanRow = (String, Axis, [f64; 3], f64);

fn clean_table(scenes: &[Scene]) -> Res<Vec<CleanRow>> {
    let mut out = Vec::new();
    for sc in scenes {
        for axis in [Axis::Columns, Axis::Rows] {
            let m = mire(
                &sc.image,
                &MireConfig {
                    axis,
                    ..MireConfig::default()
                },
            )?;
            let a = admire(
                &sc.image,
                &AdmireConfig {
                    axis,
                    denoise: false,
                    ..AdmireConfig::default()
                },
            )?;
            let d = admire(
                &sc.image,
                &AdmireConfig {
                    axis,
                    ..AdmireConfig::default()
                },
            )?;
            out.push((
                sc.name.to_string(),
                axis,
                [
                    rmse(&sc.image, &m.image, 0)?,
                    rmse(&sc.image, &a.image, 0)?,
                    rmse(&sc.image, &d.image, 0)?,
                ],
                d.sigma.unwrap_or(0.0),
            ));
        }
    }
    Ok(out)
}

fn mean(v: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = v.fold((0.0, 0usize), |(s, n), x| (s + x, n + 1));
    if n == 0 {
        f64::NAN
    } else {
        s / n as f64
    }
}

/// The markdown report of the benchmark.
fn report(
    rows: &[Row],
    real: &[Row],
    clean: &[CleanRow],
    q: &QualityArgs,
    ncases: usize,
    peers: &[String],
) -> String {
    use std::collections::HashMap;
    use std::fmt::Write;
    let mut md = String::new();
    let by: HashMap<(&str, &str), &Row> = rows
        .iter()
        .map(|r| ((r.case.as_str(), r.method.as_str()), r))
        .collect();
    let mut order: Vec<String> = methods().iter().map(|m| m.0.to_string()).collect();
    order.extend(peers.iter().cloned());
    let ratio = |r: &Row| -> Option<f64> {
        let m = by.get(&(r.case.as_str(), "MIRE"))?;
        Some(r.rmse_ci? / m.rmse_ci?)
    };
    let _ = writeln!(
        md,
        "# NUC benchmark (issue 17)\n\n\
         Generated by `cargo run --release -p photonlab-nuc --example nuc_experiments -- quality` \
         (with the peers: `bench/nuc_benchmark.sh`). {ncases} synthetic cases: {} scenes \
         (256x256 crops; text 448x172) x {} NU families x strengths {:?} x noise σ {:?} x seeds {:?}, \
         8-bit frames (`simulate_nu_family`, clipped and rounded), scored by RMSE^CI against the \
         clean scene (lower is better). Times are wall-clock per call on a shared 2-core machine \
         under load: indicative only. Raw rows: `bench/nuc_benchmark.csv`.\n",
        scenes().map(|s| s.len()).unwrap_or(0),
        FAMILIES.len(),
        if q.quick { vec![0.5, 2.0] } else { STRENGTHS.to_vec() },
        if q.quick { vec![0.0, 6.0] } else { NOISES.to_vec() },
        q.seeds
    );
    let table = |md: &mut String, sel: &dyn Fn(&Row) -> bool, title: &str| {
        let _ = writeln!(
            md,
            "### {title}\n\n| method | mean RMSE^CI | σ ≤ 1 | σ ≥ 4 | mean / MIRE | worst / MIRE (case) | worst RMSE^CI (case) | mean ms |\n|---|---|---|---|---|---|---|---|"
        );
        for m in &order {
            let rs: Vec<&Row> = rows.iter().filter(|r| &r.method == m && sel(r)).collect();
            if rs.is_empty() {
                continue;
            }
            let v = |f: &dyn Fn(&Row) -> bool| {
                mean(rs.iter().filter(|r| f(r)).filter_map(|r| r.rmse_ci))
            };
            let worst_ratio = rs
                .iter()
                .filter_map(|r| ratio(r).map(|x| (x, r)))
                .max_by(|a, b| a.0.total_cmp(&b.0));
            let worst_abs = rs
                .iter()
                .filter_map(|r| r.rmse_ci.map(|x| (x, r)))
                .max_by(|a, b| a.0.total_cmp(&b.0));
            let _ = writeln!(
                md,
                "| {m} | {:.3} | {:.3} | {:.3} | {:.4} | {} | {} | {} |",
                v(&|_| true),
                v(&|r| r.sigma <= 1.0),
                v(&|r| r.sigma >= 4.0),
                mean(rs.iter().filter_map(|r| ratio(r))),
                worst_ratio.map_or("—".into(), |(x, r)| format!("{x:.3} ({})", r.case)),
                worst_abs.map_or("—".into(), |(x, r)| format!("{x:.2} ({})", r.case)),
                {
                    let ms = mean(rs.iter().filter_map(|r| r.ms));
                    if ms.is_nan() {
                        "—".to_string()
                    } else {
                        format!("{ms:.1}")
                    }
                },
            );
        }
        md.push('\n');
    };
    md.push_str("## All families\n\n");
    table(&mut md, &|_| true, "every case");
    md.push_str("## Per family\n\n");
    for f in FAMILIES {
        table(
            &mut md,
            &|r: &Row| r.family == f.name,
            &format!("{} ({})", f.name, f.axis),
        );
    }
    md.push_str("## Per scene class\n\n");
    for kind in ["smooth", "textured", "man-made"] {
        table(&mut md, &|r: &Row| r.kind == kind, kind);
    }
    // Acceptance.
    md.push_str("## Acceptance (issue 17)\n\n| target | measured | |\n|---|---|---|\n");
    let fam_mean = |m: &str, f: &str, sel: &dyn Fn(f64) -> bool| {
        mean(
            rows.iter()
                .filter(|r| r.method == m && r.family == f && sel(r.sigma))
                .filter_map(|r| r.rmse_ci),
        )
    };
    for f in FAMILIES {
        let (a, m) = (
            fam_mean("ADMIRE", f.name, &|s| s >= 4.0),
            fam_mean("MIRE", f.name, &|s| s >= 4.0),
        );
        let _ = writeln!(
            md,
            "| {}: ADMIRE ≤ MIRE, mean at σ ≥ 4 | {a:.3} vs {m:.3} ({:+.1}%) | {} |",
            f.name,
            100.0 * (a / m - 1.0),
            if a <= m { "met" } else { "**missed**" }
        );
        let (a, m) = (
            fam_mean("ADMIRE", f.name, &|s| s <= 1.0),
            fam_mean("MIRE", f.name, &|s| s <= 1.0),
        );
        let _ = writeln!(
            md,
            "| {}: ADMIRE within 2% of MIRE, mean at σ ≤ 1 | {a:.3} vs {m:.3} ({:+.1}%) | {} |",
            f.name,
            100.0 * (a / m - 1.0),
            if a <= 1.02 * m { "met" } else { "**missed**" }
        );
    }
    let overall = |m: &str| {
        mean(
            rows.iter()
                .filter(|r| r.method == m)
                .filter_map(|r| r.rmse_ci),
        )
    };
    let step: Vec<f64> = rows
        .iter()
        .filter(|r| r.method == "ADMIRE adaptive step")
        .filter_map(ratio)
        .collect();
    let (sm, sw) = (
        mean(step.iter().copied()),
        step.iter().copied().fold(0.0, f64::max),
    );
    let _ = writeln!(
        md,
        "| adaptive step ≤ MIRE on average, every case ≤ +2% | mean ratio {sm:.4}, worst {sw:.4}, {} of {} cases above +2% | {} |",
        step.iter().filter(|&&x| x > 1.02).count(),
        step.len(),
        if sm <= 1.0 && sw <= 1.02 { "met" } else { "**missed**" }
    );
    for p in peers {
        let (mi, pe) = (overall("MIRE"), overall(p));
        let _ = writeln!(
            md,
            "| MIRE ahead of {p} on average | {mi:.3} vs {pe:.3} | {} |",
            if mi < pe { "met" } else { "**missed**" }
        );
    }
    let worst_clean = clean
        .iter()
        .flat_map(|c| [c.2[0], c.2[1]])
        .fold(0.0, f64::max);
    let _ = writeln!(
        md,
        "| clean scenes unchanged by MIRE and the adaptive step (RMSE < 0.5) | worst {worst_clean:.3} | {} |\n",
        if worst_clean < 0.5 { "met" } else { "**missed**" }
    );
    // Clean.
    md.push_str("## Clean scenes (RMSE in grey levels, not CI)\n\n| scene | axis | MIRE | ADMIRE adaptive step | ADMIRE (denoised) | estimated σ |\n|---|---|---|---|---|---|\n");
    for (name, axis, r, sigma) in clean {
        let _ = writeln!(
            md,
            "| {name} | {axis} | {:.3} | {:.3} | {:.3} | {sigma:.2} |",
            r[0], r[1], r[2]
        );
    }
    // Real.
    md.push_str("\n## Real infrared frames (no ground truth)\n\nTV-line after / before (lower: fewer stripes, or lost detail), the spectral stripe ratio (dB, ≈ 0 without stripes, see `photonlab_nuc::metrics`), the order-violation statistic (grey levels, 0 for any per-line monotone correction, seams otherwise), time.\n\n| frame | method | TV-line ratio | stripe index (dB) | order violations | ms |\n|---|---|---|---|---|---|\n");
    for r in real {
        let _ = writeln!(
            md,
            "| {} ({}) | {} | {:.4} | {:.2} | {:.4} | {} |",
            r.scene,
            r.axis,
            r.method,
            r.tv_ratio.unwrap_or(f64::NAN),
            r.stripe_db.unwrap_or(f64::NAN),
            r.order.unwrap_or(f64::NAN),
            r.ms.map_or("—".into(), |x| format!("{x:.1}"))
        );
    }
    md
}

fn legacy_quality(size: usize) -> Result<(), Box<dyn std::error::Error>> {
    println!("| image | strength | noise σ | seed | corrupted | tvline | colstats | MIRE (s*) | ADMIRE |");
    println!("|---|---|---|---|---|---|---|---|---|");
    for noise in [0.0, 6.0] {
        let mut mean = [0.0f64; 5];
        let mut n = 0.0;
        for name in IMAGES {
            let clean = load(name, size)?;
            for strength in [0.5, 1.0, 2.0] {
                for seed in [1u64, 2] {
                    let sim = corrupt(&clean, strength, seed, noise)?;
                    let o = &sim.corrupted;
                    let m = mire(o, &MireConfig::default())?;
                    let a = admire(o, &AdmireConfig::default())?;
                    let r = [
                        rmse_ci(&clean, o, 0)?,
                        rmse_ci(&clean, &tv_line_correction(o, Axis::Columns)?, 0)?,
                        rmse_ci(&clean, &column_statistics(o, Axis::Columns)?, 0)?,
                        rmse_ci(&clean, &m.image, 0)?,
                        rmse_ci(&clean, &a.image, 0)?,
                    ];
                    for (acc, v) in mean.iter_mut().zip(r) {
                        *acc += v;
                    }
                    n += 1.0;
                    println!(
                        "| {name} | {strength} | {noise} | {seed} | {:.2} | {:.2} | {:.2} | {:.2} ({}) | {:.2} |",
                        r[0], r[1], r[2], r[3], m.s_star, r[4]
                    );
                }
            }
        }
        println!(
            "| **mean** | | {noise} | | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} |",
            mean[0] / n,
            mean[1] / n,
            mean[2] / n,
            mean[3] / n,
            mean[4] / n
        );
    }
    Ok(())
}

fn gamma(size: usize) -> Result<(), Box<dyn std::error::Error>> {
    let gammas = [1.0f32, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 6.0];
    println!("mean RMSE^CI of ADMIRE over images x strengths {{0.5, 1, 2}} x seeds {{1, 2}}, noise σ = 6");
    println!(
        "| image | {} |",
        gammas.map(|g| format!("γ = {g}")).join(" | ")
    );
    let mut total = vec![0.0f64; gammas.len()];
    for name in IMAGES {
        let clean = load(name, size)?;
        let mut row = vec![0.0f64; gammas.len()];
        for strength in [0.5, 1.0, 2.0] {
            for seed in [1u64, 2] {
                let sim = corrupt(&clean, strength, seed, 6.0)?;
                for (k, &g) in gammas.iter().enumerate() {
                    let a = admire(
                        &sim.corrupted,
                        &AdmireConfig {
                            gamma: g,
                            ..AdmireConfig::default()
                        },
                    )?;
                    row[k] += rmse_ci(&clean, &a.image, 0)? / 6.0;
                }
            }
        }
        for (t, r) in total.iter_mut().zip(&row) {
            *t += r / IMAGES.len() as f64;
        }
        println!(
            "| {name} | {} |",
            row.iter()
                .map(|v| format!("{v:.3}"))
                .collect::<Vec<_>>()
                .join(" | ")
        );
    }
    println!(
        "| **mean** | {} |",
        total
            .iter()
            .map(|v| format!("{v:.3}"))
            .collect::<Vec<_>>()
            .join(" | ")
    );
    Ok(())
}

fn clean_images(size: usize) -> Result<(), Box<dyn std::error::Error>> {
    println!("| image | MIRE s* | MIRE RMSE | adaptive MIRE RMSE | ADMIRE RMSE (σ est.) | TV(s=0) | TV(s=0.5) | TV(s=8) |");
    for name in IMAGES {
        let clean = load(name, size)?;
        let m = mire(&clean, &MireConfig::default())?;
        let a = admire(
            &clean,
            &AdmireConfig {
                denoise: false,
                ..AdmireConfig::default()
            },
        )?;
        let d = admire(&clean, &AdmireConfig::default())?;
        println!(
            "| {name} | {} | {:.3} | {:.3} | {:.3} ({:.2}) | {:.0} | {:.0} | {:.0} |",
            m.s_star,
            photonlab_core::metrics::rmse(&clean, &m.image, 0)?,
            photonlab_core::metrics::rmse(&clean, &a.image, 0)?,
            photonlab_core::metrics::rmse(&clean, &d.image, 0)?,
            d.sigma.unwrap_or(0.0),
            m.tv_by_s[0].1,
            m.tv_by_s[1].1,
            m.tv_by_s[16].1
        );
    }
    Ok(())
}

/// ADMIRE's patch margin: the RMSE it causes on clean images (adaptive step alone and with
/// denoising) against its mean RMSE^CI on simulated NU (strengths 0.5/1/2, seeds 1/2).
fn margin(size: usize) -> Result<(), Box<dyn std::error::Error>> {
    let images: Vec<Image> = IMAGES
        .iter()
        .map(|n| load(n, size))
        .collect::<Result<_, _>>()?;
    let mut sims = Vec::new();
    for noise in [0.0, 6.0] {
        for (clean, _) in images.iter().zip(IMAGES) {
            for strength in [0.5, 1.0, 2.0] {
                for seed in [1u64, 2] {
                    sims.push((noise, clean, corrupt(clean, strength, seed, noise)?));
                }
            }
        }
    }
    println!("| margin | clean RMSE, adaptive step (camera/moon/brick/astronaut) | clean RMSE, ADMIRE | RMSE^CI σ=0 | RMSE^CI σ=6 |");
    println!("|---|---|---|---|---|");
    for margin in [0.0, 0.01, 0.02, 0.05, 0.1, 0.2] {
        let mut clean_adaptive = Vec::new();
        let mut clean_full = Vec::new();
        for clean in &images {
            let cfg = AdmireConfig {
                margin,
                denoise: false,
                ..AdmireConfig::default()
            };
            let a = admire(clean, &cfg)?;
            clean_adaptive.push(format!(
                "{:.2}",
                photonlab_core::metrics::rmse(clean, &a.image, 0)?
            ));
            let d = admire(
                clean,
                &AdmireConfig {
                    margin,
                    ..AdmireConfig::default()
                },
            )?;
            clean_full.push(format!(
                "{:.2}",
                photonlab_core::metrics::rmse(clean, &d.image, 0)?
            ));
        }
        let mut score = [0.0f64; 2];
        let mut count = [0.0f64; 2];
        for (noise, clean, sim) in &sims {
            let k = usize::from(*noise > 0.0);
            let a = admire(
                &sim.corrupted,
                &AdmireConfig {
                    margin,
                    ..AdmireConfig::default()
                },
            )?;
            score[k] += rmse_ci(clean, &a.image, 0)?;
            count[k] += 1.0;
        }
        println!(
            "| {margin} | {} | {} | {:.3} | {:.3} |",
            clean_adaptive.join(" / "),
            clean_full.join(" / "),
            score[0] / count[0],
            score[1] / count[1]
        );
    }
    Ok(())
}

/// `1 − TV(MIRE_{s*}) / TV(input)` of one image under MIRE's literal argmin.
fn relative_decrease(image: &Image, axis: Axis) -> Result<(f64, f64), Box<dyn std::error::Error>> {
    let r = mire(
        image,
        &MireConfig {
            axis,
            ..MireConfig::default()
        },
    )?;
    Ok((r.s_star, 1.0 - r.tv_after / r.tv_before))
}

/// `decrease` on the benchmark scenes: the relative TV-line decrease at MIRE's literal s* of
/// every clean scene (both axes), the smallest over each family's weakest NU (strength 0.25,
/// σ 0 and 10, seeds 1 and 2), and the stripe index of clean / corrupted / MIRE frames.
fn decrease_bench() -> Res<()> {
    let scenes = scenes()?;
    println!("| scene | axis | s* (literal) | decrease | stripe index clean (dB) |");
    println!("|---|---|---|---|---|");
    for sc in &scenes {
        for axis in [Axis::Columns, Axis::Rows] {
            let (s, d) = relative_decrease(&sc.image, axis)?;
            println!(
                "| {} | {axis} | {s} | {d:.5} | {:.2} |",
                sc.name,
                stripe_index(&sc.image, axis)?
            );
        }
    }
    println!("\n| family | smallest decrease at strength 0.25 (scene) | mean stripe index: clean / corrupted x1 / MIRE (dB) |");
    println!("|---|---|---|");
    for f in FAMILIES {
        let mut smallest = (f64::INFINITY, "");
        let mut si = [0.0f64; 3];
        let mut n = 0.0;
        for sc in &scenes {
            for noise in [0.0, 10.0] {
                for seed in [1u64, 2] {
                    let o = simulate(&sc.image, f, 0.25, seed, noise)?;
                    let (_, d) = relative_decrease(&o, f.axis)?;
                    if d < smallest.0 {
                        smallest = (d, sc.name);
                    }
                }
            }
            let o = simulate(&sc.image, f, 1.0, 1, 2.0)?;
            let m = mire(
                &o,
                &MireConfig {
                    axis: f.axis,
                    ..MireConfig::default()
                },
            )?;
            si[0] += stripe_index(&sc.image, f.axis)?;
            si[1] += stripe_index(&o, f.axis)?;
            si[2] += stripe_index(&m.image, f.axis)?;
            n += 1.0;
        }
        println!(
            "| {} | {:.5} ({}) | {:.2} / {:.2} / {:.2} |",
            f.name,
            smallest.0,
            smallest.1,
            si[0] / n,
            si[1] / n,
            si[2] / n
        );
    }
    Ok(())
}

fn decrease(size: usize) -> Result<(), Box<dyn std::error::Error>> {
    println!("| image | s* | relative TV-line decrease |");
    println!("|---|---|---|");
    for name in IMAGES {
        let (s, d) = relative_decrease(&load(name, size)?, Axis::Columns)?;
        println!("| {name} (clean) | {s} | {d:.5} |");
    }
    let mut smallest = f64::INFINITY;
    for name in IMAGES {
        let clean = load(name, size)?;
        for noise in [0.0, 6.0] {
            for strength in [0.25, 0.5, 1.0, 2.0] {
                for seed in [1u64, 2] {
                    let sim = corrupt(&clean, strength, seed, noise)?;
                    let (_, d) = relative_decrease(&sim.corrupted, Axis::Columns)?;
                    smallest = smallest.min(d);
                }
            }
        }
    }
    println!("| simulated NU, strengths 0.25–2, σ 0/6 (smallest) | | {smallest:.5} |");
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/infrared");
    for (file, axis) in [
        ("flir_t420.fff", Axis::Columns),
        ("megawave_infrared.img", Axis::Rows),
    ] {
        let im = read_image(&dir.join(file))?.image;
        let (s, d) = relative_decrease(&im, axis)?;
        println!("| {file} | {s} | {d:.5} |");
    }
    Ok(())
}

/// `gate`: the line coherence ([`line_coherence`]) of every clean benchmark scene (both axes,
/// with MIRE's change of it without the test), of the real frames, and of the 2592 NU cases;
/// then, for candidate thresholds, the cases the test would send to the identity and what
/// that does to RMSE^CI against MIRE without the test (the evidence behind
/// `metrics::DEFAULT_COHERENCE`).
fn gate() -> Res<()> {
    let scenes = scenes()?;
    let off = |axis| MireConfig {
        axis,
        coherence: 0.0,
        ..MireConfig::default()
    };
    let coherence = |im: &Image, axis| -> Res<f64> {
        Ok(line_coherence(im, axis)?.ok_or("frame too small for the line coherence")?)
    };
    println!("| clean scene | axis | line coherence | s* without the test | RMSE of MIRE without the test |");
    println!("|---|---|---|---|---|");
    for sc in &scenes {
        for axis in [Axis::Columns, Axis::Rows] {
            let m = mire(&sc.image, &off(axis))?;
            println!(
                "| {} | {axis} | {:.3} | {} | {:.3} |",
                sc.name,
                coherence(&sc.image, axis)?,
                m.s_star,
                rmse(&sc.image, &m.image, 0)?
            );
        }
    }
    for (name, rel, axis) in REAL {
        println!(
            "real {name} ({axis}): line coherence {:.3}",
            coherence(&asset(rel)?, axis)?
        );
    }
    // (coherence, RMSE^CI of the input, of MIRE without the test, scene, family, strength, σ)
    let mut rows = Vec::new();
    for (si, sc) in scenes.iter().enumerate() {
        for f in FAMILIES {
            for &strength in &STRENGTHS {
                for &noise in &NOISES {
                    for seed in [1u64, 2] {
                        let o = simulate(&sc.image, f, strength, seed, noise)?;
                        let m = mire(&o, &off(f.axis))?;
                        rows.push((
                            coherence(&o, f.axis)?,
                            rmse_ci(&sc.image, &o, 0)?,
                            rmse_ci(&sc.image, &m.image, 0)?,
                            si,
                            f.name,
                            strength,
                            noise,
                        ));
                    }
                }
            }
        }
    }
    let mean_m = rows.iter().map(|r| r.2).sum::<f64>() / rows.len() as f64;
    for t in [0.1, 0.12, 0.15, 0.2, 0.25] {
        // With the test, a case below t keeps its input (when MIRE without the test changed
        // it; otherwise both are the input).
        let score = |r: &(f64, f64, f64, usize, &str, f64, f64)| if r.0 < t { r.1 } else { r.2 };
        let gated: Vec<_> = rows.iter().filter(|r| r.0 < t).collect();
        let mean = rows.iter().map(score).sum::<f64>() / rows.len() as f64;
        println!(
            "threshold {t}: {} of {} cases to the identity; mean RMSE^CI {mean:.3} (without the test {mean_m:.3})",
            gated.len(),
            rows.len()
        );
        let mut worst = gated.clone();
        worst.sort_by(|a, b| (b.1 / b.2).total_cmp(&(a.1 / a.2)));
        for r in worst.iter().take(3) {
            println!(
                "    {:.3}x MIRE: {} {} strength {} σ {} (coherence {:.3})",
                r.1 / r.2,
                scenes[r.3].name,
                r.4,
                r.5,
                r.6,
                r.0
            );
        }
        for f in FAMILIES {
            let fr: Vec<_> = rows.iter().filter(|r| r.4 == f.name).collect();
            let with = fr.iter().map(|r| score(r)).sum::<f64>() / fr.len() as f64;
            let without = fr.iter().map(|r| r.2).sum::<f64>() / fr.len() as f64;
            let n = fr.iter().filter(|r| r.0 < t).count();
            println!(
                "    {}: {with:.3} vs {without:.3} ({n} to the identity)",
                f.name
            );
        }
    }
    Ok(())
}
