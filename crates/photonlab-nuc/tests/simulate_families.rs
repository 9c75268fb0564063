//! The NU families of `simulate_nu_family`: the default family is the bowed model of the
//! original single-family simulator bit for bit, every family is a strictly increasing transfer per line, seeded, and has the
//! shape its documentation promises.
#![allow(clippy::unwrap_used)] // test helpers outside #[test] functions

use photonlab_core::{Image, SampleFormat};
use photonlab_nuc::{simulate_nu, simulate_nu_family, Axis, NuFamily, SimulationConfig};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal, StandardNormal};

/// A 40x30 image with every column increasing downwards and varied rows.
fn scene() -> Image {
    let (w, h) = (40, 30);
    Image::grey(
        w,
        h,
        (0..w * h)
            .map(|i| {
                let (x, y) = ((i % w) as f32, (i / w) as f32);
                20.0 + 6.0 * y + 3.0 * (x * 0.7).sin() + x
            })
            .collect(),
    )
    .unwrap()
}

/// The bowed-model simulator as it was written before the families (column axis, Gaussian
/// noise, f32 output): the reference the default family must reproduce exactly.
fn bowed_reference(
    clean: &Image,
    strength: f64,
    seed: u64,
    noise_sigma: f64,
    rho: f64,
) -> Vec<f32> {
    let (lo, hi) = clean.min_max();
    let (a, span) = (f64::from(lo), f64::from(hi - lo).max(1.0));
    let (w, h) = (clean.width(), clean.height());
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let innov = (1.0 - rho * rho).sqrt();
    let mut z = [0.0f64; 3];
    let mut params = Vec::new();
    for l in 0..w {
        for zk in z.iter_mut() {
            let e: f64 = StandardNormal.sample(&mut rng);
            *zk = if l == 0 { e } else { rho * *zk + innov * e };
        }
        params.push((
            (0.05 * strength * z[0]).exp(),
            0.03 * strength * z[1],
            (0.3 * strength * z[2]).clamp(-0.9, 0.9),
        ));
    }
    let noise = Normal::new(0.0, noise_sigma).unwrap();
    let p = clean.plane(0);
    let mut out = vec![0.0f32; w * h];
    for (l, &(gain, offset, bow)) in params.iter().enumerate() {
        for q in 0..h {
            let i = l + q * w;
            let mut v = f64::from(p[i]);
            if noise_sigma > 0.0 {
                v += noise.sample(&mut rng);
            }
            let x = (v - a) / span;
            let phi = a
                + offset * span
                + gain * span * (x + bow * (std::f64::consts::PI * x).sin() / std::f64::consts::PI);
            out[i] = phi as f32;
        }
    }
    out
}

#[test]
fn the_default_family_is_the_bowed_reference_bit_for_bit() {
    let clean = scene();
    for (strength, seed, noise, rho) in
        [(1.0, 3, 0.0, 0.0), (2.0, 11, 4.0, 0.5), (0.25, 0, 1.0, 0.9)]
    {
        let cfg = SimulationConfig {
            strength,
            seed,
            noise_sigma: noise,
            correlation: rho,
            ..SimulationConfig::default()
        };
        let a = simulate_nu(&clean, SampleFormat::F32, &cfg).unwrap();
        let b = simulate_nu_family(&clean, SampleFormat::F32, &cfg, NuFamily::Bowed).unwrap();
        assert_eq!(a.corrupted, b.corrupted);
        assert_eq!(
            a.corrupted.plane(0),
            &bowed_reference(&clean, strength, seed, noise, rho)[..]
        );
        assert_eq!(NuFamily::default(), NuFamily::Bowed);
    }
}

#[test]
fn every_family_is_increasing_along_each_line_and_seeded() {
    let clean = scene();
    for family in NuFamily::ALL {
        for axis in [Axis::Columns, Axis::Rows] {
            let im = match axis {
                Axis::Columns => clean.clone(),
                Axis::Rows => clean.transpose(),
            };
            let cfg = SimulationConfig {
                strength: 2.0,
                seed: 5,
                axis,
                ..SimulationConfig::default()
            };
            let s = simulate_nu_family(&im, SampleFormat::F32, &cfg, family).unwrap();
            let again = simulate_nu_family(&im, SampleFormat::F32, &cfg, family).unwrap();
            assert_eq!(s.corrupted, again.corrupted, "{family}");
            let other = SimulationConfig { seed: 6, ..cfg };
            assert_ne!(
                simulate_nu_family(&im, SampleFormat::F32, &other, family)
                    .unwrap()
                    .corrupted,
                s.corrupted,
                "{family}"
            );
            // The scene increases down every column (across every row once transposed), and
            // so must the corrupted frame: φ_j is strictly increasing.
            let out = match axis {
                Axis::Columns => s.corrupted.clone(),
                Axis::Rows => s.corrupted.transpose(),
            };
            let (w, h) = (out.width(), out.height());
            let p = out.plane(0);
            for j in 0..w {
                for i in 1..h {
                    assert!(
                        p[i * w + j] > p[(i - 1) * w + j],
                        "{family} {axis} column {j}"
                    );
                }
            }
            // And it differs from the clean frame: there are stripes.
            assert_ne!(s.corrupted, im, "{family}");
        }
    }
}

#[test]
fn strength_zero_is_the_identity_for_every_family() {
    let clean = scene();
    let cfg = SimulationConfig {
        strength: 0.0,
        ..SimulationConfig::default()
    };
    for family in NuFamily::ALL {
        let s = simulate_nu_family(&clean, SampleFormat::F32, &cfg, family).unwrap();
        for (a, b) in s.corrupted.plane(0).iter().zip(clean.plane(0)) {
            assert!((a - b).abs() < 1e-3, "{family}: {a} vs {b}");
        }
    }
}

/// Per-column means minus the clean ones.
fn column_offsets(out: &Image, clean: &Image) -> Vec<f64> {
    let (w, h) = (out.width(), out.height());
    (0..w)
        .map(|j| {
            (0..h)
                .map(|i| f64::from(out.plane(0)[i * w + j] - clean.plane(0)[i * w + j]))
                .sum::<f64>()
                / h as f64
        })
        .collect()
}

#[test]
fn families_have_their_documented_shapes() {
    // A flat grey frame at mid-range: a frame with range [0, 200] everywhere else.
    let (w, h) = (256, 8);
    let mut data = vec![100.0f32; w * h];
    data[0] = 0.0;
    data[1] = 200.0;
    let flat = Image::grey(w, h, data).unwrap();
    let cfg = SimulationConfig {
        strength: 1.0,
        seed: 2,
        ..SimulationConfig::default()
    };
    let offsets = |f| {
        let s = simulate_nu_family(&flat, SampleFormat::F32, &cfg, f).unwrap();
        column_offsets(&s.corrupted, &flat)
    };
    // Offset only: every column is shifted by a constant, the same on every row.
    let s = simulate_nu_family(&flat, SampleFormat::F32, &cfg, NuFamily::Offset).unwrap();
    let p = s.corrupted.plane(0);
    for j in 2..w {
        for i in 1..h {
            assert!((p[i * w + j] - p[j]).abs() < 1e-4);
        }
    }
    // Drift: the column offsets are smooth — their first differences are far smaller than
    // the offsets themselves (white offsets have differences √2 times larger).
    let d = offsets(NuFamily::Drift);
    let rms = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt();
    let diffs: Vec<f64> = d[3..].windows(2).map(|p| p[1] - p[0]).collect();
    assert!(
        rms(&diffs) < 0.35 * rms(&d[2..]),
        "{} {}",
        rms(&diffs),
        rms(&d[2..])
    );
    let o = offsets(NuFamily::Offset);
    let od: Vec<f64> = o[3..].windows(2).map(|p| p[1] - p[0]).collect();
    assert!(rms(&od) > rms(&o[2..]), "white offsets are rough");
    // Gamma keeps black and white: a frame of only 0 and 200 is unchanged.
    let bw = Image::grey(4, 2, vec![0.0, 200.0, 0.0, 200.0, 200.0, 0.0, 200.0, 0.0]).unwrap();
    let g = simulate_nu_family(
        &bw,
        SampleFormat::F32,
        &SimulationConfig {
            strength: 2.0,
            ..cfg
        },
        NuFamily::Gamma,
    )
    .unwrap();
    for (a, b) in g.corrupted.plane(0).iter().zip(bw.plane(0)) {
        assert!((a - b).abs() < 1e-3, "{a} vs {b}");
    }
    // ... and moves the mid-tones of some columns.
    assert!(offsets(NuFamily::Gamma).iter().any(|x| x.abs() > 1.0));
}

#[test]
fn family_names_round_trip() {
    for f in NuFamily::ALL {
        assert_eq!(f.name().parse::<NuFamily>().unwrap(), f);
        assert_eq!(f.to_string(), f.name());
        let json = serde_json::to_string(&f).unwrap();
        assert_eq!(json, format!("\"{}\"", f.name()));
        assert_eq!(serde_json::from_str::<NuFamily>(&json).unwrap(), f);
    }
    // The names of `nuc simulate --family`.
    let names: Vec<&str> = NuFamily::ALL.iter().map(|f| f.name()).collect();
    assert_eq!(names, ["offset", "gain-offset", "gamma", "bowed", "drift"]);
    let e = "sine".parse::<NuFamily>().unwrap_err().to_string();
    assert!(e.contains("\"sine\"") && e.contains("gain-offset"), "{e}");
}
