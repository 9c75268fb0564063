//! The orthonormal colour transform shared by the DCT denoiser (`dct`) and the noise
//! estimator (`noise`): white noise of σ on each of R, G, B stays white noise of σ on
//! each transformed plane, so a grey-image estimator or denoiser applies plane by plane (the transform the
//! colour DCT denoiser applies first, as OpenCV's `xphoto::dctDenoising` does). A bottom module: it uses
//! neither of them.

use photonlab_core::Image;

/// The orthonormal 3-point colour transform (rows: mean, R − B, R − 2G + B).
pub(crate) const COLOUR: [[f32; 3]; 3] = [
    [0.577_350_26, 0.577_350_26, 0.577_350_26],
    [
        std::f32::consts::FRAC_1_SQRT_2,
        0.0,
        -std::f32::consts::FRAC_1_SQRT_2,
    ],
    [0.408_248_3, -0.816_496_6, 0.408_248_3],
];

/// The planes the denoiser and the noise estimators work on: grey planes as they are, RGB
/// through the orthonormal colour transform (which keeps white noise's σ).
pub(crate) fn decorrelated_planes(image: &Image) -> Vec<Vec<f32>> {
    let (w, h) = (image.width(), image.height());
    if image.channels() == 3 {
        let p = image.planes();
        COLOUR
            .iter()
            .map(|m| {
                (0..w * h)
                    .map(|i| m[0] * p[0][i] + m[1] * p[1][i] + m[2] * p[2][i])
                    .collect()
            })
            .collect()
    } else {
        image.planes().to_vec()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_colour_transform_is_orthonormal() {
        for i in 0..3 {
            for j in 0..3 {
                let d: f32 = (0..3).map(|k| COLOUR[i][k] * COLOUR[j][k]).sum();
                let want = if i == j { 1.0 } else { 0.0 };
                assert!((d - want).abs() < 1e-6, "row {i} . row {j} = {d}");
            }
        }
    }

    #[test]
    fn grey_planes_pass_through_and_rgb_is_transformed() {
        let g = Image::grey(2, 1, vec![1.0, 2.0]).unwrap();
        assert_eq!(decorrelated_planes(&g), vec![vec![1.0, 2.0]]);
        // A grey RGB pixel (r = g = b) has only a mean component: sqrt(3) * value.
        let rgb = Image::new(1, 1, vec![vec![2.0], vec![2.0], vec![2.0]]).unwrap();
        let q = decorrelated_planes(&rgb);
        assert!((q[0][0] - 2.0 * 3f32.sqrt()).abs() < 1e-5);
        assert!(q[1][0].abs() < 1e-6 && q[2][0].abs() < 1e-6);
    }
}
