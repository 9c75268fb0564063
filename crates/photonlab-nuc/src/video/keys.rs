//! Key frames of [`super::VideoConfig::map_every`]: MIRE on every `map_every`-th frame and
//! on the first after an input scene cut, its per-line maps ([`super::line_maps`]) on the
//! frames in between. A scheduled key frame's MIRE may run apart and be taken up some pushes
//! later ([`Running`]); the frames pushed meanwhile wait for its maps.

use super::knots::{image_knots, input_cut};
use super::line_maps::{key_maps, Affine, LineMaps};
use super::scale::{mire_once, Scaler};
use super::schedule::{join, Caller};
use super::window::{mapped_knots, Stage, Window};
use crate::axis::Axis;
use crate::error::{NucError, Result};
use crate::input::check_input;
use crate::mire::{MireContext, Scale};
use photonlab_core::Image;
use std::borrow::Cow;
use std::sync::Arc;

/// The quantile knots of each plane of `frame` corrected by `maps` at the global scale
/// `to_key` (`None`: the identity), as [`Stage::knots`] gives them once it is.
fn knots_by(frame: &Image, maps: Option<&[LineMaps]>, to_key: Affine) -> Vec<Vec<f32>> {
    match maps {
        Some(maps) => mapped_knots(frame, maps, to_key),
        None => image_knots(frame),
    }
}

/// A scheduled key frame's MIRE, run apart and taken up [`KeyFrames::key_lag`] pushes
/// later: the push of a key frame returns the frame W before it without waiting for MIRE,
/// and so do the pushes until the take-up. The frames pushed in between wait for the key
/// frame's maps ([`Stage::Waiting`]: the correction, s and global scale they would have had
/// with the key frame corrected on its own push). In the windows of the frames that leave in
/// between, the quantile knots of the key frame and of those waiting frames are provisional,
/// those the previous key frame's maps give (as for any mapped frame); at the take-up they
/// become their own, and the cut tests between them are redone. The output is the same
/// wherever MIRE runs ([`super::schedule`]): a camera leaves the cores idle most of each frame
/// period, and the MIRE runs there.
struct Running {
    /// The key frame's index in the stream.
    index: usize,
    /// Taken up on push `index + lag` ([`KeyFrames::key_lag`]) at the latest.
    lag: usize,
    /// Quantile knots of the key frame's input (the global scale of its maps).
    input_knots: Option<Vec<f32>>,
    /// The corrected frame with its s (or why not), or the thread computing it.
    result: KeyResult,
}

impl std::fmt::Debug for Running {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "key frame {} running", self.index)
    }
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
pub(super) type Keyed = (Stage, f64, Option<Vec<Vec<f32>>>);

/// A key frame's per-plane maps (`None`: the identity).
type KeyMaps = Option<Arc<Vec<LineMaps>>>;

/// The key frames' state: the last key frame's maps, the one running apart.
#[derive(Debug)]
pub(super) struct KeyFrames {
    /// Frames per key frame ([`super::VideoConfig::map_every`]).
    every: usize,
    axis: Axis,
    /// Half-width of the temporal window: a key frame's MIRE is taken up at most that many
    /// pushes later (before it leaves).
    window: usize,
    /// A causal window: frames leave on their own push, nothing would wait for a key frame.
    causal: bool,
    /// Scheduled key frames take provisional knots and their MIRE is taken up some pushes
    /// later ([`Running`]); the tests compare with `false`, every key frame corrected on its
    /// own push.
    pub(super) apart: bool,
    /// The key frame's s and its per-plane maps (`None`: the identity).
    maps: Option<(f64, KeyMaps)>,
    /// The key frame's maps are still to be built from MIRE's sorted lines, which stay in the
    /// corrector's MIRE buffers until the next key frame: they are built by the first frame
    /// that needs them, not on the key frame's own push, whose time is the latency of the
    /// frame W before it. A key frame's thread ([`Running`]) builds them itself.
    unbuilt: bool,
    /// Frames corrected by the maps since the key frame.
    since: usize,
    /// Quantile knots of the previous input frame (cut detection).
    input_knots: Option<Vec<f32>>,
    /// Key frames so far.
    count: usize,
    /// Quantile knots of the key frame's input (the global scale of its maps).
    key_knots: Option<Vec<f32>>,
    /// The key frame whose MIRE runs apart, taken up [`KeyFrames::key_lag`] pushes later.
    running: Option<Running>,
    /// The input cut test of the frame being pushed, when it was made before the push moved
    /// onto a worker (a running key frame is then taken up first); `None`: made there.
    cut: Option<bool>,
}

impl KeyFrames {
    /// No key frame yet: one every `every` frames along `axis`, with a temporal window of
    /// half-width `window`.
    pub(super) fn new(every: usize, axis: Axis, window: usize, causal: bool) -> Self {
        KeyFrames {
            every,
            axis,
            window,
            causal,
            apart: true,
            maps: None,
            unbuilt: false,
            since: 0,
            input_knots: None,
            count: 0,
            key_knots: None,
            running: None,
            cut: None,
        }
    }

    /// Key frames so far.
    pub(super) fn count(&self) -> usize {
        self.count
    }

    /// The input cut test of `frame`, made before its push moves onto a worker when a key
    /// frame is running (a cut takes it up, and the wait for it happens outside the pool), in
    /// [`Self::correct`] otherwise.
    pub(super) fn test_cut_early(&mut self, frame: &Image) {
        if self.running.is_some() {
            self.cut = Some(input_cut(&mut self.input_knots, frame));
        }
    }

    /// Corrects frame `index` alone, by MIRE on a key frame (at `scaler`'s scale, in `mire`'s
    /// buffers) and by the key frame's maps otherwise.
    ///
    /// A mapped frame keeps its input until it leaves: `frame` is moved there when the caller
    /// gave it away and copied otherwise. A key frame taken up some pushes later ([`Running`])
    /// comes with its provisional knots.
    pub(super) fn correct(
        &mut self,
        frame: Cow<'_, Image>,
        index: usize,
        scaler: &mut Scaler,
        mire: &mut MireContext,
        caller: &Caller,
    ) -> Result<Keyed> {
        let cut = match self.cut.take() {
            Some(cut) => cut,
            None => input_cut(&mut self.input_knots, &frame),
        };
        let due = self.since + 1 >= self.every;
        if !cut && !due && self.unbuilt {
            if let Some((s, maps)) = &mut self.maps {
                *maps = key_maps(mire, *s).map(Arc::new);
            }
            self.unbuilt = false;
        }
        match &self.maps {
            Some((s, maps)) if !cut && !due => {
                // The key frame's correction, applied (the checks MIRE would make first).
                check_input(&frame, self.axis)?;
                let s = *s;
                self.since += 1;
                if let Some(run) = &self.running {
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
                    // and offset jitter), mapped when it leaves.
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
                if !cut && !self.unbuilt && self.apart && self.window > 0 && !self.causal =>
            {
                match scaler.background_scale() {
                    Some(scale) => {
                        let (s, maps) = (*s, maps.clone());
                        let maps = maps.as_deref().map(Vec::as_slice);
                        self.start(frame.into_owned(), index, maps, s, scale, mire, caller)
                    }
                    None => self.key_now(&frame, scaler, mire),
                }
            }
            _ => self.key_now(&frame, scaler, mire),
        }
    }

    /// This frame's input brought to the key frame's global scale (the camera's gain and
    /// offset jitter, [`Affine`]).
    fn to_key(&self) -> Affine {
        self.affine_to(self.key_knots.as_deref())
    }

    /// This frame's input brought to the global scale of the input whose quantile knots are
    /// `key`.
    fn affine_to(&self, key: Option<&[f32]>) -> Affine {
        match (key, &self.input_knots) {
            (Some(key), Some(now)) => Affine::between_knots(now, key),
            _ => Affine::IDENTITY,
        }
    }

    /// Starts the MIRE of key frame `frame` (number `index`, [`Running`]): on a thread of its
    /// own when the caller is outside the pool, here otherwise. Its provisional knots are
    /// those of `frame` mapped by the previous key frame's `maps` (of scale `s`; `None`: the
    /// identity), as they would be for a frame corrected by those maps.
    #[allow(clippy::too_many_arguments)]
    fn start(
        &mut self,
        frame: Image,
        index: usize,
        maps: Option<&[LineMaps]>,
        s: f64,
        scale: Scale,
        mire: &mut MireContext,
        caller: &Caller,
    ) -> Result<Keyed> {
        // The checks MIRE makes first, while the frame is this push's.
        check_input(&frame, self.axis)?;
        let knots = knots_by(&frame, maps, self.to_key());
        let axis = self.axis;
        let result = if caller.outside_pool {
            let mut theirs_mire = std::mem::take(mire);
            // Shared, so that the frame is still here if no thread can be started.
            let frame = Arc::new(frame);
            let theirs = Arc::clone(&frame);
            let spawned = caller.spawn(move || {
                let r = mire_once(&mut theirs_mire, &theirs, axis, scale);
                // The maps too, while the next frame is awaited.
                let maps = r
                    .as_ref()
                    .ok()
                    .map(|&(_, s)| key_maps(&theirs_mire, s).map(Arc::new));
                (theirs_mire, r, maps)
            });
            match spawned {
                Ok(handle) => KeyResult::Thread(handle),
                // No thread to be had: here, in fresh buffers (MIRE's went with the closure).
                Err(_) => KeyResult::Ready(mire_once(mire, &frame, axis, scale), None),
            }
        } else {
            KeyResult::Ready(mire_once(mire, &frame, axis, scale), None)
        };
        self.running = Some(Running {
            index,
            lag: self.key_lag(scale),
            input_knots: self.input_knots.clone(),
            result,
        });
        self.since = 0;
        self.count += 1;
        Ok((Stage::Running, s, Some(knots)))
    }

    /// Waits for the running key frame's MIRE on its thread ([`join`]) and takes MIRE's
    /// buffers back into `mire`.
    pub(super) fn wait(&mut self, mire: &mut MireContext) -> Result<()> {
        let Some(run) = self.running.take() else {
            return Ok(());
        };
        let result = match run.result {
            KeyResult::Thread(handle) => {
                let (theirs, result, maps) = join(handle).map_err(|_| {
                    NucError::param(
                        "frame",
                        format!("key frame {}: its MIRE panicked", run.index),
                    )
                })?;
                *mire = theirs;
                KeyResult::Ready(result, maps)
            }
            ready => ready,
        };
        self.running = Some(Running { result, ..run });
        Ok(())
    }

    /// Puts the running key frame's correction, knots and s in `window` once its MIRE is done
    /// ([`Self::wait`]); its maps are then the key frame's.
    pub(super) fn join(&mut self, mire: &mut MireContext, window: &mut Window) -> Result<()> {
        self.wait(mire)?;
        let Some(run) = self.running.take() else {
            return Ok(());
        };
        let KeyResult::Ready(result, maps) = run.result else {
            return Err(NucError::param(
                "frame",
                format!("key frame {}: its MIRE was not waited for", run.index),
            ));
        };
        let (image, s) = result?;
        // MIRE ran on the push (`None`): its maps are built now if frames wait for them, by
        // the first frame that needs them otherwise.
        let maps = match maps {
            None if run.index + 1 < window.received() => Some(key_maps(mire, s).map(Arc::new)),
            maps => maps,
        };
        let key_maps = maps.clone().flatten();
        window.take_up(run.index, image, s, key_maps.as_ref())?;
        self.unbuilt = maps.is_none();
        self.maps = Some((s, key_maps));
        self.key_knots = run.input_knots;
        Ok(())
    }

    /// A key frame corrected on this push.
    fn key_now(
        &mut self,
        frame: &Image,
        scaler: &mut Scaler,
        mire: &mut MireContext,
    ) -> Result<Keyed> {
        let (image, s) = scaler.correct(mire, frame)?;
        self.maps = Some((s, None));
        self.unbuilt = true;
        self.key_knots = self.input_knots.clone();
        self.since = 0;
        self.count += 1;
        Ok((Stage::Corrected(image), s, None))
    }

    /// Pushes after a key frame (scheduled, not a scene cut) whose MIRE at `scale` runs
    /// apart ([`Running`]) before it is taken up; the frames pushed in between wait for its
    /// maps with provisional knots. At a fixed s, the next push: the fast path's one sort and
    /// one weighted sum per column fit in a frame period. For the scan, half-way to the next
    /// key frame, never later than the key frame leaves (W pushes on): the frame periods in
    /// between give the scan and the maps their time without delaying a push, while every
    /// frame in between costs a provisional subsample sort of its knots, which a fixed s does
    /// not pay.
    pub(super) fn key_lag(&self, scale: Scale) -> usize {
        match scale {
            Scale::Fixed(_) => 1,
            _ => (self.every / 2).min(self.window).max(1),
        }
    }

    /// Whether the running key frame ([`Running`]) is taken up on this push (`received`
    /// frames in so far): `key_lag` pushes after its own, or before a key frame of its own
    /// (scheduled or at a cut), or at the end of the stream.
    pub(super) fn take_up_now(&self, end_of_stream: bool, received: usize) -> bool {
        let Some(run) = &self.running else {
            return false;
        };
        end_of_stream
            || self.cut == Some(true)
            || self.since + 1 >= self.every
            || received >= run.index + run.lag
    }
}
