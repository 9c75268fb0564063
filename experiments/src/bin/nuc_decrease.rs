//! The relative TV-line decrease at MIRE's s* on clean, simulated-NU and real infrared images
//! (what a significance margin on the global scan must stay below); `--bench`: the same on
//! the benchmark scenes and NU families, with the stripe index.
//!
//! `cargo run --release -p photonlab-experiments --bin nuc_decrease -- [SIZE | --bench]`
//! (default size 512)

use photonlab_core::Image;
use photonlab_experiments::io::asset;
use photonlab_experiments::nuc_bench::{corrupt, load, scenes, simulate, FAMILIES, IMAGES};
use photonlab_experiments::Res;
use photonlab_nuc::{mire, stripe_index, Axis, MireConfig};

const USAGE: &str = "usage: nuc_decrease [SIZE | --bench]";

fn main() -> Res<()> {
    let a = photonlab_experiments::args(USAGE);
    match a.first().map(String::as_str) {
        Some("--bench") => decrease_bench(),
        size => decrease(photonlab_experiments::parse_or(size, 512)?),
    }
}

/// `1 − TV(MIRE_{s*}) / TV(input)` of one image under MIRE's literal argmin.
fn relative_decrease(image: &Image, axis: Axis) -> Res<(f64, f64)> {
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

fn decrease(size: usize) -> Res<()> {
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
    for (file, axis) in [
        ("flir_t420.fff", Axis::Columns),
        ("megawave_infrared.img", Axis::Rows),
    ] {
        let im = asset(&format!("infrared/{file}"))?;
        let (s, d) = relative_decrease(&im, axis)?;
        println!("| {file} | {s} | {d:.5} |");
    }
    Ok(())
}
