//! Unit tests of the parent module (kept beside it so that the module stays one concern).

use super::binary::BinaryState;
use super::*;
use crate::code::catalog::BuiltinCode;
use crate::code::Code;
use crate::design::numerical::{design_time_step, numerical_code};
use crate::theory::density::VelocityDensity;
use crate::theory::evaluation::best_snapshot_on_average;
use crate::theory::evaluation::{evaluate, SnapshotOnAverage};
use crate::theory::snr::ShutterKind;
use photonlab_core::poisson::chunk_rng;
use proptest::prelude::*;
use rand::Rng;
use rayon::prelude::*;

fn setup(d: &VelocityDensity, len: usize, c: f64) -> (SnapshotOnAverage, Code, ExpectedNoiseModel) {
    let snap = best_snapshot_on_average(d).unwrap();
    let dt = design_time_step(&snap, len, c).unwrap();
    let code = numerical_code(d, len, dt).unwrap();
    let model = ExpectedNoiseModel::new(d, len, dt).unwrap();
    (snap, code, model)
}

#[test]
fn search_model_matches_the_accurate_expected_noise() {
    for d in [
        VelocityDensity::gaussian(0.25).unwrap(),
        VelocityDensity::uniform(1.0).unwrap(),
        VelocityDensity::trimodal(0.6, 2.0).unwrap(),
        VelocityDensity::histogram(&[(0.3, 1.0), (0.7, 2.0), (-1.0, 1.0), (0.0, 0.5)]).unwrap(),
    ] {
        let (snap, code, model) = setup(&d, 52, 5.0);
        let fast = model.value(code.coeffs(), ShutterKind::Numerical);
        let exact = evaluate(&code, ShutterKind::Numerical, &d, &snap)
            .unwrap()
            .expected_noise;
        assert!(
            ((fast - exact) / exact).abs() < 1e-5,
            "{}: {fast} vs {exact}",
            d.label()
        );
        let agr = BuiltinCode::Agrawal.code(code.dt()).unwrap();
        let fast = model.value(agr.coeffs(), ShutterKind::Analog);
        let exact = evaluate(&agr, ShutterKind::Analog, &d, &snap)
            .unwrap()
            .expected_noise;
        assert!(
            ((fast - exact) / exact).abs() < 1e-4,
            "{}: {fast} vs {exact}",
            d.label()
        );
    }
}

#[test]
fn gradient_matches_finite_differences() {
    let d = VelocityDensity::gaussian(0.25).unwrap();
    let (_, code, model) = setup(&d, 20, 3.0);
    let x: Vec<f64> = analog_projection(&code)
        .unwrap()
        .coeffs()
        .iter()
        .map(|a| 0.2 + 0.6 * a)
        .collect();
    for kind in [ShutterKind::Numerical, ShutterKind::Analog] {
        let mut g = vec![0.0; x.len()];
        let f = model.value_and_gradient(&x, kind, &mut g);
        assert!((f - model.value(&x, kind)).abs() < 1e-12 * f);
        for k in [0, 7, 13, 19] {
            let h = 1e-6;
            let (mut xp, mut xm) = (x.clone(), x.clone());
            xp[k] += h;
            xm[k] -= h;
            let fd = (model.value(&xp, kind) - model.value(&xm, kind)) / (2.0 * h);
            assert!(
                (fd - g[k]).abs() < 1e-5 * g[k].abs().max(f),
                "{kind:?} {k}: {fd} vs {}",
                g[k]
            );
        }
    }
}

fn bits_of(mask: u32, len: usize) -> Vec<f64> {
    (0..len)
        .map(|k| if mask >> k & 1 == 1 { 1.0 } else { 0.0 })
        .collect()
}

/// The best binary code of `len` slots by the search model, over all 2^len − 1 codes.
fn exhaustive_binary(model: &ExpectedNoiseModel, len: usize) -> (Vec<f64>, f64) {
    (1u32..1 << len)
        .into_par_iter()
        .map(|mask| {
            let c = bits_of(mask, len);
            let v = model.value(&c, ShutterKind::Numerical);
            (c, v)
        })
        .reduce(
            || (Vec::new(), f64::INFINITY),
            |a, b| {
                if b.1 < a.1 || (b.1 == a.1 && b.0 < a.0) {
                    b
                } else {
                    a
                }
            },
        )
}

/// No single flip and no swap of an open and a closed slot lowers J: a local minimum of
/// the binary search, checked by direct evaluation.
fn is_binary_local_minimum(model: &ExpectedNoiseModel, c: &[f64]) -> bool {
    let f = model.value(c, ShutterKind::Numerical);
    let len = c.len();
    let lower = |x: &[f64]| model.value(x, ShutterKind::Numerical) < f * (1.0 - 1e-12);
    for k in 0..len {
        let mut x = c.to_vec();
        x[k] = 1.0 - x[k];
        if x.iter().any(|&a| a > 0.0) && lower(&x) {
            return false;
        }
    }
    for i in (0..len).filter(|&i| c[i] == 1.0) {
        for j in (0..len).filter(|&j| c[j] == 0.0) {
            let mut x = c.to_vec();
            x.swap(i, j);
            if lower(&x) {
                return false;
            }
        }
    }
    true
}

#[test]
fn binary_design_finds_the_exhaustive_optimum() {
    // L = 14, Gaussian σ = 0.25, c = 3 and 5: every binary code is evaluated by the search
    // model. The design must return the best one, which is not the projection it starts
    // from (so the search does the work). At c = 5 the accurate expected noise of every
    // candidate is ∞ (the Gaussian's tail reaches velocities where they are singular):
    // the search model decides.
    let d = VelocityDensity::gaussian(0.25).unwrap();
    for c in [3.0, 5.0] {
        let (snap, code, model) = setup(&d, 14, c);
        let (best, jbest) = exhaustive_binary(&model, 14);
        let des = design_binary(&d, &snap, &code, 7).unwrap();
        let got = model.value(des.code.coeffs(), ShutterKind::Numerical);
        let proj = model.value(des.projection.code.coeffs(), ShutterKind::Numerical);
        eprintln!("c = {c}: exhaustive {jbest:.6} {best:?}, design {got:.6}, projection {proj:.6}");
        // The optimum up to a shift or a reversal of its open slots (the same |α̂|, the
        // same J).
        let trim = |c: &[f64]| -> Vec<f64> {
            let first = c.iter().position(|&a| a != 0.0).unwrap();
            let last = c.iter().rposition(|&a| a != 0.0).unwrap();
            c[first..=last].to_vec()
        };
        let shape = trim(&best);
        let reversed: Vec<f64> = shape.iter().rev().copied().collect();
        let got_shape = trim(des.code.coeffs());
        assert!(
            got_shape == shape || got_shape == reversed,
            "c = {c}: {:?} ({got}) vs {best:?} ({jbest})",
            des.code.coeffs()
        );
        assert!(
            (got - jbest).abs() <= 1e-12 * jbest,
            "c = {c}: {got} vs {jbest}"
        );
        assert!(
            proj > 1.1 * jbest,
            "c = {c}: projection {proj} vs the optimum {jbest}"
        );
        // From poor starts (one open slot, every slot open) and random ones the local
        // search reaches true local minima far below where it started, and most random
        // starts reach the optimum itself.
        let mut rng = chunk_rng(2024, 0);
        let mut starts: Vec<Vec<bool>> = vec![(0..14).map(|k| k == 0).collect(), vec![true; 14]];
        for _ in 0..20 {
            starts.push((0..14).map(|_| rng.random_bool(0.5)).collect());
        }
        let mut reached = 0;
        for (i, bits) in starts.into_iter().enumerate() {
            if !bits.iter().any(|&b| b) {
                continue;
            }
            let mut st = BinaryState::new(&model, bits);
            let before = st.value;
            st.descend();
            let coeffs: Vec<f64> = st.bits.iter().map(|&b| if b { 1.0 } else { 0.0 }).collect();
            assert!(
                is_binary_local_minimum(&model, &coeffs),
                "c = {c} start {i}: not a local minimum"
            );
            assert!(st.value >= jbest * (1.0 - 1e-12));
            eprintln!(
                "  c = {c} start {i}: {before:.4} -> {:.6} ({:.2}x)",
                st.value,
                before / st.value
            );
            assert!(st.value <= before);
            if i < 2 {
                assert!(
                    before > 2.0 * st.value,
                    "c = {c} poor start {i}: {before} -> {}",
                    st.value
                );
            }
            if st.value <= jbest * (1.0 + 1e-12) {
                reached += 1;
            }
        }
        eprintln!("  c = {c}: {reached} of 22 starts reach the optimum");
        assert!(
            reached >= 5,
            "c = {c}: only {reached} of 22 starts reach the optimum"
        );
    }
}

#[test]
fn analog_search_finds_the_optimum_of_a_dense_grid() {
    // L = 3: J(tα) = J(α)/t for the analog noise, so the optimum has a tap at 1; the three
    // faces {α_i = 1} of the cube on a 201 x 201 grid are an independent search.
    let d = VelocityDensity::gaussian(0.25).unwrap();
    let (_, code, model) = setup(&d, 3, 1.4);
    let n = 200;
    let mut grid_best = (f64::INFINITY, vec![0.0; 3]);
    for face in 0..3 {
        for i in 0..=n {
            for j in 0..=n {
                let (a, b) = (i as f64 / n as f64, j as f64 / n as f64);
                let x = match face {
                    0 => vec![1.0, a, b],
                    1 => vec![a, 1.0, b],
                    _ => vec![a, b, 1.0],
                };
                let v = model.value(&x, ShutterKind::Analog);
                if v < grid_best.0 {
                    grid_best = (v, x);
                }
            }
        }
    }
    let kkt = |x: &[f64]| {
        // Finite differences of J, one-sided at the bounds.
        let f = model.value(x, ShutterKind::Analog);
        (0..x.len())
            .map(|k| {
                let h = 1e-6;
                let mut p = x.to_vec();
                let mut m = x.to_vec();
                p[k] = (x[k] + h).min(1.0);
                m[k] = (x[k] - h).max(0.0);
                let g = (model.value(&p, ShutterKind::Analog)
                    - model.value(&m, ShutterKind::Analog))
                    / (p[k] - m[k]);
                // The part of the gradient the box allows to follow.
                let free = if x[k] <= 1e-9 {
                    g.min(0.0)
                } else if x[k] >= 1.0 - 1e-9 {
                    g.max(0.0)
                } else {
                    g
                };
                free.abs() / f
            })
            .fold(0.0, f64::max)
    };
    // The design (its random starts: from the symmetric projection the projected gradient
    // stays on the symmetric stationary point (0.496, 1, 0.496), J = 4.022).
    let des = design_analog(&d, &best_snapshot_on_average(&d).unwrap(), &code, 7).unwrap();
    let jdes = model.value(des.code.coeffs(), ShutterKind::Analog);
    eprintln!("analog L=3 design {:.5?} {jdes:.6}", des.code.coeffs());
    assert!(
        jdes <= grid_best.0 * (1.0 + 1e-9),
        "design {jdes} vs grid {}",
        grid_best.0
    );
    let proj = analog_projection(&code).unwrap();
    assert!(model.value(proj.coeffs(), ShutterKind::Analog) > 1.2 * grid_best.0);
    let mut rng = chunk_rng(77, 0);
    let mut starts = vec![
        vec![0.05, 0.1, 0.02],
        vec![1.0, 0.0, 0.0],
        des.code.coeffs().to_vec(),
    ];
    for _ in 0..4 {
        starts.push((0..3).map(|_| rng.random_range(0.0..1.0)).collect());
    }
    for x0 in starts {
        let f0 = model.value(&x0, ShutterKind::Analog);
        let (x, f) = optimise_analog(&model, &x0, 400);
        eprintln!(
            "analog L=3 from {x0:.3?} ({f0:.5}): {x:.5?} {f:.6}, kkt {:.2e}; grid {:.6} at {:.3?}",
            kkt(&x),
            grid_best.0,
            grid_best.1
        );
        assert!(
            f <= grid_best.0 * (1.0 + 1e-9),
            "{x0:?}: {f} above the grid's {}",
            grid_best.0
        );
        // The grid's argmin or its reversal (|α̂| does not change when the code is reversed).
        let near = |g: &[f64]| {
            x.iter()
                .zip(g)
                .all(|(a, b)| (a - b).abs() <= 1.5 / n as f64)
        };
        let reversed: Vec<f64> = grid_best.1.iter().rev().copied().collect();
        assert!(
            near(&grid_best.1) || near(&reversed),
            "{x:?} vs {:?}",
            grid_best.1
        );
        assert!(kkt(&x) < 1e-4, "{x:?}: projected gradient {}", kkt(&x));
    }
}

#[test]
fn analog_and_binary_searches_improve_poor_and_random_starts() {
    // L = 52, c = 5, Gaussian σ = 0.25: starts that are not the answer (one open slot,
    // seeded random gains or slots, the best random baseline) must improve J by the stated
    // factors, with a margin below what the searches achieve.
    let d = VelocityDensity::gaussian(0.25).unwrap();
    let (snap, code, model) = setup(&d, 52, 5.0);
    let des = design_analog(&d, &snap, &code, 7).unwrap();
    let jopt = model.value(des.code.coeffs(), ShutterKind::Analog);
    let mut rng = chunk_rng(99, 0);
    let mut starts: Vec<Vec<f64>> = vec![(0..52).map(|k| if k == 0 { 1.0 } else { 0.0 }).collect()];
    for _ in 0..3 {
        starts.push((0..52).map(|_| rng.random_range(0.0..1.0)).collect());
    }
    for (i, x0) in starts.iter().enumerate() {
        let f0 = model.value(x0, ShutterKind::Analog);
        let (x, f) = optimise_analog(&model, x0, 400);
        eprintln!(
            "analog start {i}: {f0:.4} -> {f:.4} ({:.2}x); design {jopt:.4}",
            f0 / f
        );
        assert!(x.iter().all(|&a| (0.0..=1.0).contains(&a)));
        assert!(f < f0 / 5.0, "start {i}: {f0} -> {f}");
        assert!(f < jopt * 1.01, "start {i}: {f} vs the design's {jopt}");
    }
    // Binary: seeded random codes (not the design's own starts) and the best random
    // baseline are improved by the local search.
    let bin = design_binary(&d, &snap, &code, 7).unwrap();
    let jbin = model.value(bin.code.coeffs(), ShutterKind::Numerical);
    let mut rng = chunk_rng(5, 5);
    for i in 0..3 {
        let bits: Vec<bool> = (0..52).map(|_| rng.random_bool(0.5)).collect();
        let mut st = BinaryState::new(&model, bits);
        let before = st.value;
        st.descend();
        eprintln!(
            "binary start {i}: {before:.4} -> {:.4} ({:.2}x); design {jbin:.4}",
            st.value,
            before / st.value
        );
        assert!(
            st.value < before / 3.0,
            "start {i}: {before} -> {}",
            st.value
        );
        assert!(
            st.value < jbin * 1.06,
            "start {i}: {} vs the design's {jbin}",
            st.value
        );
    }
    let open = bin.code.coeffs().iter().filter(|&&a| a > 0.5).count();
    let rb = best_random_binary(&model, open, RANDOM_BASELINE_TRIALS, 7);
    let mut st = BinaryState::new(&model, rb);
    let before = st.value;
    st.descend();
    eprintln!(
        "best random baseline: {before:.4} -> {:.4} ({:.3}x)",
        st.value,
        before / st.value
    );
    // Measured: 1.67x (5.069 -> 3.042).
    assert!(st.value < before / 1.5, "{before} -> {}", st.value);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(8))]

    #[test]
    fn binary_local_search_stays_binary_and_descends(bits in proptest::collection::vec(any::<bool>(), 16)) {
        prop_assume!(bits.iter().any(|&b| b));
        let d = VelocityDensity::gaussian(1.0).unwrap();
        let snap = best_snapshot_on_average(&d).unwrap();
        let dt = design_time_step(&snap, 16, 4.0).unwrap();
        let model = ExpectedNoiseModel::new(&d, 16, dt).unwrap();
        let mut st = BinaryState::new(&model, bits.clone());
        let before = st.value;
        st.descend();
        prop_assert!(st.value <= before);
        prop_assert_eq!(st.open, st.bits.iter().filter(|&&b| b).count());
        let coeffs: Vec<f64> = st.bits.iter().map(|&b| if b { 1.0 } else { 0.0 }).collect();
        let direct = model.value(&coeffs, ShutterKind::Numerical);
        prop_assert!((direct - st.value).abs() <= 1e-9 * direct.abs().max(1.0));
    }
}
