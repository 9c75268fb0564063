//! ADMIRE's column-strip adaptive step (strips anchored at s*): never more than 2% worse
//! than MIRE on pinned cases where the 8x8 patch rule loses more; clean images left exactly
//! as they are; no seams, by the order-violation statistic (what the output changes in the
//! order of two neighbours along a line) and by the stripe index.
#![allow(clippy::unwrap_used)] // test helpers outside #[test] functions

use photonlab_core::metrics::{rmse, rmse_ci};
use photonlab_core::{Image, SampleFormat};
use photonlab_io::read_image;
use photonlab_nuc::{
    admire, mire, simulate_nu_family, stripe_index, AdmireConfig, Axis, MireConfig, NuFamily,
    SimulationConfig,
};
use std::path::Path;

fn asset(rel: &str) -> Image {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets")
        .join(rel);
    read_image(&p).unwrap().image
}

/// The benchmark's 256x256 crop of a committed image.
fn crop(name: &str, x: usize, y: usize) -> Image {
    let im = asset(&format!("images/{name}.png")).to_grey();
    im.crop(x, y, 256.min(im.width() - x), 256.min(im.height() - y))
        .unwrap()
}

fn adaptive_only() -> AdmireConfig {
    AdmireConfig {
        denoise: false,
        ..AdmireConfig::default()
    }
}

/// The mean, over neighbour pairs along the lines, of the part of the output difference
/// that contradicts the input's order (all of it where the input ties). Zero for every
/// per-line non-decreasing, tie-keeping map, as MIRE_s is: a blend of patches that switch
/// scales along a line breaks it, which is how a seam shows.
fn order_violations(input: &Image, output: &Image, axis: Axis) -> f64 {
    let (w, h) = (input.width(), input.height());
    let (a, b) = (input.plane(0), output.plane(0));
    let pairs: Vec<(usize, usize)> = match axis {
        Axis::Columns => (0..(h - 1) * w).map(|i| (i, i + w)).collect(),
        Axis::Rows => (0..w * h)
            .filter(|i| i % w + 1 < w)
            .map(|i| (i, i + 1))
            .collect(),
    };
    let sum: f64 = pairs
        .iter()
        .map(|&(i, k)| {
            let (dx, dy) = (a[k] - a[i], b[k] - b[i]);
            f64::from(if dx > 0.0 {
                (-dy).max(0.0)
            } else if dx < 0.0 {
                dy.max(0.0)
            } else {
                dy.abs()
            })
        })
        .sum();
    sum / pairs.len() as f64
}

#[test]
fn the_adaptive_step_stays_within_two_percent_of_mire() {
    let grass = crop("grass", 0, 0);
    let gravel = crop("gravel", 0, 0);
    let brick = crop("brick", 128, 128);
    let sky = crop("rocket", 200, 0);
    // (scene, family, axis, strength, σ): the 8x8 patch rule's worst cases of the quick
    // benchmark (grass and gravel without noise) and cases where adaptivity pays.
    let cases: [(&str, &Image, NuFamily, Axis, f64, f64); 6] = [
        ("grass", &grass, NuFamily::Bowed, Axis::Rows, 2.0, 0.0),
        ("grass", &grass, NuFamily::Offset, Axis::Columns, 0.5, 0.0),
        ("gravel", &gravel, NuFamily::Bowed, Axis::Columns, 2.0, 0.0),
        (
            "brick",
            &brick,
            NuFamily::GainOffset,
            Axis::Columns,
            0.5,
            6.0,
        ),
        ("sky", &sky, NuFamily::Gamma, Axis::Columns, 1.0, 2.0),
        ("gravel", &gravel, NuFamily::Drift, Axis::Columns, 1.0, 6.0),
    ];
    let mut patch_rule_worst = 0.0f64;
    for (name, clean, family, axis, strength, sigma) in cases {
        let cfg = SimulationConfig {
            strength,
            seed: 1,
            noise_sigma: sigma,
            axis,
            ..SimulationConfig::default()
        };
        let o = simulate_nu_family(clean, SampleFormat::U8, &cfg, family)
            .unwrap()
            .corrupted;
        let m = mire(
            &o,
            &MireConfig {
                axis,
                ..MireConfig::default()
            },
        )
        .unwrap();
        let a = admire(
            &o,
            &AdmireConfig {
                axis,
                ..adaptive_only()
            },
        )
        .unwrap();
        let patch = admire(
            &o,
            &AdmireConfig {
                axis,
                ..adaptive_only().patch_rule()
            },
        )
        .unwrap();
        let rm = rmse_ci(clean, &m.image, 0).unwrap();
        let ra = rmse_ci(clean, &a.image, 0).unwrap() / rm;
        let rp = rmse_ci(clean, &patch.image, 0).unwrap() / rm;
        eprintln!("{name} {family} {axis} x{strength} σ {sigma}: MIRE {rm:.3}, adaptive {ra:.4}, 8x8 patch rule {rp:.4}");
        assert!(ra <= 1.02, "{name} {family} {axis}: {ra}");
        patch_rule_worst = patch_rule_worst.max(rp);
    }
    // The pinned set does tell the rules apart: the 8x8 patch rule loses more than 5% on it.
    assert!(patch_rule_worst > 1.05, "{patch_rule_worst}");
}

#[test]
fn clean_images_are_left_exactly_as_they_are() {
    // The legacy 512² images and the benchmark crops on which MIRE's scan keeps s = 0 (all
    // but sky and brick along columns, whose tall vertical structures lower the TV-line
    // under column mixing: MIRE itself changes them).
    let mut images: Vec<(String, Image, Axis)> = ["camera", "moon", "brick", "astronaut"]
        .iter()
        .map(|n| {
            (
                n.to_string(),
                asset(&format!("images/{n}.png")).to_grey(),
                Axis::Columns,
            )
        })
        .collect();
    for (n, x, y) in [
        ("grass", 0, 0),
        ("gravel", 0, 0),
        ("text", 0, 0),
        ("camera", 128, 128),
    ] {
        for axis in [Axis::Columns, Axis::Rows] {
            images.push((n.to_string(), crop(n, x, y), axis));
        }
    }
    for (name, clean, axis) in images {
        let m = mire(
            &clean,
            &MireConfig {
                axis,
                ..MireConfig::default()
            },
        )
        .unwrap();
        let a = admire(
            &clean,
            &AdmireConfig {
                axis,
                ..adaptive_only()
            },
        )
        .unwrap();
        assert_eq!(m.s_star, 0.0, "{name} {axis}");
        let e = rmse(&clean, &a.image, 0).unwrap();
        assert!(a.image == clean, "{name} {axis}: changed, RMSE {e}");
    }
}

#[test]
fn no_seams_every_output_line_is_a_monotone_map_of_the_input_line() {
    // The real FLIR T420 frame (column stripes, integer counts with many ties).
    let t420 = asset("infrared/flir_t420.fff");
    let a = admire(&t420, &adaptive_only()).unwrap();
    assert!(a.s_star > 0.0);
    let (w, h) = (t420.width(), t420.height());
    let (p, q) = (t420.plane(0), a.image.plane(0));
    for j in 0..w {
        let mut idx: Vec<usize> = (0..h).map(|i| i * w + j).collect();
        idx.sort_by(|&x, &y| p[x].total_cmp(&p[y]));
        for pair in idx.windows(2) {
            let (x, y) = (pair[0], pair[1]);
            if p[x] == p[y] {
                assert_eq!(q[x], q[y], "column {j}: a tie split");
            } else {
                assert!(q[x] <= q[y], "column {j}: order reversed");
            }
        }
    }
    assert_eq!(order_violations(&t420, &a.image, Axis::Columns), 0.0);
    // The 8x8 rules blend patches that switch scales down a column: seams, measurably.
    let thesis = admire(&t420, &adaptive_only().thesis()).unwrap();
    let patch = admire(&t420, &adaptive_only().patch_rule()).unwrap();
    let (vt, vi) = (
        order_violations(&t420, &thesis.image, Axis::Columns),
        order_violations(&t420, &patch.image, Axis::Columns),
    );
    eprintln!("order violations: thesis {vt:.4}, 8x8 patch rule {vi:.4}");
    assert!(vt > 1e-3 && vi > 1e-3, "{vt} {vi}");
    // Across the columns, the blend adds no stripes: the stripe index is not above MIRE's.
    let m = mire(&t420, &MireConfig::default()).unwrap();
    let (sa, sm) = (
        stripe_index(&a.image, Axis::Columns).unwrap(),
        stripe_index(&m.image, Axis::Columns).unwrap(),
    );
    eprintln!("stripe index: adaptive {sa:.2} dB, MIRE {sm:.2} dB");
    assert!(sa <= sm + 0.25, "{sa} vs {sm}");
    // The MegaWave frame has row stripes: the same holds along rows.
    let mw = asset("infrared/megawave_infrared.img");
    let rows = AdmireConfig {
        axis: Axis::Rows,
        ..adaptive_only()
    };
    let b = admire(&mw, &rows).unwrap();
    assert!(b.s_star > 0.0);
    assert_eq!(order_violations(&mw, &b.image, Axis::Rows), 0.0);
}
