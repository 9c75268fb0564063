//! A frame's global histogram as quantile knots, and the scene-cut test on them: what the
//! temporal midway averages and what tells a new scene from camera jitter.

use photonlab_core::Image;

/// Number of quantile knots of a frame's global histogram.
pub const KNOTS: usize = 1025;
/// Samples of a frame used for its quantile knots (a regular subsample of larger frames).
pub const QUANTILE_SAMPLES: usize = 1 << 14;

/// The quantile knots of `plane` at levels i/(KNOTS−1), from a regular subsample.
///
/// ```
/// use photonlab_nuc::video::{quantile_knots, KNOTS};
/// let plane: Vec<f32> = (0..=1024).map(|i| i as f32).collect(); // 0, 1, ..., 1024
/// let q = quantile_knots(&plane);
/// assert_eq!(q.len(), KNOTS);
/// assert_eq!((q[0], q[512], q[KNOTS - 1]), (0.0, 512.0, 1024.0));
/// assert!(q.windows(2).all(|w| w[0] <= w[1])); // a quantile function
/// ```
pub fn quantile_knots(plane: &[f32]) -> Vec<f32> {
    let step = sample_step(plane.len());
    knots_of_sample(plane.iter().step_by(step).copied().collect())
}

/// The step of the regular subsample of [`quantile_knots`] (at most [`QUANTILE_SAMPLES`]).
pub(super) fn sample_step(len: usize) -> usize {
    len.div_ceil(QUANTILE_SAMPLES).max(1)
}

/// The [`KNOTS`] quantile knots of a subsample.
pub(super) fn knots_of_sample(mut sample: Vec<f32>) -> Vec<f32> {
    sample.sort_unstable_by(f32::total_cmp);
    let n = sample.len();
    (0..KNOTS)
        .map(|i| {
            let t = i as f64 / (KNOTS - 1) as f64 * (n - 1) as f64;
            let k = t.floor() as usize;
            let f = (t - k as f64) as f32;
            if k + 1 < n {
                sample[k] * (1.0 - f) + sample[k + 1] * f
            } else {
                sample[n - 1]
            }
        })
        .collect()
}

/// The quantile knots of each plane of `image`.
pub(super) fn image_knots(image: &Image) -> Vec<Vec<f32>> {
    (0..image.channels())
        .map(|c| quantile_knots(image.plane(c)))
        .collect()
}

/// Whether `frame` starts another scene than the input frame whose knots `prev` holds;
/// `prev` then holds `frame`'s (the input cut test of the tracked scan and of key frames).
pub(super) fn input_cut(prev: &mut Option<Vec<f32>>, frame: &Image) -> bool {
    let knots = quantile_knots(frame.plane(0));
    let cut = prev.as_ref().is_some_and(|p| is_scene_cut(p, &knots));
    *prev = Some(knots);
    cut
}

/// The shape distance above which two consecutive frames are different scenes.
pub const CUT_THRESHOLD: f32 = 0.15;

/// Whether two consecutive frames (quantile knots) belong to different scenes.
///
/// Camera gain and offset jitter change a histogram affinely; a scene change changes its
/// shape. Both quantile functions are standardised (median removed, divided by the 10–90%
/// spread) and compared in L¹ (the Wasserstein-1 distance of the standardised histograms);
/// a spread that changes by more than 1.5x also counts as a cut.
///
/// ```
/// use photonlab_nuc::video::{is_scene_cut, quantile_knots};
/// let frame: Vec<f32> = (0..4096).map(|i| ((i * 37) % 1000) as f32).collect();
/// // The same scene through another camera gain and offset: not a cut.
/// let brighter: Vec<f32> = frame.iter().map(|v| 1.2 * v + 40.0).collect();
/// assert!(!is_scene_cut(&quantile_knots(&frame), &quantile_knots(&brighter)));
/// // A histogram of another shape (two objects, one cold, one hot): a cut.
/// let other: Vec<f32> = frame.iter().map(|&v| if v >= 600.0 { 999.0 } else { 0.0 }).collect();
/// assert!(is_scene_cut(&quantile_knots(&frame), &quantile_knots(&other)));
/// ```
pub fn is_scene_cut(prev: &[f32], next: &[f32]) -> bool {
    let n = prev.len();
    let stats = |q: &[f32]| (q[n / 2], q[n * 9 / 10] - q[n / 10]);
    let ((m0, s0), (m1, s1)) = (stats(prev), stats(next));
    if s0 <= 0.0 || s1 <= 0.0 {
        return (s0 <= 0.0) != (s1 <= 0.0);
    }
    if s0.max(s1) > 1.5 * s0.min(s1) {
        return true;
    }
    let w1 = prev
        .iter()
        .zip(next)
        .map(|(a, b)| ((a - m0) / s0 - (b - m1) / s1).abs())
        .sum::<f32>()
        / n as f32;
    w1 > CUT_THRESHOLD
}
