//! Why ADMIRE's adaptive step lost to MIRE, and the variants that do not: patch shapes,
//! anchors, caps and two truth-aware oracles, RMSE^CI against MIRE and the seam statistic
//! (docs/nuc/single-frame.md); `--quick`: one strength and two noise levels; `--grid`: the
//! candidate default rules on the whole benchmark grid.
//!
//! `cargo run --release -p photonlab-experiments --bin nuc_adaptive -- [--quick | --grid]`

use photonlab_core::metrics::rmse_ci;
use photonlab_core::Image;
use photonlab_experiments::nuc_bench::{
    order_violations, scenes, simulate, FAMILIES, NOISES, STRENGTHS,
};
use photonlab_experiments::Res;
use photonlab_nuc::{admire, mire, mire_at, AdmireConfig, Anchor, Axis, MireConfig};

const USAGE: &str = "usage: nuc_adaptive [--quick | --grid]";

fn main() -> Res<()> {
    let a = photonlab_experiments::args(USAGE);
    if a.first().map(String::as_str) == Some("--grid") {
        adaptive_grid()
    } else {
        adaptive(&a)
    }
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
        ("patch (8x8, s<=s*, identity +5%)", base.patch_rule()),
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
                            // The patch rule: how often a patch keeps the identity.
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
        "\npatch rule: {:.1}% of the patches keep s = 0 on average",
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
