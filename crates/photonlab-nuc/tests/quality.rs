//! Quality targets on simulated non-uniformity (committed clean images, several strengths):
//! MIRE and ADMIRE bring RMSE^CI well below the corrupted input and below both baselines;
//! with noticeable noise (σ = 6) ADMIRE beats MIRE on average; a clean image is left alone;
//! the noise estimator is accurate on images with known σ.
#![allow(clippy::unwrap_used)] // test helpers outside #[test] functions

use photonlab_core::io::read_image;
use photonlab_core::metrics::{rmse, rmse_ci};
use photonlab_core::{Image, SampleFormat};
use photonlab_nuc::{
    admire, column_statistics, estimate_sigma, mire, simulate_nu, tv_line_correction, AdmireConfig,
    Axis, MireConfig, SimulationConfig,
};
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};
use std::path::Path;

const IMAGES: [&str; 4] = ["camera", "moon", "brick", "astronaut"];

fn load(name: &str) -> Image {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../../assets/images/{name}.png"));
    read_image(&p).unwrap().image.to_grey()
}

/// RMSE^CI of [corrupted, tvline, colstats, MIRE, ADMIRE] for one simulation.
fn scores(clean: &Image, strength: f64, noise: f64, seed: u64) -> [f64; 5] {
    let cfg = SimulationConfig {
        strength,
        seed,
        noise_sigma: noise,
        ..SimulationConfig::default()
    };
    let o = simulate_nu(clean, SampleFormat::U8, &cfg)
        .unwrap()
        .corrupted;
    [
        rmse_ci(clean, &o, 0).unwrap(),
        rmse_ci(clean, &tv_line_correction(&o, Axis::Columns).unwrap(), 0).unwrap(),
        rmse_ci(clean, &column_statistics(&o, Axis::Columns).unwrap(), 0).unwrap(),
        rmse_ci(clean, &mire(&o, &MireConfig::default()).unwrap().image, 0).unwrap(),
        rmse_ci(
            clean,
            &admire(&o, &AdmireConfig::default()).unwrap().image,
            0,
        )
        .unwrap(),
    ]
}

#[test]
fn mire_and_admire_beat_the_input_and_the_baselines() {
    let images: Vec<Image> = IMAGES.iter().map(|n| load(n)).collect();
    for noise in [0.0, 6.0] {
        for strength in [1.0, 2.0] {
            let mut mean = [0.0; 5];
            for (name, clean) in IMAGES.iter().zip(&images) {
                let s = scores(clean, strength, noise, 1);
                eprintln!("{name} strength {strength} noise {noise}: {s:.2?}");
                // Per image: both corrections are below the corrupted input.
                assert!(
                    s[3] < s[0] && s[4] < s[0],
                    "{name} {strength} {noise}: {s:?}"
                );
                for (m, v) in mean.iter_mut().zip(s) {
                    *m += v / IMAGES.len() as f64;
                }
            }
            let [corrupted, tvline, colstats, mire, admire] = mean;
            // "Well below" the input: at most 60% of its RMSE^CI on average.
            assert!(
                mire < 0.6 * corrupted && admire < 0.6 * corrupted,
                "{mean:?}"
            );
            assert!(
                mire < tvline.min(colstats) && admire < tvline.min(colstats),
                "{mean:?}"
            );
            if noise > 0.0 {
                assert!(
                    admire < mire,
                    "with noise, ADMIRE must beat MIRE on average: {mean:?}"
                );
            }
        }
    }
}

#[test]
fn a_clean_image_is_left_unchanged() {
    for name in IMAGES {
        let clean = load(name);
        let r = mire(&clean, &MireConfig::default()).unwrap();
        eprintln!("{name}: s* = {}", r.s_star);
        assert_eq!(r.s_star, 0.0, "{name}");
        assert_eq!(r.image, clean, "{name}");
        assert_eq!(r.tv_after, r.tv_before);
    }
    // The literal argmin (margin 0) moves brick and astronaut to s = 0.5 for a TV-line
    // decrease of a fraction of a percent, changing them by about half a grey level.
    let literal = MireConfig {
        margin: 0.0,
        ..MireConfig::default()
    };
    for name in ["brick", "astronaut"] {
        let clean = load(name);
        let r = mire(&clean, &literal).unwrap();
        let e = rmse(&clean, &r.image, 0).unwrap();
        let decrease = 1.0 - r.tv_after / r.tv_before;
        assert_eq!(r.s_star, 0.5, "{name}");
        assert!(
            decrease > 0.0 && decrease < 0.5 * photonlab_nuc::mire::DEFAULT_MARGIN,
            "{name}: {decrease}"
        );
        assert!(e > 0.4 && e < 0.6, "{name}: RMSE {e}");
    }
}

#[test]
fn admire_leaves_a_clean_image_alone() {
    let no_denoise = AdmireConfig {
        denoise: false,
        ..AdmireConfig::default()
    };
    for name in IMAGES {
        let clean = load(name);
        let a = admire(&clean, &no_denoise).unwrap();
        let e = rmse(&clean, &a.image, 0).unwrap();
        eprintln!(
            "{name}: adaptive step RMSE {e:.3}, s histogram {:?}",
            a.s_histogram
        );
        // With the global margin every one of them has s* = 0, so the cap leaves them as is.
        assert!(e < 0.25, "{name}: RMSE {e}");
        if a.s_star == 0.0 {
            assert!(
                e < 1e-4,
                "{name}: s* = 0 must leave the image as is, RMSE {e}"
            );
            assert_eq!(a.s_histogram[0].1, a.s_histogram.iter().map(|h| h.1).sum());
        }
    }
    // The thesis' literal rule (8x8 patches, every scale for every patch, no margin) fails
    // the safety check: content-driven patches choose large scales (RMSE 2.4 to 6.7 grey
    // levels).
    let literal = no_denoise.thesis();
    let clean = load("camera");
    let e = rmse(&clean, &admire(&clean, &literal).unwrap().image, 0).unwrap();
    assert!(e > 1.0, "{e}");
}

#[test]
fn the_noise_estimator_is_accurate_for_known_sigma() {
    for name in IMAGES {
        let clean = load(name);
        for (k, sigma) in [5.0f32, 10.0, 20.0].into_iter().enumerate() {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(k as u64);
            let noise = Normal::new(0.0, sigma).unwrap();
            let noisy = clean
                .map_planes(|p| p.iter().map(|&v| v + noise.sample(&mut rng)).collect())
                .unwrap();
            let est = estimate_sigma(&noisy);
            eprintln!("{name} sigma {sigma}: estimated {est:.2}");
            // Texture biases the estimate upward: within +30% at σ = 5, +15% at σ >= 10.
            let tol = if sigma < 6.0 { 0.3 } else { 0.15 };
            assert!(
                est > 0.95 * f64::from(sigma) && est < (1.0 + tol) * f64::from(sigma),
                "{name}: {est}"
            );
        }
    }
    // Column offsets (stripes) do not inflate it: HH cancels them.
    let clean = load("moon");
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
    let noise = Normal::new(0.0f32, 6.0).unwrap();
    let w = clean.width();
    let striped = clean
        .map_planes(|p| {
            p.iter()
                .enumerate()
                .map(|(i, &v)| v + noise.sample(&mut rng) + ((i % w * 7919) % 41) as f32)
                .collect()
        })
        .unwrap();
    let est = estimate_sigma(&striped);
    assert!((est - 6.0).abs() < 0.5, "{est}");
}
