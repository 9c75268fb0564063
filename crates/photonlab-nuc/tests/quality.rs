//! Quality targets on simulated non-uniformity (committed clean images, several strengths):
//! MIRE and ADMIRE bring RMSE^CI well below the corrupted input and below both baselines;
//! with noticeable noise (σ = 6) ADMIRE beats MIRE on every case; a clean image is left alone
//! (exactly, without the denoiser); the weakest NU is still corrected; the noise estimator is
//! accurate on images with known σ.
#![allow(clippy::unwrap_used)] // test helpers outside #[test] functions

use photonlab_core::metrics::{rmse, rmse_ci};
use photonlab_core::{Image, SampleFormat};
use photonlab_io::read_image;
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
    // σ = 0: strengths 1 and 2, seed 1. σ = 6: docs/nuc/single-frame.md's cases, strengths 0.5/1/2
    // and seeds 1/2, where ADMIRE must beat MIRE on every single case, not only on average.
    let images: Vec<Image> = IMAGES.iter().map(|n| load(n)).collect();
    for (noise, strengths, seeds) in [
        (0.0, &[1.0, 2.0][..], &[1u64][..]),
        (6.0, &[0.5, 1.0, 2.0][..], &[1u64, 2][..]),
    ] {
        for &strength in strengths {
            let mut mean = [0.0; 5];
            let cases = (IMAGES.len() * seeds.len()) as f64;
            for (name, clean) in IMAGES.iter().zip(&images) {
                for &seed in seeds {
                    let s = scores(clean, strength, noise, seed);
                    eprintln!("{name} strength {strength} noise {noise} seed {seed}: {s:.2?}");
                    // Per case: both corrections are below the corrupted input.
                    assert!(
                        s[3] < s[0] && s[4] < s[0],
                        "{name} {strength} {noise} seed {seed}: {s:?}"
                    );
                    if noise > 0.0 {
                        assert!(
                            s[4] < s[3],
                            "with noise, ADMIRE must beat MIRE: {name} strength {strength} \
                             seed {seed}: {s:?}"
                        );
                    }
                    for (m, v) in mean.iter_mut().zip(s) {
                        *m += v / cases;
                    }
                }
            }
            let [corrupted, tvline, colstats, mire, admire] = mean;
            // "Well below" the input for NU of strength 1 and 2: at most 60% of its RMSE^CI on
            // average (at strength 0.5 and σ = 6 the noise dominates).
            if strength >= 1.0 {
                assert!(
                    mire < 0.6 * corrupted && admire < 0.6 * corrupted,
                    "{mean:?}"
                );
            }
            assert!(
                mire < tvline.min(colstats) && admire < tvline.min(colstats),
                "{mean:?}"
            );
        }
    }
}

#[test]
fn the_weakest_simulated_nu_is_still_corrected() {
    // The other side of MIRE's margin: NU of strength 0.25 (the weakest of the experiments)
    // must still be detected (s* > 0, TV-line decreasing far above the margin) on every image and seed, while clean images stay at s* = 0
    // (a_clean_image_is_left_unchanged); and corrected (RMSE^CI decreases) on camera, moon and
    // astronaut.
    for name in IMAGES {
        let clean = load(name);
        for seed in [1u64, 2] {
            let cfg = SimulationConfig {
                strength: 0.25,
                seed,
                ..SimulationConfig::default()
            };
            let o = simulate_nu(&clean, SampleFormat::U8, &cfg)
                .unwrap()
                .corrupted;
            let r = mire(&o, &MireConfig::default()).unwrap();
            let (before, after) = (
                rmse_ci(&clean, &o, 0).unwrap(),
                rmse_ci(&clean, &r.image, 0).unwrap(),
            );
            let decrease = 1.0 - r.tv_after / r.tv_before;
            eprintln!(
                "{name} seed {seed}: s* = {}, TV-line -{:.1}%, RMSE^CI {before:.3} -> {after:.3}",
                r.s_star,
                100.0 * decrease
            );
            assert!(r.s_star > 0.0, "{name} seed {seed}: s* = 0");
            assert!(
                decrease >= photonlab_nuc::mire::DEFAULT_MARGIN,
                "{name} seed {seed}: TV-line decrease {decrease}"
            );
            if name == "brick" {
                // The NU is detected, but correcting it costs more of brick's texture than
                // the NU did. Pinned; when MIRE improves, move brick to the corrected images.
                assert!(
                    after > before,
                    "brick seed {seed} is now corrected ({before} -> {after}): update this test"
                );
            } else {
                assert!(after < before, "{name} seed {seed}: {before} -> {after}");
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
    // The literal argmin (margin 0, no coherence test) moves brick and astronaut to s = 0.5
    // for a TV-line decrease of a fraction of a percent, changing them by about half a grey
    // level.
    let literal = MireConfig {
        margin: 0.0,
        coherence: 0.0,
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

/// The benchmark's two clean crops that the margin alone did not protect: the rocket on the
/// sky and the vertical bricks, whose TV-line falls under MIRE by more than the real FLIR
/// T420 frame's because equalising their columns flattens the objects. Their column pattern
/// does not repeat along the columns (a low line coherence), so the coherence test keeps
/// them exactly; without it (coherence 0)
/// they change by grey levels. The same crops with simulated column NU pass the test and
/// get exactly the thesis rule's correction.
#[test]
fn vertical_objects_are_not_taken_for_stripes() {
    let crop = |file: &str, x: usize, y: usize| load(file).crop(x, y, 256, 256).unwrap();
    let off = MireConfig {
        coherence: 0.0,
        ..MireConfig::default()
    };
    for (name, clean) in [
        ("sky", crop("rocket", 200, 0)),
        ("brick", crop("brick", 128, 128)),
    ] {
        let r = mire(&clean, &MireConfig::default()).unwrap();
        let c = r.line_coherence.unwrap();
        assert!(c < 0.1, "{name}: coherence {c}");
        assert_eq!((r.s_star, &r.image), (0.0, &clean), "{name}");
        let a = admire(
            &clean,
            &AdmireConfig {
                denoise: false,
                ..AdmireConfig::default()
            },
        )
        .unwrap();
        assert_eq!(
            (a.s_star, &a.image),
            (0.0, &clean),
            "{name}: ADMIRE's adaptive step"
        );
        let literal = mire(&clean, &off).unwrap();
        assert_eq!(
            literal.line_coherence, None,
            "{name}: not measured when off"
        );
        let e = rmse(&clean, &literal.image, 0).unwrap();
        assert!(
            literal.s_star > 0.0 && e > 5.0,
            "{name}: s* {} RMSE {e}",
            literal.s_star
        );
        // Stripes on the same scene: coherent, corrected.
        for seed in [1u64, 2] {
            let cfg = SimulationConfig {
                strength: 0.5,
                seed,
                noise_sigma: 2.0,
                ..SimulationConfig::default()
            };
            let o = simulate_nu(&clean, SampleFormat::U8, &cfg)
                .unwrap()
                .corrupted;
            let m = mire(&o, &MireConfig::default()).unwrap();
            assert!(
                m.line_coherence.unwrap() > 0.3,
                "{name} seed {seed}: {:?}",
                m.line_coherence
            );
            assert!(m.s_star > 0.0, "{name} seed {seed}");
            // Coherent: exactly the result without the test.
            assert_eq!(m.image, mire(&o, &off).unwrap().image, "{name} seed {seed}");
        }
    }
    // The real FLIR T420 frame keeps its correction.
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/infrared/flir_t420.fff");
    let flir = read_image(&p).unwrap().image.to_grey();
    let r = mire(&flir, &MireConfig::default()).unwrap();
    assert!(r.line_coherence.unwrap() > 0.2, "{:?}", r.line_coherence);
    assert!(r.s_star > 0.0);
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
        eprintln!("{name}: s* = {}, s histogram {:?}", a.s_star, a.s_histogram);
        // The adaptive step alone (`--no-denoise`): every patch at s = 0 and the input back,
        // exactly for the integer images; the grey astronaut (fractional values) comes back
        // within one f32 rounding of the patch average.
        if name == "astronaut" {
            let d = a
                .image
                .plane(0)
                .iter()
                .zip(clean.plane(0))
                .map(|(x, y)| (x - y).abs())
                .fold(0.0f32, f32::max);
            assert!(d <= 2.0 * 255.0 * f32::EPSILON, "{name}: max change {d}");
            assert!((a.tv_after - a.tv_before).abs() <= 1e-9 * a.tv_before);
        } else {
            assert_eq!(a.image, clean, "{name}");
            assert_eq!(a.tv_after, a.tv_before);
        }
        assert_eq!(a.s_star, 0.0, "{name}");
        assert_eq!(
            a.s_histogram[0].1,
            a.s_histogram.iter().map(|h| h.1).sum::<usize>()
        );
    }
    // The thesis' literal rule (8x8 patches, every scale for every patch, no margin) fails
    // the safety check: content-driven patches choose large scales.
    let literal = no_denoise.thesis();
    let clean = load("camera");
    let e = rmse(&clean, &admire(&clean, &literal).unwrap().image, 0).unwrap();
    assert!(e > 1.0, "{e}");
}

#[test]
fn admire_denoiser_changes_clean_images_as_measured() {
    // With denoising (the default) a clean image changes as under any denoiser, by an amount
    // set by the estimated σ. Pinned to ±0.002 on the grey conversions of the bundled images
    // (σ̂, RMSE change): the texture-robust estimator reads these clean 8-bit photographs by
    // their own rounding and sensor noise, where the MAD estimator read texture as noise.
    let measured = [
        ("camera", 0.4656, 0.3421),
        ("moon", 0.0, 0.0),
        ("brick", 0.4084, 0.3417),
        ("astronaut", 0.4887, 0.3049),
    ];
    // Every image first, then the checks, so a failure shows all the measured values.
    let got: Vec<(f64, f64, bool)> = measured
        .iter()
        .map(|&(name, _, _)| {
            let clean = load(name);
            let a = admire(&clean, &AdmireConfig::default()).unwrap();
            let e = rmse(&clean, &a.image, 0).unwrap();
            let s = a.sigma.unwrap_or(f64::NAN);
            eprintln!("{name}: estimated sigma {s:.4}, RMSE change {e:.4}");
            (s, e, a.sigma_estimated)
        })
        .collect();
    for ((name, sigma, change), (s, e, estimated)) in measured.into_iter().zip(got) {
        assert!(estimated, "{name}");
        assert!((s - sigma).abs() < 0.002, "{name}: sigma {s} vs {sigma}");
        assert!((e - change).abs() < 0.002, "{name}: change {e} vs {change}");
        if sigma == 0.0 {
            // σ̂ = 0: the thresholds are 0 and the DCT round trip leaves f32 rounding only.
            assert!(e < 1e-4, "{name}: σ̂ = 0 changes the image by {e}");
        }
    }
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
            // The texture-robust estimator: within 7% (the MAD estimator reads texture as
            // noise).
            assert!(
                est > 0.93 * f64::from(sigma) && est < 1.07 * f64::from(sigma),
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
