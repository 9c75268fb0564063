//! Video NUC: streaming, flicker-free correction of infrared sequences (thesis Part II, the
//! temporal midway of Delon's scale-time equalisation).
//!
//! Each frame is corrected alone by MIRE (or ADMIRE), which removes the stripes without memory
//! and so without ghosts. The per-frame contrast then still jumps from frame to frame (camera
//! gain jitter, a scale s that changes): the temporal midway specifies frame t onto the
//! Gaussian-weighted midway (mean of quantile functions) of the global histograms of frames
//! t−W..t+W (only t−W..t with `causal`). Specification is monotone, so it changes no rank:
//! the stripe correction and the contrast-invariant error of every frame are untouched, and a
//! sudden scene change is corrected in the very next frame.
//!
//! Memory: at most 2W+1 corrected frames are held, whatever the sequence length.

use crate::admire::{admire, AdmireConfig};
use crate::error::{NucError, Result};
use line_maps::{Affine, LineMaps};
use crate::mire::{MireContext, Scale};
use specify::KnotMap;
use crate::axis::Axis;
use photonlab_core::Image;
use std::borrow::Cow;
use std::collections::VecDeque;

pub use specify::specify_by_knots;

mod keys;
pub(crate) mod line_maps;
mod specify;
use keys::{mapped_knots, mire_once, KeyFrames};

/// Number of quantile knots of a frame's global histogram.
pub const KNOTS: usize = 1025;
/// Samples of a frame used for its quantile knots (a regular subsample of larger frames).
pub const QUANTILE_SAMPLES: usize = 1 << 14;

/// How the MIRE scale is chosen along the sequence.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ScalePolicy {
    /// The automatic scan on every frame.
    PerFrame,
    /// The automatic scan on the first `frames` frames; the median s* is then reused (the
    /// fast path: one sort and one weighted sum per column and frame).
    FixedFromFirst {
        /// Frames scanned before the scale is frozen.
        frames: usize,
    },
    /// A given scale for every frame.
    Given(f64),
    /// The automatic scan on every frame, tracked in time: only the scales within `radius`
    /// steps of the previous frame's s* are scanned (and s = 0, the identity of the margin
    /// rule). The whole grid is scanned on the first frame, every `refresh` frames (0:
    /// never on schedule), after a scene cut of the input ([`is_scene_cut`] on the input
    /// frames), and whenever the least TV-line of the local window lies on one of its inner
    /// edges (the minimum may then lie beyond). Every scanned TV-line is the value of the full
    /// scan, so the frame is the [`ScalePolicy::PerFrame`] frame bit for bit whenever
    /// TV-line(MIRE_s) is unimodal along the grid (then an interior minimum of a window is
    /// the global one); otherwise it is an approximation (README, "Video NUC": measured
    /// max |Δ|). With `denoise` (ADMIRE has its own scan) it is [`ScalePolicy::PerFrame`].
    Tracked {
        /// Grid steps scanned each side of the previous s*.
        radius: usize,
        /// Frames between scheduled full scans (0: only at the start, cuts and edges).
        refresh: usize,
    },
}

/// The tracked policy of the CLI's `--s tracked`: two steps each side, a full scan every 30
/// frames.
pub const TRACKED_DEFAULT: ScalePolicy = ScalePolicy::Tracked {
    radius: 2,
    refresh: 30,
};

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
    /// method; more is a documented approximation (README, "Key-frame column maps": its
    /// measured RMSE^CI and difference to MIRE). At most [`MAX_MAP_EVERY`]; MIRE only
    /// (ADMIRE's scale changes from patch to patch). With a non-causal window, a key frame on
    /// schedule is taken up some pushes later: the next one at a fixed s, half-way to the next
    /// key frame for the scan (`map_every / 2` pushes, at most W, at least 1). Its push returns
    /// without waiting for its MIRE, which runs on a thread of its own when the caller is
    /// outside the rayon pool (the output is the same either way); the frames pushed until the
    /// take-up wait for its maps, and in the windows of the frames that leave meanwhile its
    /// quantile knots and theirs are provisional, those the previous key frame's maps give.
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
            policy: ScalePolicy::PerFrame,
            window: 8,
            causal: false,
            denoise: false,
            map_every: 1,
        }
    }
}

/// One corrected frame.
#[derive(Clone, Debug)]
pub struct CorrectedFrame {
    /// Position in the sequence (0-based).
    pub index: usize,
    /// The corrected frame.
    pub image: Image,
    /// The MIRE scale used.
    pub s: f64,
}

struct Pending {
    index: usize,
    /// The frame corrected alone; taken when the frame is emitted (only its knots stay).
    frame: Option<Stage>,
    /// Quantile knots of each plane.
    knots: Vec<Vec<f32>>,
    s: f64,
    /// A scene cut lies between the previous frame and this one.
    cut_before: bool,
}

/// A frame corrected alone, or waiting for its key frame's maps (`map_every`): those are
/// applied when the frame leaves, together with its temporal-midway specification (one
/// look-up per pixel, [`line_maps::LineMaps::apply_at`]).
enum Stage {
    Corrected(Image),
    Mapped {
        input: Image,
        /// The key frame's maps, one per plane.
        maps: std::sync::Arc<Vec<LineMaps>>,
        /// This frame brought to the key frame's global scale.
        to_key: Affine,
    },
    /// A key frame taken up some pushes later ([`keys::Running`]); until then its knots are
    /// provisional.
    Running,
    /// A frame pushed after a key frame still running ([`keys::Running`]): mapped by that key
    /// frame's maps once it is taken up; until then its knots are provisional (those the
    /// previous key frame's maps give it).
    Waiting {
        input: Image,
        /// This frame brought to the running key frame's global scale.
        to_key: Affine,
    },
}

impl Stage {
    /// The quantile knots of each plane of the corrected frame: for a mapped frame, of its
    /// subsample's mapped values (the knots [`quantile_knots`] gives on the mapped frame,
    /// bit for bit, without mapping the whole frame first).
    fn knots(&self) -> Vec<Vec<f32>> {
        match self {
            Stage::Corrected(image) => image_knots(image),
            Stage::Mapped {
                input,
                maps,
                to_key,
            } => mapped_knots(input, maps, *to_key),
            // Their provisional knots are made where they start.
            Stage::Running | Stage::Waiting { .. } => Vec::new(),
        }
    }
}

/// The streaming corrector: push frames in order, collect the corrected ones.
#[derive(Debug)]
pub struct VideoCorrector {
    cfg: VideoConfig,
    frozen: Option<f64>,
    first_scales: Vec<f64>,
    buffer: VecDeque<PendingBox>,
    received: usize,
    emitted: usize,
    size: Option<(usize, usize, usize)>,
    last_knots: Option<Vec<f32>>,
    /// MIRE's buffers (sorted lines, ranks, targets), kept from frame to frame.
    mire: MireContext,
    /// The scan's grid (`cfg.scan.scales()`).
    grid: Vec<f64>,
    /// [`ScalePolicy::Tracked`]: the state of the tracked scan.
    track: Track,
    /// [`VideoConfig::map_every`]: the state of the key frames.
    keys: KeyFrames,
    /// Scheduled key frames take provisional knots and their MIRE is taken up some pushes
    /// later ([`keys::Running`]); the tests compare with `false`, every key frame corrected on its
    /// own push.
    background_keys: bool,
    /// The last push came from outside the rayon pool ([`keys::Running`]: MIRE on a thread).
    caller_outside_pool: bool,
    /// When the last push returned.
    returned: Option<std::time::Instant>,
    /// The last push came [`CALLER_WAITED`] or more after the one before returned (a
    /// camera's frame period), not at once (frames read ahead from a file): where a key
    /// frame's scan runs ([`keys::Running`]; the output is the same either way).
    caller_waited: bool,
}

/// The time between pushes above which the caller counts as waiting for its frames (a camera
/// at up to ~300 fps) rather than pushing them back to back.
const CALLER_WAITED: std::time::Duration = std::time::Duration::from_millis(2);

/// The state of [`ScalePolicy::Tracked`] between frames.
#[derive(Debug, Default)]
struct Track {
    /// Grid index of the previous frame's s*.
    prev: Option<usize>,
    /// Frames since the last full scan.
    since_full: usize,
    /// Quantile knots of the previous input frame (cut detection).
    input_knots: Option<Vec<f32>>,
    /// Full scans so far.
    full_scans: usize,
}

/// Boxed pending frame (keeps `VideoCorrector: Debug` cheap).
struct PendingBox(Box<Pending>);

impl std::fmt::Debug for PendingBox {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "frame {}", self.0.index)
    }
}

/// The quantile knots of `plane` at levels i/(KNOTS−1), from a regular subsample.
///
/// ```
/// use photonlab_nuc::video::{quantile_knots, KNOTS};
/// let plane: Vec<f32> = (0..=1024).map(|i| i as f32).collect(); // 0, 1, ..., 1024
/// let q = quantile_knots(&plane);
/// assert_eq!(q.len(), KNOTS);
/// assert_eq!((q[0], q[512], q[KNOTS - 1]), (0.0, 512.0, 1024.0));
/// assert!(q.windows(2).all(|w| w[0] <= w[1])); // a quantile function
/// ```
pub fn quantile_knots(plane: &[f32]) -> Vec<f32> {
    let step = sample_step(plane.len());
    knots_of_sample(plane.iter().step_by(step).copied().collect())
}

/// The step of the regular subsample of [`quantile_knots`] (at most [`QUANTILE_SAMPLES`]).
fn sample_step(len: usize) -> usize {
    len.div_ceil(QUANTILE_SAMPLES).max(1)
}

/// The [`KNOTS`] quantile knots of a subsample.
fn knots_of_sample(mut sample: Vec<f32>) -> Vec<f32> {
    sample.sort_unstable_by(f32::total_cmp);
    let n = sample.len();
    (0..KNOTS)
        .map(|i| {
            let t = i as f64 / (KNOTS - 1) as f64 * (n - 1) as f64;
            let k = t.floor() as usize;
            let f = (t - k as f64) as f32;
            if k + 1 < n {
                sample[k] * (1.0 - f) + sample[k + 1] * f
            } else {
                sample[n - 1]
            }
        })
        .collect()
}

/// The quantile knots of each plane of `image`.
fn image_knots(image: &Image) -> Vec<Vec<f32>> {
    (0..image.channels())
        .map(|c| quantile_knots(image.plane(c)))
        .collect()
}

/// Whether `frame` starts another scene than the input frame whose knots `prev` holds;
/// `prev` then holds `frame`'s (the input cut test of the tracked scan and of key frames).
fn input_cut(prev: &mut Option<Vec<f32>>, frame: &Image) -> bool {
    let knots = quantile_knots(frame.plane(0));
    let cut = prev.as_ref().is_some_and(|p| is_scene_cut(p, &knots));
    *prev = Some(knots);
    cut
}

/// The shape distance above which two consecutive frames are different scenes.
pub const CUT_THRESHOLD: f32 = 0.15;

/// Whether two consecutive frames (quantile knots) belong to different scenes.
///
/// Camera gain and offset jitter change a histogram affinely; a scene change changes its
/// shape. Both quantile functions are standardised (median removed, divided by the 10–90%
/// spread) and compared in L¹ (the Wasserstein-1 distance of the standardised histograms);
/// a spread that changes by more than 1.5x also counts as a cut.
///
/// ```
/// use photonlab_nuc::video::{is_scene_cut, quantile_knots};
/// let frame: Vec<f32> = (0..4096).map(|i| ((i * 37) % 1000) as f32).collect();
/// // The same scene through another camera gain and offset: not a cut.
/// let brighter: Vec<f32> = frame.iter().map(|v| 1.2 * v + 40.0).collect();
/// assert!(!is_scene_cut(&quantile_knots(&frame), &quantile_knots(&brighter)));
/// // A histogram of another shape (two objects, one cold, one hot): a cut.
/// let other: Vec<f32> = frame.iter().map(|&v| if v >= 600.0 { 999.0 } else { 0.0 }).collect();
/// assert!(is_scene_cut(&quantile_knots(&frame), &quantile_knots(&other)));
/// ```
pub fn is_scene_cut(prev: &[f32], next: &[f32]) -> bool {
    let n = prev.len();
    let stats = |q: &[f32]| (q[n / 2], q[n * 9 / 10] - q[n / 10]);
    let ((m0, s0), (m1, s1)) = (stats(prev), stats(next));
    if s0 <= 0.0 || s1 <= 0.0 {
        return (s0 <= 0.0) != (s1 <= 0.0);
    }
    if s0.max(s1) > 1.5 * s0.min(s1) {
        return true;
    }
    let w1 = prev
        .iter()
        .zip(next)
        .map(|(a, b)| ((a - m0) / s0 - (b - m1) / s1).abs())
        .sum::<f32>()
        / n as f32;
    w1 > CUT_THRESHOLD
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
            frozen: match cfg.policy {
                ScalePolicy::Given(s) => Some(s),
                _ => None,
            },
            first_scales: Vec::new(),
            buffer: VecDeque::new(),
            received: 0,
            emitted: 0,
            size: None,
            last_knots: None,
            mire: MireContext::new(),
            grid: cfg.scan.scales()?,
            track: Track::default(),
            keys: KeyFrames::default(),
            background_keys: true,
            caller_outside_pool: false,
            returned: None,
            caller_waited: true,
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
            self.keys.count
        } else {
            self.received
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
        self.track.full_scans
    }

    /// MIRE of `frame` with the tracked scan of [`ScalePolicy::Tracked`].
    fn mire_tracked(
        &mut self,
        frame: &Image,
        radius: usize,
        refresh: usize,
    ) -> Result<(Image, f64)> {
        let axis = self.cfg.axis;
        // The rules of MireConfig::default(), as the per-frame scan.
        let rule = crate::mire::IdentityRule::DEFAULT;
        MireContext::check_scan(frame, axis, rule)?;
        let cut = input_cut(&mut self.track.input_knots, frame);
        let n = self.grid.len();
        self.mire.rank(frame, axis);
        let tv_before = crate::mire::tv_line(frame, axis);
        let scheduled = refresh > 0 && self.track.since_full + 1 >= refresh;
        let local = match self.track.prev {
            Some(p) if !cut && !scheduled && 2 * radius + 1 < n => {
                let (lo, hi) = (p.saturating_sub(radius), (p + radius).min(n - 1));
                // s = 0 first (the margin rule needs the identity), then the window.
                let idx: Vec<usize> = (lo > 0).then_some(0).into_iter().chain(lo..=hi).collect();
                let scales: Vec<f64> = idx.iter().map(|&i| self.grid[i]).collect();
                let tv = self.mire.scan_ranked(tv_before, &scales);
                // The window's own least TV-line (ties to the smaller scale).
                let first = usize::from(lo > 0);
                let mut j = first;
                for k in first..tv.len() {
                    if tv[k].1 < tv[j].1 {
                        j = k;
                    }
                }
                let at = idx[j];
                let on_inner_edge = (at == lo && lo > 0) || (at == hi && hi < n - 1);
                Some((on_inner_edge, idx, tv))
            }
            _ => None,
        };
        let tv_by_s = match local {
            Some((false, _, tv)) => {
                self.track.since_full += 1;
                tv
            }
            other => {
                // The whole grid; the scales the window scanned keep their (identical) values.
                self.track.since_full = 0;
                self.track.full_scans += 1;
                let (done, tv) = other.map(|(_, i, t)| (i, t)).unwrap_or_default();
                let missing: Vec<f64> = (0..n)
                    .filter(|i| !done.contains(i))
                    .map(|i| self.grid[i])
                    .collect();
                let rest = self.mire.scan_ranked(tv_before, &missing);
                let mut all: Vec<(f64, f64)> = done
                    .iter()
                    .map(|&i| self.grid[i])
                    .zip(tv.into_iter().map(|p| p.1))
                    .chain(rest)
                    .collect();
                all.sort_by(|a, b| a.0.total_cmp(&b.0));
                all
            }
        };
        let r = self
            .mire
            .choose_and_render(frame, axis, rule, tv_before, tv_by_s)?;
        self.track.prev = self.grid.iter().position(|&s| s == r.s_star);
        Ok((r.image, r.s_star))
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
        self.received
    }

    fn correct_alone(&mut self, frame: &Image) -> Result<(Image, f64)> {
        let scale = match self.frozen {
            Some(s) => Scale::Fixed(s),
            None => self.cfg.scan,
        };
        let (image, s) = if self.cfg.denoise {
            let r = admire(
                frame,
                &AdmireConfig {
                    axis: self.cfg.axis,
                    scale,
                    ..AdmireConfig::default()
                },
            )?;
            (r.image, r.s_star)
        } else if let (ScalePolicy::Tracked { radius, refresh }, None) =
            (self.cfg.policy, self.frozen)
        {
            self.mire_tracked(frame, radius, refresh)?
        } else {
            mire_once(&mut self.mire, frame, self.cfg.axis, scale)?
        };
        if let ScalePolicy::FixedFromFirst { frames } = self.cfg.policy {
            if self.frozen.is_none() {
                self.first_scales.push(s);
                if self.first_scales.len() >= frames {
                    let mut v = self.first_scales.clone();
                    v.sort_by(f64::total_cmp);
                    self.frozen = Some(v[v.len() / 2]);
                }
            }
        }
        Ok((image, s))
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
    /// instead of a copy (the streaming pipeline's case: 0.4 ms per 1280x1024 frame).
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
    /// worker, the time it returned noted ([`CALLER_WAITED`]).
    fn push_cow(&mut self, frame: Cow<'_, Image>) -> Result<Vec<CorrectedFrame>> {
        self.before_push(Some(&frame))?;
        let out = photonlab_core::parallel::on_worker(|| self.push_on_worker(frame));
        self.returned = Some(std::time::Instant::now());
        out
    }

    /// What a push decides before it moves onto a worker: the frame's size against the
    /// sequence's, the input cut test of key frames, where the caller is (outside the rayon
    /// pool or on one of its workers, and whether it waited for this frame) and, outside, the
    /// wait for a running key frame's MIRE
    /// when this push takes it up (a blocking wait inside the pool could hold the very worker
    /// that MIRE needs). `frame` `None`: the end of the stream.
    fn before_push(&mut self, frame: Option<&Image>) -> Result<()> {
        self.caller_outside_pool = rayon::current_thread_index().is_none();
        self.caller_waited = self.returned.is_none_or(|t| t.elapsed() >= CALLER_WAITED);
        if let Some(frame) = frame {
            let size = (frame.width(), frame.height(), frame.channels());
            match self.size {
                None => self.size = Some(size),
                Some(s) if s != size => {
                    return Err(NucError::param(
                        "input",
                        format!(
                            "frame {} is {}x{}x{}, the sequence started with {}x{}x{}",
                            self.received, size.0, size.1, size.2, s.0, s.1, s.2
                        ),
                    ))
                }
                _ => {}
            }
            if self.cfg.map_every > 1 {
                self.keys.test_cut_early(frame);
            }
        }
        if self.take_up_now(frame) {
            self.wait_key()?;
        }
        Ok(())
    }

    fn push_on_worker(&mut self, frame: Cow<'_, Image>) -> Result<Vec<CorrectedFrame>> {
        // A key frame's MIRE, done meanwhile on its thread (or on its own push): taken up
        // on schedule, before this frame needs its maps or becomes a key frame itself.
        if self.take_up_now(Some(&frame)) {
            self.join_key()?;
        }
        let (stage, s, provisional) = self.correct_keyed(frame)?;
        let knots = provisional.unwrap_or_else(|| stage.knots());
        let cut_before = self
            .last_knots
            .as_ref()
            .is_some_and(|prev| is_scene_cut(prev, &knots[0]));
        self.last_knots = Some(knots[0].clone());
        self.buffer.push_back(PendingBox(Box::new(Pending {
            index: self.received,
            frame: Some(stage),
            knots,
            s,
            cut_before,
        })));
        self.received += 1;
        let mut out = Vec::new();
        // Non-causal: frame t leaves once t + W is in; causal: at once.
        let lag = if self.cfg.causal { 0 } else { self.cfg.window };
        while self.emitted + lag < self.received {
            out.push(self.emit()?);
        }
        Ok(out)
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
            self.join_key()?;
            let mut out = Vec::new();
            while self.emitted < self.received {
                out.push(self.emit()?);
            }
            Ok(out)
        })
    }

    fn emit(&mut self) -> Result<CorrectedFrame> {
        let t = self.emitted;
        let w = self.cfg.window;
        let sigma = (w as f64 / 2.0).max(0.5);
        let front = self.buffer.front().map_or(t, |p| p.0.index);
        let mut lo = t.saturating_sub(w).max(front);
        let mut hi = if self.cfg.causal {
            t
        } else {
            (t + w).min(self.received - 1)
        };
        // The window never straddles a scene cut: the new scene keeps its own contrast from
        // its very first frame (no temporal ghost of the previous histogram).
        if let Some(k) = (lo + 1..=t)
            .rev()
            .find(|&k| self.buffer[k - front].0.cut_before)
        {
            lo = k;
        }
        if let Some(k) = (t + 1..=hi).find(|&k| self.buffer[k - front].0.cut_before) {
            hi = k - 1;
        }
        let pos = t - front;
        let stage = self.buffer[pos]
            .0
            .frame
            .take()
            .ok_or_else(|| NucError::param("frame", format!("frame {t} was emitted twice")))?;
        let target_frame = &self.buffer[pos].0;
        // The specification of each plane onto its window's midway (none without a window).
        let specs: Vec<Option<KnotMap>> = (0..target_frame.knots.len())
            .map(|c| {
                if w == 0 || target_frame.knots[c].is_empty() {
                    return None;
                }
                let mut target = vec![0.0f64; KNOTS];
                let mut total = 0.0;
                for k in lo..=hi {
                    let d = k as f64 - t as f64;
                    let g = (-d * d / (2.0 * sigma * sigma)).exp();
                    total += g;
                    for (a, &q) in target.iter_mut().zip(&self.buffer[k - front].0.knots[c]) {
                        *a += g * f64::from(q);
                    }
                }
                let target: Vec<f32> = target.iter().map(|&a| (a / total) as f32).collect();
                Some(KnotMap::new(&target_frame.knots[c], &target))
            })
            .collect();
        let level = crate::simd::level();
        let image = match stage {
            Stage::Corrected(mut image) => {
                for (c, spec) in specs.iter().enumerate() {
                    if let Some(g) = spec {
                        g.apply_all(level, image.plane_mut(c));
                    }
                }
                image
            }
            Stage::Mapped {
                input,
                maps,
                to_key,
            } => {
                // The key frame's maps and the specification in one look-up per pixel.
                let planes = maps
                    .iter()
                    .zip(&specs)
                    .enumerate()
                    .map(|(c, (m, spec))| {
                        let mut out = vec![0.0; input.width() * input.height()];
                        m.apply_at(level, to_key, spec.as_ref(), input.plane(c), &mut out);
                        out
                    })
                    .collect();
                Image::new(input.width(), input.height(), planes)?
            }
            // Never: a key frame is taken up at most W pushes after its own, before it leaves
            // (with W = 0 or a causal window it is corrected on its own push).
            Stage::Running | Stage::Waiting { .. } => {
                return Err(NucError::param(
                    "frame",
                    format!("frame {t} left before its MIRE was joined"),
                ))
            }
        };
        let s = target_frame.s;
        self.emitted += 1;
        // Drop what no later frame needs: frames before (t + 1) − W.
        let keep_from = (t + 1).saturating_sub(w);
        while self.buffer.front().is_some_and(|p| p.0.index < keep_from) {
            self.buffer.pop_front();
        }
        Ok(CorrectedFrame { index: t, image, s })
    }
}

/// A synthetic infrared sequence for tests and benchmarks: a scene panning slowly, per-column
/// gains and offsets drifting slowly, a global camera gain jittering from frame to frame
/// (the flicker), Gaussian noise; optionally a cut to another scene at frame `cut`.
/// Returns (corrupted frames, clean frames).
///
/// ```
/// use photonlab_core::Image;
/// use photonlab_nuc::video::simulate_sequence;
/// let scene = Image::grey(40, 16, (0..640).map(|i| (i % 40) as f32 * 3.0).collect())?;
/// let (corrupted, clean) = simulate_sequence(&scene, None, 4, 32, 16, None, 7)?;
/// assert_eq!((corrupted.len(), clean.len()), (4, 4));
/// assert_eq!((clean[0].width(), clean[0].height()), (32, 16));
/// assert_ne!(corrupted[0], clean[0]); // per-column gains, offsets and noise
/// // The same seed, the same sequence.
/// assert_eq!(simulate_sequence(&scene, None, 4, 32, 16, None, 7)?.0, corrupted);
/// // A scene too small for the pan is refused.
/// assert!(simulate_sequence(&scene, None, 40, 32, 16, None, 7).is_err());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn simulate_sequence(
    scene: &Image,
    other: Option<&Image>,
    frames: usize,
    width: usize,
    height: usize,
    cut: Option<usize>,
    seed: u64,
) -> Result<(Vec<Image>, Vec<Image>)> {
    use rand::{Rng, SeedableRng};
    use rand_distr::{Distribution, Normal};
    if width + frames / 2 > scene.width() || height > scene.height() {
        return Err(NucError::param(
            "scene",
            "too small for the requested frames and pan",
        ));
    }
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let gain0: Vec<f32> = (0..width).map(|_| rng.random_range(0.85..1.15)).collect();
    let off0: Vec<f32> = (0..width).map(|_| rng.random_range(-15.0..15.0)).collect();
    let drift: Vec<f32> = (0..width).map(|_| rng.random_range(-0.1..0.1)).collect();
    let noise = Normal::new(0.0f32, 1.5).map_err(|e| NucError::param("noise", e.to_string()))?;
    let mut corrupted = Vec::with_capacity(frames);
    let mut clean = Vec::with_capacity(frames);
    for t in 0..frames {
        let src = match (cut, other) {
            (Some(c), Some(o)) if t >= c => o,
            _ => scene,
        };
        let x0 = t / 2; // panning: half a pixel per frame
        let u = src
            .to_grey()
            .crop(x0.min(src.width() - width), 0, width, height)?;
        let jitter: f32 = 1.0 + 0.04 * rng.random_range(-1.0f32..1.0);
        let phase = t as f32 / frames.max(1) as f32;
        let mut o = vec![0.0f32; width * height];
        for y in 0..height {
            for x in 0..width {
                let v = u.plane(0)[y * width + x];
                let g = gain0[x] * (1.0 + drift[x] * phase);
                let b = off0[x] * (1.0 + drift[x] * phase);
                // A mildly nonlinear column response, then the global gain jitter.
                let r = g * 255.0 * (v / 255.0).max(0.0).powf(0.9 + 0.2 * (gain0[x] - 1.0)) + b;
                o[y * width + x] = jitter * r + noise.sample(&mut rng);
            }
        }
        corrupted.push(Image::grey(width, height, o)?);
        clean.push(u);
    }
    Ok((corrupted, clean))
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::mire::{mire, MireConfig};
    use photonlab_core::io::read_image;
    use photonlab_core::metrics::rmse_ci;
    use std::path::PathBuf;

    fn asset(name: &str) -> Image {
        let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../../assets/images")
            .join(name);
        read_image(&p).unwrap().image
    }

    fn mean_flicker(frames: &[Image]) -> (f64, f64) {
        // Mean |Δ global mean| and mean over deciles of |Δ percentile|.
        let stats: Vec<(f64, Vec<f32>)> = frames
            .iter()
            .map(|f| (f.mean(0), quantile_knots(f.plane(0))))
            .collect();
        let n = (stats.len() - 1) as f64;
        let dm = stats
            .windows(2)
            .map(|w| (w[1].0 - w[0].0).abs())
            .sum::<f64>()
            / n;
        let dp = stats
            .windows(2)
            .map(|w| {
                (1..10)
                    .map(|d| {
                        let i = d * (KNOTS - 1) / 10;
                        f64::from((w[1].1[i] - w[0].1[i]).abs())
                    })
                    .sum::<f64>()
                    / 9.0
            })
            .sum::<f64>()
            / n;
        (dm, dp)
    }

    fn run(cfg: VideoConfig, frames: &[Image]) -> Vec<CorrectedFrame> {
        let mut v = VideoCorrector::new(cfg).unwrap();
        let mut out = Vec::new();
        for f in frames {
            out.extend(v.push(f).unwrap());
            // Bounded memory: never more than 2W+1 frames held.
            assert!(v.buffer.len() <= 2 * cfg.window + 1);
        }
        out.extend(v.finish().unwrap());
        assert_eq!(out.len(), frames.len());
        assert!(out.iter().enumerate().all(|(i, f)| f.index == i));
        out
    }

    #[test]
    fn identical_at_any_thread_count() {
        // Explicit pools of 1, 2 and 3 workers; MIRE per frame with the temporal midway, the
        // frozen-scale fast path (causal), and ADMIRE.
        let scene = asset("camera.png").crop(100, 150, 300, 200).unwrap();
        let (frames, _) = simulate_sequence(&scene, None, 10, 96, 72, None, 5).unwrap();
        for cfg in [
            VideoConfig {
                window: 3,
                ..VideoConfig::default()
            },
            VideoConfig {
                window: 2,
                causal: true,
                policy: ScalePolicy::FixedFromFirst { frames: 3 },
                ..VideoConfig::default()
            },
            VideoConfig {
                window: 2,
                denoise: true,
                ..VideoConfig::default()
            },
            VideoConfig {
                window: 2,
                policy: ScalePolicy::Tracked {
                    radius: 1,
                    refresh: 4,
                },
                ..VideoConfig::default()
            },
            VideoConfig {
                window: 2,
                map_every: 3,
                ..VideoConfig::default()
            },
        ] {
            let runs: Vec<Vec<CorrectedFrame>> = [1, 2, 3]
                .into_iter()
                .map(|t| {
                    rayon::ThreadPoolBuilder::new()
                        .num_threads(t)
                        .build()
                        .unwrap()
                        .install(|| run(cfg, &frames))
                })
                .collect();
            for r in &runs[1..] {
                for (a, b) in r.iter().zip(&runs[0]) {
                    assert_eq!(a.image, b.image, "{cfg:?} frame {}", a.index);
                    assert_eq!(a.s.to_bits(), b.s.to_bits(), "{cfg:?} frame {}", a.index);
                }
            }
        }
    }

    #[test]
    fn key_frame_maps_cost_little_rmse_ci_and_follow_the_camera_gain() {
        // A panning scene under drifting column NU and a camera gain jittering by up to 4%
        // from frame to frame. MIRE on key frames and their column maps in between: the
        // frames between keys stay within a few percent of MIRE on every frame in RMSE^CI.
        let scene = asset("camera.png").crop(60, 100, 400, 300).unwrap();
        let (frames, clean) = simulate_sequence(&scene, None, 24, 256, 192, None, 9).unwrap();
        let score = |out: &[CorrectedFrame]| {
            out.iter()
                .zip(&clean)
                .map(|(f, c)| rmse_ci(c, &f.image, 0).unwrap())
                .sum::<f64>()
                / out.len() as f64
        };
        let input = frames
            .iter()
            .zip(&clean)
            .map(|(f, c)| rmse_ci(c, f, 0).unwrap())
            .sum::<f64>()
            / frames.len() as f64;
        // Without a window, and with one: then the frames between keys are mapped and
        // specified in one look-up per pixel (the specification folded into the maps).
        for window in [0, 4] {
            let cfg = |map_every| VideoConfig {
                window,
                policy: ScalePolicy::FixedFromFirst { frames: 1 },
                map_every,
                ..VideoConfig::default()
            };
            let exact = run(cfg(1), &frames);
            let e = score(&exact);
            for (every, allowed) in [(2, 1.02), (4, 1.04)] {
                let keyed = run(cfg(every), &frames);
                let k = score(&keyed);
                assert!(
                    k <= allowed * e,
                    "W {window} map_every {every}: {k} against {e} (input {input})"
                );
                // Key frames are MIRE's own frames, bit for bit (without a window: with
                // one, their midway takes in the neighbours' corrections).
                for i in (0..frames.len()).step_by(every).filter(|_| window == 0) {
                    assert_eq!(keyed[i].image, exact[i].image, "key frame {i}");
                }
            }
            assert!(e < 0.7 * input, "W {window}: {e} {input}");
        }
    }

    #[test]
    fn a_mapped_frames_knots_are_those_of_the_mapped_frame() {
        // The knots of a frame waiting for its key frame's maps come from its subsample
        // alone: they must be, bit for bit, the knots of the whole mapped frame.
        let scene = asset("camera.png").crop(60, 100, 400, 300).unwrap();
        let (frames, _) = simulate_sequence(&scene, None, 7, 256, 192, None, 4).unwrap();
        let mut v = VideoCorrector::new(VideoConfig {
            window: 3,
            policy: ScalePolicy::Given(2.0),
            map_every: 4,
            ..VideoConfig::default()
        })
        .unwrap();
        for f in &frames {
            v.push(f).unwrap();
        }
        let mut mapped = Vec::new();
        for p in &v.buffer {
            if let Some(Stage::Mapped {
                input,
                maps,
                to_key,
            }) = &p.0.frame
            {
                let mut out = vec![0.0f32; input.width() * input.height()];
                maps[0].apply(*to_key, None, input.plane(0), &mut out);
                let bits = |k: &[f32]| k.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(
                    bits(&p.0.knots[0]),
                    bits(&quantile_knots(&out)),
                    "frame {}",
                    p.0.index
                );
                mapped.push(p.0.index);
            }
        }
        // Frames 5 and 6 wait for their maps (0..=3 have left; frame 4 is a key frame, taken
        // up two pushes later, on frame 6's: frame 5 was mapped then, its knots until then
        // those of frame 0's maps).
        assert_eq!(mapped, vec![5, 6]);
    }

    #[test]
    fn a_frame_under_another_camera_gain_is_corrected_as_its_key_frame() {
        // The same striped frame, then through a camera gain 10% higher and an offset: the
        // key frame's maps, applied at the key frame's global scale, give the key frame's
        // correction through the same gain and offset.
        let scene = asset("camera.png").crop(100, 150, 300, 200).unwrap();
        let (frames, _) = simulate_sequence(&scene, None, 1, 96, 72, None, 8).unwrap();
        let brighter = Image::grey(
            96,
            72,
            frames[0].plane(0).iter().map(|v| 1.1 * v + 20.0).collect(),
        )
        .unwrap();
        let out = run(
            VideoConfig {
                window: 0,
                map_every: 2,
                policy: ScalePolicy::Given(3.0),
                ..VideoConfig::default()
            },
            &[frames[0].clone(), brighter],
        );
        let (key, mapped) = (out[0].image.plane(0), out[1].image.plane(0));
        let d: Vec<f32> = key
            .iter()
            .zip(mapped)
            .map(|(a, b)| (1.1 * a + 20.0 - b).abs())
            .collect();
        // Grey levels 0..255: the 10%/90% quantiles fix the affine to a fraction of a level;
        // the extreme 2% of each column's samples (at most 4% of the pixels) continue as an
        // offset where MIRE gave them their own targets.
        let mean = d.iter().map(|&x| f64::from(x)).sum::<f64>() / d.len() as f64;
        let far = d.iter().filter(|&&x| x > 2.0).count() as f64 / d.len() as f64;
        assert!(
            mean < 0.5 && far < 0.04,
            "mean {mean}, {far} beyond 2 levels"
        );
    }

    #[test]
    fn key_frames_in_the_background_change_only_the_frames_before_them_and_little() {
        // The same stream with every key frame corrected on its own push: scheduled key
        // frames' MIRE taken up `key_lag` pushes later gives the same s, the same frames where
        // no provisional knots are in the window (causal, W = 0, every frame but the `key_lag`
        // that leave from a scheduled key frame's push to its take-up) and, in those, a
        // difference far below the NU.
        let a = asset("camera.png").crop(100, 150, 300, 200).unwrap();
        let b = asset("moon.png").crop(100, 150, 300, 200).unwrap();
        let (frames, _) = simulate_sequence(&a, Some(&b), 30, 96, 72, Some(17), 6).unwrap();
        let same = |a: &[CorrectedFrame], b: &[CorrectedFrame]| {
            for (a, b) in a.iter().zip(b) {
                assert_eq!((a.index, a.s, &a.image), (b.index, b.s, &b.image));
            }
        };
        let both = |cfg: VideoConfig| {
            // `waited`: whether each push comes as after a camera's frame period (a key frame's
            // MIRE then runs in the key pool) or at once (in the caller's pool).
            let run_waiting = |background, waited: bool| {
                let mut v = VideoCorrector::new(cfg).unwrap();
                v.background_keys = background;
                let mut out = Vec::new();
                let mut keys = Vec::new();
                for (i, f) in frames.iter().enumerate() {
                    let before = v.key_frames();
                    let now = std::time::Instant::now();
                    v.returned = (!waited).then(|| now + std::time::Duration::from_secs(60));
                    out.extend(v.push_owned(f.clone()).unwrap());
                    assert_eq!(v.caller_waited, waited);
                    if v.key_frames() > before {
                        keys.push(i);
                    }
                }
                out.extend(v.finish().unwrap());
                assert_eq!(out.len(), frames.len());
                (out, keys)
            };
            let run_with = |background| run_waiting(background, true);
            let (fg, keys) = run_with(false);
            let (bg, bg_keys) = run_with(true);
            assert_eq!(keys, bg_keys);
            // Frames pushed back to back: the key frames' MIRE in the caller's pool, the same.
            let (at_once, _) = run_waiting(true, false);
            same(&bg, &at_once);
            // Pushed from a worker of a pool of one, MIRE runs on the push itself: the same.
            let one = rayon::ThreadPoolBuilder::new()
                .num_threads(1)
                .build()
                .unwrap();
            let (inside, _) = one.install(|| run_with(true));
            same(&bg, &inside);
            (fg, bg, keys)
        };
        for policy in [ScalePolicy::Given(2.0), ScalePolicy::PerFrame] {
            for (window, causal) in [(0, false), (3, true)] {
                let (fg, bg, _) = both(VideoConfig {
                    window,
                    causal,
                    map_every: 4,
                    policy,
                    ..VideoConfig::default()
                });
                for (f, g) in fg.iter().zip(&bg) {
                    assert_eq!((f.index, f.s), (g.index, g.s));
                    assert_eq!(
                        f.image, g.image,
                        "frame {} ({policy:?}, W {window})",
                        f.index
                    );
                }
            }
            let w = 2;
            // At s = 0 the previous key frame's maps are the identity, and the provisional
            // knots of a key frame (its input's) are its own: the same frames.
            let (fg, bg, _) = both(VideoConfig {
                window: w,
                map_every: 6,
                policy: ScalePolicy::Given(0.0),
                ..VideoConfig::default()
            });
            same(&fg, &bg);
            let cfg = VideoConfig {
                window: w,
                map_every: 6,
                policy,
                ..VideoConfig::default()
            };
            // At a fixed s, taken up on the next push; the scan's, half-way to the next one.
            let (scale, lag) = match policy {
                ScalePolicy::Given(s) => (Scale::Fixed(s), 1),
                _ => (cfg.scan, 2),
            };
            assert_eq!(VideoCorrector::new(cfg).unwrap().key_lag(scale), lag);
            let (fg, bg, keys) = both(cfg);
            // 0, 6, 12, the cut at 17, then 23, 29.
            assert_eq!(keys, vec![0, 6, 12, 17, 23, 29]);
            let mut differ = Vec::new();
            for (f, g) in fg.iter().zip(&bg) {
                assert_eq!(f.s, g.s, "frame {}", f.index);
                if f.image != g.image {
                    differ.push(f.index);
                    let d: Vec<f32> = f
                        .image
                        .plane(0)
                        .iter()
                        .zip(g.image.plane(0))
                        .map(|(x, y)| (x - y).abs())
                        .collect();
                    let max = d.iter().copied().fold(0.0f32, f32::max);
                    let mean = d.iter().map(|&x| f64::from(x)).sum::<f64>() / d.len() as f64;
                    // Grey levels 0..255 under NU of tens of levels: measured mean 0.022 to
                    // 0.21, max 0.61 to 12.7 (the frame that leaves on the push after the key
                    // frame's has two provisional knots in its window, the key frame's and
                    // the next frame's, from maps six frames older; the moon's histogram has
                    // gaps where the specification is steep).
                    assert!(
                        mean < 0.3 && max < 16.0,
                        "{policy:?} frame {}: mean |Δ| {mean}, max {max}",
                        f.index
                    );
                }
            }
            // Only frames that leave from a scheduled key frame K's push (not the first, not
            // the cut's) to its take-up: K - W ..= K + lag - 1 - W.
            assert!(!differ.is_empty());
            assert!(
                differ.iter().all(|&t| [6, 12, 23, 29]
                    .iter()
                    .any(|&k| k <= t + w && t + w < k + lag)),
                "{policy:?}: {differ:?}"
            );
        }
    }

    #[test]
    fn key_frames_fall_on_schedule_and_at_scene_cuts() {
        let a = asset("camera.png").crop(100, 150, 300, 200).unwrap();
        let b = asset("moon.png").crop(100, 150, 300, 200).unwrap();
        let (frames, _) = simulate_sequence(&a, Some(&b), 12, 96, 72, Some(5), 4).unwrap();
        let mut v = VideoCorrector::new(VideoConfig {
            window: 0,
            map_every: 4,
            policy: ScalePolicy::Given(2.0),
            ..VideoConfig::default()
        })
        .unwrap();
        let mut keys = Vec::new();
        for (i, f) in frames.iter().enumerate() {
            let before = v.key_frames();
            v.push(f).unwrap();
            if v.key_frames() > before {
                keys.push(i);
            }
        }
        // 0, 4, then the cut at 5 (a key frame at once), then 4 frames later: 9.
        assert_eq!(keys, vec![0, 4, 5, 9]);
    }

    #[test]
    fn map_every_is_validated_naming_it() {
        for (cfg, needle) in [
            (
                VideoConfig {
                    map_every: 0,
                    ..VideoConfig::default()
                },
                "map_every",
            ),
            (
                VideoConfig {
                    map_every: MAX_MAP_EVERY + 1,
                    ..VideoConfig::default()
                },
                "map_every",
            ),
            (
                VideoConfig {
                    map_every: 2,
                    denoise: true,
                    ..VideoConfig::default()
                },
                "`denoise`",
            ),
        ] {
            let e = VideoCorrector::new(cfg).unwrap_err().to_string();
            assert!(e.contains("map_every") && e.contains(needle), "{e}");
        }
        // A NaN frame between key frames is refused as MIRE refuses it.
        let mut v = VideoCorrector::new(VideoConfig {
            map_every: 4,
            window: 0,
            ..VideoConfig::default()
        })
        .unwrap();
        let good = Image::grey(16, 8, (0..128).map(|i| ((i * 7) % 40) as f32).collect()).unwrap();
        v.push(&good).unwrap();
        let mut bad = good.clone();
        bad.plane_mut(0)[5] = f32::NAN;
        assert!(v.push(&bad).is_err());
    }

    #[test]
    fn temporal_midway_removes_flicker_and_keeps_per_frame_quality() {
        let scene = asset("camera.png").crop(100, 150, 300, 200).unwrap();
        let (corrupted, clean) = simulate_sequence(&scene, None, 40, 160, 120, None, 3).unwrap();
        let alone: Vec<Image> = corrupted
            .iter()
            .map(|f| mire(f, &MireConfig::default()).unwrap().image)
            .collect();
        let video: Vec<Image> = run(VideoConfig::default(), &corrupted)
            .into_iter()
            .map(|f| f.image)
            .collect();
        let (m_alone, p_alone) = mean_flicker(&alone);
        let (m_video, p_video) = mean_flicker(&video);
        assert!(
            m_video * 5.0 < m_alone,
            "mean flicker {m_video} vs per-frame MIRE {m_alone}"
        );
        assert!(
            p_video * 5.0 < p_alone,
            "percentile flicker {p_video} vs per-frame MIRE {p_alone}"
        );
        // RMSE^CI scales with the output's contrast, which the midway moves up and down with
        // the jitter: compare the mean over the sequence.
        let n = clean.len() as f64;
        let a = (0..clean.len())
            .map(|i| rmse_ci(&clean[i], &alone[i], 0).unwrap())
            .sum::<f64>()
            / n;
        let b = (0..clean.len())
            .map(|i| rmse_ci(&clean[i], &video[i], 0).unwrap())
            .sum::<f64>()
            / n;
        assert!(b <= a * 1.01, "mean RMSE^CI {b} vs per-frame MIRE {a}");
    }

    #[test]
    fn a_scene_cut_is_corrected_in_the_next_frame() {
        let (a, b) = (
            asset("camera.png").crop(100, 150, 300, 200).unwrap(),
            asset("brick.png"),
        );
        let (corrupted, clean) =
            simulate_sequence(&a, Some(&b), 24, 160, 120, Some(12), 5).unwrap();
        for causal in [false, true] {
            let cfg = VideoConfig {
                causal,
                ..VideoConfig::default()
            };
            let video = run(cfg, &corrupted);
            let alone = mire(&corrupted[12], &MireConfig::default()).unwrap().image;
            let err_video = rmse_ci(&clean[12], &video[12].image, 0).unwrap();
            let err_alone = rmse_ci(&clean[12], &alone, 0).unwrap();
            let err_input = rmse_ci(&clean[12], &corrupted[12], 0).unwrap();
            assert!(!is_scene_cut(
                &quantile_knots(video[10].image.plane(0)),
                &quantile_knots(video[11].image.plane(0))
            ));
            assert!(
                err_video <= err_alone * 1.02 + 1e-3 && err_video < 0.8 * err_input,
                "causal={causal}: {err_video} vs alone {err_alone}, input {err_input}"
            );
        }
    }

    /// Runs `policy` and the exact per-frame scan on `frames`; returns the outputs and the
    /// tracked run's number of full scans.
    fn tracked_vs_exact(
        frames: &[Image],
        policy: ScalePolicy,
    ) -> (Vec<CorrectedFrame>, Vec<CorrectedFrame>, usize) {
        let exact = run(
            VideoConfig {
                window: 2,
                ..VideoConfig::default()
            },
            frames,
        );
        let cfg = VideoConfig {
            window: 2,
            policy,
            ..VideoConfig::default()
        };
        let mut v = VideoCorrector::new(cfg).unwrap();
        let mut out = Vec::new();
        for f in frames {
            out.extend(v.push(f).unwrap());
        }
        out.extend(v.finish().unwrap());
        (exact, out, v.full_scans())
    }

    #[test]
    fn the_tracked_scan_equals_the_full_scan_on_simulated_sequences() {
        // Panning scene, drifting column NU, flicker, and a scene cut: the tracked scan
        // reproduces every frame of the full scan bit for bit while scanning the whole grid
        // on only a few frames (the first, the cut, the schedule, the window edges).
        let (a, b) = (
            asset("camera.png").crop(100, 150, 300, 200).unwrap(),
            asset("brick.png"),
        );
        let (frames, _) = simulate_sequence(&a, Some(&b), 40, 160, 120, Some(20), 9).unwrap();
        for policy in [
            TRACKED_DEFAULT,
            ScalePolicy::Tracked {
                radius: 1,
                refresh: 0,
            },
        ] {
            let (exact, tracked, full) = tracked_vs_exact(&frames, policy);
            for (e, t) in exact.iter().zip(&tracked) {
                assert_eq!(e.s.to_bits(), t.s.to_bits(), "{policy:?} frame {}", e.index);
                assert_eq!(e.image, t.image, "{policy:?} frame {}", e.index);
            }
            // The first frame and the cut at least; most frames scanned locally.
            assert!((2..=12).contains(&full), "{policy:?}: {full} full scans");
        }
    }

    #[test]
    fn the_tracked_scan_rescans_on_schedule_at_cuts_and_on_window_edges() {
        let scene = asset("camera.png").crop(100, 150, 300, 200).unwrap();
        let (frames, _) = simulate_sequence(&scene, None, 12, 96, 72, None, 4).unwrap();
        // Every 3 frames: frames 0, 3, 6, 9 at least.
        let (_, _, full) = tracked_vs_exact(
            &frames,
            ScalePolicy::Tracked {
                radius: 2,
                refresh: 3,
            },
        );
        assert!(full >= 4, "{full}");
        // A window wider than the grid is a full scan on every frame.
        let (_, _, full) = tracked_vs_exact(
            &frames,
            ScalePolicy::Tracked {
                radius: 100,
                refresh: 0,
            },
        );
        assert_eq!(full, 12);
        // A jump of s* beyond the window without a cut: the frames alternate between an
        // untouched copy of the scene (s* = 0) and a heavily striped one; the local window
        // around 0 has its least TV-line on its inner edge, so it rescans and finds the
        // exact s* again.
        let clean = Image::grey(
            96,
            72,
            (0..96 * 72)
                .map(|i| ((i % 96) as f32 * 0.3).sin() * 30.0 + (i / 96) as f32 + 100.0)
                .collect(),
        )
        .unwrap();
        let striped = Image::grey(
            96,
            72,
            clean
                .plane(0)
                .iter()
                .enumerate()
                .map(|(i, &v)| v + if (i % 96) % 2 == 0 { 9.0 } else { -9.0 })
                .collect(),
        )
        .unwrap();
        let alternating: Vec<Image> = (0..8)
            .map(|t| {
                if t % 2 == 0 {
                    clean.clone()
                } else {
                    striped.clone()
                }
            })
            .collect();
        let (exact, tracked, _) = tracked_vs_exact(
            &alternating,
            ScalePolicy::Tracked {
                radius: 1,
                refresh: 0,
            },
        );
        for (e, t) in exact.iter().zip(&tracked) {
            assert_eq!(e.s.to_bits(), t.s.to_bits(), "frame {}", e.index);
            assert_eq!(e.image, t.image, "frame {}", e.index);
        }
    }

    #[test]
    fn fixed_scale_is_frozen_and_specification_keeps_ties() {
        let scene = asset("camera.png");
        let (corrupted, _) = simulate_sequence(&scene, None, 6, 96, 64, None, 1).unwrap();
        let cfg = VideoConfig {
            policy: ScalePolicy::FixedFromFirst { frames: 2 },
            ..VideoConfig::default()
        };
        let out = run(cfg, &corrupted);
        let s_frozen = out[2].s;
        assert!(out[2..].iter().all(|f| f.s == s_frozen));
        // Ties stay ties.
        let mut p = vec![1.0f32, 1.0, 2.0, 5.0, 5.0, 9.0];
        let from = quantile_knots(&p);
        let to: Vec<f32> = from.iter().map(|v| 2.0 * v + 1.0).collect();
        specify_by_knots(&mut p, &from, &to);
        assert_eq!(p[0], p[1]);
        assert_eq!(p[3], p[4]);
        assert!((p[5] - 19.0).abs() < 1e-4);
        let bad = Image::grey(10, 10, vec![0.0; 100]).unwrap();
        let mut v = VideoCorrector::new(VideoConfig::default()).unwrap();
        v.push(&corrupted[0]).unwrap();
        assert!(v.push(&bad).is_err());
    }
}
