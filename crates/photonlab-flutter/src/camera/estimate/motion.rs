//! The motion of a coded image whose direction may be unknown (thesis VIII §4): the blur
//! axis from both axes' score curves, the speed, and the sign off the restored image.

use super::scores::{check_minimum, EstimateOptions, MIN_CONTRAST};
use super::velocity::{estimate_velocity, VelocityEstimate};
use crate::camera::deconvolve::{check_invertible, deconvolve_rows, min_margin, Boundary, Filter};
use crate::camera::direction::Direction;
use crate::code::Code;
use crate::error::{FlutterError, Result};
use photonlab_core::Image;

/// The motion read off a coded image whose direction may be unknown ([`estimate_motion`]).
#[derive(Clone, Debug, serde::Serialize)]
pub struct MotionEstimate {
    /// The blur axis.
    pub direction: Direction,
    /// The signed velocity along that axis (positive: towards increasing column, or row,
    /// index, the convention of [`crate::camera::simulate::SimulationConfig::velocity`]). Positive
    /// when the sign is not determined.
    pub velocity: f64,
    /// The |v| estimate along `direction` (score curve, spread, lines used).
    pub speed: VelocityEstimate,
    /// The [`score_contrast`](super::scores::score_contrast) of the minimum along `direction`.
    pub contrast: f64,
    /// The score contrast along the other axis (`None` when the axis was given, or when the
    /// other axis could not be scored at all).
    pub other_contrast: Option<f64>,
    /// The relative total-variation excess of the image deconvolved with the rejected sign:
    /// `TV(−v)/TV(v) − 1` along the blur. 0 for a symmetric code, whose blur is the same at
    /// ±v.
    pub sign_contrast: f64,
    /// Whether the sign was determined (`sign_contrast ≥ MIN_SIGN_CONTRAST`).
    pub sign_determined: bool,
}

/// The smallest [`MotionEstimate::sign_contrast`] taken as a determined sign.
pub const MIN_SIGN_CONTRAST: f64 = 0.01;

/// Estimates the blur axis, the speed and the sign of the motion from one coded image.
///
/// - Axis: with `axis = None` both the rows and the columns are scored; the axis whose curve
///   has the clearer minimum ([`score_contrast`][super::scores::score_contrast]) wins. An
///   axis whose curve has no clear minimum (least score at an end of the range, or a
///   contrast below [`MIN_CONTRAST`]) is never chosen; when neither has one the result is
///   [`FlutterError::NoClearMinimum`].
/// - Speed: [`estimate_velocity`] along that axis.
/// - Sign: |α̂(−ξ)| = |α̂(ξ)|, so the spectrum's modulus cannot tell ±v apart; the phase can.
///   Deconvolving with the wrong sign multiplies the scene by the all-pass filter
///   `α̂(vξ)/α̂(−vξ)`, which scatters every edge into the code's echoes, so the total
///   variation along the blur grows. The sign whose restoration (inverse filter, mirror
///   boundary) has the smaller total variation is kept. A code whose centred kernel is even
///   (a palindromic code) blurs ±v alike: the sign is then reported undetermined (and does
///   not matter for deblurring).
///
/// ```
/// use photonlab_io::read_image;
/// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/images/camera.png");
/// let scene = read_image(std::path::Path::new(path))?.image;
/// use photonlab_flutter::estimate::{estimate_motion, EstimateOptions};
/// use photonlab_flutter::simulate::{simulate, SimulationConfig};
/// use photonlab_flutter::{BuiltinCode, Direction};
/// // A vertical blur of the camera image at v = 1.3: the axis is found, then the speed.
/// let code = BuiltinCode::Agrawal.code(1.0)?;
/// let cfg = SimulationConfig::new(code.clone(), 1.3).with_direction(Direction::Columns);
/// let sim = simulate(&scene, &cfg)?;
/// let m = estimate_motion(&sim.acquired, &code, EstimateOptions::default(), None)?;
/// assert_eq!(m.direction, Direction::Columns);
/// assert!((m.speed.velocity - 1.3).abs() < 0.02, "{}", m.speed.velocity);
/// assert_eq!(m.velocity.abs(), m.speed.velocity);
/// # Ok::<(), photonlab_flutter::FlutterError>(())
/// ```
pub fn estimate_motion(
    acquired: &Image,
    code: &Code,
    opts: EstimateOptions,
    axis: Option<Direction>,
) -> Result<MotionEstimate> {
    let rows_of = |d: Direction| match d {
        Direction::Rows => acquired.clone(),
        Direction::Columns => acquired.transpose(),
    };
    let axis_name = |d: Direction| match d {
        Direction::Rows => "rows",
        Direction::Columns => "columns",
    };
    let score_axis = |d: Direction| -> Result<(VelocityEstimate, f64)> {
        let e = estimate_velocity(&rows_of(d), code, opts)?;
        let c = check_minimum(&e.curve, axis_name(d))?;
        Ok((e, c))
    };
    let (direction, speed, contrast, other_contrast) = match axis {
        Some(d) => {
            let (e, c) = score_axis(d)?;
            (d, e, c, None)
        }
        None => {
            let r = score_axis(Direction::Rows);
            let c = score_axis(Direction::Columns);
            // The contrast of a refused curve, for the report.
            let raw = |x: &Result<(VelocityEstimate, f64)>| match x {
                Ok((_, c)) => Some(*c),
                Err(FlutterError::NoClearMinimum { contrast, .. }) => Some(*contrast),
                Err(_) => None,
            };
            let (rc, cc) = (raw(&r), raw(&c));
            match (r, c) {
                (Ok(a), Ok(b)) => {
                    if a.1 >= b.1 {
                        (Direction::Rows, a.0, a.1, Some(b.1))
                    } else {
                        (Direction::Columns, b.0, b.1, Some(a.1))
                    }
                }
                (Ok(a), Err(_)) => (Direction::Rows, a.0, a.1, cc),
                (Err(_), Ok(b)) => (Direction::Columns, b.0, b.1, rc),
                (Err(ea), Err(eb)) => {
                    // Neither axis: report the error of the axis that came closer.
                    let pick_a = rc.unwrap_or(-1.0) >= cc.unwrap_or(-1.0);
                    return Err(match (pick_a, ea, eb) {
                        (true, FlutterError::NoClearMinimum { reason, .. }, _)
                        | (false, _, FlutterError::NoClearMinimum { reason, .. }) => {
                            FlutterError::NoClearMinimum {
                                axis: "rows or columns",
                                contrast: rc.unwrap_or(0.0).max(cc.unwrap_or(0.0)),
                                threshold: MIN_CONTRAST,
                                reason: format!(
                                    "neither axis has a clear minimum (contrast rows {}, \
                                     columns {}); {reason}",
                                    fmt_contrast(rc),
                                    fmt_contrast(cc)
                                ),
                            }
                        }
                        (true, e, _) | (false, _, e) => e,
                    });
                }
            }
        }
    };
    let (sign, sign_contrast) = motion_sign(&rows_of(direction), code, speed.velocity)?;
    let sign_determined = sign_contrast >= MIN_SIGN_CONTRAST;
    Ok(MotionEstimate {
        direction,
        velocity: if sign_determined {
            sign * speed.velocity
        } else {
            speed.velocity
        },
        speed,
        contrast,
        other_contrast,
        sign_contrast,
        sign_determined,
    })
}

fn fmt_contrast(c: Option<f64>) -> String {
    c.map_or_else(|| "-".to_string(), |c| format!("{c:.4}"))
}

/// Mean |first difference| along the rows of `plane` (rows of `width`), `skip` pixels left
/// out at both ends of every row.
fn row_tv(plane: &[f32], width: usize, skip: usize) -> f64 {
    let (mut s, mut n) = (0.0, 0usize);
    for row in plane.chunks(width) {
        let r = &row[skip..width - skip];
        for p in r.windows(2) {
            s += f64::from((p[1] - p[0]).abs());
            n += 1;
        }
    }
    s / n.max(1) as f64
}

/// `(sign, TV(wrong)/TV(right) − 1)` for a row-blurred image and a speed (see
/// [`estimate_motion`]).
fn motion_sign(rows: &Image, code: &Code, speed: f64) -> Result<(f64, f64)> {
    let grey = rows.to_grey();
    let (w, h) = (grey.width(), grey.height());
    let margin = min_margin(code, speed);
    if w < 4 * margin + 8 {
        return Err(FlutterError::param(
            "input",
            format!(
                "{w} pixels along the blur cannot hold the 2 x {margin}-pixel margins of a \
                 {speed:.3} px blur and a window to read its sign from"
            ),
        ));
    }
    let inner = w - 2 * margin;
    let window = grey.crop(margin, 0, inner, h)?;
    // The inverse filter where it exists; a light Wiener filter where the speed puts a zero
    // of the code on the band (the comparison only needs the two signs treated alike).
    let filter = if check_invertible(code, speed).is_ok() {
        Filter::Inverse
    } else {
        Filter::Wiener(1e-3)
    };
    let tv = |v: f64| -> Result<f64> {
        let r = deconvolve_rows(window.plane(0), inner, code, v, filter, Boundary::Mirror)?;
        Ok(row_tv(&r, inner, margin))
    };
    let (plus, minus) = (tv(speed)?, tv(-speed)?);
    Ok(if plus <= minus {
        (1.0, minus / plus.max(f64::MIN_POSITIVE) - 1.0)
    } else {
        (-1.0, plus / minus.max(f64::MIN_POSITIVE) - 1.0)
    })
}
