//! NUC in the radiometric chain: correct the raw counts, then convert to temperatures.
//!
//! The non-uniformity is a property of the detector's readout: every column (or row) reads
//! the incident radiance through its own transfer function, `o(i,j) = φ_j(u(i,j))` (thesis
//! Part II, I.1), and the raw counts `o` are what that model describes. A temperature is a
//! nonlinear function of the count (Planck's law, [`photonlab_io::radiometry`]), so the
//! same column offset of `δ` counts is a temperature offset that changes with the scene
//! temperature (a hot pixel's stripe is smaller in °C than a cold pixel's). The stripes of a
//! temperature image computed from striped counts are therefore no longer what MIRE's or the
//! TV-line correction's model assumes, and the denoiser's noise level is in counts too. This
//! module applies a correction to the counts and only then converts them, so the correction
//! works on the data its model is about; the test below measures the difference.

use crate::video_stream::FrameConsumer;
use photonlab_core::{Image, SampleFormat};
use photonlab_io::flir::FlirFile;
use photonlab_io::radiometry::{
    counts_to_temperature, Calibration, TemperatureOptions, Temperatures, UsedParameters,
};
use photonlab_io::stream::StreamError;
use photonlab_io::Loaded;
use photonlab_nuc::video::CorrectedFrame;
use photonlab_nuc::{NucError, Result};
use std::collections::VecDeque;
use std::sync::mpsc::{channel, Receiver};

/// A corrected thermal frame: the corrected counts and their temperatures.
#[derive(Clone, Debug)]
pub struct CorrectedTemperatures {
    /// The counts after the correction (not rounded: fractional counts carry information).
    pub counts: Image,
    /// The temperatures of the corrected counts, with the parameters used.
    pub temperatures: Temperatures,
}

/// What a temperature image holds, for reports (`--json` of `ir temperature` and of
/// `nuc --temperature`, the Python results): unit, parameters used, range of the finite
/// pixels, undefined (NaN) pixels.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct TemperatureReport {
    /// Unit of the temperatures.
    pub unit: photonlab_io::radiometry::TemperatureUnit,
    /// The object parameters actually used.
    pub parameters: UsedParameters,
    /// Lowest finite temperature.
    pub min: Option<f64>,
    /// Highest finite temperature.
    pub max: Option<f64>,
    /// Pixels where the model is undefined (written as NaN).
    pub undefined_pixels: usize,
}

impl TemperatureReport {
    /// The report of `t`.
    ///
    /// ```
    /// use photonlab_io::flir::read_flir;
    /// use photonlab_io::radiometry::counts_to_temperature;
    /// use photonlab_app::thermal::TemperatureReport;
    /// let f = read_flir(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/infrared/flir_t420.fff").as_ref())?;
    /// let t = counts_to_temperature(&f.counts, f.calibration()?, &Default::default())?;
    /// let r = TemperatureReport::of(&t);
    /// let (lo, hi) = t.finite_range().unwrap();
    /// assert_eq!((r.min, r.max), (Some(f64::from(lo)), Some(f64::from(hi))));
    /// assert_eq!(r.undefined_pixels, t.undefined_pixels);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn of(t: &Temperatures) -> Self {
        let range = t.finite_range();
        TemperatureReport {
            unit: t.unit,
            parameters: t.parameters.clone(),
            min: range.map(|(lo, _)| f64::from(lo)),
            max: range.map(|(_, hi)| f64::from(hi)),
            undefined_pixels: t.undefined_pixels,
        }
    }
}

/// Corrects the raw `counts` with `correct` (e.g. `|c| mire(c, &cfg).map(|r| r.image)`), then
/// converts the corrected counts to temperatures with `cal` and the overrides of `opts`.
///
/// The calibration and options are validated before the correction runs, so a bad emissivity
/// fails at once rather than after a long ADMIRE.
///
/// ```
/// use photonlab_io::radiometry::{Calibration, TemperatureOptions};
/// use photonlab_core::Image;
/// use photonlab_nuc::{tv_line_correction, Axis};
/// use photonlab_app::thermal::correct_then_temperature;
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
    photonlab_io::radiometry::RadiometricModel::new(cal, opts)?;
    let corrected = correct(counts)?;
    let temperatures = counts_to_temperature(&corrected, cal, opts)?;
    Ok(CorrectedTemperatures {
        counts: corrected,
        temperatures,
    })
}

/// Places a calibration error of the core ([`photonlab_core::CoreError::BadCalibration`]) in
/// its file and frame; every other error is returned unchanged.
///
/// ```
/// use photonlab_app::thermal::correct_then_temperature;
/// use photonlab_io::radiometry::{Calibration, TemperatureOptions};
/// let mut cal = Calibration::example_t420();
/// cal.planck_r1 = 0.0;
/// let counts = photonlab_core::Image::constant(4, 4, 18000.0)?;
/// let e = correct_then_temperature(&counts, &cal, &TemperatureOptions::default(), |c| Ok(c.clone()))
///     .unwrap_err();
/// let e = photonlab_app::thermal::in_file(e, "f.seq".as_ref(), Some(2));
/// assert!(e.to_string().starts_with("f.seq frame 2: the calibration's planck_r1 is 0"), "{e}");
/// # Ok::<(), photonlab_core::CoreError>(())
/// ```
pub fn in_file(e: NucError, path: &std::path::Path, frame: Option<usize>) -> NucError {
    match e {
        NucError::Core(c) => NucError::Core(c.in_file(path, frame)),
        other => other,
    }
}

/// The frames of a FLIR sequence (e.g. [`photonlab_io::flir::FlirSequence::frames`]) as raw counts
/// for [`crate::video_stream::correct_stream`], each frame's calibration sent in order to the
/// returned receiver, for a [`TemperatureConsumer`]: video NUC corrects the counts and the
/// consumer converts every corrected frame with its own frame's calibration.
///
/// A frame without calibration ends the stream with [`photonlab_core::CoreError::NoCalibration`].
///
/// ```
/// use photonlab_io::flir::read_flir;
/// use photonlab_app::thermal::calibrated_frames;
/// let p = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/infrared/flir_t420.fff");
/// let frames = (0..3).map(|_| read_flir(p.as_ref()));
/// let (counts, calibrations) = calibrated_frames(frames);
/// let counts: Vec<_> = counts.collect::<Result<_, _>>().unwrap();
/// assert_eq!(counts.len(), 3);
/// assert_eq!(calibrations.try_iter().count(), 3); // one calibration per frame, in order
/// ```
pub fn calibrated_frames<I>(
    frames: I,
) -> (
    impl Iterator<Item = std::result::Result<Loaded, StreamError>> + Send,
    Receiver<Calibration>,
)
where
    I: Iterator<Item = photonlab_core::Result<FlirFile>> + Send,
{
    let (tx, rx) = channel();
    let mut failed = false;
    let source = frames.map_while(move |f| {
        if failed {
            return None;
        }
        let item = f.and_then(|f| {
            let cal = f.calibration()?.clone();
            // The receiver outlives the stream in correct use; a dropped one only loses
            // the conversion, which the consumer then reports.
            let _ = tx.send(cal);
            Ok(Loaded {
                image: f.counts,
                format: SampleFormat::U16,
            })
        });
        failed = item.is_err();
        Some(item.map_err(StreamError::from))
    });
    (source, rx)
}

/// A [`FrameConsumer`] that converts every corrected frame (counts) to temperatures with the
/// calibration of the same input frame (from [`calibrated_frames`]) and hands float32
/// temperature frames to `inner`.
pub struct TemperatureConsumer<C> {
    inner: C,
    calibrations: Receiver<Calibration>,
    waiting: VecDeque<Calibration>,
    options: TemperatureOptions,
    /// The parameters used for each frame, in order.
    pub parameters: Vec<UsedParameters>,
    /// Undefined (NaN) pixels of each frame.
    pub undefined_pixels: Vec<usize>,
}

impl<C: FrameConsumer> TemperatureConsumer<C> {
    /// Wraps `inner`; `calibrations` is the receiver of [`calibrated_frames`].
    ///
    /// ```
    /// use photonlab_io::{flir::read_flir, Loaded};
    /// use photonlab_app::thermal::{calibrated_frames, TemperatureConsumer};
    /// use photonlab_nuc::video::{CorrectedFrame, VideoConfig};
    /// use photonlab_app::video_stream::{correct_stream, FrameConsumer};
    /// /// Keeps the hottest pixel of every frame it is handed.
    /// struct Hottest(Vec<f32>);
    /// impl FrameConsumer for Hottest {
    ///     fn start(&mut self, _: &Loaded) -> photonlab_nuc::Result<()> { Ok(()) }
    ///     fn frame(&mut self, f: &CorrectedFrame) -> photonlab_nuc::Result<()> {
    ///         self.0.push(f.image.plane(0).iter().copied().fold(f32::MIN, f32::max));
    ///         Ok(())
    ///     }
    /// }
    /// let p = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/infrared/flir_t420.fff");
    /// let (counts, cals) = calibrated_frames((0..2).map(|_| read_flir(p.as_ref())));
    /// let mut temps = TemperatureConsumer::new(Hottest(Vec::new()), cals, Default::default());
    /// let cfg = VideoConfig { window: 1, ..VideoConfig::default() };
    /// correct_stream(counts, cfg, &mut temps, &mut |_| {})?;
    /// let hottest = temps.into_inner().0;
    /// assert_eq!(hottest.len(), 2);
    /// assert!(hottest.iter().all(|&t| (20.0..60.0).contains(&t))); // °C, not counts
    /// # Ok::<(), photonlab_nuc::NucError>(())
    /// ```
    pub fn new(inner: C, calibrations: Receiver<Calibration>, options: TemperatureOptions) -> Self {
        TemperatureConsumer {
            inner,
            calibrations,
            waiting: VecDeque::new(),
            options,
            parameters: Vec::new(),
            undefined_pixels: Vec::new(),
        }
    }

    /// The wrapped consumer.
    ///
    /// ```
    /// use photonlab_app::thermal::TemperatureConsumer;
    /// use photonlab_app::video_stream::FrameConsumer;
    /// struct Nothing(u8);
    /// impl FrameConsumer for Nothing {
    ///     fn start(&mut self, _: &photonlab_io::Loaded) -> photonlab_nuc::Result<()> { Ok(()) }
    ///     fn frame(&mut self, _: &photonlab_nuc::video::CorrectedFrame) -> photonlab_nuc::Result<()> { Ok(()) }
    /// }
    /// let (_tx, rx) = std::sync::mpsc::channel();
    /// let c = TemperatureConsumer::new(Nothing(7), rx, Default::default());
    /// assert_eq!(c.into_inner().0, 7);
    /// ```
    pub fn into_inner(self) -> C {
        self.inner
    }

    fn next_calibration(&mut self) -> Result<Calibration> {
        if let Some(c) = self.waiting.pop_front() {
            return Ok(c);
        }
        self.calibrations.recv().map_err(|_| {
            photonlab_nuc::NucError::param("calibration", "a frame arrived without its calibration")
        })
    }
}

impl<C: FrameConsumer> FrameConsumer for TemperatureConsumer<C> {
    fn start(&mut self, first: &Loaded) -> Result<()> {
        // The inner consumer sees float temperatures of the first frame (its range sizes
        // previews); the calibration is kept for that frame's turn.
        let cal = self.next_calibration()?;
        let t = counts_to_temperature(&first.image, &cal, &self.options)
            .map_err(|e| NucError::Core(e.in_frame(0)))?;
        self.waiting.push_front(cal);
        self.inner.start(&Loaded {
            image: t.image,
            format: SampleFormat::F32,
        })
    }

    fn frame(&mut self, frame: &CorrectedFrame) -> Result<()> {
        let cal = self.next_calibration()?;
        let t = counts_to_temperature(&frame.image, &cal, &self.options)
            .map_err(|e| NucError::Core(e.in_frame(frame.index)))?;
        self.parameters.push(t.parameters);
        self.undefined_pixels.push(t.undefined_pixels);
        self.inner.frame(&CorrectedFrame {
            index: frame.index,
            image: t.image,
            s: frame.s,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use photonlab_io::radiometry::temperature_to_counts;
    use photonlab_nuc::{tv_line_correction, Axis};

    /// A scene from 0 °C (top) to 120 °C (bottom), the same in every column, seen through
    /// zero-mean column offsets in counts: the TV-line model exactly.
    fn striped_scene() -> (Image, Image, Calibration) {
        let cal = Calibration::example_t420();
        let (w, h) = (16usize, 64usize);
        let truth: Vec<f32> = (0..h)
            .flat_map(|y| std::iter::repeat_n(120.0 * y as f32 / (h - 1) as f32, w))
            .collect();
        let truth = Image::grey(w, h, truth).unwrap();
        let clean = temperature_to_counts(&truth, &cal, &TemperatureOptions::default()).unwrap();
        let offsets: Vec<f32> = (0..w)
            .map(|x| if x % 2 == 0 { 150.0 } else { -150.0 })
            .collect();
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
        // 150 counts are 1.0 °C at 0 °C and 0.4 °C at 120 °C on the T420 calibration, so
        // one offset per column in °C leaves stripes of a few tenths of a degree.
        assert!(
            wrong_err > 0.1,
            "temperatures first: max error {wrong_err} °C"
        );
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

    #[test]
    fn video_temperatures_use_each_frames_calibration() {
        use crate::video_stream::correct_stream;
        use photonlab_nuc::video::VideoConfig;
        struct Keep(Vec<Image>, Option<SampleFormat>);
        impl FrameConsumer for Keep {
            fn start(&mut self, first: &Loaded) -> Result<()> {
                self.1 = Some(first.format);
                Ok(())
            }
            fn frame(&mut self, f: &CorrectedFrame) -> Result<()> {
                self.0.push(f.image.clone());
                Ok(())
            }
        }
        let path = std::path::Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../assets/infrared/flir_t420.fff"
        ));
        let base = photonlab_io::flir::read_flir(path).unwrap();
        let frames: Vec<FlirFile> = [0.95, 0.6, 0.95]
            .iter()
            .map(|&e| {
                let mut f = base.clone();
                if let Some(c) = f.metadata.camera.as_mut() {
                    if let Some(k) = c.calibration.as_mut() {
                        k.emissivity = e;
                    }
                }
                f
            })
            .collect();
        let (source, rx) = calibrated_frames(frames.clone().into_iter().map(Ok));
        let cfg = VideoConfig {
            window: 0,
            ..VideoConfig::default()
        };
        let opts = TemperatureOptions::default();
        let mut tc = TemperatureConsumer::new(Keep(Vec::new(), None), rx, opts.clone());
        correct_stream(source, cfg, &mut tc, &mut |_| {}).unwrap();
        let params: Vec<f64> = tc.parameters.iter().map(|p| p.emissivity).collect();
        assert_eq!(params, vec![0.95, 0.6, 0.95]);
        let got = tc.into_inner();
        assert_eq!(got.1, Some(SampleFormat::F32));
        // Each frame: the video correction of its counts, converted with its own calibration.
        let mut plain = Keep(Vec::new(), None);
        let counts = frames.iter().map(|f| {
            Ok(Loaded {
                image: f.counts.clone(),
                format: SampleFormat::U16,
            })
        });
        correct_stream(counts, cfg, &mut plain, &mut |_| {}).unwrap();
        for (k, f) in frames.iter().enumerate() {
            let want = counts_to_temperature(&plain.0[k], f.calibration().unwrap(), &opts).unwrap();
            assert_eq!(max_error(&got.0[k], &want.image), 0.0, "frame {k}");
        }
        assert!(max_error(&got.0[0], &got.0[1]) > 1.0);
        // A frame without calibration stops the stream with an error.
        let mut bare = base.clone();
        bare.metadata.camera = None;
        let (source, rx) = calibrated_frames(vec![Ok(base.clone()), Ok(bare)].into_iter());
        let mut tc = TemperatureConsumer::new(Keep(Vec::new(), None), rx, opts);
        let e = correct_stream(source, VideoConfig::default(), &mut tc, &mut |_| {}).unwrap_err();
        assert!(e.to_string().contains("no radiometric calibration"), "{e}");
    }
}
