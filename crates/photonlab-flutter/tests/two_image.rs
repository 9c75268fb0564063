//! Acquisition-only simulation and the two-image scheme of thesis ch. VIII §4:
//! a smooth, SNR-efficient code cannot be read for its velocity, so a companion image is
//! acquired with the accumulation code (a long exposure, not invertible), the velocity is
//! estimated from it, and the smooth-code image is deblurred with that estimate.
#![allow(clippy::unwrap_used)]

use photonlab_core::Image;
use photonlab_flutter::deconvolve::{deconvolve_rows, Boundary, Filter};
use photonlab_flutter::estimate::{estimate_velocity, EstimateOptions};
use photonlab_flutter::simulate::{acquire, simulate, Direction, SimulationConfig};
use photonlab_flutter::{BuiltinCode, FlutterError, ShutterKind};
use photonlab_io::read_image;
use std::path::PathBuf;

fn asset(name: &str) -> Image {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets/images")
        .join(name);
    read_image(&p).unwrap().image
}

fn config(code: BuiltinCode, v: f64, seed: u64) -> SimulationConfig {
    SimulationConfig {
        code: code.code(1.0).unwrap(),
        velocity: v,
        kind: ShutterKind::Numerical,
        snr: 100.0,
        seed,
        direction: Direction::Rows,
        boundary: Boundary::Mirror,
        filter: Filter::Inverse,
        margin: None,
        interior: None,
    }
}

#[test]
fn acquisition_alone_is_the_simulators_acquisition() {
    let u = asset("camera.png").crop(0, 0, 300, 40).unwrap();
    for (code, dir) in [
        (BuiltinCode::Agrawal, Direction::Rows),
        (BuiltinCode::Random, Direction::Columns),
    ] {
        let mut cfg = config(code, 0.9, 4);
        cfg.direction = dir;
        let u = match dir {
            Direction::Rows => u.clone(),
            Direction::Columns => u.transpose(),
        };
        let a = acquire(&u, &cfg).unwrap();
        let s = simulate(&u, &cfg).unwrap();
        assert_eq!(a.acquired, s.acquired);
        assert_eq!(a.expected, s.expected);
    }
}

#[test]
fn the_accumulation_code_is_acquired_but_not_restored() {
    let u = asset("camera.png");
    let cfg = config(BuiltinCode::Accumulation, 1.0, 2);
    assert!(matches!(
        simulate(&u, &cfg),
        Err(FlutterError::NotInvertible { .. })
    ));
    let a = acquire(&u, &cfg).unwrap();
    assert_eq!((a.acquired.width(), a.acquired.height()), (512, 512));
    // A long exposure of 52 time units: the expected image integrates the landscape over 52
    // pixels, so its mean is 52 × mean(u) up to the mirrored scene at the edges; the photon
    // counts scatter around it with variance mean/λ² (λ² = 100 at SNR 100).
    let ratio = a.expected.mean(0) / (52.0 * u.mean(0));
    assert!((ratio - 1.0).abs() < 0.02, "{ratio}");
    let n = a.acquired.plane(0).len() as f64;
    let var = a
        .acquired
        .plane(0)
        .iter()
        .zip(a.expected.plane(0))
        .map(|(&x, &e)| (f64::from(x) - f64::from(e)).powi(2))
        .sum::<f64>()
        / n;
    let want = a.expected.mean(0) / 100.0;
    assert!((var / want - 1.0).abs() < 0.02, "{var} vs {want}");
    // Refusals that remain: an analog shutter with negative gains, a slot blur of 2 pixels.
    assert!(acquire(&u, &config(BuiltinCode::Random, 1.0, 2)).is_ok());
    let mut bad = config(BuiltinCode::Random, 1.0, 2);
    bad.kind = ShutterKind::Analog;
    assert!(acquire(&u, &bad).is_err());
    assert!(acquire(&u, &config(BuiltinCode::Agrawal, 2.0, 2)).is_err());
    assert!(acquire(&u, &config(BuiltinCode::Agrawal, 0.0, 2)).is_err());
}

#[test]
fn two_image_scheme_end_to_end() {
    let u = asset("camera.png");
    let v = 1.0;
    // Image 1: the sinc code, near-optimal SNR, but its smooth spectrum cannot be read.
    let smooth = config(BuiltinCode::Sinc, v, 21);
    let sim = simulate(&u, &smooth).unwrap();
    assert!(estimate_velocity(&sim.acquired, &smooth.code, EstimateOptions::default()).is_err());
    // Image 2: the accumulation companion, acquired only.
    let companion = config(BuiltinCode::Accumulation, v, 22);
    let acc = acquire(&u, &companion).unwrap();
    let e = estimate_velocity(&acc.acquired, &companion.code, EstimateOptions::default()).unwrap();
    assert!(
        (e.velocity - v).abs() < 0.005 * v,
        "estimated {}",
        e.velocity
    );
    // Deblur image 1 with the estimate: within 10% of the RMSE with the true velocity.
    let (w, m) = (u.width(), sim.margin);
    let window = sim.acquired.crop(m, 0, w - 2 * m, u.height()).unwrap();
    let restore = |vel: f64| {
        let r = deconvolve_rows(
            window.plane(0),
            w - 2 * m,
            &smooth.code,
            vel,
            Filter::Inverse,
            Boundary::Mirror,
        )
        .unwrap();
        // The observation is registered at the middle of the exposure, `v t_c` rounded to the
        // pixel grid (deconvolve::centring): a velocity off by 1% may move that pixel, so the
        // restoration is compared with the truth at the best integer shift.
        let iw = w - 2 * m;
        let b = sim.interior;
        (-3isize..=3)
            .map(|d| {
                let mut s2 = 0.0;
                let mut n = 0usize;
                for (rr, tt) in r.chunks(iw).zip(sim.truth.plane(0).chunks(iw)) {
                    for x in b..iw - b {
                        let e = f64::from(rr[x]) - f64::from(tt[(x as isize + d) as usize]);
                        s2 += e * e;
                        n += 1;
                    }
                }
                (s2 / n as f64).sqrt()
            })
            .fold(f64::INFINITY, f64::min)
    };
    let (with_truth, with_estimate) = (restore(v), restore(e.velocity));
    eprintln!(
        "v̂ = {:.4}: RMSE {with_estimate:.4} vs {with_truth:.4}",
        e.velocity
    );
    assert!(
        with_estimate < 1.1 * with_truth,
        "{with_estimate} vs {with_truth}"
    );
}
