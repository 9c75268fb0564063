//! The quality table of the 8x8 patch rule's study: four 512² bundled images, the default NU
//! family, strengths 0.5/1/2, seeds 1/2, σ 0 and 6; RMSE^CI of the input, TV-line, column
//! statistics, MIRE and ADMIRE (docs/nuc/single-frame.md, "Quality on the bundled images").
//!
//! `cargo run --release -p photonlab-experiments --bin nuc_legacy -- [SIZE]` (default 512)

use photonlab_core::metrics::rmse_ci;
use photonlab_experiments::nuc_bench::{corrupt, load, IMAGES};
use photonlab_experiments::Res;
use photonlab_nuc::{
    admire, column_statistics, mire, tv_line_correction, AdmireConfig, Axis, MireConfig,
};

const USAGE: &str = "usage: nuc_legacy [SIZE]";

fn main() -> Res<()> {
    let a = photonlab_experiments::args(USAGE);
    legacy_quality(photonlab_experiments::parse_or(
        a.first().map(String::as_str),
        512,
    )?)
}

fn legacy_quality(size: usize) -> Res<()> {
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
