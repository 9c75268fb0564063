//! Deblurring a coded acquisition at a known velocity: the restoration step of the simulator
//! (crop the blur support, deconvolve every row of every plane) as a function of its own, for
//! real coded images and for `photonlab deblur`. Acquisitions are taken as the simulator
//! writes them, divided by ∫α = Δt Σ α_k so that they read like the landscape (thesis VIII
//! §1.7 step 3).

use crate::camera::deconvolve::{
    check_invertible, deconvolve_rows, deconvolve_rows_lsq_full, min_margin, Boundary, Filter,
};
use crate::camera::direction::Direction;
use crate::code::spectrum::check_slot_blur;
use crate::code::Code;
use crate::error::{FlutterError, Result};
use photonlab_core::Image;

/// What [`deblur`] needs besides the image.
#[derive(Clone, Debug)]
pub struct DeblurConfig {
    /// The code the camera used (coefficients and Δt).
    pub code: Code,
    /// The velocity in pixels per unit time (the sign is the direction of motion).
    pub velocity: f64,
    /// The blur direction.
    pub direction: Direction,
    /// The restoration filter.
    pub filter: Filter,
    /// The boundary treatment.
    pub boundary: Boundary,
}

impl DeblurConfig {
    /// The inverse filter with the default (least-squares) boundary, blur along rows, as the
    /// simulator restores by default.
    ///
    /// ```
    /// use photonlab_flutter::deconvolve::{Boundary, Filter};
    /// use photonlab_flutter::{BuiltinCode, DeblurConfig, Direction};
    /// let cfg = DeblurConfig::new(BuiltinCode::Agrawal.code(1.0)?, 1.5);
    /// assert_eq!(cfg.velocity, 1.5);
    /// assert_eq!(cfg.direction, Direction::Rows);
    /// assert_eq!((cfg.filter, cfg.boundary), (Filter::Inverse, Boundary::DEFAULT));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn new(code: Code, velocity: f64) -> Self {
        DeblurConfig {
            code,
            velocity,
            direction: Direction::Rows,
            filter: Filter::Inverse,
            boundary: Boundary::DEFAULT,
        }
    }
}

/// The restored valid window.
#[derive(Clone, Debug)]
pub struct Deblurred {
    /// The restoration: the input without `margin` pixels on both sides along the blur.
    pub image: Image,
    /// Pixels cropped on each side along the blur: ⌈L|v|Δt⌉.
    pub margin: usize,
}

/// The factor that turns an acquisition into landscape units for display: 1/∫α, or `None`
/// when the code integrates to (numerically) zero and no such normalisation exists.
///
/// ```
/// use photonlab_flutter::deblur::display_scale;
/// use photonlab_flutter::{BuiltinCode, Code};
/// // Agrawal: 26 open slots of Δt = 0.5, ∫α = 13.
/// let agrawal = BuiltinCode::Agrawal.code(0.5).unwrap();
/// assert_eq!(display_scale(&agrawal), Some(1.0 / 13.0));
/// // A zero-mean code has no such normalisation.
/// assert_eq!(display_scale(&Code::new(vec![1.0, -1.0], 1.0).unwrap()), None);
/// ```
pub fn display_scale(code: &Code) -> Option<f64> {
    let integral = code.integral();
    (integral.abs() > 1e-6 * code.l1_norm()).then(|| 1.0 / integral)
}

/// The acquisition as people and [`deblur`] expect it: multiplied by [`display_scale`]
/// (divided by `∫α = Δt Σ α_k`, III.3) so that it reads like the landscape; stretched to
/// `0..=255` ([`Image::stretched_to_u8_range`]) when the code integrates to (nearly) zero.
///
/// ```
/// use photonlab_core::Image;
/// use photonlab_flutter::deblur::acquired_view;
/// use photonlab_flutter::{BuiltinCode, Code};
/// // A flat landscape of 100 acquired through the Agrawal code (∫α = 26) reads 100 again.
/// let code = BuiltinCode::Agrawal.code(1.0)?;
/// let view = acquired_view(&Image::constant(4, 2, 2600.0)?, &code)?;
/// assert!(view.plane(0).iter().all(|&v| (v - 100.0).abs() < 1e-3));
/// // A zero-mean code: the view is the stretched acquisition.
/// let zero = Code::new(vec![1.0, -1.0], 1.0)?;
/// let img = Image::grey(2, 1, vec![-1.0, 3.0])?;
/// assert_eq!(acquired_view(&img, &zero)?.plane(0), &[0.0, 255.0]);
/// # Ok::<(), photonlab_flutter::FlutterError>(())
/// ```
pub fn acquired_view(acquired: &Image, code: &Code) -> Result<Image> {
    Ok(match display_scale(code) {
        Some(scale) => {
            let k = scale as f32;
            acquired.map_planes(|p| p.iter().map(|v| v * k).collect())?
        }
        None => acquired.stretched_to_u8_range(),
    })
}

/// Deblurs an acquisition (divided by ∫α) at `config.velocity`.
///
/// Every size derived from the velocity is checked against the image before anything is
/// allocated: |v|Δt < 2 (else no code is invertible), and the image must keep at least 8
/// pixels between the two margins.
///
/// ```
/// use photonlab_core::Image;
/// use photonlab_flutter::deblur::{deblur, DeblurConfig};
/// use photonlab_flutter::BuiltinCode;
///
/// let code = BuiltinCode::Agrawal.code(1.0)?;
/// let flat = Image::constant(160, 4, 100.0)?;
/// let out = deblur(&flat, &DeblurConfig::new(code, 1.0))?;
/// assert_eq!(out.margin, 52);
/// assert_eq!(out.image.width(), 160 - 2 * 52);
/// // A flat acquisition is a flat landscape.
/// assert!(out.image.plane(0).iter().all(|v| (v - 100.0).abs() < 1e-2));
/// # Ok::<(), photonlab_flutter::FlutterError>(())
/// ```
pub fn deblur(acquired: &Image, config: &DeblurConfig) -> Result<Deblurred> {
    acquired.check_finite()?;
    let code = &config.code;
    // The velocity is what a deblurring user chooses: name it when the slot blur is too long.
    check_slot_blur(config.velocity, code.dt()).map_err(|e| match e {
        FlutterError::Parameter { reason, .. } => FlutterError::param(
            "velocity",
            format!("{} with dt = {}: {reason}", config.velocity, code.dt()),
        ),
        other => other,
    })?;
    if let Filter::Wiener(k) = config.filter {
        if !(k.is_finite() && k >= 0.0) {
            return Err(FlutterError::param(
                "wiener",
                format!("{k}: must be a finite K >= 0"),
            ));
        }
    }
    let rows = match config.direction {
        Direction::Rows => acquired.clone(),
        Direction::Columns => acquired.transpose(),
    };
    let (w, h) = (rows.width(), rows.height());
    // |v|Δt < 2 and the code-length cap bound this, but stay checked.
    let margin = min_margin(code, config.velocity);
    let needed = margin.checked_mul(2).and_then(|m| m.checked_add(8));
    if needed.is_none_or(|n| w < n) {
        return Err(FlutterError::param(
            "velocity",
            format!(
                "{}: the image is {w} pixels along the blur, but the blur support ⌈L|v|Δt⌉ = \
                 {margin} pixels must be cropped on each side and 8 kept; use a larger image, a \
                 lower velocity or a shorter code",
                config.velocity
            ),
        ));
    }
    if config.filter == Filter::Inverse {
        check_invertible(code, config.velocity)?;
    }
    let inner = w - 2 * margin;
    // Undo the display normalisation so the filter sees ê = û α̂.
    let scale = display_scale(code).map_or(1.0, |k| (1.0 / k) as f32);
    let mut planes = Vec::with_capacity(rows.channels());
    for plane in rows.planes() {
        let scaled: Vec<f32> = plane.iter().map(|v| v * scale).collect();
        let restored = match config.boundary {
            Boundary::Mirror => {
                let obs: Vec<f32> = scaled
                    .chunks(w)
                    .flat_map(|row| row[margin..w - margin].iter().copied())
                    .collect();
                deconvolve_rows(
                    &obs,
                    inner,
                    code,
                    config.velocity,
                    config.filter,
                    Boundary::Mirror,
                )?
            }
            Boundary::Lsq => {
                deconvolve_rows_lsq_full(&scaled, w, margin, code, config.velocity, config.filter)?
            }
        };
        planes.push(restored);
    }
    let image = Image::new(inner, h, planes)?;
    Ok(Deblurred {
        image: match config.direction {
            Direction::Rows => image,
            Direction::Columns => image.transpose(),
        },
        margin,
    })
}

#[allow(clippy::unwrap_used)]
#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::simulate::{simulate, SimulationConfig};
    use crate::code::catalog::BuiltinCode;
    use crate::theory::snr::ShutterKind;

    #[test]
    fn a_tiny_dt_is_refused_naming_dt_never_a_nan_image() {
        // dt = 1e-300: the kernel's total gain is 2.6e-299, its inverse overflows. Mirror once
        // wrote an all-NaN TIFF (deblur) or blamed the scene ("invalid image: ... NaN").
        let code = BuiltinCode::Agrawal.code(1e-300).unwrap();
        let scene = Image::grey(128, 4, (0..128 * 4).map(|i| (i % 7) as f32).collect()).unwrap();
        for boundary in [Boundary::Mirror, Boundary::Lsq] {
            for filter in [Filter::Inverse, Filter::Wiener(1e-4)] {
                let mut cfg = DeblurConfig::new(code.clone(), 1.0);
                (cfg.boundary, cfg.filter) = (boundary, filter);
                let e = deblur(&scene, &cfg).unwrap_err();
                assert!(
                    matches!(e, FlutterError::Parameter { name: "dt", .. }),
                    "{boundary:?} {filter:?}: {e}"
                );
                let sim = SimulationConfig::new(code.clone(), 1.0)
                    .with_boundary(boundary)
                    .with_filter(filter);
                let e = simulate(&scene, &sim).unwrap_err();
                assert!(
                    matches!(e, FlutterError::Parameter { name: "dt", .. }),
                    "{boundary:?} {filter:?}: {e}"
                );
            }
        }
        // Samples near f32's limit overflow the restoration: refused, naming the input.
        let huge = Image::grey(
            128,
            4,
            (0..128 * 4).map(|i| 3e38 - (i % 7) as f32 * 1e37).collect(),
        )
        .unwrap();
        let mut cfg = DeblurConfig::new(BuiltinCode::Agrawal.code(1.0).unwrap(), 1.0);
        cfg.boundary = Boundary::Mirror;
        let e = deblur(&huge, &cfg).unwrap_err();
        assert!(
            matches!(e, FlutterError::Parameter { name: "input", .. })
                && e.to_string().contains("overflows f32"),
            "{e}"
        );
        // A short but sane slot still restores (finite).
        let short = DeblurConfig::new(BuiltinCode::Agrawal.code(1e-10).unwrap(), 1e10);
        let r = deblur(&scene, &short).unwrap();
        assert!(r.image.planes()[0].iter().all(|x| x.is_finite()));
    }

    fn agrawal() -> Code {
        BuiltinCode::Agrawal.code(1.0).unwrap()
    }

    #[test]
    fn huge_velocities_are_refused_not_overflowed() {
        let img = Image::constant(150, 3, 1.0).unwrap();
        for v in [1e30, f64::INFINITY, 3.6e17, -1e300] {
            let e = deblur(&img, &DeblurConfig::new(agrawal(), v)).unwrap_err();
            assert!(matches!(e, FlutterError::Parameter { .. }), "{v}: {e}");
        }
        let mut cfg = DeblurConfig::new(agrawal(), 1.9);
        assert!(
            deblur(&img, &cfg).is_err(),
            "blur support exceeds the image"
        );
        cfg.velocity = 1.0;
        assert!(deblur(&img, &cfg).is_ok());
    }

    /// The noiseless acquisition of the simulator, divided by ∫α, deblurs to the simulator's
    /// own noiseless restoration, in both directions.
    #[test]
    fn deblurring_the_simulators_acquisition_gives_its_restoration() {
        let u = Image::grey(
            200,
            40,
            (0..200 * 40)
                .map(|i| (((i % 200) as f32) * 0.3).sin() * 50.0 + 100.0 + (i / 200) as f32)
                .collect(),
        )
        .unwrap();
        for direction in [Direction::Rows, Direction::Columns] {
            let u = match direction {
                Direction::Rows => u.clone(),
                Direction::Columns => u.transpose(),
            };
            let cfg = SimulationConfig {
                code: agrawal(),
                velocity: 1.0,
                kind: ShutterKind::Numerical,
                snr: 100.0,
                seed: 1,
                direction,
                boundary: Boundary::Mirror,
                filter: Filter::Inverse,
                margin: None,
                interior: Some(0),
            };
            let sim = simulate(&u, &cfg).unwrap();
            let k = display_scale(&cfg.code).unwrap() as f32;
            let view = sim
                .expected
                .map_planes(|p| p.iter().map(|v| v * k).collect())
                .unwrap();
            let mut d = DeblurConfig::new(cfg.code.clone(), 1.0);
            d.direction = direction;
            d.boundary = cfg.boundary;
            let out = deblur(&view, &d).unwrap();
            assert_eq!(out.margin, sim.margin);
            let worst = out
                .image
                .plane(0)
                .iter()
                .zip(sim.restored_noiseless.plane(0))
                .map(|(a, b)| (a - b).abs())
                .fold(0.0f32, f32::max);
            assert!(worst < 1e-3, "{direction:?}: {worst}");
        }
    }
}
