//! Tests of MIRE: the scan against rendered images, the kernels against each other and the
//! thesis' definitions.

use super::*;
use photonlab_core::midway::{Ranking, Ties};

#[test]
fn mire_at_equals_mire_with_a_fixed_scale() {
    let data: Vec<f32> = (0..40 * 30)
        .map(|i| ((i * 7919) % 251) as f32 + (i % 40) as f32)
        .collect();
    let img = Image::grey(40, 30, data).unwrap();
    for s in [0.0, 1.5, 4.0] {
        let cfg = MireConfig {
            axis: Axis::Columns,
            scale: Scale::Fixed(s),
            ..MireConfig::default()
        };
        assert_eq!(
            mire_at(&img, Axis::Columns, s).unwrap(),
            mire(&img, &cfg).unwrap().image
        );
    }
}

#[test]
fn weights_are_normalised_and_truncated() {
    assert_eq!(gaussian_weights(0.0), vec![1.0]);
    assert_eq!(gaussian_weights(0.2), vec![1.0]);
    let g = gaussian_weights(2.0);
    assert_eq!(g.len(), 9);
    let total: f64 = f64::from(g[0]) + 2.0 * g[1..].iter().map(|&v| f64::from(v)).sum::<f64>();
    assert!((total - 1.0).abs() < 1e-6);
    assert!(g.windows(2).all(|p| p[0] > p[1]));
}

#[test]
fn mirror_is_half_sample_symmetric() {
    let m: Vec<usize> = (-4..7).map(|i| mirror(i, 3)).collect();
    assert_eq!(m, vec![2, 2, 1, 0, 0, 1, 2, 2, 1, 0, 0]);
    assert_eq!(mirror(-1, 1), 0);
}

#[test]
fn scales_of_the_default_scan() {
    let s = Scale::default().scales().unwrap();
    assert_eq!(s.len(), 17);
    assert_eq!((s[0], s[16]), (0.0, 8.0));
    assert!(Scale::Fixed(-1.0).scales().is_err());
    assert!(Scale::Auto {
        s_max: 8.0,
        s_step: 0.0
    }
    .scales()
    .is_err());
    assert!(Scale::Auto {
        s_max: 8.0,
        s_step: 1e-6
    }
    .scales()
    .is_err());
    // A step so small that the count overflows usize: refused naming s_step, not an empty scan.
    for s_step in [1e-300, f64::MIN_POSITIVE, 5e-324] {
        let e = Scale::Auto { s_max: 8.0, s_step }.scales().unwrap_err();
        assert!(
            matches!(e, NucError::Parameter { name: "s_step", .. }),
            "{s_step}: {e}"
        );
    }
    assert_eq!(
        Scale::Auto {
            s_max: 0.0,
            s_step: 1e-300
        }
        .scales()
        .unwrap(),
        vec![0.0]
    );
}

/// The direct definition: per-column specification onto the weighted midway, through the
/// core's `Ranking::specify` with averaged ties.
fn reference(image: &Image, s: f64) -> Vec<f32> {
    let (w, h) = (image.width(), image.height());
    let p = image.plane(0);
    let g = gaussian_weights(s);
    let n = g.len() as isize - 1;
    let ranks: Vec<Ranking> = (0..w).map(|j| Ranking::strided(p, j, w, h)).collect();
    let mut out = vec![0.0; w * h];
    for j in 0..w {
        let target: Vec<f32> = (0..h)
            .map(|r| {
                let mut acc = g[0] * ranks[j].sorted()[r];
                for k in 1..=n {
                    let a = ranks[mirror(j as isize + k, w)].sorted()[r];
                    let b = ranks[mirror(j as isize - k, w)].sorted()[r];
                    acc += g[k as usize] * (a + b);
                }
                acc
            })
            .collect();
        ranks[j]
            .specify_with(&target, Ties::Average, |i, v| out[i * w + j] = v)
            .unwrap();
    }
    out
}

#[test]
fn matches_the_direct_definition_with_ties() {
    // 13x11 with many ties (values 0..5) and a column of 3 (narrower than the kernel).
    let data: Vec<f32> = (0..13 * 11)
        .map(|i| ((i * 7 + i / 13) % 6) as f32)
        .collect();
    let im = Image::grey(13, 11, data).unwrap();
    for s in [0.5, 1.0, 2.5, 8.0] {
        let cfg = MireConfig {
            axis: Axis::Columns,
            scale: Scale::Fixed(s),
            ..MireConfig::default()
        };
        let got = mire(&im, &cfg).unwrap();
        assert_eq!(got.image.plane(0), reference(&im, s).as_slice(), "s = {s}");
    }
    let narrow = Image::grey(3, 4, (0..12).map(|v| v as f32).collect()).unwrap();
    let cfg = MireConfig {
        axis: Axis::Columns,
        scale: Scale::Fixed(3.0),
        ..MireConfig::default()
    };
    assert_eq!(
        mire(&narrow, &cfg).unwrap().image.plane(0),
        reference(&narrow, 3.0).as_slice()
    );
}

/// A 16-bit-like frame with stripes and ties, `w` x `h`.
fn striped(w: usize, h: usize, levels: usize) -> Image {
    let data = (0..w * h)
        .map(|i| {
            let (x, y) = (i % w, i / w);
            (17000 + ((x * 37 + y * 11 + (x * y) % 7) % levels) + 3 * (x % 5)) as f32
        })
        .collect();
    Image::grey(w, h, data).unwrap()
}

#[test]
fn fused_tv_equals_the_tv_of_the_rendered_image() {
    // Line counts around the runs of 8 differences and the tasks of 32 (full, a remainder,
    // a single run), both axes.
    for (w, h) in [
        (130, 40),
        (129, 33),
        (65, 17),
        (200, 70),
        (3, 5),
        (2, 2),
        (9, 2),
        (2, 9),
    ] {
        let img = striped(w, h, 300);
        for axis in [Axis::Columns, Axis::Rows] {
            let plane = img.plane(0);
            let sl = SortedLines::new(plane, w, h, axis);
            let mut buf = vec![0.0; sl.buffer_len()];
            let mut out = vec![0.0; w * h];
            let scales = [0.5, 1.0, 3.5, 8.0];
            let kernels: Vec<Vec<f32>> = scales.iter().map(|&s| gaussian_weights(s)).collect();
            let tvs = sl.tv_scan(&kernels, &mut Vec::new());
            for (&s, &tv) in scales.iter().zip(&tvs) {
                let g = gaussian_weights(s);
                sl.targets(&g, &mut buf);
                sl.render(&buf, &mut out);
                let direct = tv_line_plane(&out, w, h, axis);
                // The same terms in the same order: equal, not just close.
                assert_eq!(tv, direct, "{w}x{h} {axis} s = {s}");
                assert!((tv - direct).abs() <= 1e-9 * direct.abs());
                let mut again = vec![0.0; w * h];
                let mut scan = MireScan::new(&img, axis);
                scan.apply(0, plane, s, &mut again);
                assert_eq!(again, out);
            }
            let cfg = MireConfig {
                axis,
                scale: Scale::default(),
                ..MireConfig::default()
            };
            let r = mire(&img, &cfg).unwrap();
            assert_eq!(tv_line(&r.image, axis), r.tv_after);
            for &(s, tv) in &r.tv_by_s {
                let one = mire_at(&img, axis, s).unwrap();
                assert_eq!(tv_line(&one, axis), tv, "{w}x{h} {axis} s = {s}");
            }
        }
    }
}

#[test]
fn rows_equal_columns_of_the_transpose() {
    let img = striped(70, 45, 200);
    let t = img.transpose();
    for s in [0.0, 1.5, 6.0] {
        let rows = mire_at(&t, Axis::Rows, s).unwrap();
        let cols = mire_at(&img, Axis::Columns, s).unwrap();
        assert_eq!(rows, cols.transpose(), "s = {s}");
    }
    let cfg = |axis| MireConfig {
        axis,
        scale: Scale::default(),
        ..MireConfig::default()
    };
    let (r, c) = (
        mire(&t, &cfg(Axis::Rows)).unwrap(),
        mire(&img, &cfg(Axis::Columns)).unwrap(),
    );
    assert_eq!(r.s_star, c.s_star);
    assert_eq!(r.image, c.image.transpose());
}

/// True when the AVX2 build can be tested here. A CPU without AVX2 fails the test that
/// asks, unless `PHOTONLAB_ALLOW_NO_AVX2=1`: then the skip is written straight to standard
/// error (past the test harness' capture) with a `PHOTONLAB-SKIPPED` tag to count.
fn avx2_or_skip(test: &str) -> bool {
    if crate::simd::avx2_available() {
        return true;
    }
    if std::env::var("PHOTONLAB_ALLOW_NO_AVX2").as_deref() == Ok("1") {
        use std::io::Write;
        let _ = writeln!(
            std::io::stderr(),
            "PHOTONLAB-SKIPPED {test}: this CPU has no AVX2 (PHOTONLAB_ALLOW_NO_AVX2=1)"
        );
        return false;
    }
    panic!(
        "{test}: this CPU has no AVX2, so the AVX2 kernels cannot be compared with the \
         portable ones; set PHOTONLAB_ALLOW_NO_AVX2=1 to skip (the skip is printed)"
    );
}

/// The line kernel's targets of every line of `sl` at scale `s`, in the build `level`;
/// returns them with the build that ran.
fn line_targets_at(sl: &SortedLines, s: f64, level: SimdLevel) -> (Vec<f32>, SimdLevel) {
    let g = gaussian_weights(s);
    let n = g.len() - 1;
    let count = sl.lines.count;
    let taps: Vec<(usize, usize)> = (0..count)
        .flat_map(|l| neighbour_pairs(l, n, count))
        .collect();
    let groups: Vec<&[(u32, u32)]> = (0..count)
        .map(|l| &sl.groups[sl.group_start[l]..sl.group_start[l + 1]])
        .collect();
    let mut out = vec![0.0f32; count * sl.pitch];
    let mut dsts: Vec<&mut [f32]> = out.chunks_mut(sl.pitch).collect();
    let job = LineJob {
        sorted: &sl.sorted,
        pitch: sl.pitch,
        nr: sl.lines.len,
        l0: 0,
        g: &g,
        taps: &taps,
        groups: &groups,
    };
    let ran = run_kernel_at(level, Kernel::Lines(&job, &mut dsts));
    (out, ran)
}

#[test]
fn the_portable_line_kernel_is_the_direct_definition() {
    // 77 ranks: two full blocks of 32 (portable) and a remainder; ties everywhere.
    let img = striped(90, 77, 500);
    let sl = SortedLines::new(img.plane(0), 90, 77, Axis::Columns);
    for s in [0.5, 2.0, 8.0] {
        let (targets, ran) = line_targets_at(&sl, s, SimdLevel::Portable);
        assert_eq!(ran, SimdLevel::Portable);
        let mut out = vec![0.0; 90 * 77];
        sl.render(&targets, &mut out);
        assert_eq!(out, reference(&img, s), "s = {s}");
    }
}

#[test]
fn avx2_and_portable_targets_agree_bit_for_bit() {
    if !avx2_or_skip("avx2_and_portable_targets_agree_bit_for_bit") {
        return;
    }
    // 77 ranks: one full block of 64 (AVX2), two of 32 (portable) and remainders.
    for axis in [Axis::Columns, Axis::Rows] {
        let img = striped(90, 77, 500);
        let sl = SortedLines::new(img.plane(0), 90, 77, axis);
        for s in [0.5, 2.0, 8.0] {
            let (portable, p) = line_targets_at(&sl, s, SimdLevel::Portable);
            let (avx2, a) = line_targets_at(&sl, s, SimdLevel::Avx2);
            assert_eq!((p, a), (SimdLevel::Portable, SimdLevel::Avx2));
            let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&portable), bits(&avx2), "{axis} s = {s}");
        }
    }
}

#[test]
fn the_scales_kernel_gives_the_targets_of_each_scale() {
    // 77 ranks: two full blocks of 32 (AVX2), four of 16 (portable) and a remainder.
    let mut levels = vec![SimdLevel::Portable];
    if avx2_or_skip("the_scales_kernel_gives_the_targets_of_each_scale (AVX2 part)") {
        levels.push(SimdLevel::Avx2);
    }
    for axis in [Axis::Columns, Axis::Rows] {
        let img = striped(90, 77, 500);
        let sl = SortedLines::new(img.plane(0), 90, 77, axis);
        let nr = sl.lines.len;
        let scales = [0.5, 1.0, 2.0, 3.5, 8.0, 30.0];
        let kernels: Vec<Vec<f32>> = scales.iter().map(|&s| gaussian_weights(s)).collect();
        let mut bufs: Vec<Vec<f32>> = Vec::new();
        for g in &kernels {
            let mut buf = vec![0.0; sl.buffer_len()];
            sl.targets(g, &mut buf);
            bufs.push(buf);
        }
        let mut sc = ScanScratch::default();
        sc.slot.resize(nr, Lanes::default());
        for l in 0..sl.lines.count {
            sl.multi_targets(l, &kernels, &mut sc);
            for (s, buf) in bufs.iter().enumerate() {
                for r in 0..nr {
                    assert_eq!(
                        sc.slot[r].0[s].to_bits(),
                        buf[l * sl.pitch + r].to_bits(),
                        "{axis} line {l} rank {r} s = {}",
                        scales[s]
                    );
                }
            }
            // Each build, called explicitly, gives the bits of the per-scale line kernel.
            let job = ScalesJob {
                sorted: &sl.sorted,
                pitch: sl.pitch,
                nr,
                l,
                kernels: &kernels,
                taps: &sc.taps,
            };
            for &level in &levels {
                let mut slot = vec![Lanes::default(); nr];
                let mut pairs = Vec::new();
                let ran = run_kernel_at(level, Kernel::Scales(&job, &mut pairs, &mut slot));
                assert_eq!(ran, level);
                let groups = &sl.groups[sl.group_start[l]..sl.group_start[l + 1]];
                average_tie_lanes(groups, &mut slot);
                for (s, buf) in bufs.iter().enumerate() {
                    for r in 0..nr {
                        assert_eq!(
                            slot[r].0[s].to_bits(),
                            buf[l * sl.pitch + r].to_bits(),
                            "{level} {axis} line {l} rank {r} s = {}",
                            scales[s]
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn scans_of_many_scales_take_several_groups() {
    // 41 scales: three groups of the fused scan; each TV is that of the rendered image.
    let img = striped(50, 30, 400);
    let cfg = MireConfig {
        scale: Scale::Auto {
            s_max: 10.0,
            s_step: 0.25,
        },
        margin: 0.0,
        ..MireConfig::default()
    };
    let r = mire(&img, &cfg).unwrap();
    assert_eq!(r.tv_by_s.len(), 41);
    for &(s, tv) in &r.tv_by_s {
        let one = mire_at(&img, Axis::Columns, s).unwrap();
        assert_eq!(tv_line(&one, Axis::Columns), tv, "s = {s}");
    }
    let best = r.tv_by_s.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
    assert_eq!(r.tv_after, best);
    assert!(r.tv_after < r.tv_before);
}

#[test]
fn wide_keys_and_long_lines_take_the_general_sort() {
    // Float data with many exponents (keys wider than 16 bits) and negative values.
    let data: Vec<f32> = (0..23 * 19)
        .map(|i| ((i * 7919) % 1013) as f32 * 0.37 - 150.0 + (i % 3) as f32 * 1e-3)
        .collect();
    let img = Image::grey(23, 19, data).unwrap();
    for s in [0.5, 2.5] {
        let cfg = MireConfig {
            axis: Axis::Columns,
            scale: Scale::Fixed(s),
            ..MireConfig::default()
        };
        assert_eq!(
            mire(&img, &cfg).unwrap().image.plane(0),
            reference(&img, s).as_slice()
        );
    }
    // A line longer than 65536 samples: u32 ranks.
    let long = Image::grey(3, 70_000, (0..210_000).map(|i| (i % 4099) as f32).collect()).unwrap();
    let r = mire_at(&long, Axis::Columns, 1.0).unwrap();
    assert_eq!(r, reference_image(&long, 1.0));
    // The fused scan on u32 ranks: each TV is that of the rendered image.
    let cfg = MireConfig {
        scale: Scale::Auto {
            s_max: 1.0,
            s_step: 0.5,
        },
        ..MireConfig::default()
    };
    let scan = mire(&long, &cfg).unwrap();
    for &(s, tv) in &scan.tv_by_s[1..] {
        assert_eq!(
            tv_line(&mire_at(&long, Axis::Columns, s).unwrap(), Axis::Columns),
            tv
        );
    }
}

#[test]
fn the_scan_of_a_colour_image_adds_its_planes() {
    let grey = striped(41, 23, 250);
    let planes = (0..3)
        .map(|c| {
            grey.plane(0)
                .iter()
                .map(|&v| v * (1.0 + 0.1 * c as f32))
                .collect()
        })
        .collect();
    let img = Image::new(41, 23, planes).unwrap();
    let r = mire(&img, &MireConfig::default()).unwrap();
    assert_eq!(tv_line(&r.image, Axis::Columns), r.tv_after);
    for &(s, tv) in &r.tv_by_s {
        assert_eq!(
            tv_line(&mire_at(&img, Axis::Columns, s).unwrap(), Axis::Columns),
            tv
        );
    }
}

fn reference_image(image: &Image, s: f64) -> Image {
    Image::grey(image.width(), image.height(), reference(image, s)).unwrap()
}

#[test]
fn a_reused_context_gives_the_same_results() {
    let mut ctx = MireContext::new();
    let a = striped(64, 40, 100);
    let b = striped(50, 33, 250);
    for img in [&a, &b, &a] {
        let cfg = MireConfig::default();
        let fresh = mire(img, &cfg).unwrap();
        let reused = ctx.mire(img, &cfg).unwrap();
        assert_eq!(fresh.image, reused.image);
        assert_eq!(fresh.tv_by_s, reused.tv_by_s);
        assert_eq!(
            ctx.mire_at(img, Axis::Rows, 2.0).unwrap(),
            mire_at(img, Axis::Rows, 2.0).unwrap()
        );
    }
}

#[test]
fn refuses_bad_input() {
    let one_col = Image::grey(1, 5, vec![0.0; 5]).unwrap();
    let e = mire(&one_col, &MireConfig::default()).unwrap_err();
    assert!(matches!(e, NucError::TooFewLines { .. }) && e.is_input_error());
    let rows = MireConfig {
        axis: Axis::Rows,
        ..MireConfig::default()
    };
    // Along rows the same image has five lines of one pixel: nothing to equalise.
    assert_eq!(mire(&one_col, &rows).unwrap().image, one_col);
    let nan = Image::grey(2, 2, vec![0.0, f32::NAN, 1.0, 2.0]).unwrap();
    assert!(mire(&nan, &MireConfig::default())
        .unwrap_err()
        .is_input_error());
}

#[test]
fn identity_rules_are_validated_with_the_callers_names() {
    let img = Image::grey(40, 40, (0..1600).map(|i| (i % 37) as f32).collect()).unwrap();
    let name = |r: Result<f64>| match r {
        Err(NucError::Parameter { name, .. }) => name,
        other => panic!("{other:?}"),
    };
    for bad in [-0.1, 1.0, f64::NAN] {
        let coherence = MireConfig {
            coherence: bad,
            ..MireConfig::default()
        };
        assert_eq!(name(mire(&img, &coherence).map(|r| r.s_star)), "coherence");
    }
    // 0 turns the test off: nothing is measured.
    let off = MireConfig {
        coherence: 0.0,
        ..MireConfig::default()
    };
    assert_eq!(mire(&img, &off).unwrap().line_coherence, None);
    assert!(mire(&img, &MireConfig::default())
        .unwrap()
        .line_coherence
        .is_some());
}
