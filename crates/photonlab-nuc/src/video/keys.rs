//! Key frames of [`super::VideoConfig::map_every`]: their MIRE on a key push, or run apart
//! and taken up some pushes later ([`Running`]); their per-line maps and the quantile knots of
//! the frames those maps correct.

use super::{
    image_knots, input_cut, is_scene_cut, knots_of_sample, sample_step, ScalePolicy, Stage,
    VideoCorrector,
};
use crate::error::{NucError, Result};
use super::line_maps::{Affine, LineMaps};
use crate::mire::{MireConfig, MireContext, Scale};
use crate::axis::Axis;
use photonlab_core::Image;
use std::borrow::Cow;

/// The quantile knots of each plane of `frame` corrected by `maps` at the global scale
/// `to_key` (`None`: the identity), as [`Stage::knots`] gives them once it is.
fn knots_by(frame: &Image, maps: Option<&[LineMaps]>, to_key: Affine) -> Vec<Vec<f32>> {
    match maps {
        Some(maps) => mapped_knots(frame, maps, to_key),
        None => image_knots(frame),
    }
}

/// The quantile knots of each plane of `input` mapped by `maps` at the global scale `to_key`:
/// those of the mapped frame, bit for bit, from its subsample alone.
pub(super) fn mapped_knots(input: &Image, maps: &[LineMaps], to_key: Affine) -> Vec<Vec<f32>> {
    maps.iter()
        .enumerate()
        .map(|(c, m)| {
            let plane = input.plane(c);
            let step = sample_step(plane.len());
            let sample = plane
                .iter()
                .enumerate()
                .step_by(step)
                .map(|(q, &v)| m.map_sample(to_key, q, v))
                .collect();
            knots_of_sample(sample)
        })
        .collect()
}

/// A scheduled key frame's MIRE, run apart and taken up [`VideoCorrector::key_lag`] pushes
/// later: the push of a key frame returns the frame W before it without waiting for MIRE,
/// and so do the pushes until the take-up. The frames pushed in between wait for the key
/// frame's maps ([`Stage::Waiting`]: the correction, s and global scale they would have had
/// with the key frame corrected on its own push). In the windows of the frames that leave in
/// between, the quantile knots of the key frame and of those waiting frames are provisional,
/// those the previous key frame's maps give (as for any mapped frame); at the take-up they
/// become their own, and the cut tests between them are redone. The output is the same
/// wherever MIRE runs: on a thread of its own when the caller is outside the rayon pool (the
/// streaming pipeline; a camera leaves the cores idle most of each frame period, and the MIRE
/// runs there), on the push itself when the caller is a worker of the pool (a blocking wait
/// inside the pool could hold the very worker the MIRE needs).
pub(super) struct Running {
    /// The key frame's index in the stream.
    index: usize,
    /// Taken up on push `index + lag` ([`VideoCorrector::key_lag`]) at the latest.
    lag: usize,
    /// Quantile knots of the key frame's input (the global scale of its maps).
    input_knots: Option<Vec<f32>>,
    /// The corrected frame with its s (or why not), or the thread computing it.
    result: KeyResult,
}

/// The pool of the key frames' MIRE when the caller waits for its frames ([`Running`]), as
/// many threads as the caller's pool: its loops queue apart from those of the pushes, which
/// would otherwise wait behind a whole loop of the key frame's MIRE (a rayon pool takes up a
/// newly injected job only once its workers' own queues are empty: 28-40 ms key pushes at
/// 1280x1024 `--s auto`), and the two pools share the cores. `None` if it cannot be built (the
/// key frame's MIRE then shares the caller's pool).
fn key_pool(threads: usize) -> Option<&'static rayon::ThreadPool> {
    static POOL: std::sync::OnceLock<Option<rayon::ThreadPool>> = std::sync::OnceLock::new();
    POOL.get_or_init(|| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .thread_name(|i| format!("photonlab-key-frame-{i}"))
            .build()
            .ok()
    })
    .as_ref()
}

/// A key frame's MIRE: done, or on its thread (which hands MIRE's buffers back, with the
/// key frame's maps already built there).
enum KeyResult {
    Ready(Result<(Image, f64)>, Option<KeyMaps>),
    Thread(std::thread::JoinHandle<KeyDone>),
}

/// What a key frame's thread hands back: MIRE's buffers, the corrected frame with its s (or
/// why not), the key frame's maps.
type KeyDone = (MireContext, Result<(Image, f64)>, Option<KeyMaps>);

/// A frame corrected alone: its stage, its s and, for a key frame taken up some pushes later
/// ([`Running`]), its provisional quantile knots.
type Keyed = (Stage, f64, Option<Vec<Vec<f32>>>);

/// A key frame's per-plane maps (`None`: the identity).
type KeyMaps = Option<std::sync::Arc<Vec<LineMaps>>>;

impl std::fmt::Debug for Running {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "key frame {} running", self.index)
    }
}

/// MIRE of one frame at `scale` in `mire`'s buffers: at a fixed scale the fast path (one sort
/// and one weighted sum per column, no TV-line figures), otherwise the scan.
pub(super) fn mire_once(
    mire: &mut MireContext,
    frame: &Image,
    axis: Axis,
    scale: Scale,
) -> Result<(Image, f64)> {
    if let Scale::Fixed(s) = scale {
        return Ok((mire.mire_at(frame, axis, s)?, s));
    }
    let r = mire.mire(
        frame,
        &MireConfig {
            axis,
            scale,
            ..MireConfig::default()
        },
    )?;
    Ok((r.image, r.s_star))
}

/// The last key frame's maps (`map_every` > 1).
#[derive(Debug, Default)]
pub(super) struct KeyFrames {
    /// The key frame's s and its per-plane maps (`None`: the identity).
    maps: Option<(f64, KeyMaps)>,
    /// The key frame's maps are still to be built from MIRE's sorted lines, which stay in
    /// [`VideoCorrector::mire`] until the next key frame: they are built by the first frame
    /// that needs them, not on the key frame's own push, whose time is the latency of the
    /// frame W before it (the maps' tables took 3.2 of a key push's 16.5 ms at 1280x1024).
    /// A key frame's thread ([`Running`]) builds them itself.
    unbuilt: bool,
    /// Frames corrected by the maps since the key frame.
    since: usize,
    /// Quantile knots of the previous input frame (cut detection).
    input_knots: Option<Vec<f32>>,
    /// Key frames so far.
    pub(super) count: usize,
    /// Quantile knots of the key frame's input (the global scale of its maps).
    key_knots: Option<Vec<f32>>,
    /// The key frame whose MIRE runs apart, taken up [`VideoCorrector::key_lag`] pushes later.
    running: Option<Running>,
    /// The input cut test of the frame being pushed, when it was made before the push moved
    /// onto a worker (a running key frame is then taken up first); `None`: made there.
    cut: Option<bool>,
}

impl KeyFrames {
    /// The input cut test of `frame`, made before its push moves onto a worker when a key
    /// frame is running (a cut takes it up, and the wait for it happens outside the pool), in
    /// [`VideoCorrector::correct_keyed`] otherwise.
    pub(super) fn test_cut_early(&mut self, frame: &Image) {
        if self.running.is_some() {
            self.cut = Some(input_cut(&mut self.input_knots, frame));
        }
    }
}

impl VideoCorrector {
    /// Corrects `frame` alone, by MIRE on a key frame and by the key frame's maps otherwise
    /// ([`super::VideoConfig::map_every`]).
    ///
    /// A mapped frame keeps its input until it leaves: `frame` is moved there when the caller
    /// gave it away ([`Self::push_owned`]) and copied otherwise. A key frame taken up some
    /// pushes later ([`Running`]) comes with its provisional knots.
    pub(super) fn correct_keyed(&mut self, frame: Cow<'_, Image>) -> Result<Keyed> {
        if self.cfg.map_every <= 1 {
            let (image, s) = self.correct_alone(&frame)?;
            return Ok((Stage::Corrected(image), s, None));
        }
        let cut = match self.keys.cut.take() {
            Some(cut) => cut,
            None => input_cut(&mut self.keys.input_knots, &frame),
        };
        let due = self.keys.since + 1 >= self.cfg.map_every;
        if !cut && !due && self.keys.unbuilt {
            if let Some((s, maps)) = &mut self.keys.maps {
                *maps = self.mire.line_maps(*s).map(std::sync::Arc::new);
            }
            self.keys.unbuilt = false;
        }
        match &self.keys.maps {
            Some((s, maps)) if !cut && !due => {
                // The key frame's correction, applied (the checks MIRE would make first).
                crate::input::check_input(&frame, self.cfg.axis)?;
                let s = *s;
                self.keys.since += 1;
                if let Some(run) = &self.keys.running {
                    // The running key frame's maps will correct it: its knots meanwhile are
                    // those of the previous key frame's maps.
                    let knots = knots_by(&frame, maps.as_deref().map(Vec::as_slice), self.to_key());
                    let to_key = self.affine_to(run.input_knots.as_deref());
                    let input = frame.into_owned();
                    return Ok((Stage::Waiting { input, to_key }, s, Some(knots)));
                }
                let stage = match maps {
                    None => Stage::Corrected(frame.into_owned()),
                    // This frame brought to the key frame's global scale (the camera's gain
                    // and offset jitter; see `line_maps`), mapped when it leaves.
                    Some(maps) => Stage::Mapped {
                        input: frame.into_owned(),
                        maps: maps.clone(),
                        to_key: self.to_key(),
                    },
                };
                Ok((stage, s, None))
            }
            // A key frame on schedule, with the previous key frame's maps (or its identity) to
            // take its provisional knots from. (Not when frames leave on their own push:
            // nothing would wait for it.)
            Some((s, maps))
                if !cut
                    && !self.keys.unbuilt
                    && self.background_keys
                    && self.cfg.window > 0
                    && !self.cfg.causal =>
            {
                match self.background_scale() {
                    Some(scale) => {
                        let (s, maps) = (*s, maps.clone());
                        self.start_key(
                            frame.into_owned(),
                            maps.as_deref().map(Vec::as_slice),
                            s,
                            scale,
                        )
                    }
                    None => self.key_now(&frame),
                }
            }
            _ => self.key_now(&frame),
        }
    }

    /// This frame's input brought to the key frame's global scale (the camera's gain and
    /// offset jitter; see `line_maps`).
    fn to_key(&self) -> Affine {
        self.affine_to(self.keys.key_knots.as_deref())
    }

    /// This frame's input brought to the global scale of the input whose quantile knots are
    /// `key`.
    fn affine_to(&self, key: Option<&[f32]>) -> Affine {
        match (key, &self.keys.input_knots) {
            (Some(key), Some(now)) => Affine::between_knots(now, key),
            _ => Affine::IDENTITY,
        }
    }

    /// The scale of a key frame's MIRE when it can run apart from the corrector's state: a
    /// fixed or frozen s, or the whole scan (not the tracked scan, not before the first
    /// frames fix s).
    fn background_scale(&self) -> Option<Scale> {
        if self.cfg.denoise {
            return None;
        }
        match (self.cfg.policy, self.frozen) {
            (_, Some(s)) => Some(Scale::Fixed(s)),
            (ScalePolicy::PerFrame, None) => Some(self.cfg.scan),
            _ => None,
        }
    }

    /// Starts the MIRE of key frame `frame` ([`Running`]): on a thread of its own when the
    /// caller is outside the pool, here otherwise. Its provisional knots are those of `frame`
    /// mapped by the previous key frame's `maps` (of scale `s`; `None`: the identity), as
    /// they would be for a frame corrected by those maps.
    fn start_key(
        &mut self,
        frame: Image,
        maps: Option<&[LineMaps]>,
        s: f64,
        scale: Scale,
    ) -> Result<Keyed> {
        // The checks MIRE makes first, while the frame is this push's.
        crate::input::check_input(&frame, self.cfg.axis)?;
        let knots = knots_by(&frame, maps, self.to_key());
        let axis = self.cfg.axis;
        let threads = rayon::current_num_threads();
        // In a pool of its own when the caller waits for its frames (a camera); frames pushed
        // back to back gain nothing from it: a second pool there only costs (200 frames
        // 1280x1024 `--map-every 8`: 1.30 -> 1.39 s at a fixed s, 1.60 -> 1.73 s at `--s auto`).
        let apart = self.caller_waited;
        let result = if self.caller_outside_pool {
            let mut mire = std::mem::take(&mut self.mire);
            // Shared, so that the frame is still here if no thread can be started.
            let frame = std::sync::Arc::new(frame);
            let theirs = std::sync::Arc::clone(&frame);
            let spawned = std::thread::Builder::new()
                .name("photonlab-key-frame".into())
                .spawn(move || {
                    let run = move || {
                        let r = mire_once(&mut mire, &theirs, axis, scale);
                        // The maps too, while the next frame is awaited.
                        let maps = r
                            .as_ref()
                            .ok()
                            .map(|&(_, s)| mire.line_maps(s).map(std::sync::Arc::new));
                        (mire, r, maps)
                    };
                    match apart.then(|| key_pool(threads)).flatten() {
                        Some(pool) => pool.install(run),
                        None => run(),
                    }
                });
            match spawned {
                Ok(handle) => KeyResult::Thread(handle),
                // No thread to be had: here, in fresh buffers (MIRE's went with the closure).
                Err(_) => KeyResult::Ready(mire_once(&mut self.mire, &frame, axis, scale), None),
            }
        } else {
            KeyResult::Ready(mire_once(&mut self.mire, &frame, axis, scale), None)
        };
        self.keys.running = Some(Running {
            index: self.received,
            lag: self.key_lag(scale),
            input_knots: self.keys.input_knots.clone(),
            result,
        });
        self.keys.since = 0;
        self.keys.count += 1;
        Ok((Stage::Running, s, Some(knots)))
    }

    /// Waits for the key frame's MIRE on its thread: a caller outside the pool blocks (the
    /// MIRE's parallel loops run on the pool's workers); a worker runs the pool's pending
    /// jobs meanwhile (among them, when it is the same pool, the MIRE's own loops).
    pub(super) fn wait_key(&mut self) -> Result<()> {
        let Some(run) = self.keys.running.take() else {
            return Ok(());
        };
        let result = match run.result {
            KeyResult::Thread(handle) => {
                if rayon::current_thread_index().is_some() {
                    while !handle.is_finished() {
                        if rayon::yield_now() != Some(rayon::Yield::Executed) {
                            std::thread::yield_now();
                        }
                    }
                }
                let (mire, result, maps) = handle.join().map_err(|_| {
                    NucError::param(
                        "frame",
                        format!("key frame {}: its MIRE panicked", run.index),
                    )
                })?;
                self.mire = mire;
                KeyResult::Ready(result, maps)
            }
            ready => ready,
        };
        self.keys.running = Some(Running { result, ..run });
        Ok(())
    }

    /// Puts the key frame's correction, knots and s in place once its MIRE is done
    /// ([`Self::wait_key`]); its maps are then the key frame's.
    pub(super) fn join_key(&mut self) -> Result<()> {
        self.wait_key()?;
        let Some(run) = self.keys.running.take() else {
            return Ok(());
        };
        let KeyResult::Ready(result, maps) = run.result else {
            return Err(NucError::param(
                "frame",
                format!("key frame {}: its MIRE was not waited for", run.index),
            ));
        };
        let (image, s) = result?;
        let stage = Stage::Corrected(image);
        let knots = stage.knots();
        let front = self.buffer.front().map_or(run.index, |p| p.0.index);
        let entry = self
            .buffer
            .get_mut(run.index.wrapping_sub(front))
            .ok_or_else(|| {
                NucError::param("frame", format!("key frame {} left unjoined", run.index))
            })?;
        entry.0.frame = Some(stage);
        entry.0.knots = knots;
        entry.0.s = s;
        // MIRE ran on the push (`None`): its maps are built now if frames wait for them, by
        // the first frame that needs them otherwise.
        let maps = match maps {
            None if run.index + 1 < self.received => {
                Some(self.mire.line_maps(s).map(std::sync::Arc::new))
            }
            maps => maps,
        };
        let key_maps = maps.clone().flatten();
        // The frames pushed since: corrected by the key frame's maps, their knots and the
        // cut tests between them those of the frames they now are.
        let buffer = self.buffer.make_contiguous();
        for k in run.index - front + 1..buffer.len() {
            let (before, after) = buffer.split_at_mut(k);
            let (prev, entry) = (&before[k - 1].0, &mut after[0].0);
            if let Some(Stage::Waiting { input, to_key }) = entry.frame.take() {
                let stage = match &key_maps {
                    Some(maps) => Stage::Mapped {
                        input,
                        maps: maps.clone(),
                        to_key,
                    },
                    None => Stage::Corrected(input),
                };
                entry.knots = stage.knots();
                entry.s = s;
                entry.frame = Some(stage);
            }
            entry.cut_before = is_scene_cut(&prev.knots[0], &entry.knots[0]);
        }
        // The next frame's cut test compares with the last frame's knots as corrected.
        self.last_knots = buffer.last().map(|p| p.0.knots[0].clone());
        self.keys.unbuilt = maps.is_none();
        self.keys.maps = Some((s, key_maps));
        self.keys.key_knots = run.input_knots;
        Ok(())
    }

    /// A key frame corrected on this push.
    fn key_now(&mut self, frame: &Image) -> Result<Keyed> {
        let (image, s) = self.correct_alone(frame)?;
        self.keys.maps = Some((s, None));
        self.keys.unbuilt = true;
        self.keys.key_knots = self.keys.input_knots.clone();
        self.keys.since = 0;
        self.keys.count += 1;
        Ok((Stage::Corrected(image), s, None))
    }

    /// Pushes after a key frame (scheduled, not a scene cut) whose MIRE at `scale` runs
    /// apart ([`Running`]) before it is taken up; the frames pushed in between wait for its
    /// maps with provisional knots. At a fixed s, the next push (the fast path's one sort and
    /// one weighted sum per column fit in a frame period). For the scan, half-way to the next
    /// key frame, never later than the key frame leaves (W pushes on): the frame periods in
    /// between give its MIRE and maps (38 ms of a 2-core machine for a 1280x1024 frame at
    /// `--s auto`) the time they take at 60 fps without delaying a push; the provisional knots
    /// of the frames in between cost 3 of their mapped knots' subsample sorts per key frame,
    /// which a fixed s does not pay.
    pub(super) fn key_lag(&self, scale: Scale) -> usize {
        match scale {
            Scale::Fixed(_) => 1,
            _ => (self.cfg.map_every / 2).min(self.cfg.window).max(1),
        }
    }

    /// Whether the running key frame ([`Running`]) is taken up on this push: `key_lag`
    /// pushes after its own, or before a key frame of its own (scheduled or at a cut), or at
    /// the end of the stream (`frame` `None`).
    pub(super) fn take_up_now(&self, frame: Option<&Image>) -> bool {
        let Some(run) = &self.keys.running else {
            return false;
        };
        frame.is_none()
            || self.keys.cut == Some(true)
            || self.keys.since + 1 >= self.cfg.map_every
            || self.received >= run.index + run.lag
    }
}
