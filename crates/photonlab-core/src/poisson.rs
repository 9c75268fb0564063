//! Exact Poisson photon counts, reproducible bit for bit whatever the number of threads.
//!
//! Every row (or any caller-chosen chunk) draws from its own ChaCha8 stream, keyed by the
//! user's seed and the chunk's index — never by a thread — so the output depends only on the
//! seed. Sampling is exact at every intensity (rand_distr: Knuth's product method below 12,
//! Ahrens–Dieter's PD algorithm above); there is no Gaussian approximation.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Poisson};
use rayon::prelude::*;

/// The random stream of chunk `chunk` for the user's `seed`.
///
/// ```
/// use photonlab_core::poisson::chunk_rng;
/// use rand::RngCore;
/// // One independent, reproducible stream per chunk: the same whatever thread draws it.
/// assert_eq!(chunk_rng(7, 3).next_u64(), chunk_rng(7, 3).next_u64());
/// assert_ne!(chunk_rng(7, 3).next_u64(), chunk_rng(7, 4).next_u64());
/// ```
pub fn chunk_rng(seed: u64, chunk: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(chunk);
    rng
}

/// One Poisson(λ) count. λ ≤ 0 (including the small negative expectations that band-limited
/// interpolation can produce next to sharp edges) and NaN give 0 photons.
///
/// ```
/// use photonlab_core::poisson::{chunk_rng, poisson};
/// let mut rng = chunk_rng(1, 0);
/// assert_eq!(poisson(0.0, &mut rng), 0.0);
/// assert_eq!(poisson(-0.3, &mut rng), 0.0); // a slightly negative expectation: no photon
/// // The sample mean of Poisson(4) draws is close to 4 (standard error 0.02 over 10^4).
/// let mean = (0..10_000).map(|_| poisson(4.0, &mut rng)).sum::<f64>() / 1e4;
/// assert!((mean - 4.0).abs() < 0.1, "{mean}");
/// ```
pub fn poisson<R: rand::Rng + ?Sized>(lambda: f64, rng: &mut R) -> f64 {
    match Poisson::new(lambda) {
        Ok(d) => d.sample(rng),
        // Not positive or not finite: no photon. (Above Poisson::MAX_LAMBDA ≈ 1.8e19, far beyond
        // any sensor, rand_distr refuses; the mean is then returned, exact to 1e-9 relative.)
        Err(_) if lambda.is_finite() && lambda > 0.0 => lambda.round(),
        Err(_) => 0.0,
    }
}

/// Replaces every expected count `e` of a row-major plane by a Poisson(`scale`·e) draw,
/// row `y` using stream `stream_base + y`.
///
/// ```
/// use photonlab_core::poisson::sample_plane;
/// let mut a = vec![50.0f32; 64];
/// let mut b = a.clone();
/// sample_plane(&mut a, 8, 1.0, 42, 0);
/// sample_plane(&mut b, 8, 1.0, 42, 0);
/// assert_eq!(a, b); // reproducible from (seed, stream), whatever the thread count
/// assert!(a.iter().all(|&v| v >= 0.0 && v == v.round())); // photon counts
/// ```
pub fn sample_plane(expected: &mut [f32], width: usize, scale: f64, seed: u64, stream_base: u64) {
    expected
        .par_chunks_mut(width.max(1))
        .enumerate()
        .for_each(|(y, row)| {
            let mut rng = chunk_rng(seed, stream_base + y as u64);
            for v in row.iter_mut() {
                *v = poisson(scale * f64::from(*v), &mut rng) as f32;
            }
        });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moments_match_at_small_and_large_intensities() {
        for lambda in [0.3, 5.0, 11.9, 12.0, 40.0, 2500.0] {
            let mut rng = chunk_rng(7, 0);
            let n = 200_000;
            let xs: Vec<f64> = (0..n).map(|_| poisson(lambda, &mut rng)).collect();
            let mean = xs.iter().sum::<f64>() / n as f64;
            let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
            // Standard errors: mean √(λ/n), variance ≈ λ√(2/n).
            assert!(
                (mean - lambda).abs() < 5.0 * (lambda / n as f64).sqrt(),
                "λ={lambda} mean={mean}"
            );
            assert!(
                (var - lambda).abs() < 6.0 * lambda * (2.0 / n as f64).sqrt() + 0.01,
                "λ={lambda} var={var}"
            );
            assert!(xs.iter().all(|x| x.fract() == 0.0 && *x >= 0.0));
        }
        let mut rng = chunk_rng(1, 0);
        assert_eq!(poisson(0.0, &mut rng), 0.0);
        assert_eq!(poisson(-1.0, &mut rng), 0.0);
        assert_eq!(poisson(f64::NAN, &mut rng), 0.0);
    }

    #[test]
    fn identical_at_any_thread_count() {
        let base: Vec<f32> = (0..64 * 64).map(|i| (i % 97) as f32).collect();
        let run = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let mut v = base.clone();
            pool.install(|| sample_plane(&mut v, 64, 3.0, 42, 0));
            v
        };
        let one = run(1);
        assert_eq!(one, run(2));
        assert_eq!(one, run(3));
        let mut other = base.clone();
        sample_plane(&mut other, 64, 3.0, 43, 0);
        assert_ne!(one, other);
    }
}
