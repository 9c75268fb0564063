//! The texture- and stripe-robust noise estimator on committed images with known Gaussian noise (seeded):
//! within 20% of the true σ on smooth and man-made scenes, with and without column
//! non-uniformity and after MIRE; closer than the old MAD estimator on textured ones; and
//! blind to column offsets.
#![allow(clippy::unwrap_used)] // test helpers outside #[test] functions

use photonlab_core::{Image, SampleFormat};
use photonlab_io::read_image;
use photonlab_nuc::{
    estimate_noise, estimate_sigma, estimate_sigma_mad, mire, simulate_nu_family, Axis, MireConfig,
    NoiseConfig, NuFamily, SimulationConfig,
};
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};
use std::path::Path;

/// A 256x256 crop (the benchmark's) of a committed image.
fn crop(name: &str, x: usize, y: usize) -> Image {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../../assets/images/{name}.png"));
    let im = read_image(&p).unwrap().image.to_grey();
    im.crop(x, y, 256.min(im.width() - x), 256.min(im.height() - y))
        .unwrap()
}

/// `clean` with noise σ (and NU of `family` at `strength` along `axis`), 8-bit, seed 1.
fn noisy(clean: &Image, sigma: f64, family: NuFamily, strength: f64, axis: Axis) -> Image {
    let cfg = SimulationConfig {
        strength,
        seed: 1,
        noise_sigma: sigma,
        axis,
        ..SimulationConfig::default()
    };
    simulate_nu_family(clean, SampleFormat::U8, &cfg, family)
        .unwrap()
        .corrupted
}

fn estimate(im: &Image) -> f64 {
    estimate_noise(im, &NoiseConfig::default()).unwrap().sigma
}

#[test]
fn within_twenty_percent_on_smooth_and_man_made_scenes() {
    let sky = crop("rocket", 200, 0);
    let moon = crop("moon", 128, 128);
    let towers = crop("rocket", 0, 100);
    let text = crop("text", 0, 0);
    let brick = crop("brick", 128, 128);
    // (scene, σ, family, strength, axis, after MIRE)
    let cases: [(&str, &Image, f64, NuFamily, f64, Axis, bool); 8] = [
        ("sky", &sky, 1.0, NuFamily::Bowed, 0.0, Axis::Columns, false),
        ("sky", &sky, 2.0, NuFamily::Bowed, 1.0, Axis::Columns, true),
        (
            "moon",
            &moon,
            4.0,
            NuFamily::GainOffset,
            2.0,
            Axis::Columns,
            false,
        ),
        ("moon", &moon, 1.0, NuFamily::Bowed, 1.0, Axis::Rows, false),
        (
            "towers",
            &towers,
            6.0,
            NuFamily::Gamma,
            2.0,
            Axis::Columns,
            false,
        ),
        (
            "text",
            &text,
            10.0,
            NuFamily::Offset,
            2.0,
            Axis::Columns,
            true,
        ),
        (
            "brick",
            &brick,
            4.0,
            NuFamily::Bowed,
            1.0,
            Axis::Columns,
            false,
        ),
        (
            "brick",
            &brick,
            2.0,
            NuFamily::Bowed,
            0.0,
            Axis::Columns,
            false,
        ),
    ];
    for (name, clean, sigma, family, strength, axis, corrected) in cases {
        let o = noisy(clean, sigma, family, strength, axis);
        let input = if corrected {
            mire(
                &o,
                &MireConfig {
                    axis,
                    ..MireConfig::default()
                },
            )
            .unwrap()
            .image
        } else {
            o
        };
        let e = estimate(&input);
        eprintln!("{name} σ {sigma} {family} {strength} {axis} corrected {corrected}: {e:.3}");
        assert!(
            (e / sigma - 1.0).abs() <= 0.2,
            "{name} σ = {sigma}: estimated {e}"
        );
        // The entry point of the denoiser is the same estimator.
        assert_eq!(estimate_sigma(&input), e);
    }
}

#[test]
fn texture_misleads_it_far_less_than_the_mad_estimator() {
    // Dense grass at σ = 4: the clean scene alone has pixel-scale texture that no
    // second-order statistic separates from noise, so neither estimator is within 20%, but
    // the new one is much closer (MAD reads the grass itself as noise).
    let grass = crop("grass", 0, 0);
    for sigma in [4.0, 10.0] {
        let o = noisy(&grass, sigma, NuFamily::Bowed, 1.0, Axis::Columns);
        let (e, mad) = (estimate(&o), estimate_sigma_mad(&o));
        eprintln!("grass σ {sigma}: new {e:.2}, MAD {mad:.2}");
        assert!(e >= 0.9 * sigma, "{e}");
        assert!(
            (e - sigma).abs() < 0.5 * (mad - sigma).abs(),
            "{e} vs MAD {mad}"
        );
    }
}

#[test]
fn column_offsets_do_not_inflate_it() {
    // Strong white column offsets (up to 40 grey levels) on the moon with σ = 3: the
    // coefficients of zero vertical frequency, where offsets live, are never used.
    let clean = crop("moon", 128, 128);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
    let noise = Normal::new(0.0f32, 3.0).unwrap();
    let w = clean.width();
    let offsets: Vec<f32> = (0..w).map(|j| ((j * 7919) % 41) as f32).collect();
    let striped = clean
        .map_planes(|p| {
            p.iter()
                .enumerate()
                .map(|(i, &v)| v + noise.sample(&mut rng) + offsets[i % w])
                .collect()
        })
        .unwrap();
    let e = estimate(&striped);
    assert!((e - 3.0).abs() < 0.15, "{e}");
    // The same offsets along rows.
    let e = estimate(&striped.transpose());
    assert!((e - 3.0).abs() < 0.15, "{e}");
    // MAD's Haar HH also cancels pure offsets; this is not where the two differ.
    assert!((estimate_sigma_mad(&striped) - 3.0).abs() < 0.5);
}

#[test]
fn colour_images_use_the_decorrelated_planes() {
    // Independent σ = 5 noise on each channel of a colour crop: the orthonormal colour
    // transform keeps σ = 5 on every transformed plane.
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/images/astronaut.png");
    let rgb = read_image(&p)
        .unwrap()
        .image
        .crop(300, 0, 200, 200)
        .unwrap();
    assert_eq!(rgb.channels(), 3);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(4);
    let noise = Normal::new(0.0f32, 5.0).unwrap();
    let noisy = rgb
        .map_planes(|q| q.iter().map(|&v| v + noise.sample(&mut rng)).collect())
        .unwrap();
    let e = estimate(&noisy);
    assert!((e / 5.0 - 1.0).abs() <= 0.2, "{e}");
}
