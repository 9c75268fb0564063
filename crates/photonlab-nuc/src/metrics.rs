//! No-reference measures of stripes, for real frames that have no ground truth.
//!
//! - [`stripe_index`]: the *spectral stripe ratio*. Line non-uniformity along
//!   [`Axis::Columns`] adds a pattern constant down the columns, whose 2-D spectrum lies on the
//!   zero-vertical-frequency line `f_y = 0`. A natural scene's spectrum is smooth and close to
//!   isotropic at high frequency (≈ `1/|f|²`), so on the high horizontal frequencies
//!   `|f_x| ≥ width/8` the line `f_y = 0` carries about as much power as the lines
//!   `f_y = ±4, ±5` next to it (where `|f|` differs by under 1%). The index is the ratio of the
//!   two powers, in decibels: about 0 dB for a frame without stripes, +10 to +20 dB for
//!   visible stripes; a correction that over-flattens the columns drives it below 0.
//!   The frame is Hann-windowed along the lines (so its ends do not leak power onto
//!   `f_y = 0`) and its line means are not removed (they are what stripes are). It is
//!   contrast-invariant (a gain cancels) and does not favour one correction: MIRE, TV-line
//!   and column statistics each zero a different statistic (TV-line, median steps, column
//!   moments), none of them this one.
//! - TV-line ([`crate::tv_line`]) is the other score, the criterion MIRE minimises.

use crate::{check_input, Axis, Result};
use photonlab_core::Image;

/// The lines `f_y` (frequency along the lines) used as the reference of [`stripe_index`].
const REFERENCE_LINES: [usize; 2] = [4, 5];

/// The spectral stripe ratio of `image` for non-uniformity along `axis`, in dB (see the
/// module documentation). Planes are averaged in power. Needs at least 16 pixels along and
/// 16 across the lines; smaller frames give 0.
///
/// ```
/// use photonlab_core::Image;
/// use photonlab_nuc::{stripe_index, Axis};
/// // A textured frame, then the same frame with alternating column offsets of ±8.
/// let (w, h) = (64, 64);
/// let scene = |stripes: f32| {
///     let data = (0..w * h)
///         .map(|i| {
///             let (x, y) = ((i % w) as f32, (i / w) as f32);
///             let texture = 30.0 * (x * 0.3).sin() * (y * 0.2).cos() + 5.0 * ((x * 7.1 + y * 3.3).sin());
///             let offset = if i % w % 2 == 0 { stripes } else { -stripes };
///             100.0 + texture + offset
///         })
///         .collect();
///     Image::grey(w, h, data).unwrap()
/// };
/// let clean = stripe_index(&scene(0.0), Axis::Columns)?;
/// let striped = stripe_index(&scene(8.0), Axis::Columns)?;
/// assert!(striped > clean + 6.0, "{clean} dB -> {striped} dB");
/// # Ok::<(), photonlab_nuc::NucError>(())
/// ```
pub fn stripe_index(image: &Image, axis: Axis) -> Result<f64> {
    check_input(image, axis)?;
    let (w, h) = (image.width(), image.height());
    let lines = axis.lines(w, h);
    // n across the lines (the horizontal frequencies of column stripes), m along them.
    let (n, m) = (lines.count, lines.len);
    if n < 16 || m < 16 {
        return Ok(0.0);
    }
    let hann: Vec<f64> = (0..m)
        .map(|i| {
            let t = std::f64::consts::PI * (i as f64 + 0.5) / m as f64;
            t.sin().powi(2)
        })
        .collect();
    let ks: Vec<usize> = std::iter::once(0).chain(REFERENCE_LINES).collect();
    let mut power = vec![0.0f64; ks.len()];
    for p in image.planes() {
        // Projections of every line on e^{−2πi k q / m} (windowed), for the frequencies k.
        let proj: Vec<Vec<(f64, f64)>> = ks
            .iter()
            .map(|&k| {
                (0..n)
                    .map(|l| {
                        let (mut re, mut im) = (0.0, 0.0);
                        for q in 0..m {
                            let v = f64::from(p[l * lines.line_stride + q * lines.pos_stride])
                                * hann[q];
                            let a = std::f64::consts::TAU * (k * q % m) as f64 / m as f64;
                            re += v * a.cos();
                            im -= v * a.sin();
                        }
                        (re, im)
                    })
                    .collect()
            })
            .collect();
        // DFT across the lines, summed over the high band |f_x| ≥ n/8 (both signs).
        for (kk, pr) in proj.iter().enumerate() {
            let mut e = 0.0;
            for f in 0..n {
                let fx = f.min(n - f);
                if fx * 8 < n {
                    continue;
                }
                let (mut re, mut im) = (0.0, 0.0);
                for (l, &(a, b)) in pr.iter().enumerate() {
                    let t = std::f64::consts::TAU * ((f * l) % n) as f64 / n as f64;
                    let (c, s) = (t.cos(), t.sin());
                    re += a * c + b * s;
                    im += b * c - a * s;
                }
                e += re * re + im * im;
            }
            // Frequencies ±k carry the same total power for a real plane: one side suffices.
            power[kk] += e;
        }
    }
    let stripes = power[0];
    let reference = power[1..].iter().sum::<f64>() / REFERENCE_LINES.len() as f64;
    if reference <= 0.0 || stripes <= 0.0 {
        return Ok(0.0);
    }
    Ok(10.0 * (stripes / reference).log10())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A smooth isotropic-ish texture plus optional column offsets.
    fn scene(w: usize, h: usize, stripes: f32) -> Image {
        let mut s = 12345u64;
        let mut rnd = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s % 1000) as f32 / 1000.0 - 0.5
        };
        let offsets: Vec<f32> = (0..w).map(|_| stripes * rnd()).collect();
        let noise: Vec<f32> = (0..w * h).map(|_| 10.0 * rnd()).collect();
        let data = (0..w * h)
            .map(|i| {
                let (x, y) = ((i % w) as f32, (i / w) as f32);
                100.0 + 30.0 * (x * 0.05).sin() * (y * 0.04).cos() + noise[i] + offsets[i % w]
            })
            .collect();
        Image::grey(w, h, data).unwrap_or_else(|e| panic!("{e}"))
    }

    #[test]
    fn white_noise_reads_zero_db_and_stripes_raise_it() {
        let clean = stripe_index(&scene(96, 80, 0.0), Axis::Columns).unwrap();
        assert!(clean.abs() < 1.5, "{clean}");
        let striped = stripe_index(&scene(96, 80, 20.0), Axis::Columns).unwrap();
        assert!(striped > 10.0, "{striped}");
        // The row axis sees the transposed frame.
        let t = stripe_index(&scene(96, 80, 20.0).transpose(), Axis::Rows).unwrap();
        assert!((t - striped).abs() < 1e-9, "{t} vs {striped}");
        // Contrast-invariant.
        let g = scene(96, 80, 20.0)
            .map_planes(|p| p.iter().map(|v| 3.0 * v + 7.0).collect())
            .unwrap();
        assert!((stripe_index(&g, Axis::Columns).unwrap() - striped).abs() < 1e-6);
    }
}
