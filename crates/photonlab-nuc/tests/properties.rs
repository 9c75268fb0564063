//! Invariants of MIRE and ADMIRE (proptest): constants and s = 0 are the identity, ties make
//! the result independent of pixel order, rows are transposed columns, and results do not
//! depend on the number of threads.
#![allow(clippy::unwrap_used)] // test helpers outside #[test] functions

use photonlab_core::Image;
use photonlab_nuc::{admire, dct_denoise, mire, AdmireConfig, Axis, DctConfig, MireConfig, Scale};
use proptest::prelude::*;

fn cfg(axis: Axis, scale: Scale) -> MireConfig {
    MireConfig {
        axis,
        scale,
        ..MireConfig::default()
    }
}

/// Integer-valued images (many ties, like raw data) of 2..12 x 2..12 pixels.
fn small_image() -> impl Strategy<Value = Image> {
    (2usize..12, 2usize..12).prop_flat_map(|(w, h)| {
        proptest::collection::vec(0u16..6, w * h)
            .prop_map(move |v| Image::grey(w, h, v.into_iter().map(f32::from).collect()).unwrap())
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn mire_of_a_constant_image_is_the_identity(w in 2usize..20, h in 1usize..20, v in -1e4f32..1e4, s in 0.0f64..8.0) {
        let im = Image::constant(w, h, v).unwrap();
        let auto = mire(&im, &MireConfig::default()).unwrap();
        prop_assert_eq!(&auto.image, &im);
        prop_assert_eq!(auto.s_star, 0.0);
        // A fixed scale only rounds: the normalised weights sum to 1 up to f32 precision.
        let fixed = mire(&im, &cfg(Axis::Columns, Scale::Fixed(s))).unwrap();
        for &x in fixed.image.plane(0) {
            prop_assert!((x - v).abs() <= 1e-5 * v.abs().max(1.0));
        }
    }

    #[test]
    fn mire_at_scale_zero_is_the_identity(im in small_image(), rows in any::<bool>()) {
        let axis = if rows { Axis::Rows } else { Axis::Columns };
        let r = mire(&im, &cfg(axis, Scale::Fixed(0.0))).unwrap();
        prop_assert_eq!(&r.image, &im);
        prop_assert_eq!(r.tv_before, r.tv_after);
    }

    #[test]
    fn ties_make_the_result_independent_of_pixel_order(im in small_image(), seed in any::<u64>(), s in 0.5f64..4.0) {
        // Permute the pixels inside every column independently: the output follows.
        let (w, h) = (im.width(), im.height());
        let mut perms = Vec::new();
        let mut x = seed | 1;
        for _ in 0..w {
            let mut p: Vec<usize> = (0..h).collect();
            for i in (1..h).rev() {
                x ^= x << 13; x ^= x >> 7; x ^= x << 17;
                p.swap(i, (x % (i as u64 + 1)) as usize);
            }
            perms.push(p);
        }
        let permute = |img: &Image| {
            let src = img.plane(0);
            let data = (0..w * h).map(|k| { let (i, j) = (k / w, k % w); src[perms[j][i] * w + j] }).collect();
            Image::grey(w, h, data).unwrap()
        };
        let c = cfg(Axis::Columns, Scale::Fixed(s));
        let a = mire(&permute(&im), &c).unwrap().image;
        let b = permute(&mire(&im, &c).unwrap().image);
        prop_assert_eq!(a, b);
    }

    #[test]
    fn rows_axis_is_the_transposed_columns_result(im in small_image(), fixed in proptest::option::of(0.5f64..5.0)) {
        let scale = fixed.map_or(Scale::default(), Scale::Fixed);
        let cols = mire(&im, &cfg(Axis::Columns, scale)).unwrap();
        let rows = mire(&im.transpose(), &cfg(Axis::Rows, scale)).unwrap();
        prop_assert_eq!(rows.image, cols.image.transpose());
        prop_assert_eq!(rows.s_star, cols.s_star);
        prop_assert_eq!(rows.tv_by_s, cols.tv_by_s);
    }

    #[test]
    fn admire_rows_is_the_transposed_columns_result(im in small_image()) {
        // The two orientations round differently (1e-6), which flips a hard-threshold decision
        // when a DCT coefficient sits exactly on T: with σ = 1, T = 3 is a coefficient that
        // small integer images do produce (a 2x2 patch [[3.5, 3.5], [0.5, 0.5]] has one of
        // exactly 3; proptest found it, see properties.proptest-regressions). T = 3.111 is not.
        let c = AdmireConfig { sigma: Some(1.037), ..AdmireConfig::default() };
        let cols = admire(&im, &c).unwrap();
        let rows = admire(&im.transpose(), &AdmireConfig { axis: Axis::Rows, ..c }).unwrap();
        for (a, b) in rows.image.plane(0).iter().zip(cols.image.transpose().plane(0)) {
            prop_assert!((a - b).abs() < 1e-3, "{} vs {}", a, b);
        }
        prop_assert_eq!(rows.s_histogram, cols.s_histogram);
    }
}

fn textured(w: usize, h: usize) -> Image {
    let data = (0..w * h)
        .map(|i| {
            let (x, y) = ((i % w) as f32, (i / w) as f32);
            (100.0
                + 40.0 * (x * 0.11).sin() * (y * 0.07).cos()
                + ((i * 7919) % 23) as f32
                + (i % w % 5) as f32 * 3.0)
                .round()
        })
        .collect();
    Image::grey(w, h, data).unwrap()
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let im = textured(150, 140);
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let m = mire(&im, &MireConfig::default()).unwrap();
            let rows = MireConfig {
                axis: Axis::Rows,
                ..MireConfig::default()
            };
            let r = mire(&im, &rows).unwrap();
            let a = admire(&im, &AdmireConfig::default()).unwrap();
            let d = dct_denoise(&im, &DctConfig::new(5.0)).unwrap();
            (m.image, m.tv_by_s, r.tv_by_s, a.image, a.sigma, d)
        })
    };
    assert_eq!(run(1), run(2));
    assert_eq!(run(1), run(3));
}

#[test]
fn constant_stripes_are_removed_and_a_clean_ramp_is_kept() {
    // A vertical ramp: every column has the same histogram, s* = 0, unchanged. (A horizontal
    // gradient would look like stripes to MIRE: it equalises neighbouring columns' histograms.)
    let ramp = Image::grey(
        64,
        48,
        (0..64 * 48).map(|i| (i / 64) as f32 * 1.5).collect(),
    )
    .unwrap();
    let r = mire(&ramp, &MireConfig::default()).unwrap();
    assert_eq!(r.s_star, 0.0);
    assert_eq!(r.image, ramp);
    // Column offsets on a horizontally constant scene: MIRE flattens the stripes.
    let striped = Image::grey(
        64,
        48,
        (0..64 * 48)
            .map(|i| (i / 64) as f32 + ((i % 64 * 37) % 11) as f32)
            .collect(),
    )
    .unwrap();
    let r = mire(&striped, &MireConfig::default()).unwrap();
    assert!(r.s_star > 0.0);
    assert!(
        r.tv_after < 0.2 * r.tv_before,
        "{} -> {}",
        r.tv_before,
        r.tv_after
    );
}
