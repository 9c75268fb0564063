//! Golden test: automatic MIRE on the bundled FLIR T420 raw frame (real column stripes).
//! `REGENERATE_NUC_GOLDEN=1 cargo test -p photonlab-nuc --release --test golden` rewrites the
//! golden files after an intended change and then fails ("regenerated, rerun without the
//! variable"), so a regenerating run can never pass; review the new
//! `tests/golden/flir_t420_mire.png` before committing it.
#![allow(clippy::unwrap_used)] // test helpers outside #[test] functions

use photonlab_core::SampleFormat;
use photonlab_io::{read_image, write_image};
use photonlab_nuc::{mire, tv_line, Axis, MireConfig};
use std::path::Path;

#[test]
fn mire_on_the_flir_t420_frame() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let input = read_image(&root.join("../../assets/infrared/flir_t420.fff")).unwrap();
    assert_eq!(input.format, SampleFormat::U16);
    let r = mire(&input.image, &MireConfig::default()).unwrap();
    let golden_png = root.join("tests/golden/flir_t420_mire.png");
    let golden_json = root.join("tests/golden/flir_t420_mire.json");
    let summary = format!(
        "{{\"s_star\": {}, \"tv_before\": {:.1}, \"tv_after\": {:.1}}}\n",
        r.s_star, r.tv_before, r.tv_after
    );
    if std::env::var_os("REGENERATE_NUC_GOLDEN").is_some() {
        std::fs::create_dir_all(golden_png.parent().unwrap()).unwrap();
        write_image(&golden_png, &r.image, SampleFormat::U16).unwrap();
        std::fs::write(&golden_json, &summary).unwrap();
        panic!(
            "regenerated {} and {}; rerun without REGENERATE_NUC_GOLDEN",
            golden_png.display(),
            golden_json.display()
        );
    }
    assert_eq!(std::fs::read_to_string(&golden_json).unwrap(), summary);
    let loaded = read_image(&golden_png).unwrap();
    let golden = loaded.image;
    // The sizes and the format first: zipping the pixels of images of different sizes would
    // compare a prefix only.
    assert_eq!(loaded.format, SampleFormat::U16, "golden format");
    assert_eq!(
        (golden.width(), golden.height(), golden.channels()),
        (r.image.width(), r.image.height(), r.image.channels()),
        "golden size"
    );
    assert_eq!(
        (golden.width(), golden.height(), golden.channels()),
        (320, 240, 1)
    );
    for (i, (&a, &b)) in r.image.plane(0).iter().zip(golden.plane(0)).enumerate() {
        assert!((a - b).abs() <= 0.5 + 1e-3, "pixel {i}: {a} vs golden {b}");
    }
    // The frame has visible column stripes: MIRE must pick a positive scale and stay in range.
    assert!(r.s_star > 0.0);
    assert!(r.tv_after < 0.97 * r.tv_before);
    let (lo, hi) = r.image.min_max();
    assert!(lo >= 17899.0 && hi <= 19192.0, "{lo}..{hi}");
    assert_eq!(tv_line(&r.image, Axis::Columns), r.tv_after);
}
