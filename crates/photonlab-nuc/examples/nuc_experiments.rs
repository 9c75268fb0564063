//! Experiments behind the numbers of the NUC documentation, on the committed clean images:
//!
//! - `quality`: RMSE^CI of the corrupted input, TV-line, column statistics, MIRE and ADMIRE
//!   per image, strength, seed and noise level;
//! - `gamma`: ADMIRE's stripe-threshold multiplier γ swept on simulated NU (σ = 6);
//! - `sigma`: accuracy of the noise estimator on images with known Gaussian noise;
//! - `clean`: how much MIRE and ADMIRE change clean images (the safety check);
//! - `decrease`: the relative TV-line decrease at MIRE's s* on clean, simulated-NU and real
//!   infrared images (what a significance margin on the global scan must stay below);
//! - `margin`: ADMIRE's patch margin swept: change of clean images against RMSE^CI on
//!   simulated NU.
//!
//! `cargo run --release -p photonlab-nuc --example nuc_experiments -- [quality|gamma|sigma] [SIZE]`
//! (SIZE: side of the centre crop, 512 = whole image).

use photonlab_core::io::read_image;
use photonlab_core::metrics::rmse_ci;
use photonlab_core::{Image, SampleFormat};
use photonlab_nuc::{
    admire, column_statistics, estimate_sigma, mire, simulate_nu, tv_line_correction, AdmireConfig,
    Axis, MireConfig, SimulationConfig,
};
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};
use std::path::Path;

const IMAGES: [&str; 4] = ["camera", "moon", "brick", "astronaut"];

fn load(name: &str, size: usize) -> Result<Image, Box<dyn std::error::Error>> {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../../assets/images/{name}.png"));
    let im = read_image(&p)?.image.to_grey();
    let (x0, y0) = ((im.width() - size) / 2, (im.height() - size) / 2);
    Ok(im.crop(x0, y0, size, size)?)
}

/// The 8-bit NU simulation of `clean` at one strength, seed and noise level.
fn corrupt(
    clean: &Image,
    strength: f64,
    seed: u64,
    noise_sigma: f64,
) -> Result<photonlab_nuc::NuSimulation, Box<dyn std::error::Error>> {
    let cfg = SimulationConfig {
        strength,
        seed,
        noise_sigma,
        ..SimulationConfig::default()
    };
    Ok(simulate_nu(clean, SampleFormat::U8, &cfg)?)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let what = args.get(1).map_or("quality", String::as_str);
    let size: usize = args.get(2).map_or(Ok(512), |s| s.parse())?;
    match what {
        "quality" => quality(size),
        "gamma" => gamma(size),
        "sigma" => sigma(size),
        "clean" => clean_images(size),
        "margin" => margin(size),
        "decrease" => decrease(size),
        other => Err(format!("unknown experiment {other}").into()),
    }
}

fn quality(size: usize) -> Result<(), Box<dyn std::error::Error>> {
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

fn sigma(size: usize) -> Result<(), Box<dyn std::error::Error>> {
    let sigmas = [0.0, 2.0, 5.0, 10.0, 20.0];
    println!(
        "| image | {} |",
        sigmas.map(|s| format!("σ = {s}")).join(" | ")
    );
    for name in IMAGES {
        let clean = load(name, size)?;
        let mut cells = Vec::new();
        for (k, &s) in sigmas.iter().enumerate() {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(k as u64);
            let noise = Normal::new(0.0f32, s as f32)?;
            let noisy =
                clean.map_planes(|p| p.iter().map(|&v| v + noise.sample(&mut rng)).collect())?;
            cells.push(format!("{:.2}", estimate_sigma(&noisy)));
        }
        println!("| {name} | {} |", cells.join(" | "));
    }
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
