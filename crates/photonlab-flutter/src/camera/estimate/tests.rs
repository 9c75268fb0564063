//! Unit tests of the parent module (kept beside it so that the module stays one concern).

use super::scores::refine_on_log_grid;
use super::*;
use crate::error::FlutterError;
use photonlab_core::Image;

#[test]
fn the_log_parabola_finds_the_vertex_between_grid_points() {
    // A score quadratic in ln v is refined exactly; the ends and a flat triple stay put.
    let grid: Vec<f64> = (0..20).map(|i| 0.1 * (0.2 * i as f64).exp()).collect();
    for v0 in [0.37, 0.41, 1.05, 2.2] {
        let s: Vec<f64> = grid.iter().map(|g| (g / v0).ln().powi(2) + 3.0).collect();
        let best = (0..s.len()).min_by(|&a, &b| s[a].total_cmp(&s[b])).unwrap();
        let r = refine_on_log_grid(&grid, &s, best);
        assert!((r - v0).abs() < 1e-12 * v0, "{v0}: {r}");
    }
    let s: Vec<f64> = grid.to_vec();
    assert_eq!(refine_on_log_grid(&grid, &s, 0), grid[0]);
    assert_eq!(refine_on_log_grid(&grid, &s, 19), grid[19]);
    let flat = vec![1.0; 20];
    assert_eq!(refine_on_log_grid(&grid, &flat, 5), grid[5]);
}
use crate::camera::deconvolve::{Boundary, Filter};
use crate::camera::simulate::{evaluate, simulate, Direction, SimulationConfig};
use crate::code::catalog::BuiltinCode;
use crate::theory::snr::ShutterKind;
use photonlab_io::read_image;
use std::path::PathBuf;

fn asset(name: &str) -> Image {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets/images")
        .join(name);
    read_image(&p).unwrap().image
}

fn cfg(code: &str, v: f64) -> SimulationConfig {
    SimulationConfig {
        code: BuiltinCode::from_name(code).unwrap().code(1.0).unwrap(),
        velocity: v,
        kind: ShutterKind::Numerical,
        snr: 100.0,
        seed: 4,
        direction: Direction::Rows,
        boundary: Boundary::Mirror,
        filter: Filter::Inverse,
        margin: None,
        interior: None,
    }
}

/// The coarse grid of [`estimate_velocity`] with `opts` (log-spaced), rebuilt here.
fn coarse_grid(opts: EstimateOptions) -> Vec<f64> {
    let ratio = (opts.v_max / opts.v_min).ln();
    (0..opts.grid)
        .map(|i| opts.v_min * (ratio * i as f64 / (opts.grid - 1) as f64).exp())
        .collect()
}

#[test]
fn estimates_to_the_precision_the_fine_search_achieves() {
    // The velocities: round ones, the demo's 1.3, and three in the middle between two
    // points of the coarse grid (1.43% apart), where the nearest grid point is 0.71% off:
    // an estimator without its fine search cannot meet the bound there.
    let opts = EstimateOptions::default();
    let grid = coarse_grid(opts);
    let mid = |i: usize| (grid[i] * grid[i + 1]).sqrt();
    let tol = 0.005;
    let mids = [mid(136), mid(180), mid(196)];
    for &v in &mids {
        let coarse = grid
            .iter()
            .map(|g| (g - v).abs() / v)
            .fold(f64::INFINITY, f64::min);
        assert!(
            coarse > 1.4 * tol,
            "{v}: a grid point is only {coarse} away"
        );
    }
    let mut worst: (f64, String) = (0.0, String::new());
    let cases: Vec<(&str, &str, f64)> = [
        ("camera.png", "agrawal", 1.3),
        ("camera.png", "agrawal", 0.5),
        ("camera.png", "agrawal", 1.0),
        ("camera.png", "agrawal", 1.7),
        ("brick.png", "agrawal", 1.0),
        ("camera.png", "random", 1.0),
        ("brick.png", "random", 0.5),
    ]
    .into_iter()
    .chain(mids.iter().map(|&v| ("camera.png", "agrawal", v)))
    .chain([("brick.png", "random", mids[1])])
    .collect();
    for (img, code, v) in cases {
        let u = asset(img);
        let c = cfg(code, v);
        let sim = simulate(&u, &c).unwrap();
        let e = estimate_velocity(&sim.acquired, &c.code, opts).unwrap();
        let err = (e.velocity - v).abs() / v;
        eprintln!(
            "{img} {code} v={v:.5}: {:.5} ({:.3}%) spread {:.4} lines {}",
            e.velocity,
            100.0 * err,
            e.spread,
            e.lines_used
        );
        if err > worst.0 {
            worst = (err, format!("{img} {code} v={v}"));
        }
        assert!(
            err < tol,
            "{img} {code} v={v}: estimated {} ({:.3}%)",
            e.velocity,
            100.0 * err
        );
        // The per-line spread is a real dispersion: positive (the lines do not all land
        // on one grid candidate) and below 1.5 v (single lines are unreliable at low speed
        // and on brick).
        assert!(
            e.spread > 0.0 && e.spread < 1.5 * v,
            "{img} {code} v={v}: spread {}",
            e.spread
        );
        assert!(
            e.lines_used > u.height() / 2,
            "{img} {code} v={v}: {} lines",
            e.lines_used
        );
        // The reported curve is the coarse grid with its combined score, minimal near v.
        assert_eq!(e.curve.len(), opts.grid);
        let best = e.curve.iter().min_by(|a, b| a[1].total_cmp(&b[1])).unwrap()[0];
        assert!((best - v).abs() / v < 0.015, "coarse argmin {best} for {v}");
    }
    eprintln!("worst relative error {:.4}% ({})", 100.0 * worst.0, worst.1);
}

#[test]
fn identical_at_any_thread_count() {
    let u = asset("camera.png").crop(0, 0, 512, 160).unwrap();
    let c = cfg("agrawal", 1.3);
    let sim = simulate(&u, &c).unwrap();
    let runs: Vec<VelocityEstimate> = [1, 2, 3]
        .into_iter()
        .map(|t| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(t)
                .build()
                .unwrap()
                .install(|| {
                    estimate_velocity(&sim.acquired, &c.code, EstimateOptions::default()).unwrap()
                })
        })
        .collect();
    for r in &runs[1..] {
        assert_eq!(r.velocity.to_bits(), runs[0].velocity.to_bits());
        assert_eq!(r.spread.to_bits(), runs[0].spread.to_bits());
        assert_eq!(r.lines_used, runs[0].lines_used);
        assert_eq!(r.curve, runs[0].curve);
    }
}

#[test]
fn smooth_codes_are_refused() {
    let u = asset("camera.png").crop(0, 0, 256, 16).unwrap();
    for code in ["sinc", "snapshot", "mip"] {
        let c = BuiltinCode::from_name(code).unwrap().code(1.0).unwrap();
        assert!(
            estimate_velocity(&u, &c, EstimateOptions::default()).is_err(),
            "{code}"
        );
    }
    let c = BuiltinCode::Agrawal.code(1.0).unwrap();
    assert!(spectral_oscillation(&c) > MIN_OSCILLATION);
}

#[test]
fn a_range_that_blurs_under_a_pixel_is_refused_naming_dt() {
    // Agrawal at dt = 1e-300: L·vmax·dt ≈ 1.6e-298 pixels, refused as such rather than as a
    // score curve without a clear minimum.
    let u = asset("camera.png").crop(0, 0, 256, 16).unwrap();
    let c = BuiltinCode::Agrawal.code(1e-300).unwrap();
    let e = estimate_velocity(&u, &c, EstimateOptions::default()).unwrap_err();
    assert!(
        matches!(e, FlutterError::Parameter { name: "dt", .. })
            && e.to_string().contains("under one"),
        "{e}"
    );
    // One pixel of blur at the fastest velocity is the bound (3 · 52 · dt = 1).
    let c = BuiltinCode::Agrawal.code(1.0 / 156.0).unwrap();
    if let Err(e) = estimate_velocity(&u, &c, EstimateOptions::default()) {
        assert!(
            !matches!(e, FlutterError::Parameter { name: "dt", .. }),
            "{e}"
        );
    }
}

#[test]
fn auto_velocity_deblurs_nearly_as_well_as_the_truth() {
    let u = asset("moon.png");
    let c = cfg("agrawal", 1.0);
    let sim = simulate(&u, &c).unwrap();
    let e = estimate_velocity(&sim.acquired, &c.code, EstimateOptions::default()).unwrap();
    let truth = evaluate(&sim, &c).unwrap().rmse;
    let mut c2 = c.clone();
    c2.velocity = e.velocity;
    let restored = crate::camera::deconvolve::deconvolve_rows(
        sim.acquired
            .crop(sim.margin, 0, u.width() - 2 * sim.margin, u.height())
            .unwrap()
            .plane(0),
        u.width() - 2 * sim.margin,
        &c.code,
        e.velocity,
        Filter::Inverse,
        Boundary::Mirror,
    )
    .unwrap();
    let r = Image::grey(u.width() - 2 * sim.margin, u.height(), restored).unwrap();
    let b = sim.interior;
    let w = r.width() - 2 * b;
    let est = photonlab_core::metrics::rmse(
        &sim.truth.crop(b, 0, w, u.height()).unwrap(),
        &r.crop(b, 0, w, u.height()).unwrap(),
        0,
    )
    .unwrap();
    assert!(est < 1.1 * truth, "auto {est} vs true-velocity {truth}");
}
