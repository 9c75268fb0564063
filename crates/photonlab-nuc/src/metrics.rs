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
//! - [`line_coherence`]: whether the line-to-line pattern repeats along the lines, as line
//!   non-uniformity does and scene content mostly does not; MIRE's automatic scan uses it to
//!   tell stripes from vertical objects ([`crate::MireConfig::coherence`]).

use crate::axis::{Axis, Lines};
use crate::error::Result;
use crate::input::check_input;
use photonlab_core::Image;
use rayon::prelude::*;

/// Bands along the lines used by [`line_coherence`].
pub const COHERENCE_BANDS: usize = 4;

/// The default least [`line_coherence`] MIRE's automatic scan needs to leave the identity
/// ([`crate::MireConfig::coherence`]).
///
/// Above what clean scenes read (vertical objects included), well below the real striped
/// frames: the non-uniformity it leaves uncorrected is mostly slow drift, whose high-passed
/// pattern is weak and where MIRE gains little (`experiments/src/bin/nuc_gate.rs`).
pub const DEFAULT_COHERENCE: f64 = 0.12;

/// Fewest lines, and fewest samples per band along them, for which [`line_coherence`] is
/// measured: below, a correlation of so few terms says nothing.
const COHERENCE_MIN_LINES: usize = 16;
const COHERENCE_MIN_BAND: usize = 8;

/// The *line coherence* of `image` along `axis`: how much the pattern that tells one line
/// from its neighbours repeats from one part of the lines to another, in [−1, 1]; `None`
/// when the image is too small to measure it (fewer than 16 lines, or fewer than 8 samples
/// per band along them).
///
/// Line non-uniformity applies one transfer function to a whole line (thesis Part II, I.1),
/// so its pattern across the lines is the same in every part of them; a vertical object
/// (a pole, a rocket, a row of bricks) makes its lines differ only where it is. Each line
/// is cut into [`COHERENCE_BANDS`] bands along its length; in each band, the line's median
/// minus the mean of its two neighbours' medians (a high-pass across the lines, blind to
/// smooth gradients) gives one profile across the lines; the coherence is the median, over
/// the pairs of bands, of the correlation of their profiles. Column offsets under the noise
/// read close to 1, a clean scene close to 0. Each plane
/// is measured; the largest value is returned (one plane with coherent stripes suffices).
///
/// ```
/// use photonlab_core::Image;
/// use photonlab_nuc::{metrics::line_coherence, Axis};
/// let (w, h) = (64, 64);
/// let noise = |i: usize| ((i * 7919 % 101) as f32 - 50.0) / 10.0;
/// // Column offsets: the same pattern in every band of rows.
/// let stripes = Image::grey(w, h, (0..w * h)
///     .map(|i| 100.0 + 8.0 * ((i % w * 37 % 11) as f32 - 5.0) + noise(i))
///     .collect())?;
/// assert!(line_coherence(&stripes, Axis::Columns)?.unwrap() > 0.8);
/// // A bright post in the lower half only: its columns differ in two bands of four.
/// let post = Image::grey(w, h, (0..w * h)
///     .map(|i| 100.0 + noise(i) + if i / w > 32 && (20..26).contains(&(i % w)) { 80.0 } else { 0.0 })
///     .collect())?;
/// assert!(line_coherence(&post, Axis::Columns)?.unwrap() < 0.3);
/// assert_eq!(line_coherence(&Image::constant(8, 8, 1.0)?, Axis::Columns)?, None);
/// # Ok::<(), photonlab_nuc::NucError>(())
/// ```
pub fn line_coherence(image: &Image, axis: Axis) -> Result<Option<f64>> {
    check_input(image, axis)?;
    Ok(coherence_of(image, axis))
}

/// [`line_coherence`] of a checked image: the largest over its planes.
pub(crate) fn coherence_of(image: &Image, axis: Axis) -> Option<f64> {
    let lines = axis.lines(image.width(), image.height());
    image
        .planes()
        .iter()
        .filter_map(|p| plane_coherence(p, lines))
        .reduce(f64::max)
}

/// [`line_coherence`] of one plane.
fn plane_coherence(plane: &[f32], lines: Lines) -> Option<f64> {
    let (n, m) = (lines.count, lines.len);
    let band = m / COHERENCE_BANDS;
    if n < COHERENCE_MIN_LINES || band < COHERENCE_MIN_BAND {
        return None;
    }
    // medians[l * BANDS + b]: the median of line l over band b (the last band takes the
    // remainder). Lines are taken 16 at a time; for columns, each image row then gives 16
    // contiguous samples (one cache line), not 16 strided ones.
    const BLOCK: usize = 16;
    let bounds = |b: usize| {
        (
            b * band,
            if b + 1 == COHERENCE_BANDS {
                m
            } else {
                (b + 1) * band
            },
        )
    };
    let medians: Vec<f64> = (0..n.div_ceil(BLOCK))
        .into_par_iter()
        .flat_map_iter(|blk| {
            let (l0, l1) = (blk * BLOCK, ((blk + 1) * BLOCK).min(n));
            let mut bufs: Vec<Vec<f32>> =
                (l0..l1).map(|_| Vec::with_capacity(m - 3 * band)).collect();
            let mut out = vec![0.0; (l1 - l0) * COHERENCE_BANDS];
            for b in 0..COHERENCE_BANDS {
                let (q0, q1) = bounds(b);
                bufs.iter_mut().for_each(Vec::clear);
                for q in q0..q1 {
                    for (k, buf) in bufs.iter_mut().enumerate() {
                        buf.push(plane[(l0 + k) * lines.line_stride + q * lines.pos_stride]);
                    }
                }
                for (k, buf) in bufs.iter_mut().enumerate() {
                    out[k * COHERENCE_BANDS + b] = median(buf, f32::total_cmp);
                }
            }
            out
        })
        .collect();
    let at = |l: usize, b: usize| medians[l * COHERENCE_BANDS + b];
    let profiles: Vec<Vec<f64>> = (0..COHERENCE_BANDS)
        .map(|b| {
            (1..n - 1)
                .map(|l| at(l, b) - 0.5 * (at(l - 1, b) + at(l + 1, b)))
                .collect()
        })
        .collect();
    let mut r = Vec::with_capacity(COHERENCE_BANDS * (COHERENCE_BANDS - 1) / 2);
    for a in 0..COHERENCE_BANDS {
        for b in a + 1..COHERENCE_BANDS {
            let (mut ab, mut aa, mut bb) = (0.0, 0.0, 0.0);
            for (x, y) in profiles[a].iter().zip(&profiles[b]) {
                ab += x * y;
                aa += x * x;
                bb += y * y;
            }
            // A flat profile (a constant band) correlates with nothing.
            r.push(if aa > 0.0 && bb > 0.0 {
                ab / (aa * bb).sqrt()
            } else {
                0.0
            });
        }
    }
    Some(median(&mut r, f64::total_cmp))
}

/// The median of `v` in the order `cmp` (the mean of the two middle values for an even
/// count); `v` is reordered. `f32` samples are compared as `f32` (their `f64` conversions are
/// exact and keep the order, so the value is the same). `cmp` is a type parameter, not a
/// function pointer, so the selection inlines it (a pointer doubled the time of
/// [`line_coherence`]).
fn median<T, F>(v: &mut [T], cmp: F) -> f64
where
    T: Copy + Into<f64>,
    F: Fn(&T, &T) -> std::cmp::Ordering + Copy,
{
    let k = v.len() / 2;
    let odd = v.len() % 2 == 1;
    let (lower, &mut hi, _) = v.select_nth_unstable_by(k, cmp);
    if odd {
        return hi.into();
    }
    // Everything below the k-th is at most it: the largest is the lower middle value.
    let lo = lower
        .iter()
        .map(|&x| x.into())
        .fold(f64::NEG_INFINITY, f64::max);
    0.5 * (lo + hi.into())
}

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

    #[test]
    fn line_coherence_sees_stripes_not_objects_and_ignores_gain_and_axis() {
        let striped = scene(96, 80, 20.0);
        let c = line_coherence(&striped, Axis::Columns).unwrap().unwrap();
        assert!(c > 0.8, "{c}");
        let clean = line_coherence(&scene(96, 80, 0.0), Axis::Columns)
            .unwrap()
            .unwrap();
        assert!(clean.abs() < 0.3, "{clean}");
        // The row axis sees the transposed frame; a gain and an offset change nothing.
        let t = line_coherence(&striped.transpose(), Axis::Rows).unwrap();
        assert_eq!(t, Some(c));
        let g = striped
            .map_planes(|p| p.iter().map(|v| 4.0 * v - 9.0).collect())
            .unwrap();
        let cg = line_coherence(&g, Axis::Columns).unwrap().unwrap();
        assert!((cg - c).abs() < 1e-9, "{cg} vs {c}");
        // An object in the lower half: its columns differ in two bands of four only.
        let (w, h) = (96, 80);
        let mut post = scene(w, h, 0.0).plane(0).to_vec();
        for (i, v) in post.iter_mut().enumerate() {
            if i / w >= h / 2 && (40..47).contains(&(i % w)) {
                *v += 120.0;
            }
        }
        let post = Image::grey(w, h, post).unwrap();
        let cp = line_coherence(&post, Axis::Columns).unwrap().unwrap();
        assert!(cp < 0.3, "{cp}");
        // Too small to measure; a constant frame correlates with nothing.
        assert_eq!(
            line_coherence(&scene(15, 80, 5.0), Axis::Columns).unwrap(),
            None
        );
        assert_eq!(
            line_coherence(&scene(96, 31, 5.0), Axis::Columns).unwrap(),
            None
        );
        let flat = Image::constant(32, 32, 7.0).unwrap();
        assert_eq!(line_coherence(&flat, Axis::Columns).unwrap(), Some(0.0));
        // Several planes: the largest.
        let two = Image::new(
            96,
            80,
            vec![
                scene(96, 80, 0.0).plane(0).to_vec(),
                striped.plane(0).to_vec(),
            ],
        )
        .unwrap();
        assert_eq!(line_coherence(&two, Axis::Columns).unwrap(), Some(c));
    }

    #[test]
    fn median_of_odd_and_even_counts() {
        assert_eq!(median(&mut [3.0f64, 1.0, 2.0], f64::total_cmp), 2.0);
        assert_eq!(median(&mut [4.0f64, 1.0, 3.0, 2.0], f64::total_cmp), 2.5);
        assert_eq!(median(&mut [5.0f32], f32::total_cmp), 5.0);
        assert_eq!(median(&mut [4.0f32, 1.0, 3.0, 2.0], f32::total_cmp), 2.5);
    }
}
