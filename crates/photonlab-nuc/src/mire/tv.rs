//! TV-line (thesis §4.3), the criterion of the scale scan, in the fixed summation order the
//! fused scan reproduces bit for bit.

use super::*;

/// Line differences summed in f32 before they join the f64 total of TV-line (the order of
/// [`tv_line_plane`], which the fused scan reproduces).
pub(crate) const TV_RUN: usize = 8;

/// The mirrored neighbours `(l + k, l − k)`, k = 1..=n, of line l among `nl` lines: the taps of
/// a half kernel of n + 1 weights.
pub(crate) fn neighbour_pairs(
    l: usize,
    n: usize,
    nl: usize,
) -> impl Iterator<Item = (usize, usize)> {
    (1..=n).map(move |k| {
        (
            mirror(l as isize + k as isize, nl),
            mirror(l as isize - k as isize, nl),
        )
    })
}

/// TV-line of one plane: Σ |I(i, j+1) − I(i, j)| across the lines of `axis` (thesis §4.3);
/// for [`Axis::Rows`] the differences are between consecutive rows.
///
/// The order of the sum is fixed, whatever the thread count, and shared with the fused scan
/// of MIRE (so both give the same bits): the line differences are taken in runs of 8
/// consecutive ones; at each position along the lines a run is summed in f32, in
/// line order; the run's total is the f64 sum of these over the positions, in order; TV-line
/// is the f64 sum of the runs' totals, in order. A run of 8 f32 terms keeps f32 precision;
/// the long sums are in f64.
///
/// ```
/// use photonlab_nuc::{mire::tv_line_plane, Axis};
/// // Columns of the 3x1 plane [0 1 3]: |1 − 0| + |3 − 1| = 3.
/// assert_eq!(tv_line_plane(&[0.0, 1.0, 3.0], 3, 1, Axis::Columns), 3.0);
/// // Along rows, the 1x3 plane has the same lines.
/// assert_eq!(tv_line_plane(&[0.0, 1.0, 3.0], 1, 3, Axis::Rows), 3.0);
/// ```
pub fn tv_line_plane(plane: &[f32], width: usize, height: usize, axis: Axis) -> f64 {
    let lines = axis.lines(width, height);
    let diffs = lines.count.saturating_sub(1);
    let per_run: Vec<f64> = (0..diffs.div_ceil(TV_RUN))
        .into_par_iter()
        .map(|b| {
            let (d0, d1) = (b * TV_RUN, ((b + 1) * TV_RUN).min(diffs));
            match axis {
                // Rows are the lines: each position's run is a lane of a vector sum.
                Axis::Rows => {
                    let mut acc = vec![0.0f32; width];
                    for d in d0..d1 {
                        let (a, b) = (&plane[d * width..][..width], &plane[(d + 1) * width..]);
                        for ((s, x), y) in acc.iter_mut().zip(a).zip(b) {
                            *s += (y - x).abs();
                        }
                    }
                    acc.iter().fold(0.0f64, |t, &v| t + f64::from(v))
                }
                // Columns are the lines: a run is a few neighbours inside one row.
                Axis::Columns => plane.chunks_exact(width).fold(0.0f64, |t, row| {
                    let run = &row[d0..=d1];
                    let s = run.windows(2).fold(0.0f32, |s, p| s + (p[1] - p[0]).abs());
                    t + f64::from(s)
                }),
            }
        })
        .collect();
    per_run.iter().fold(0.0, |t, &v| t + v)
}

/// TV-line of an image, summed over its planes.
///
/// ```
/// use photonlab_core::Image;
/// use photonlab_nuc::{tv_line, Axis};
/// // Two columns 0 and 3 on two rows: TV-line = |3 − 0| + |3 − 0| = 6.
/// let img = Image::grey(2, 2, vec![0.0, 3.0, 0.0, 3.0]).unwrap();
/// assert_eq!(tv_line(&img, Axis::Columns), 6.0);
/// assert_eq!(tv_line(&img, Axis::Rows), 0.0);
/// ```
pub fn tv_line(image: &Image, axis: Axis) -> f64 {
    (0..image.channels())
        .map(|c| tv_line_plane(image.plane(c), image.width(), image.height(), axis))
        .fold(0.0, |t, v| t + v)
}
