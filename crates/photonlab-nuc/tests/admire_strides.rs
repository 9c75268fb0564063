//! ADMIRE's patch stride: every accepted stride covers every pixel (strides that do not
//! divide the side once left NaN pixels at the end), and a stride beyond the patch side is
//! refused.
#![allow(clippy::unwrap_used)]

use photonlab_core::Image;
use photonlab_nuc::{admire, AdmireConfig};

fn striped(w: usize, h: usize) -> Image {
    let data = (0..w * h)
        .map(|i| {
            let (x, y) = (i % w, i / w);
            ((x * 7 + y * 3) % 23) as f32 * 4.0 + if x % 3 == 0 { 9.0 } else { 0.0 }
        })
        .collect();
    Image::grey(w, h, data).unwrap()
}

#[test]
fn every_accepted_stride_covers_every_pixel() {
    let img = striped(45, 31);
    for patch in [4usize, 8] {
        for stride in 1..=patch {
            let cfg = AdmireConfig {
                patch,
                stride,
                denoise: false,
                ..AdmireConfig::default()
            };
            let r = admire(&img, &cfg).unwrap();
            assert!(
                r.image.plane(0).iter().all(|v| v.is_finite()),
                "patch {patch}, stride {stride}: a pixel is not covered"
            );
        }
        let cfg = AdmireConfig {
            patch,
            stride: patch + 1,
            denoise: false,
            ..AdmireConfig::default()
        };
        let e = admire(&img, &cfg).unwrap_err();
        assert!(e.to_string().contains("stride"), "{e}");
    }
}
