//! A synthetic infrared sequence for the tests and benchmarks of video NUC: a panning scene
//! under drifting per-column non-uniformity (thesis Part II, I.1), camera flicker and noise.

use crate::error::{NucError, Result};
use photonlab_core::Image;

/// A synthetic infrared sequence for tests and benchmarks: a scene panning slowly, per-column
/// gains and offsets drifting slowly, a global camera gain jittering from frame to frame
/// (the flicker), Gaussian noise; optionally a cut to another scene at frame `cut`.
/// Returns (corrupted frames, clean frames).
///
/// ```
/// use photonlab_core::Image;
/// use photonlab_nuc::video::simulate_sequence;
/// let scene = Image::grey(40, 16, (0..640).map(|i| (i % 40) as f32 * 3.0).collect())?;
/// let (corrupted, clean) = simulate_sequence(&scene, None, 4, 32, 16, None, 7)?;
/// assert_eq!((corrupted.len(), clean.len()), (4, 4));
/// assert_eq!((clean[0].width(), clean[0].height()), (32, 16));
/// assert_ne!(corrupted[0], clean[0]); // per-column gains, offsets and noise
/// // The same seed, the same sequence.
/// assert_eq!(simulate_sequence(&scene, None, 4, 32, 16, None, 7)?.0, corrupted);
/// // A scene too small for the pan is refused.
/// assert!(simulate_sequence(&scene, None, 40, 32, 16, None, 7).is_err());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn simulate_sequence(
    scene: &Image,
    other: Option<&Image>,
    frames: usize,
    width: usize,
    height: usize,
    cut: Option<usize>,
    seed: u64,
) -> Result<(Vec<Image>, Vec<Image>)> {
    use rand::{Rng, SeedableRng};
    use rand_distr::{Distribution, Normal};
    if width + frames / 2 > scene.width() || height > scene.height() {
        return Err(NucError::param(
            "scene",
            "too small for the requested frames and pan",
        ));
    }
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let gain0: Vec<f32> = (0..width).map(|_| rng.random_range(0.85..1.15)).collect();
    let off0: Vec<f32> = (0..width).map(|_| rng.random_range(-15.0..15.0)).collect();
    let drift: Vec<f32> = (0..width).map(|_| rng.random_range(-0.1..0.1)).collect();
    let noise = Normal::new(0.0f32, 1.5).map_err(|e| NucError::param("noise", e.to_string()))?;
    let mut corrupted = Vec::with_capacity(frames);
    let mut clean = Vec::with_capacity(frames);
    for t in 0..frames {
        let src = match (cut, other) {
            (Some(c), Some(o)) if t >= c => o,
            _ => scene,
        };
        let x0 = t / 2; // panning: half a pixel per frame
        let u = src
            .to_grey()
            .crop(x0.min(src.width() - width), 0, width, height)?;
        let jitter: f32 = 1.0 + 0.04 * rng.random_range(-1.0f32..1.0);
        let phase = t as f32 / frames.max(1) as f32;
        let mut o = vec![0.0f32; width * height];
        for y in 0..height {
            for x in 0..width {
                let v = u.plane(0)[y * width + x];
                let g = gain0[x] * (1.0 + drift[x] * phase);
                let b = off0[x] * (1.0 + drift[x] * phase);
                // A mildly nonlinear column response, then the global gain jitter.
                let r = g * 255.0 * (v / 255.0).max(0.0).powf(0.9 + 0.2 * (gain0[x] - 1.0)) + b;
                o[y * width + x] = jitter * r + noise.sample(&mut rng);
            }
        }
        corrupted.push(Image::grey(width, height, o)?);
        clean.push(u);
    }
    Ok((corrupted, clean))
}
