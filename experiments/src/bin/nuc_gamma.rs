//! ADMIRE's stripe-threshold multiplier γ swept on simulated NU (σ = 6): mean RMSE^CI per
//! image over strengths 0.5/1/2 and seeds 1/2.
//!
//! `cargo run --release -p photonlab-experiments --bin nuc_gamma -- [SIZE]` (default 512)

use photonlab_core::metrics::rmse_ci;
use photonlab_experiments::nuc_bench::{corrupt, load, IMAGES};
use photonlab_experiments::Res;
use photonlab_nuc::{admire, AdmireConfig};

const USAGE: &str = "usage: nuc_gamma [SIZE]";

fn main() -> Res<()> {
    let a = photonlab_experiments::args(USAGE);
    gamma(photonlab_experiments::parse_or(
        a.first().map(String::as_str),
        512,
    )?)
}

fn gamma(size: usize) -> Res<()> {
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
