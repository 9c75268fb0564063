//! The temporal window of the temporal midway (thesis Part II; Delon's scale-time
//! equalisation): the frames corrected alone wait until frames t−W..t+W are in (t−W..t when
//! causal), then leave specified onto the Gaussian-weighted midway of the window's histograms,
//! the window never straddling a scene cut.

use super::knots::{image_knots, is_scene_cut, knots_of_sample, sample_step, KNOTS};
use super::line_maps::{Affine, LineMaps};
use super::specify::KnotMap;
use crate::error::{NucError, Result};
use photonlab_core::Image;
use std::collections::VecDeque;
use std::sync::Arc;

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

/// A frame corrected alone, or waiting for its key frame's maps (`map_every`): those are
/// applied when the frame leaves, together with its temporal-midway specification (one
/// look-up per pixel, [`LineMaps::apply_at`]).
pub(super) enum Stage {
    Corrected(Image),
    Mapped {
        input: Image,
        /// The key frame's maps, one per plane.
        maps: Arc<Vec<LineMaps>>,
        /// This frame brought to the key frame's global scale.
        to_key: Affine,
    },
    /// A key frame taken up some pushes later ([`super::keys`]); until then its knots are
    /// provisional.
    Running,
    /// A frame pushed after a key frame still running: mapped by that key frame's maps once
    /// it is taken up; until then its knots are provisional (those the previous key frame's
    /// maps give it).
    Waiting {
        input: Image,
        /// This frame brought to the running key frame's global scale.
        to_key: Affine,
    },
}

impl Stage {
    /// The quantile knots of each plane of the corrected frame: for a mapped frame, of its
    /// subsample's mapped values (the knots [`super::quantile_knots`] gives on the mapped
    /// frame, bit for bit, without mapping the whole frame first).
    pub(super) fn knots(&self) -> Vec<Vec<f32>> {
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

/// A frame in the window.
pub(super) struct Pending {
    pub(super) index: usize,
    /// The frame corrected alone; taken when the frame is emitted (only its knots stay).
    pub(super) frame: Option<Stage>,
    /// Quantile knots of each plane.
    pub(super) knots: Vec<Vec<f32>>,
    s: f64,
    /// A scene cut lies between the previous frame and this one.
    cut_before: bool,
}

/// Boxed pending frame (keeps the corrector's `Debug` cheap).
struct PendingBox(Box<Pending>);

impl std::fmt::Debug for PendingBox {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "frame {}", self.0.index)
    }
}

/// The frames whose window is not complete yet, and those it still needs: at most 2W+1.
#[derive(Debug)]
pub(super) struct Window {
    /// Half-width W (0: no temporal midway).
    w: usize,
    /// Only past frames.
    causal: bool,
    buffer: VecDeque<PendingBox>,
    /// Frames pushed so far.
    received: usize,
    /// Frames emitted so far.
    emitted: usize,
    /// Quantile knots of the last frame pushed, as corrected (the next cut test).
    last_knots: Option<Vec<f32>>,
}

impl Window {
    /// An empty window of half-width `w`.
    pub(super) fn new(w: usize, causal: bool) -> Self {
        Window {
            w,
            causal,
            buffer: VecDeque::new(),
            received: 0,
            emitted: 0,
            last_knots: None,
        }
    }

    /// Frames pushed so far.
    pub(super) fn received(&self) -> usize {
        self.received
    }

    /// The frames held.
    #[cfg(test)]
    pub(super) fn pending(&self) -> impl Iterator<Item = &Pending> {
        self.buffer.iter().map(|p| &*p.0)
    }

    /// Adds the next frame, corrected alone (`stage`, scale `s`), with its knots: the
    /// `provisional` ones of a frame whose correction is not known yet, those of the
    /// corrected frame otherwise.
    pub(super) fn push(&mut self, stage: Stage, s: f64, provisional: Option<Vec<Vec<f32>>>) {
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
    }

    /// The frames whose window is now complete: non-causal, frame t leaves once t + W is in;
    /// causal, at once.
    pub(super) fn ready(&mut self) -> Result<Vec<CorrectedFrame>> {
        let lag = if self.causal { 0 } else { self.w };
        let mut out = Vec::new();
        while self.emitted + lag < self.received {
            out.push(self.emit()?);
        }
        Ok(out)
    }

    /// Every frame still held (the end of the stream).
    pub(super) fn flush(&mut self) -> Result<Vec<CorrectedFrame>> {
        let mut out = Vec::new();
        while self.emitted < self.received {
            out.push(self.emit()?);
        }
        Ok(out)
    }

    /// Puts a key frame's correction (`image` at scale `s`) in place, with its knots, and
    /// corrects the frames pushed since, which waited for its `maps` (`None`: the identity):
    /// their knots and the cut tests between them become those of the frames they now are.
    pub(super) fn take_up(
        &mut self,
        index: usize,
        image: Image,
        s: f64,
        maps: Option<&Arc<Vec<LineMaps>>>,
    ) -> Result<()> {
        let stage = Stage::Corrected(image);
        let knots = stage.knots();
        let front = self.buffer.front().map_or(index, |p| p.0.index);
        let entry = self
            .buffer
            .get_mut(index.wrapping_sub(front))
            .ok_or_else(|| NucError::param("frame", format!("key frame {index} left unjoined")))?;
        entry.0.frame = Some(stage);
        entry.0.knots = knots;
        entry.0.s = s;
        let buffer = self.buffer.make_contiguous();
        for k in index - front + 1..buffer.len() {
            let (before, after) = buffer.split_at_mut(k);
            let (prev, entry) = (&before[k - 1].0, &mut after[0].0);
            if let Some(Stage::Waiting { input, to_key }) = entry.frame.take() {
                let stage = match maps {
                    Some(maps) => Stage::Mapped {
                        input,
                        maps: Arc::clone(maps),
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
        Ok(())
    }

    /// The next frame, specified onto the midway of its window.
    fn emit(&mut self) -> Result<CorrectedFrame> {
        let t = self.emitted;
        let w = self.w;
        let sigma = (w as f64 / 2.0).max(0.5);
        let front = self.buffer.front().map_or(t, |p| p.0.index);
        let mut lo = t.saturating_sub(w).max(front);
        let mut hi = if self.causal {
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
