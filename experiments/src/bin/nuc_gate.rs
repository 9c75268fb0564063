//! The line coherence of clean, real and simulated-NU frames, and MIRE's coherence threshold
//! swept: the cases the test sends to the identity and what that does to RMSE^CI (the
//! evidence behind `photonlab_nuc::metrics::DEFAULT_COHERENCE`, docs/nuc/benchmark.md).
//!
//! `cargo run --release -p photonlab-experiments --bin nuc_gate`

use photonlab_core::metrics::{rmse, rmse_ci};
use photonlab_core::Image;
use photonlab_experiments::io::asset;
use photonlab_experiments::nuc_bench::{scenes, simulate, FAMILIES, NOISES, REAL, STRENGTHS};
use photonlab_experiments::Res;
use photonlab_nuc::metrics::line_coherence;
use photonlab_nuc::{mire, Axis, MireConfig};

const USAGE: &str = "usage: nuc_gate";

fn main() -> Res<()> {
    photonlab_experiments::args(USAGE);
    gate()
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
