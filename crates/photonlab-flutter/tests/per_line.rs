//! Learning ρ(v): one velocity per band of lines, their histogram, and the
//! round trip through the density-file format read by `VelocityDensity::parse_histogram`
//! (what `design --density file:` reads).
#![allow(clippy::unwrap_used)]

use photonlab_core::Image;
use photonlab_flutter::deconvolve::{Boundary, Filter};
use photonlab_flutter::estimate::{
    density_from_line_estimates, estimate_velocity_per_line, histogram_text, velocity_histogram,
    EstimateOptions, LineVelocity, MIN_CONTRAST,
};
use photonlab_flutter::simulate::{acquire, Direction, SimulationConfig};
use photonlab_flutter::{BuiltinCode, VelocityDensity};
use photonlab_io::read_image;
use std::path::PathBuf;

fn acquired(u: &Image, v: f64, seed: u64) -> Image {
    let cfg = SimulationConfig {
        code: BuiltinCode::Agrawal.code(1.0).unwrap(),
        velocity: v,
        kind: photonlab_flutter::ShutterKind::Numerical,
        snr: 100.0,
        seed,
        direction: Direction::Rows,
        boundary: Boundary::Mirror,
        filter: Filter::Inverse,
        margin: None,
        interior: None,
    };
    acquire(u, &cfg).unwrap().acquired.to_grey()
}

#[test]
fn two_moving_halves_give_two_masses_and_the_file_reads_back_exactly() {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../assets/images/camera.png");
    let u = read_image(&p).unwrap().image;
    // The top half of the scene moves at 0.6 px per unit time, the bottom half at 1.3.
    let (slow, fast) = (acquired(&u, 0.6, 1), acquired(&u, 1.3, 2));
    let w = u.width();
    let mut plane = slow.plane(0)[..256 * w].to_vec();
    plane.extend_from_slice(&fast.plane(0)[256 * w..]);
    let scene = Image::grey(w, 512, plane).unwrap();
    let code = BuiltinCode::Agrawal.code(1.0).unwrap();
    let bands = estimate_velocity_per_line(&scene, &code, EstimateOptions::default(), 16).unwrap();
    // Bands whose lines are all at the noise floor (the flat sky) are left out.
    assert!(bands.len() >= 24 && bands.len() <= 32, "{}", bands.len());
    assert!(bands.windows(2).all(|p| p[0].first_line < p[1].first_line));
    let mut good = 0;
    for b in &bands {
        let truth = if b.first_line < 256 { 0.6 } else { 1.3 };
        assert_eq!(b.lines, 16);
        assert!(b.lines_used >= 1 && b.lines_used <= 16);
        if (b.velocity - truth).abs() < 0.03 * truth {
            good += 1;
        }
    }
    assert!(
        good >= bands.len() - 2,
        "{good} of {} bands within 3%",
        bands.len()
    );
    let rows = velocity_histogram(&bands, 0.05, MIN_CONTRAST).unwrap();
    let rho = density_from_line_estimates(&bands, 0.05, MIN_CONTRAST).unwrap();
    // Two masses of about one half each, at 0.6 and 1.3 (bins of 0.05).
    let near = |v0: f64| -> f64 {
        rho.atoms()
            .iter()
            .filter(|(v, _)| (v - v0).abs() < 0.051)
            .map(|a| a.1)
            .sum()
    };
    assert!((near(0.6) - 0.5).abs() < 0.07, "{:?}", rho.atoms());
    assert!((near(1.3) - 0.5).abs() < 0.07, "{:?}", rho.atoms());
    // The density file: written, read back, the same density to the last bit.
    let text = histogram_text(&rows);
    assert!(text.starts_with("velocity,weight\n"));
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("lines.csv");
    std::fs::write(&path, &text).unwrap();
    let back = VelocityDensity::read_histogram(&path).unwrap();
    assert_eq!(back.atoms(), rho.atoms());
    assert_eq!(back.atoms().len(), rows.len());
}

#[test]
fn per_line_bands_and_histogram_rules() {
    let e = |v: f64, c: f64, lines: usize| LineVelocity {
        first_line: 0,
        lines,
        lines_used: lines,
        velocity: v,
        contrast: c,
    };
    // Bins are round(|v|/width)·width; weights are line counts; low contrasts are left out.
    let rows = velocity_histogram(
        &[
            e(1.02, 0.1, 8),
            e(-0.98, 0.1, 8),
            e(1.5, 0.001, 8),
            e(0.51, 0.1, 4),
        ],
        0.1,
        0.004,
    )
    .unwrap();
    assert_eq!(rows.len(), 2);
    assert!((rows[0].0 - 0.5).abs() < 1e-12 && rows[0].1 == 4.0);
    assert!((rows[1].0 - 1.0).abs() < 1e-12 && rows[1].1 == 16.0);
    assert!(velocity_histogram(&[e(1.0, 0.001, 8)], 0.1, 0.004).is_err());
    assert!(velocity_histogram(&[e(1.0, 0.1, 8)], 0.0, 0.004).is_err());
    assert!(velocity_histogram(&[e(1.0, 0.1, 8)], f64::NAN, 0.004).is_err());
    // Bad band sizes.
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../assets/images/camera.png");
    let u = read_image(&p).unwrap().image.crop(0, 0, 256, 8).unwrap();
    let code = BuiltinCode::Agrawal.code(1.0).unwrap();
    assert!(estimate_velocity_per_line(&u, &code, EstimateOptions::default(), 0).is_err());
}
