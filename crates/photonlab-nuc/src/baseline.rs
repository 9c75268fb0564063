//! Baselines for comparison with MIRE: the TV-line correction (thesis Part II §6.1, MegaWave
//! `resthline`) and constant-statistics column equalisation.

use crate::axis::{Axis, Lines};
use crate::error::{NucError, Result};
use crate::input::check_input;
use crate::mire::tv_line;
use photonlab_core::Image;

/// The median of `v` (mean of the two middle values for an even count); `v` is reordered.
fn median(v: &mut [f64]) -> f64 {
    let n = v.len();
    let (_, &mut hi, _) = v.select_nth_unstable_by(n / 2, f64::total_cmp);
    if n % 2 == 1 {
        hi
    } else {
        let lo = v[..n / 2].iter().copied().fold(f64::NEG_INFINITY, f64::max);
        0.5 * (lo + hi)
    }
}

fn at(lines: &Lines, l: usize, p: usize) -> usize {
    l * lines.line_stride + p * lines.pos_stride
}

/// TV-line correction: adds a constant k(j) to every column with `k(j+1) = k(j) + δ(j)`,
/// `δ(j) = argmin_δ Σ_i |o(i,j+1) + δ − o(i,j)|` = the median of `o(i,j) − o(i,j+1)` (exact, no
/// grid search), then restores the image mean (thesis §6.1; MegaWave `resthline`).
///
/// Each plane is corrected separately. The offsets accumulate along the image, which is the
/// known weakness of the method (streaks below strong horizontal edges, thesis Fig. A.8).
///
/// ```
/// use photonlab_core::Image;
/// use photonlab_nuc::{tv_line, tv_line_correction, Axis};
/// // A smooth ramp with a fixed offset on every third column: vertical stripes.
/// let (w, h) = (48, 32);
/// let data: Vec<f32> = (0..w * h)
///     .map(|i| (i / w) as f32 * 2.0 + (i % w) as f32 + if i % w % 3 == 0 { 12.0 } else { 0.0 })
///     .collect();
/// let frame = Image::grey(w, h, data).unwrap();
/// let out = tv_line_correction(&frame, Axis::Columns).unwrap();
/// assert!(tv_line(&out, Axis::Columns) < tv_line(&frame, Axis::Columns));
/// ```
pub fn tv_line_correction(image: &Image, axis: Axis) -> Result<Image> {
    check_input(image, axis)?;
    let lines = axis.lines(image.width(), image.height());
    image
        .map_planes(|p| {
            let mut k = vec![0.0f64; lines.count];
            let mut diff = vec![0.0f64; lines.len];
            for l in 0..lines.count - 1 {
                for (q, d) in diff.iter_mut().enumerate() {
                    *d = f64::from(p[at(&lines, l, q)]) - f64::from(p[at(&lines, l + 1, q)]);
                }
                k[l + 1] = k[l] + median(&mut diff);
            }
            let mean_k = k.iter().sum::<f64>() / k.len() as f64;
            let mut out = p.to_vec();
            for (l, &kl) in k.iter().enumerate() {
                for q in 0..lines.len {
                    let i = at(&lines, l, q);
                    out[i] = (f64::from(p[i]) + kl - mean_k) as f32;
                }
            }
            out
        })
        .map_err(Into::into)
}

/// Constant-statistics equalisation inside one frame: every column gets the mean and standard
/// deviation of the whole image, `(o − m_j) σ / σ_j + m` (a column of zero spread is only
/// shifted). Assumes every column sees the same scene statistics, which natural images violate.
///
/// ```
/// use photonlab_core::Image;
/// use photonlab_nuc::{column_statistics, Axis};
/// // Two columns with the same content but different gain and offset become equal.
/// let img = Image::grey(2, 3, vec![1.0, 12.0, 2.0, 14.0, 3.0, 16.0]).unwrap();
/// let out = column_statistics(&img, Axis::Columns).unwrap();
/// let p = out.plane(0);
/// assert!((p[0] - p[1]).abs() < 1e-4 && (p[4] - p[5]).abs() < 1e-4);
/// ```
pub fn column_statistics(image: &Image, axis: Axis) -> Result<Image> {
    check_input(image, axis)?;
    let lines = axis.lines(image.width(), image.height());
    image
        .map_planes(|p| {
            let stats = |it: &mut dyn Iterator<Item = f32>| {
                let (mut n, mut s, mut s2) = (0.0f64, 0.0f64, 0.0f64);
                for v in it {
                    let v = f64::from(v);
                    n += 1.0;
                    s += v;
                    s2 += v * v;
                }
                let m = s / n;
                (m, (s2 / n - m * m).max(0.0).sqrt())
            };
            let (gm, gs) = stats(&mut p.iter().copied());
            let mut out = p.to_vec();
            for l in 0..lines.count {
                let (m, sd) = stats(&mut (0..lines.len).map(|q| p[at(&lines, l, q)]));
                let scale = if sd > 0.0 { gs / sd } else { 1.0 };
                for q in 0..lines.len {
                    let i = at(&lines, l, q);
                    out[i] = ((f64::from(p[i]) - m) * scale + gm) as f32;
                }
            }
            out
        })
        .map_err(Into::into)
}

/// One of the two baselines, by the name the CLI and the Python package give it.
///
/// As a string (`FromStr`, `Display`, serde): `tvline` or `colstats`, exactly.
///
/// ```
/// use photonlab_nuc::BaselineMethod;
/// assert_eq!("tvline".parse::<BaselineMethod>()?, BaselineMethod::TvLine);
/// assert_eq!(BaselineMethod::ColumnStatistics.to_string(), "colstats");
/// let e = "mire".parse::<BaselineMethod>().unwrap_err().to_string();
/// assert_eq!(e, "invalid method: \"mire\": use tvline or colstats");
/// # Ok::<(), photonlab_nuc::NucError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum BaselineMethod {
    /// [`tv_line_correction`] (`tvline`).
    #[serde(rename = "tvline")]
    TvLine,
    /// [`column_statistics`] (`colstats`).
    #[serde(rename = "colstats")]
    ColumnStatistics,
}

impl BaselineMethod {
    /// `"tvline"` or `"colstats"`.
    ///
    /// ```
    /// use photonlab_nuc::BaselineMethod;
    /// assert_eq!(BaselineMethod::TvLine.name(), "tvline");
    /// assert_eq!(BaselineMethod::from_name("colstats"), Some(BaselineMethod::ColumnStatistics));
    /// assert_eq!(BaselineMethod::from_name("mire"), None);
    /// ```
    pub fn name(self) -> &'static str {
        match self {
            BaselineMethod::TvLine => "tvline",
            BaselineMethod::ColumnStatistics => "colstats",
        }
    }

    /// The method of a name (`"tvline"`, `"colstats"`), `None` for any other.
    ///
    /// ```
    /// use photonlab_nuc::BaselineMethod;
    /// for m in [BaselineMethod::TvLine, BaselineMethod::ColumnStatistics] {
    ///     assert_eq!(BaselineMethod::from_name(m.name()), Some(m)); // names round-trip
    /// }
    /// assert_eq!(BaselineMethod::from_name("TVLINE"), None); // exact names only
    /// ```
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "tvline" => Some(BaselineMethod::TvLine),
            "colstats" => Some(BaselineMethod::ColumnStatistics),
            _ => None,
        }
    }
}

impl std::fmt::Display for BaselineMethod {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for BaselineMethod {
    type Err = NucError;

    fn from_str(s: &str) -> Result<Self> {
        BaselineMethod::from_name(s)
            .ok_or_else(|| NucError::param("method", format!("{s:?}: use tvline or colstats")))
    }
}

/// What a baseline run reports: the fields of MIRE's report, `s_star` always `None` (a
/// baseline has no scale), so that the reports of all NUC methods line up in one table.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct BaselineReport {
    /// The method run.
    pub method: BaselineMethod,
    /// Always `None`: the baselines have no scale.
    pub s_star: Option<f64>,
    /// TV-line of the input along `axis`.
    pub tv_before: f64,
    /// TV-line of the (float) output along `axis`.
    pub tv_after: f64,
    /// The readout direction corrected.
    pub axis: Axis,
    /// Frame width.
    pub width: usize,
    /// Frame height.
    pub height: usize,
}

/// Runs a baseline and reports it: the one run behind `photonlab nuc tvline|colstats` (file
/// and folder), `photonlab.nuc.tvline|colstats` and `photonlab.batch.tvline|colstats`. The
/// TV-lines are those of the float planes (not of a rounded copy).
///
/// ```
/// use photonlab_core::Image;
/// use photonlab_nuc::{baseline_reported, tv_line, Axis, BaselineMethod};
/// let data: Vec<f32> = (0..32 * 16).map(|i| (i / 32) as f32 + if i % 2 == 0 { 9.0 } else { 0.0 }).collect();
/// let frame = Image::grey(32, 16, data).unwrap();
/// let (out, r) = baseline_reported(&frame, BaselineMethod::TvLine, Axis::Columns).unwrap();
/// assert_eq!((r.width, r.height, r.s_star), (32, 16, None));
/// assert!(r.tv_after < r.tv_before);
/// assert_eq!(r.tv_after, tv_line(&out, Axis::Columns));
/// ```
pub fn baseline_reported(
    image: &Image,
    method: BaselineMethod,
    axis: Axis,
) -> Result<(Image, BaselineReport)> {
    let out = match method {
        BaselineMethod::TvLine => tv_line_correction(image, axis)?,
        BaselineMethod::ColumnStatistics => column_statistics(image, axis)?,
    };
    let report = BaselineReport {
        method,
        s_star: None,
        tv_before: tv_line(image, axis),
        tv_after: tv_line(&out, axis),
        axis,
        width: image.width(),
        height: image.height(),
    };
    Ok((out, report))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_reported_run_is_the_plain_one_with_its_tv_lines() {
        let (w, h) = (20, 12);
        let data: Vec<f32> = (0..w * h)
            .map(|i| ((i % w) as f32 * 0.7).sin() * 30.0 + (i / w) as f32 + (i % 3) as f32 * 4.0)
            .collect();
        let im = Image::grey(w, h, data).unwrap();
        for axis in [Axis::Columns, Axis::Rows] {
            for (m, f) in [
                (
                    BaselineMethod::TvLine,
                    tv_line_correction as fn(&Image, Axis) -> Result<Image>,
                ),
                (BaselineMethod::ColumnStatistics, column_statistics),
            ] {
                let (out, r) = baseline_reported(&im, m, axis).unwrap();
                assert_eq!(out, f(&im, axis).unwrap());
                assert_eq!(r.method, m);
                assert_eq!(r.tv_before, tv_line(&im, axis));
                assert_eq!(r.tv_after, tv_line(&out, axis));
                assert_eq!((r.axis, r.width, r.height, r.s_star), (axis, w, h, None));
                assert_eq!(BaselineMethod::from_name(m.name()), Some(m));
                assert_eq!(m.to_string().parse::<BaselineMethod>().unwrap(), m);
                let json = serde_json::to_string(&m).unwrap();
                assert_eq!(serde_json::from_str::<BaselineMethod>(&json).unwrap(), m);
            }
        }
        let j = serde_json::to_value(
            baseline_reported(&im, BaselineMethod::ColumnStatistics, Axis::Rows)
                .unwrap()
                .1,
        )
        .unwrap();
        assert_eq!(j["method"], "colstats");
        assert_eq!(j["axis"], "rows");
        assert!(j["s_star"].is_null());
    }

    #[test]
    fn median_is_exact() {
        assert_eq!(median(&mut [3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&mut [4.0, 1.0, 3.0, 2.0]), 2.5);
        assert_eq!(median(&mut [5.0]), 5.0);
    }

    #[test]
    fn tv_line_removes_column_offsets_exactly() {
        let (w, h) = (6, 5);
        let clean: Vec<f32> = (0..w * h).map(|i| (i / w) as f32 * 3.0).collect(); // horizontal bands
        let offsets = [0.0, 5.0, -2.0, 7.0, 1.0, -4.0];
        let striped: Vec<f32> = (0..w * h).map(|i| clean[i] + offsets[i % w]).collect();
        let im = Image::grey(w, h, striped.clone()).unwrap();
        let out = tv_line_correction(&im, Axis::Columns).unwrap();
        let mean = |v: &[f32]| v.iter().map(|&x| f64::from(x)).sum::<f64>() / v.len() as f64;
        assert!((mean(out.plane(0)) - mean(&striped)).abs() < 1e-4);
        // Every column now equals the clean one up to one common constant.
        let c = out.plane(0)[0] - clean[0];
        for i in 0..w * h {
            assert!((out.plane(0)[i] - clean[i] - c).abs() < 1e-4);
        }
        // Rows axis is the transposed problem.
        let t = tv_line_correction(&im.transpose(), Axis::Rows).unwrap();
        assert_eq!(t, out.transpose());
    }

    #[test]
    fn column_statistics_equalises_gain_and_offset() {
        let (w, h) = (4, 50);
        let base: Vec<f32> = (0..h).map(|i| ((i * 37) % 11) as f32).collect();
        let gains = [1.0, 2.0, 0.5, 1.5];
        let data: Vec<f32> = (0..w * h)
            .map(|i| base[i / w] * gains[i % w] + i as f32 % 4.0 * 3.0)
            .collect();
        let out = column_statistics(&Image::grey(w, h, data).unwrap(), Axis::Columns).unwrap();
        let p = out.plane(0);
        for i in 0..h {
            let row = &p[i * w..(i + 1) * w];
            assert!(row.iter().all(|&v| (v - row[0]).abs() < 1e-3), "{row:?}");
        }
    }
}
