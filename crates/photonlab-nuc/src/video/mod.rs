//! Video NUC: streaming, flicker-free correction of infrared sequences (thesis Part II, the
//! temporal midway of Delon's scale-time equalisation).
//!
//! Each frame is corrected alone by MIRE (or ADMIRE), which removes the stripes without memory
//! and so without ghosts ([`ScalePolicy`] chooses its s). The per-frame contrast then
//! still jumps from frame to frame (camera gain jitter, a scale s that changes): the temporal
//! midway specifies frame t onto the Gaussian-weighted midway (mean of quantile functions) of
//! the global histograms of frames t−W..t+W (only t−W..t with `causal`). Specification is
//! monotone, so it changes no rank: the stripe correction and the contrast-invariant error of
//! every frame are untouched, and a sudden scene change is corrected in the very next frame.
//!
//! Memory: at most 2W+1 corrected frames are held, whatever the sequence length.

mod keys;
mod knots;
mod line_maps;
mod scale;
mod schedule;
mod sequence;
mod specify;
#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests;
mod window;

pub use knots::{is_scene_cut, quantile_knots, CUT_THRESHOLD, KNOTS, QUANTILE_SAMPLES};
pub use scale::{ScalePolicy, MAX_TRACKED_RADIUS, TRACKED_DEFAULT};
pub use sequence::simulate_sequence;
pub use specify::specify_by_knots;
pub use window::CorrectedFrame;

use crate::axis::Axis;
use crate::error::{NucError, Result};
use crate::mire::{MireContext, Scale};
use keys::KeyFrames;
use photonlab_core::Image;
use scale::Scaler;
use schedule::Caller;
use std::borrow::Cow;
use window::{Stage, Window};

/// Video NUC settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VideoConfig {
    /// Which lines carry their own transfer function.
    pub axis: Axis,
    /// The scan of the automatic scale.
    pub scan: Scale,
    /// How the scale is chosen along the sequence.
    pub policy: ScalePolicy,
    /// Half-width W of the temporal window (0 disables the temporal midway).
    pub window: usize,
    /// Only past frames (live streams): no latency.
    pub causal: bool,
    /// ADMIRE (with denoising) instead of MIRE.
    pub denoise: bool,
    /// Key-frame interval of the column maps: MIRE runs on every `map_every`-th frame (and
    /// on the first frame after a scene cut of the input), and the frames in between are
    /// corrected by the key frame's per-line maps (value → corrected value), one look-up per
    /// pixel, at the key frame's global scale, with the temporal midway's specification
    /// folded into the same look-up. 1 (the default) runs MIRE on every frame, the exact
    /// method; more is a documented approximation (docs/video.md, "Key-frame column maps"). At most
    /// [`MAX_MAP_EVERY`]; MIRE only (ADMIRE's scale changes from patch to patch). With a
    /// non-causal window, a key frame on schedule is taken up some pushes later: the next one
    /// at a fixed s, half-way to the next key frame for the scan (`map_every / 2` pushes, at
    /// most W, at least 1). Its push returns without waiting for its MIRE, which runs on a
    /// thread of its own when the caller is outside the rayon pool (the output is the same
    /// either way); the frames pushed until the take-up wait for its maps, and in the windows
    /// of the frames that leave meanwhile its quantile knots and theirs are provisional, those
    /// the previous key frame's maps give.
    pub map_every: usize,
}

impl VideoConfig {
    /// Checks every setting, naming the first bad one (what [`VideoCorrector::new`] does
    /// first, for front ends that validate before opening their outputs).
    ///
    /// ```
    /// use photonlab_nuc::video::VideoConfig;
    /// assert!(VideoConfig::default().validate().is_ok());
    /// let bad = VideoConfig { map_every: 2, denoise: true, ..VideoConfig::default() };
    /// assert!(bad.validate().unwrap_err().to_string().contains("map_every"));
    /// ```
    pub fn validate(&self) -> Result<()> {
        self.scan.scales()?;
        if let ScalePolicy::FixedFromFirst { frames: 0 } = self.policy {
            return Err(NucError::param(
                "s",
                "the scale must be chosen on at least one frame",
            ));
        }
        if let ScalePolicy::Given(s) = self.policy {
            Scale::Fixed(s).scales()?;
        }
        if !(1..=MAX_MAP_EVERY).contains(&self.map_every) {
            return Err(NucError::param(
                "map_every",
                format!(
                    "{}: use 1 (MIRE on every frame) to {MAX_MAP_EVERY} frames",
                    self.map_every
                ),
            ));
        }
        if self.map_every > 1 && self.denoise {
            return Err(NucError::param(
                "map_every",
                format!(
                    "{}: ADMIRE's scale changes from patch to patch, its correction is not one \
                     map per line: use 1 with `denoise`",
                    self.map_every
                ),
            ));
        }
        if self.window > 1000 {
            return Err(NucError::param(
                "window",
                format!("{}: at most 1000 frames each side", self.window),
            ));
        }
        Ok(())
    }
}

/// The largest key-frame interval [`VideoConfig::map_every`] accepts.
pub const MAX_MAP_EVERY: usize = 1000;

impl Default for VideoConfig {
    fn default() -> Self {
        VideoConfig {
            axis: Axis::Columns,
            scan: Scale::default(),
            policy: ScalePolicy::default(),
            window: 8,
            causal: false,
            denoise: false,
            map_every: 1,
        }
    }
}

/// The streaming corrector: push frames in order, collect the corrected ones.
#[derive(Debug)]
pub struct VideoCorrector {
    cfg: VideoConfig,
    /// Width, height and planes of the sequence's first frame.
    size: Option<(usize, usize, usize)>,
    /// MIRE's buffers (sorted lines, ranks, targets), kept from frame to frame.
    mire: MireContext,
    /// The scale of each frame.
    scaler: Scaler,
    /// The frames waiting for their temporal window.
    window: Window,
    /// [`VideoConfig::map_every`]: the state of the key frames.
    keys: KeyFrames,
    /// Where the pushes come from, and when (where a key frame's MIRE runs).
    caller: Caller,
}

impl VideoCorrector {
    /// A corrector for `cfg`.
    ///
    /// ```
    /// use photonlab_nuc::video::{ScalePolicy, VideoConfig, VideoCorrector};
    /// assert!(VideoCorrector::new(VideoConfig::default()).is_ok());
    /// let bad = VideoConfig { window: 5000, ..VideoConfig::default() };
    /// assert!(VideoCorrector::new(bad).unwrap_err().to_string().contains("window"));
    /// let never = VideoConfig { policy: ScalePolicy::FixedFromFirst { frames: 0 }, ..VideoConfig::default() };
    /// assert!(VideoCorrector::new(never).is_err());
    /// ```
    pub fn new(cfg: VideoConfig) -> Result<Self> {
        cfg.validate()?;
        Ok(VideoCorrector {
            cfg,
            size: None,
            mire: MireContext::new(),
            scaler: Scaler::new(cfg.axis, cfg.scan, cfg.policy, cfg.denoise)?,
            window: Window::new(cfg.window, cfg.causal),
            keys: KeyFrames::new(cfg.map_every, cfg.axis, cfg.window, cfg.causal),
            caller: Caller::default(),
        })
    }

    /// The frames MIRE corrected so far: the key frames with [`VideoConfig::map_every`] > 1
    /// (the others were corrected by their key frame's maps), every frame pushed otherwise.
    ///
    /// ```
    /// use photonlab_core::Image;
    /// use photonlab_nuc::video::{ScalePolicy, VideoConfig, VideoCorrector};
    /// let cfg = VideoConfig { map_every: 3, policy: ScalePolicy::Given(2.0), window: 0, ..VideoConfig::default() };
    /// let mut v = VideoCorrector::new(cfg)?;
    /// for k in 0..7 {
    ///     let img = Image::grey(16, 8, (0..128).map(|i| ((i * 7 + (i % 16) * 5 + k) % 40) as f32).collect())?;
    ///     v.push(&img)?;
    /// }
    /// assert_eq!(v.key_frames(), 3); // frames 0, 3 and 6
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn key_frames(&self) -> usize {
        if self.cfg.map_every > 1 {
            self.keys.count()
        } else {
            self.window.received()
        }
    }

    /// Full scans of the grid so far with [`ScalePolicy::Tracked`] (the other frames scanned
    /// only the scales near the previous s*).
    ///
    /// ```
    /// use photonlab_core::Image;
    /// use photonlab_nuc::video::{ScalePolicy, VideoConfig, VideoCorrector};
    /// let cfg = VideoConfig { policy: ScalePolicy::Tracked { radius: 2, refresh: 3 }, window: 0, ..VideoConfig::default() };
    /// let mut v = VideoCorrector::new(cfg)?;
    /// for k in 0..4 {
    ///     let img = Image::grey(16, 8, (0..128).map(|i| ((i * 7 + (i % 16) * 5 + k) % 40) as f32).collect())?;
    ///     v.push(&img)?;
    /// }
    /// // Frame 0 and frame 3 (every `refresh` frames) scanned the whole grid.
    /// assert_eq!(v.full_scans(), 2);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn full_scans(&self) -> usize {
        self.scaler.full_scans()
    }

    /// Frames pushed so far.
    ///
    /// ```
    /// use photonlab_core::Image;
    /// use photonlab_nuc::video::{VideoConfig, VideoCorrector};
    /// let mut v = VideoCorrector::new(VideoConfig { window: 2, ..VideoConfig::default() })?;
    /// let out = v.push(&Image::constant(8, 4, 3.0)?)?;
    /// assert_eq!((v.received(), out.len()), (1, 0)); // frame 0 waits for 2 future frames
    /// # Ok::<(), photonlab_nuc::NucError>(())
    /// ```
    pub fn received(&self) -> usize {
        self.window.received()
    }

    /// Corrects the next frame; returns the frames whose temporal window is now complete.
    ///
    /// ```
    /// use photonlab_core::Image;
    /// use photonlab_nuc::video::{VideoConfig, VideoCorrector};
    /// let mut v = VideoCorrector::new(VideoConfig { window: 1, ..VideoConfig::default() })?;
    /// let frame = |k: usize| Image::grey(8, 4, (0..32).map(|i| ((i * 5 + k) % 11) as f32).collect());
    /// assert!(v.push(&frame(0)?)?.is_empty());
    /// let ready = v.push(&frame(1)?)?; // frame 0's window (frames 0 and 1) is complete
    /// assert_eq!(ready.iter().map(|f| f.index).collect::<Vec<_>>(), vec![0]);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn push(&mut self, frame: &Image) -> Result<Vec<CorrectedFrame>> {
        // The frame's MIRE and the emitted frames' specifications are many parallel loops:
        // start them from a rayon worker (core::parallel).
        self.push_cow(Cow::Borrowed(frame))
    }

    /// [`Self::push`] of a frame the caller no longer needs: with
    /// [`VideoConfig::map_every`] > 1, a frame waiting for its key frame's maps keeps it
    /// instead of a copy (the streaming pipeline's case).
    ///
    /// ```
    /// use photonlab_core::Image;
    /// use photonlab_nuc::video::{ScalePolicy, VideoConfig, VideoCorrector};
    /// let cfg = VideoConfig { window: 0, map_every: 2, policy: ScalePolicy::Given(2.0), ..VideoConfig::default() };
    /// let (mut owned, mut borrowed) = (VideoCorrector::new(cfg)?, VideoCorrector::new(cfg)?);
    /// for k in 0..4 {
    ///     let f = Image::grey(16, 8, (0..128).map(|i| ((i * 7 + (i % 16) * 5 + k) % 40) as f32).collect())?;
    ///     let a = borrowed.push(&f)?;
    ///     let b = owned.push_owned(f)?;
    ///     assert_eq!(a[0].image, b[0].image); // the same frames either way
    /// }
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn push_owned(&mut self, frame: Image) -> Result<Vec<CorrectedFrame>> {
        self.push_cow(Cow::Owned(frame))
    }

    /// [`Self::push`] and [`Self::push_owned`]: decided outside the pool, corrected on a
    /// worker, the time it returned noted ([`Caller`]).
    fn push_cow(&mut self, frame: Cow<'_, Image>) -> Result<Vec<CorrectedFrame>> {
        self.before_push(Some(&frame))?;
        let out = photonlab_core::parallel::on_worker(|| self.push_on_worker(frame));
        self.caller.leave();
        out
    }

    /// What a push decides before it moves onto a worker: the frame's size against the
    /// sequence's, the input cut test of key frames, where the caller is (outside the rayon
    /// pool or on one of its workers, and whether it waited for this frame) and, outside, the
    /// wait for a running key frame's MIRE when this push takes it up (a blocking wait inside
    /// the pool could hold the very worker that MIRE needs). `frame` `None`: the end of the
    /// stream.
    fn before_push(&mut self, frame: Option<&Image>) -> Result<()> {
        self.caller.arrive();
        if let Some(frame) = frame {
            let size = (frame.width(), frame.height(), frame.channels());
            match self.size {
                None => self.size = Some(size),
                Some(s) if s != size => {
                    return Err(NucError::param(
                        "input",
                        format!(
                            "frame {} is {}x{}x{}, the sequence started with {}x{}x{}",
                            self.window.received(),
                            size.0,
                            size.1,
                            size.2,
                            s.0,
                            s.1,
                            s.2
                        ),
                    ))
                }
                _ => {}
            }
            if self.cfg.map_every > 1 {
                self.keys.test_cut_early(frame);
            }
        }
        if self
            .keys
            .take_up_now(frame.is_none(), self.window.received())
        {
            self.keys.wait(&mut self.mire)?;
        }
        Ok(())
    }

    fn push_on_worker(&mut self, frame: Cow<'_, Image>) -> Result<Vec<CorrectedFrame>> {
        // A key frame's MIRE, done meanwhile on its thread (or on its own push): taken up
        // on schedule, before this frame needs its maps or becomes a key frame itself.
        if self.keys.take_up_now(false, self.window.received()) {
            self.keys.join(&mut self.mire, &mut self.window)?;
        }
        let (stage, s, provisional) = if self.cfg.map_every > 1 {
            let index = self.window.received();
            self.keys
                .correct(frame, index, &mut self.scaler, &mut self.mire, &self.caller)?
        } else {
            let (image, s) = self.scaler.correct(&mut self.mire, &frame)?;
            (Stage::Corrected(image), s, None)
        };
        self.window.push(stage, s, provisional);
        self.window.ready()
    }

    /// Flushes the frames still waiting for their future neighbours (end of the stream).
    ///
    /// ```
    /// use photonlab_core::Image;
    /// use photonlab_nuc::video::{VideoConfig, VideoCorrector};
    /// let mut v = VideoCorrector::new(VideoConfig { window: 3, ..VideoConfig::default() })?;
    /// for k in 0..2 {
    ///     v.push(&Image::grey(8, 4, (0..32).map(|i| ((i * 3 + k) % 7) as f32).collect())?)?;
    /// }
    /// let rest = v.finish()?; // the end of the stream: nobody waits for the future any more
    /// assert_eq!(rest.iter().map(|f| f.index).collect::<Vec<_>>(), vec![0, 1]);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn finish(&mut self) -> Result<Vec<CorrectedFrame>> {
        self.before_push(None)?;
        photonlab_core::parallel::on_worker(|| {
            self.keys.join(&mut self.mire, &mut self.window)?;
            self.window.flush()
        })
    }
}
