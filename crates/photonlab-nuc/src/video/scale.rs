//! The scale of each frame along the sequence: the policy ([`ScalePolicy`], as a user spells
//! it) and its state from frame to frame (the frozen scale, the tracked scan), and the
//! correction of one frame alone at that scale (thesis Part II §4.3 for MIRE's scan, §5 for
//! ADMIRE).

use super::knots::input_cut;
use crate::admire::{admire, AdmireConfig};
use crate::axis::Axis;
use crate::error::{NucError, Result};
use crate::mire::{IdentityRule, MireConfig, MireContext, Scale, MAX_SCALE};
use photonlab_core::Image;

/// How the MIRE scale is chosen along the sequence.
///
/// As a string (`FromStr`, `Display`, serde): `auto` ([`ScalePolicy::PerFrame`]), `fixed`
/// (the scan on the first frame only), `tracked` ([`TRACKED_DEFAULT`]), `tracked:R:N` (R in
/// 0..=[`MAX_TRACKED_RADIUS`] steps, N frames) or a scale in [0, 1024] lines
/// ([`ScalePolicy::Given`]).
///
/// ```
/// use photonlab_nuc::video::ScalePolicy;
/// assert_eq!("tracked:2:30".parse::<ScalePolicy>()?, ScalePolicy::Tracked { radius: 2, refresh: 30 });
/// assert_eq!("2.5".parse::<ScalePolicy>()?, ScalePolicy::Given(2.5));
/// assert_eq!(ScalePolicy::FixedFromFirst { frames: 1 }.to_string(), "fixed");
/// let e = "tracked:2".parse::<ScalePolicy>().unwrap_err().to_string();
/// assert!(e.contains("\"tracked:2\"") && e.contains("tracked:R:N"), "{e}");
/// # Ok::<(), photonlab_nuc::NucError>(())
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum ScalePolicy {
    /// The automatic scan on every frame (`auto`, the default).
    #[default]
    PerFrame,
    /// The automatic scan on the first `frames` frames; the median s* is then reused (the
    /// fast path: one sort and one weighted sum per column and frame). `fixed` is one frame.
    FixedFromFirst {
        /// Frames scanned before the scale is frozen.
        frames: usize,
    },
    /// A given scale for every frame.
    Given(f64),
    /// The automatic scan on every frame, tracked in time: only the scales within `radius`
    /// steps of the previous frame's s* are scanned (and s = 0, the identity of the margin
    /// rule). The whole grid is scanned on the first frame, every `refresh` frames (0:
    /// never on schedule), after a scene cut of the input ([`super::is_scene_cut`] on the
    /// input frames), and whenever the least TV-line of the local window lies on one of its
    /// inner edges (the minimum may then lie beyond). Every scanned TV-line is the value of
    /// the full scan, so the frame is the [`ScalePolicy::PerFrame`] frame bit for bit
    /// whenever TV-line(MIRE_s) is unimodal along the grid (then an interior minimum of a
    /// window is the global one); otherwise it is an approximation (docs/video.md, "Scale policies").
    /// With `denoise` (ADMIRE has its own scan) it is [`ScalePolicy::PerFrame`].
    Tracked {
        /// Grid steps scanned each side of the previous s*.
        radius: usize,
        /// Frames between scheduled full scans (0: only at the start, cuts and edges).
        refresh: usize,
    },
}

/// The tracked policy of `tracked`: two steps each side, a full scan every 30 frames.
pub const TRACKED_DEFAULT: ScalePolicy = ScalePolicy::Tracked {
    radius: 2,
    refresh: 30,
};

/// The largest radius `tracked:R:N` accepts, in grid steps.
pub const MAX_TRACKED_RADIUS: usize = 1000;

/// The forms of a [`ScalePolicy`] string, for the error messages.
fn policy_forms() -> String {
    format!(
        "use auto, fixed, tracked, tracked:R:N (R in 0..={MAX_TRACKED_RADIUS} scan steps each \
         side of the previous s*, a full scan every N frames, 0: never on schedule) or a scale \
         in [0, {MAX_SCALE}] lines, e.g. 2.5"
    )
}

impl ScalePolicy {
    /// [`ScalePolicy::Given`] of a scale in [0, [`MAX_SCALE`]] lines; `text` is what the
    /// user wrote, for the error.
    fn given(s: f64, text: &str) -> Result<Self> {
        if s.is_finite() && (0.0..=MAX_SCALE).contains(&s) {
            Ok(ScalePolicy::Given(s))
        } else {
            Err(NucError::param(
                "s",
                format!(
                    "{text:?}: a scale is in [0, {MAX_SCALE}] lines; {}",
                    policy_forms()
                ),
            ))
        }
    }
}

impl std::str::FromStr for ScalePolicy {
    type Err = NucError;

    /// Parses what `photonlab nuc video --s` takes (surrounding blanks ignored, names in
    /// lower case).
    fn from_str(text: &str) -> Result<Self> {
        let v = text.trim();
        match v {
            "auto" => return Ok(ScalePolicy::PerFrame),
            "fixed" => return Ok(ScalePolicy::FixedFromFirst { frames: 1 }),
            "tracked" => return Ok(TRACKED_DEFAULT),
            _ => {}
        }
        if let Some(rest) = v.strip_prefix("tracked:") {
            let mut it = rest.split(':');
            if let (Some(r), Some(n), None) = (it.next(), it.next(), it.next()) {
                if let (Ok(radius), Ok(refresh)) = (r.parse::<usize>(), n.parse::<usize>()) {
                    if radius <= MAX_TRACKED_RADIUS {
                        return Ok(ScalePolicy::Tracked { radius, refresh });
                    }
                }
            }
            return Err(NucError::param(
                "s",
                format!(
                    "{text:?}: tracked:R:N takes R in 0..={MAX_TRACKED_RADIUS} scan steps and N \
                     frames (0: never on schedule), e.g. tracked:2:30; {}",
                    policy_forms()
                ),
            ));
        }
        match v.parse::<f64>() {
            Ok(s) => ScalePolicy::given(s, text),
            Err(_) => Err(NucError::param(
                "s",
                format!("{text:?}: {}", policy_forms()),
            )),
        }
    }
}

/// The canonical string, which [`ScalePolicy::from_str`](std::str::FromStr) reads back:
/// `auto`, `fixed`, `tracked` for [`TRACKED_DEFAULT`], `tracked:R:N`, or the scale (`2.5`).
/// A scale frozen after more than one frame, which no command line asks for, is written
/// `fixed:N` and not read back.
impl std::fmt::Display for ScalePolicy {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            ScalePolicy::PerFrame => f.write_str("auto"),
            ScalePolicy::FixedFromFirst { frames: 1 } => f.write_str("fixed"),
            ScalePolicy::FixedFromFirst { frames } => write!(f, "fixed:{frames}"),
            ScalePolicy::Given(s) => write!(f, "{s}"),
            p if p == TRACKED_DEFAULT => f.write_str("tracked"),
            ScalePolicy::Tracked { radius, refresh } => write!(f, "tracked:{radius}:{refresh}"),
        }
    }
}

impl serde::Serialize for ScalePolicy {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

/// A string of [`ScalePolicy`]'s forms, or a number (a given scale).
impl<'de> serde::Deserialize<'de> for ScalePolicy {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        #[derive(serde::Deserialize)]
        #[serde(untagged)]
        enum Form {
            Text(String),
            Scale(f64),
        }
        match Form::deserialize(d)? {
            Form::Text(t) => t.parse(),
            Form::Scale(s) => ScalePolicy::given(s, &s.to_string()),
        }
        .map_err(serde::de::Error::custom)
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

/// The scale policy's state along the sequence, and the correction of a frame alone at the
/// scale it gives.
#[derive(Debug)]
pub(super) struct Scaler {
    axis: Axis,
    /// The scan of the automatic scale.
    scan: Scale,
    policy: ScalePolicy,
    /// ADMIRE (its own scan at each frame) instead of MIRE.
    denoise: bool,
    /// The scale every frame now gets ([`ScalePolicy::Given`], or frozen by
    /// [`ScalePolicy::FixedFromFirst`]).
    frozen: Option<f64>,
    /// The s* of the frames scanned before the scale is frozen.
    first_scales: Vec<f64>,
    /// The scan's grid (`scan.scales()`).
    grid: Vec<f64>,
    /// [`ScalePolicy::Tracked`]: the state of the tracked scan.
    track: Track,
}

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

impl Scaler {
    /// The state before the first frame (`scan` checked).
    pub(super) fn new(axis: Axis, scan: Scale, policy: ScalePolicy, denoise: bool) -> Result<Self> {
        Ok(Scaler {
            axis,
            scan,
            policy,
            denoise,
            frozen: match policy {
                ScalePolicy::Given(s) => Some(s),
                _ => None,
            },
            first_scales: Vec::new(),
            grid: scan.scales()?,
            track: Track::default(),
        })
    }

    /// Full scans of the grid so far with [`ScalePolicy::Tracked`].
    pub(super) fn full_scans(&self) -> usize {
        self.track.full_scans
    }

    /// The scale of a key frame's MIRE when it can run apart from this state: a fixed or
    /// frozen s, or the whole scan (not the tracked scan, not before the first frames fix s,
    /// not ADMIRE).
    pub(super) fn background_scale(&self) -> Option<Scale> {
        if self.denoise {
            return None;
        }
        match (self.policy, self.frozen) {
            (_, Some(s)) => Some(Scale::Fixed(s)),
            (ScalePolicy::PerFrame, None) => Some(self.scan),
            _ => None,
        }
    }

    /// Corrects `frame` alone (MIRE, or ADMIRE with `denoise`) at the policy's scale, in
    /// `mire`'s buffers; returns it with its s and moves the policy on.
    pub(super) fn correct(
        &mut self,
        mire: &mut MireContext,
        frame: &Image,
    ) -> Result<(Image, f64)> {
        let scale = match self.frozen {
            Some(s) => Scale::Fixed(s),
            None => self.scan,
        };
        let (image, s) = if self.denoise {
            let r = admire(
                frame,
                &AdmireConfig {
                    axis: self.axis,
                    scale,
                    ..AdmireConfig::default()
                },
            )?;
            (r.image, r.s_star)
        } else if let (ScalePolicy::Tracked { radius, refresh }, None) = (self.policy, self.frozen)
        {
            self.tracked(mire, frame, radius, refresh)?
        } else {
            mire_once(mire, frame, self.axis, scale)?
        };
        if let ScalePolicy::FixedFromFirst { frames } = self.policy {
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

    /// MIRE of `frame` with the tracked scan of [`ScalePolicy::Tracked`].
    fn tracked(
        &mut self,
        mire: &mut MireContext,
        frame: &Image,
        radius: usize,
        refresh: usize,
    ) -> Result<(Image, f64)> {
        let axis = self.axis;
        // The rules of MireConfig::default(), as the per-frame scan.
        let rule = IdentityRule::DEFAULT;
        MireContext::check_scan(frame, axis, rule)?;
        let cut = input_cut(&mut self.track.input_knots, frame);
        let n = self.grid.len();
        mire.rank(frame, axis);
        let tv_before = crate::mire::tv_line(frame, axis);
        let scheduled = refresh > 0 && self.track.since_full + 1 >= refresh;
        let local = match self.track.prev {
            Some(p) if !cut && !scheduled && 2 * radius + 1 < n => {
                let (lo, hi) = (p.saturating_sub(radius), (p + radius).min(n - 1));
                // s = 0 first (the margin rule needs the identity), then the window.
                let idx: Vec<usize> = (lo > 0).then_some(0).into_iter().chain(lo..=hi).collect();
                let scales: Vec<f64> = idx.iter().map(|&i| self.grid[i]).collect();
                let tv = mire.scan_ranked(tv_before, &scales);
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
                let rest = mire.scan_ranked(tv_before, &missing);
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
        let r = mire.choose_and_render(frame, axis, rule, tv_before, tv_by_s)?;
        self.track.prev = self.grid.iter().position(|&s| s == r.s_star);
        Ok((r.image, r.s_star))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(s: &str) -> Result<ScalePolicy> {
        s.parse()
    }

    #[test]
    fn every_command_line_form_parses() {
        assert_eq!(parse("auto").unwrap(), ScalePolicy::PerFrame);
        assert_eq!(
            parse(" fixed ").unwrap(),
            ScalePolicy::FixedFromFirst { frames: 1 }
        );
        assert_eq!(parse("tracked").unwrap(), TRACKED_DEFAULT);
        assert_eq!(
            parse("tracked:2:30").unwrap(),
            ScalePolicy::Tracked {
                radius: 2,
                refresh: 30
            }
        );
        assert_eq!(
            parse("tracked:0:0").unwrap(),
            ScalePolicy::Tracked {
                radius: 0,
                refresh: 0
            }
        );
        assert_eq!(
            parse("tracked:1000:7").unwrap(),
            ScalePolicy::Tracked {
                radius: 1000,
                refresh: 7
            }
        );
        assert_eq!(parse("2.5").unwrap(), ScalePolicy::Given(2.5));
        assert_eq!(parse("0").unwrap(), ScalePolicy::Given(0.0));
        assert_eq!(parse("1024").unwrap(), ScalePolicy::Given(1024.0));
        assert_eq!(parse("1e1").unwrap(), ScalePolicy::Given(10.0));
    }

    #[test]
    fn refused_forms_name_the_value_and_list_the_forms() {
        for bad in [
            "",
            "Auto",
            "FIXED",
            "fast",
            "tracked:",
            "tracked:2",
            "tracked:2:30:1",
            "tracked:x:30",
            "tracked:2:-1",
            "tracked:1001:30",
            "-0.5",
            "1024.5",
            "inf",
            "NaN",
        ] {
            let e = parse(bad).unwrap_err();
            assert!(e.is_input_error());
            let m = e.to_string();
            assert!(m.starts_with("invalid s: "), "{m}");
            assert!(m.contains(&format!("{bad:?}")), "{m}");
            for form in ["auto", "fixed", "tracked:R:N", "[0, 1024]"] {
                assert!(m.contains(form), "{bad:?}: {m}");
            }
        }
    }

    #[test]
    fn the_canonical_string_reads_back() {
        for p in [
            ScalePolicy::PerFrame,
            ScalePolicy::FixedFromFirst { frames: 1 },
            TRACKED_DEFAULT,
            ScalePolicy::Tracked {
                radius: 2,
                refresh: 0,
            },
            ScalePolicy::Tracked {
                radius: 7,
                refresh: 30,
            },
            ScalePolicy::Given(0.0),
            ScalePolicy::Given(2.5),
            ScalePolicy::Given(3.0),
            ScalePolicy::Given(1e-7),
            ScalePolicy::Given(1024.0),
        ] {
            let s = p.to_string();
            assert_eq!(parse(&s).unwrap(), p, "{s}");
        }
        assert_eq!(TRACKED_DEFAULT.to_string(), "tracked");
        assert_eq!(ScalePolicy::Given(3.0).to_string(), "3");
        assert_eq!(ScalePolicy::default().to_string(), "auto");
        assert_eq!(
            ScalePolicy::FixedFromFirst { frames: 3 }.to_string(),
            "fixed:3"
        );
    }

    #[test]
    fn serde_reads_the_strings_and_numbers() {
        let p: ScalePolicy = serde_json::from_str("\"tracked:2:30\"").unwrap();
        assert_eq!(
            p,
            ScalePolicy::Tracked {
                radius: 2,
                refresh: 30
            }
        );
        let g: ScalePolicy = serde_json::from_str("2.5").unwrap();
        assert_eq!(g, ScalePolicy::Given(2.5));
        assert!(serde_json::from_str::<ScalePolicy>("2000").is_err());
        assert!(serde_json::from_str::<ScalePolicy>("\"often\"").is_err());
        assert_eq!(
            serde_json::to_string(&TRACKED_DEFAULT).unwrap(),
            "\"tracked\""
        );
    }
}
