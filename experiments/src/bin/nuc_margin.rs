//! ADMIRE's patch margin swept: the change of clean images against RMSE^CI on simulated NU.
//!
//! `cargo run --release -p photonlab-experiments --bin nuc_margin -- [SIZE]` (default 512)

use photonlab_core::metrics::rmse_ci;
use photonlab_core::Image;
use photonlab_experiments::nuc_bench::{corrupt, load, IMAGES};
use photonlab_experiments::Res;
use photonlab_nuc::{admire, AdmireConfig};

const USAGE: &str = "usage: nuc_margin [SIZE]";

fn main() -> Res<()> {
    let a = photonlab_experiments::args(USAGE);
    margin(photonlab_experiments::parse_or(
        a.first().map(String::as_str),
        512,
    )?)
}

/// ADMIRE's patch margin: the RMSE it causes on clean images (adaptive step alone and with
/// denoising) against its mean RMSE^CI on simulated NU (strengths 0.5/1/2, seeds 1/2).
fn margin(size: usize) -> Res<()> {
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
