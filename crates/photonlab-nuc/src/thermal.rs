//! NUC in the radiometric chain: correct the raw counts, then convert to temperatures.
//!
//! The non-uniformity is a property of the detector's readout: every column (or row) reads
//! the incident radiance through its own transfer function, `o(i,j) = φ_j(u(i,j))` (thesis
//! Part II, I.1), and the raw counts `o` are what that model describes. A temperature is a
//! nonlinear function of the count (Planck's law, [`photonlab_core::radiometry`]), so the
//! same column offset of `δ` counts is a temperature offset that changes with the scene
//! temperature (a hot pixel's stripe is smaller in °C than a cold pixel's). The stripes of a
//! temperature image computed from striped counts are therefore no longer what MIRE's or the
//! TV-line correction's model assumes, and the denoiser's noise level is in counts too. This
//! module applies a correction to the counts and only then converts them, so the correction
//! works on the data its model is about; the test below measures the difference.

use crate::error::Result;
use photonlab_core::radiometry::{
    counts_to_temperature, Calibration, TemperatureOptions, Temperatures,
};
use photonlab_core::Image;

/// A corrected thermal frame: the corrected counts and their temperatures.
#[derive(Clone, Debug)]
pub struct CorrectedTemperatures {
    /// The counts after the correction (not rounded: fractional counts carry information).
    pub counts: Image,
    /// The temperatures of the corrected counts, with the parameters used.
    pub temperatures: Temperatures,
}

/// Corrects the raw `counts` with `correct` (e.g. `|c| mire(c, &cfg).map(|r| r.image)`), then
/// converts the corrected counts to temperatures with `cal` and the overrides of `opts`.
///
/// The calibration and options are validated before the correction runs, so a bad emissivity
/// fails at once rather than after a long ADMIRE.
///
/// ```
/// use photonlab_core::radiometry::{Calibration, TemperatureOptions};
/// use photonlab_core::Image;
/// use photonlab_nuc::{thermal::correct_then_temperature, tv_line_correction, Axis};
/// let counts = Image::grey(4, 2, vec![18000., 18100., 18000., 18100., 18010., 18110., 18010., 18110.])?;
/// let r = correct_then_temperature(&counts, &Calibration::example_t420(), &TemperatureOptions::default(),
///     |c| tv_line_correction(c, Axis::Columns))?;
/// // The alternating column offset is gone from the counts, hence from the temperatures.
/// assert!((r.counts.get(0, 0, 0) - r.counts.get(0, 1, 0)).abs() < 1e-3);
/// assert!((r.temperatures.image.get(0, 0, 0) - r.temperatures.image.get(0, 1, 0)).abs() < 1e-4);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn correct_then_temperature<F>(
    counts: &Image,
    cal: &Calibration,
    opts: &TemperatureOptions,
    correct: F,
) -> Result<CorrectedTemperatures>
where
    F: FnOnce(&Image) -> Result<Image>,
{
    // Validate the radiometric parameters first (cheap), so that errors come before work.
    photonlab_core::radiometry::RadiometricModel::new(cal, opts)?;
    let corrected = correct(counts)?;
    let temperatures = counts_to_temperature(&corrected, cal, opts)?;
    Ok(CorrectedTemperatures {
        counts: corrected,
        temperatures,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{tv_line_correction, Axis};
    use photonlab_core::radiometry::temperature_to_counts;

    /// A scene from 0 °C (top) to 120 °C (bottom), the same in every column, seen through
    /// zero-mean column offsets in counts: the TV-line model exactly.
    fn striped_scene() -> (Image, Image, Calibration) {
        let cal = Calibration::example_t420();
        let (w, h) = (16usize, 64usize);
        let truth: Vec<f32> = (0..h)
            .flat_map(|y| std::iter::repeat(120.0 * y as f32 / (h - 1) as f32).take(w))
            .collect();
        let truth = Image::grey(w, h, truth).unwrap();
        let clean = temperature_to_counts(&truth, &cal, &TemperatureOptions::default()).unwrap();
        let offsets: Vec<f32> = (0..w).map(|x| if x % 2 == 0 { 150.0 } else { -150.0 }).collect();
        let striped: Vec<f32> = clean
            .plane(0)
            .iter()
            .enumerate()
            .map(|(i, v)| v + offsets[i % w])
            .collect();
        let striped = Image::grey(w, h, striped).unwrap();
        (truth, striped, cal)
    }

    fn max_error(a: &Image, b: &Image) -> f32 {
        a.plane(0)
            .iter()
            .zip(b.plane(0))
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f32::max)
    }

    #[test]
    fn correcting_counts_recovers_the_scene_and_destriping_temperatures_does_not() {
        let (truth, striped, cal) = striped_scene();
        let opts = TemperatureOptions::default();
        let right = correct_then_temperature(&striped, &cal, &opts, |c| {
            tv_line_correction(c, Axis::Columns)
        })
        .unwrap();
        let right_err = max_error(&right.temperatures.image, &truth);
        // The wrong order: temperatures of striped counts, then the same correction.
        let t_striped = counts_to_temperature(&striped, &cal, &opts).unwrap();
        let wrong = tv_line_correction(&t_striped.image, Axis::Columns).unwrap();
        let wrong_err = max_error(&wrong, &truth);
        assert!(right_err < 0.01, "counts first: max error {right_err} °C");
        // 150 counts are ~0.9 °C at 0 °C and ~0.3 °C at 120 °C on the T420 calibration, so
        // one offset per column in °C leaves stripes of a few tenths of a degree.
        assert!(wrong_err > 0.1, "temperatures first: max error {wrong_err} °C");
    }

    #[test]
    fn bad_parameters_fail_before_the_correction_runs() {
        let (_, striped, cal) = striped_scene();
        let opts = TemperatureOptions {
            emissivity: Some(0.0),
            ..Default::default()
        };
        let mut ran = false;
        let e = correct_then_temperature(&striped, &cal, &opts, |c| {
            ran = true;
            Ok(c.clone())
        })
        .unwrap_err();
        assert!(!ran);
        assert!(e.to_string().contains("emissivity"), "{e}");
    }
}
