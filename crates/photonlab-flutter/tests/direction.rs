//! Velocity estimation without a given direction: the blur axis, the sign and
//! a confidence, and a typed refusal when the score curve has no clear minimum.
#![allow(clippy::unwrap_used)]

use photonlab_core::Image;
use photonlab_flutter::deconvolve::{Boundary, Filter};
use photonlab_flutter::estimate::{
    estimate_motion, estimate_velocity, estimate_velocity_checked, score_contrast, EstimateOptions,
    MIN_CONTRAST, MIN_SIGN_CONTRAST,
};
use photonlab_flutter::simulate::{acquire as acquire_only, Direction, SimulationConfig};
use photonlab_flutter::{BuiltinCode, Code, FlutterError, ShutterKind};
use photonlab_io::read_image;
use std::path::PathBuf;

fn asset(name: &str) -> Image {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets/images")
        .join(name);
    read_image(&p).unwrap().image
}

fn acquire(u: &Image, code: &Code, v: f64, direction: Direction, seed: u64) -> Image {
    let cfg = SimulationConfig {
        code: code.clone(),
        velocity: v,
        kind: ShutterKind::Numerical,
        snr: 100.0,
        seed,
        direction,
        boundary: Boundary::Mirror,
        filter: Filter::Inverse,
        margin: None,
        interior: None,
    };
    acquire_only(u, &cfg).unwrap().acquired
}

fn builtin(name: &str) -> Code {
    BuiltinCode::from_name(name).unwrap().code(1.0).unwrap()
}

#[test]
fn axis_sign_and_speed_without_a_direction() {
    // Column- and row-blurred images, both signs, two codes, two images.
    let cases = [
        ("camera.png", "agrawal", 1.0, Direction::Columns),
        ("camera.png", "agrawal", -1.3, Direction::Columns),
        ("camera.png", "random", 0.7, Direction::Rows),
        ("camera.png", "random", -1.0, Direction::Rows),
        ("brick.png", "agrawal", -0.8, Direction::Rows),
        ("brick.png", "random", 1.2, Direction::Columns),
        ("brick.png", "agrawal", 1.5, Direction::Rows),
        ("brick.png", "random", -0.6, Direction::Columns),
    ];
    for (i, (img, code, v, dir)) in cases.into_iter().enumerate() {
        let c = builtin(code);
        let acq = acquire(&asset(img), &c, v, dir, 30 + i as u64);
        let m = estimate_motion(&acq, &c, EstimateOptions::default(), None).unwrap();
        eprintln!(
            "{img} {code} v={v} {dir:?}: {:?} v={:.4} contrast {:.4} other {:?} sign contrast {:.4}",
            m.direction, m.velocity, m.contrast, m.other_contrast, m.sign_contrast
        );
        assert_eq!(m.direction, dir, "{img} {code} v={v}");
        assert!(m.sign_determined, "{img} {code} v={v}: {}", m.sign_contrast);
        assert!(
            (m.velocity - v).abs() < 0.02 * v.abs(),
            "{img} {code} v={v}: estimated {}",
            m.velocity
        );
        // The chosen axis has a clear minimum, the other one does not.
        assert!(m.contrast >= MIN_CONTRAST);
        assert!(m.other_contrast.unwrap() < MIN_CONTRAST);
        // Given the right axis, the same answer.
        let given = estimate_motion(&acq, &c, EstimateOptions::default(), Some(dir)).unwrap();
        assert_eq!(given.velocity, m.velocity);
        assert_eq!(given.other_contrast, None);
    }
}

#[test]
fn the_wrong_axis_is_an_error_not_the_bottom_of_the_range() {
    // Before: estimate_velocity on the rows of a column-blurred brick image returned the
    // bottom of the range, 0.1000, as if it were an estimate.
    let c = builtin("agrawal");
    let acq = acquire(&asset("brick.png"), &c, 1.3, Direction::Rows, 4).transpose();
    let silent = estimate_velocity(&acq, &c, EstimateOptions::default()).unwrap();
    assert!((silent.velocity - 0.1).abs() < 1e-3, "{}", silent.velocity);
    assert_eq!(score_contrast(&silent.curve).0, 0);
    let e = estimate_velocity_checked(&acq, &c, EstimateOptions::default());
    assert!(
        matches!(e, Err(FlutterError::NoClearMinimum { axis: "rows", .. })),
        "{e:?}"
    );
    let e = estimate_motion(&acq, &c, EstimateOptions::default(), Some(Direction::Rows));
    assert!(
        matches!(e, Err(FlutterError::NoClearMinimum { .. })),
        "{e:?}"
    );
    // The camera image's wrong axis has an interior minimum, but a flat one.
    let acq = acquire(&asset("camera.png"), &c, 1.3, Direction::Rows, 4).transpose();
    let curve = estimate_velocity(&acq, &c, EstimateOptions::default())
        .unwrap()
        .curve;
    let (best, contrast) = score_contrast(&curve);
    assert!(best > 0 && best + 1 < curve.len(), "{best}");
    assert!(contrast < MIN_CONTRAST, "{contrast}");
    match estimate_velocity_checked(&acq, &c, EstimateOptions::default()) {
        Err(FlutterError::NoClearMinimum {
            contrast: got,
            threshold,
            ..
        }) => {
            assert_eq!(got, contrast);
            assert_eq!(threshold, MIN_CONTRAST);
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn an_unblurred_image_is_refused() {
    // The landscape itself, never blurred by any code: no axis has a clear minimum.
    let c = builtin("random");
    let e = estimate_motion(&asset("brick.png"), &c, EstimateOptions::default(), None);
    assert!(
        matches!(
            e,
            Err(FlutterError::NoClearMinimum {
                axis: "rows or columns",
                ..
            })
        ),
        "{e:?}"
    );
}

#[test]
fn a_palindromic_code_has_no_sign() {
    // The kernel of a palindromic code is even once centred: ±v blur alike, so the sign is
    // undetermined (and does not matter for deblurring), while the axis and speed are read.
    let bits = "1101000110010111";
    let mut coeffs: Vec<f64> = bits.bytes().map(|b| f64::from(b - b'0')).collect();
    let mirror: Vec<f64> = coeffs.iter().rev().copied().collect();
    coeffs.extend(mirror);
    let c = Code::new(coeffs, 1.0).unwrap();
    let acq = acquire(&asset("camera.png"), &c, -1.0, Direction::Columns, 8);
    let m = estimate_motion(&acq, &c, EstimateOptions::default(), None).unwrap();
    assert_eq!(m.direction, Direction::Columns);
    assert!((m.velocity.abs() - 1.0).abs() < 0.02, "{}", m.velocity);
    assert!(!m.sign_determined, "sign contrast {}", m.sign_contrast);
    assert!(
        m.sign_contrast < 0.1 * MIN_SIGN_CONTRAST,
        "{}",
        m.sign_contrast
    );
    assert!(m.velocity > 0.0);
}
