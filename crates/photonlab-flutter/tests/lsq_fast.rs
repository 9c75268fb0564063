//! The fast least-squares boundary: `LsqPlan` against the dense f64 solver it
//! replaced, its f32 border fill against f64, thread-count invariance, and the simulator's
//! total RMSE against the theory with it.
#![allow(clippy::unwrap_used)]

use photonlab_core::Image;
use photonlab_flutter::deconvolve::{
    deconvolve_rows_lsq_full, deconvolve_rows_lsq_reference, Boundary, Filter, LsqPlan,
};
use photonlab_flutter::simulate::{evaluate, simulate, Direction, SimulationConfig};
use photonlab_flutter::snr::check_analog;
use photonlab_flutter::spectrum::invertibility;
use photonlab_flutter::{BuiltinCode, Code, ShutterKind};
use photonlab_io::read_image;
use std::path::PathBuf;

fn asset(name: &str) -> Image {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets/images")
        .join(name);
    read_image(&p).unwrap().image
}

fn config(code: Code, v: f64, kind: ShutterKind, boundary: Boundary) -> SimulationConfig {
    SimulationConfig {
        code,
        velocity: v,
        kind,
        snr: 100.0,
        seed: 7,
        direction: Direction::Rows,
        boundary,
        filter: Filter::Inverse,
        margin: None,
        interior: None,
    }
}

/// The 52-tap `mip` of the reference simulator: the thesis' table with a 1 at index 26.
fn mip52() -> Code {
    let mut c = BuiltinCode::Mip.coeffs().unwrap();
    c.insert(26, 1.0);
    Code::new(c, 1.0).unwrap()
}

fn rms(a: &[f32], b: &[f32]) -> f64 {
    (a.iter()
        .zip(b)
        .map(|(x, y)| (f64::from(*x) - f64::from(*y)).powi(2))
        .sum::<f64>()
        / a.len() as f64)
        .sqrt()
}

#[test]
fn fast_plan_agrees_with_the_dense_f64_solver() {
    // Noisy and noiseless acquisitions of 64 camera rows; the fast plan (f32 fill) against
    // the dense normal-equation solver in f64 on the same rows.
    let u = asset("camera.png").crop(0, 180, 512, 64).unwrap();
    for (code, v) in [
        (BuiltinCode::Agrawal.code(1.0).unwrap(), 1.0),
        (BuiltinCode::Random.code(1.0).unwrap(), 0.7),
        (mip52(), 1.5),
    ] {
        let cfg = config(code.clone(), v, ShutterKind::Numerical, Boundary::Mirror);
        let sim = simulate(&u, &cfg).unwrap();
        let m = sim.margin;
        let truth = sim.truth.plane(0);
        for obs in [sim.acquired.plane(0), sim.expected.plane(0)] {
            let plan = LsqPlan::new(&code, v, 512, m, Filter::Inverse).unwrap();
            let fast = plan.restore(obs).unwrap();
            let exact = plan.restore_f64(obs).unwrap();
            let dense =
                deconvolve_rows_lsq_reference(obs, 512, m, &code, v, Filter::Inverse).unwrap();
            // f32 fill vs f64 fill: far below the photon noise.
            let f32_err = fast
                .iter()
                .zip(&exact)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0f32, f32::max);
            assert!(f32_err < 2e-3, "v={v}: f32 vs f64 max {f32_err}");
            // Against the dense solver: the two models differ only beyond the kernel's reach
            // (a periodic border vs a truncated line) and in μ → 0; the restorations agree to
            // a fraction of the photon noise (≈ 2 grey levels here) and the fast one is no
            // further from the truth.
            let diff = rms(&fast, &dense);
            let (e_fast, e_dense) = (rms(&fast, truth), rms(&dense, truth));
            eprintln!(
                "v={v}: f32-f64 {f32_err:.2e}, |fast - dense| {diff:.4}, error fast {e_fast:.4} \
                 dense {e_dense:.4}"
            );
            assert!(diff < 0.25, "v={v}: rms difference {diff}");
            assert!(
                e_fast < e_dense * 1.02 + 1e-3,
                "v={v}: {e_fast} vs {e_dense}"
            );
        }
    }
}

#[test]
fn lsq_is_identical_at_any_thread_count() {
    let u = asset("moon.png").crop(0, 0, 400, 70).unwrap();
    let cfg = config(
        BuiltinCode::Random.code(1.0).unwrap(),
        0.8,
        ShutterKind::Numerical,
        Boundary::Lsq,
    );
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| simulate(&u, &cfg).unwrap())
    };
    let (a, b) = (run(1), run(2));
    assert_eq!(a.restored, b.restored);
    assert_eq!(a.restored_noiseless, b.restored_noiseless);
}

#[test]
fn wiener_keeps_the_dense_solver_and_bad_windows_are_refused() {
    let u = asset("camera.png").crop(0, 100, 300, 8).unwrap();
    let code = BuiltinCode::Accumulation.code(1.0).unwrap();
    let obs = u.plane(0);
    let a = deconvolve_rows_lsq_full(obs, 300, 52, &code, 1.0, Filter::Wiener(1e-3)).unwrap();
    let b = deconvolve_rows_lsq_reference(obs, 300, 52, &code, 1.0, Filter::Wiener(1e-3)).unwrap();
    assert_eq!(a, b);
    assert!(deconvolve_rows_lsq_full(obs, 300, 52, &code, 1.0, Filter::Inverse).is_err());
    let agrawal = BuiltinCode::Agrawal.code(1.0).unwrap();
    assert!(LsqPlan::new(&agrawal, 1.0, 300, 150, Filter::Inverse).is_err());
    assert!(LsqPlan::new(&agrawal, 1.0, 300, 52, Filter::Wiener(-1.0)).is_err());
    let plan = LsqPlan::new(&agrawal, 1.0, 300, 52, Filter::Inverse).unwrap();
    assert_eq!(plan.output_width(), 196);
    assert!(plan.restore(&obs[..299]).is_err());
}

#[test]
fn lsq_total_rmse_is_within_five_percent_of_the_theory() {
    // Every invertible built-in code (the 51-value `mip` replaced by its 52-tap form), at
    // v ∈ {0.5, 1, 1.5} on camera and v = 1 on moon, numerical shutter, plus the analog Agrawal
    // shutter: the total RMSE (noise and bias) of the lsq restoration, measured at the
    // default interior, within 5% of predicted_rmse (with mirror, several of these cases on
    // camera exceed it, by the boundary bias).
    let mut codes: Vec<(String, Code)> = BuiltinCode::ALL
        .into_iter()
        .filter(|b| *b != BuiltinCode::Mip)
        .map(|b| (b.name().to_string(), b.code(1.0).unwrap()))
        .collect();
    codes.push(("mip52".into(), mip52()));
    let mut cases = 0;
    for img in ["camera.png", "moon.png"] {
        let u = asset(img);
        for (name, code) in &codes {
            // All three velocities on camera, v = 1 on moon (test time).
            let velocities: &[f64] = if img == "camera.png" {
                &[0.5, 1.0, 1.5]
            } else {
                &[1.0]
            };
            for &v in velocities {
                if !invertibility(code, v).unwrap().invertible {
                    continue;
                }
                let mut kinds = vec![ShutterKind::Numerical];
                if name == "agrawal" && v == 1.0 && check_analog(code).is_ok() {
                    kinds.push(ShutterKind::Analog);
                }
                for kind in kinds {
                    let cfg = config(code.clone(), v, kind, Boundary::Lsq);
                    let m = evaluate(&simulate(&u, &cfg).unwrap(), &cfg).unwrap();
                    let ratio = m.rmse / m.predicted_rmse;
                    assert!(
                        (ratio - 1.0).abs() < 0.05,
                        "{img} {name} {kind:?} v={v}: RMSE {:.3} vs theory {:.3}",
                        m.rmse,
                        m.predicted_rmse
                    );
                    cases += 1;
                }
            }
        }
    }
    // snapshot, agrawal (+ analog), random, sinc, mip-ideal, mip52; the accumulation code is
    // invertible at none of these velocities.
    assert_eq!(cases, (6 * 3 + 1) + (6 + 1));
}
