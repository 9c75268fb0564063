//! The snapshot blur sweep (thesis Fig. V.A.2): the measured RMSE of simulated
//! snapshots against the blur b = |v|Δt follows √E(b) and is least near b* ≈ 1.09.
#![allow(clippy::unwrap_used)]

use photonlab_flutter::snapshot::{
    best_snapshot, blur_range, snapshot_noise_at_unit_speed, snapshot_noise_curve,
};
use photonlab_flutter::snapshot_sweep::snapshot_blur_sweep;
use photonlab_io::read_image;
use std::path::PathBuf;

#[test]
fn measured_rmse_follows_e_of_b() {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../assets/images/camera.png");
    let u = read_image(&p).unwrap().image;
    let blurs = blur_range(0.3, 1.8, 16).unwrap();
    let sweep = snapshot_blur_sweep(&u, &blurs, 1.0, 100.0, 17).unwrap();
    let curve = snapshot_noise_curve(&blurs).unwrap();
    // E(b) as the theory gives it: the predicted RMSE is √(mean(u)/λ² · |v| E(b) / 2π).
    let k = sweep[0].predicted_rmse / curve[0].1.sqrt();
    for (pt, (b, e)) in sweep.iter().zip(&curve) {
        assert_eq!(pt.blur, *b);
        assert_eq!(pt.noise_at_unit_speed, *e);
        assert!(
            (pt.predicted_rmse / (k * e.sqrt()) - 1.0).abs() < 1e-3,
            "b = {b}"
        );
        // The measured RMSE follows it (the mirror boundary is exact for the even snapshot
        // kernel, so the RMSE is the photon noise).
        let ratio = pt.rmse / pt.predicted_rmse;
        eprintln!(
            "b = {b:.2}: E {e:.4}, theory {:.4}, RMSE {:.4} (noise {:.4}, bias {:.4}), ratio {ratio:.4}",
            pt.predicted_rmse, pt.rmse, pt.noise_rmse, pt.bias_rmse
        );
        assert!((ratio - 1.0).abs() < 0.01, "b = {b}: ratio {ratio}");
    }
    // Shape: the measured minimum lies within one grid step (0.1 px) of b* = 1.0903, and
    // the ends, where E(b) is much larger than E(b*), are clearly worse.
    let b_star = best_snapshot(1.0).unwrap().best_blur;
    let best = sweep
        .iter()
        .min_by(|a, b| a.rmse.total_cmp(&b.rmse))
        .unwrap();
    assert!((best.blur - b_star).abs() <= 0.1 + 1e-9, "{}", best.blur);
    let e_star = snapshot_noise_at_unit_speed(b_star).unwrap();
    let first = &sweep[0];
    let last = &sweep[sweep.len() - 1];
    assert!(first.rmse > 1.3 * best.rmse && last.rmse > 1.3 * best.rmse);
    assert!((first.noise_at_unit_speed / e_star - 2.49).abs() < 0.01);
    assert!((last.noise_at_unit_speed / e_star - 3.00).abs() < 0.01);
    assert!(blur_range(0.3, 2.0, 4).is_err());
    assert!(blur_range(0.3, 1.8, 1).is_err());
}
