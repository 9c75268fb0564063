//! Frame ranges `A:B[:STEP]` (`--frames`, Python `frames=`): the frames A, A+STEP, … before B,
//! counted from 0, as a Python slice reads them, but out-of-range bounds are refused.

use photonlab_core::error::{CoreError, Result};
use serde::Serialize;
use std::fmt;
use std::str::FromStr;

/// A range of frames: `start`, `start + step`, … strictly before `stop` (the end of the
/// sequence when `None`).
///
/// ```
/// use photonlab_io::FrameRange;
/// let r: FrameRange = "10:20:5".parse()?;
/// assert_eq!(r.indices(100)?, vec![10, 15]);
/// assert_eq!("3".parse::<FrameRange>()?.indices(10)?, vec![3]);
/// assert_eq!("8:".parse::<FrameRange>()?.indices(10)?, vec![8, 9]);
/// assert!("5:20".parse::<FrameRange>()?.indices(10).is_err());
/// # Ok::<(), photonlab_core::CoreError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct FrameRange {
    /// The first frame (counted from 0).
    pub start: usize,
    /// The frame the range stops before; `None` for the end of the sequence.
    pub stop: Option<usize>,
    /// Every `step`-th frame (at least 1).
    pub step: usize,
}

impl Default for FrameRange {
    /// Every frame.
    fn default() -> Self {
        FrameRange::ALL
    }
}

impl FrameRange {
    /// Every frame of the sequence.
    pub const ALL: FrameRange = FrameRange {
        start: 0,
        stop: None,
        step: 1,
    };

    /// True when the range selects every frame.
    ///
    /// ```
    /// assert!(photonlab_io::FrameRange::default().is_all());
    /// assert!(!"1:".parse::<photonlab_io::FrameRange>().unwrap().is_all());
    /// ```
    pub fn is_all(&self) -> bool {
        *self == FrameRange::ALL
    }

    /// True when frame `index` is selected (whatever the sequence length).
    ///
    /// ```
    /// let r: photonlab_io::FrameRange = "2:8:3".parse().unwrap();
    /// assert!(r.contains(2) && r.contains(5) && !r.contains(8) && !r.contains(3));
    /// ```
    pub fn contains(&self, index: usize) -> bool {
        index >= self.start
            && self.stop.is_none_or(|s| index < s)
            && (index - self.start).is_multiple_of(self.step)
    }

    /// True when no frame at or after `index` is selected.
    ///
    /// ```
    /// let r: photonlab_io::FrameRange = "2:8".parse().unwrap();
    /// assert!(!r.is_past(7) && r.is_past(8));
    /// ```
    pub fn is_past(&self, index: usize) -> bool {
        self.stop.is_some_and(|s| index >= s)
    }

    /// Checks the range against a sequence of `len` frames; the error names the frames
    /// the sequence holds.
    ///
    /// ```
    /// let r: photonlab_io::FrameRange = "0:12".parse().unwrap();
    /// assert!(r.check(12).is_ok());
    /// assert!(r.check(11).unwrap_err().to_string().contains("holds 11 frames"));
    /// ```
    pub fn check(&self, len: usize) -> Result<()> {
        let holds = match len {
            0 => "the sequence holds no frame".to_string(),
            1 => "the sequence holds 1 frame (0)".to_string(),
            n => format!("the sequence holds {n} frames (0 to {})", n - 1),
        };
        if self.start >= len || self.stop.is_some_and(|s| s > len) {
            return Err(CoreError::param("frames", format!("{self}: {holds}")));
        }
        Ok(())
    }

    /// The selected frames of a sequence of `len` frames, in order.
    ///
    /// ```
    /// let r: photonlab_io::FrameRange = ":6:2".parse().unwrap();
    /// assert_eq!(r.indices(10).unwrap(), vec![0, 2, 4]);
    /// ```
    pub fn indices(&self, len: usize) -> Result<Vec<usize>> {
        self.check(len)?;
        let stop = self.stop.unwrap_or(len);
        Ok((self.start..stop).step_by(self.step).collect())
    }
}

impl fmt::Display for FrameRange {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:", self.start)?;
        if let Some(s) = self.stop {
            write!(f, "{s}")?;
        }
        if self.step != 1 {
            write!(f, ":{}", self.step)?;
        }
        Ok(())
    }
}

impl FromStr for FrameRange {
    type Err = CoreError;

    /// `A:B[:STEP]`, `A:` (to the end), `:B`, or `A` alone (that frame only).
    ///
    /// ```
    /// use photonlab_io::FrameRange;
    /// assert_eq!("4:9:2".parse::<FrameRange>()?, FrameRange { start: 4, stop: Some(9), step: 2 });
    /// assert!("9:4".parse::<FrameRange>().is_err());
    /// assert!("0:4:0".parse::<FrameRange>().is_err());
    /// assert!("-1:".parse::<FrameRange>().is_err());
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    fn from_str(s: &str) -> Result<Self> {
        let refuse = |why: &str| {
            CoreError::param(
                "frames",
                format!(
                    "{s:?}: {why}; write A:B[:STEP] (frames A to B-1, counted from 0), A: or A"
                ),
            )
        };
        let parts: Vec<&str> = s.trim().split(':').collect();
        let number = |p: &str, what: &str| -> Result<Option<usize>> {
            let p = p.trim();
            if p.is_empty() {
                return Ok(None);
            }
            p.parse::<usize>()
                .map(Some)
                .map_err(|_| refuse(&format!("{what} {p:?} is not a whole number >= 0")))
        };
        let range = match parts.as_slice() {
            [one] => {
                let a = number(one, "frame")?.ok_or_else(|| refuse("empty"))?;
                FrameRange {
                    start: a,
                    stop: Some(a.checked_add(1).ok_or_else(|| refuse("too large"))?),
                    step: 1,
                }
            }
            [a, b] | [a, b, _] => FrameRange {
                start: number(a, "start")?.unwrap_or(0),
                stop: number(b, "stop")?,
                step: match parts.get(2) {
                    Some(st) => number(st, "step")?.unwrap_or(1),
                    None => 1,
                },
            },
            _ => return Err(refuse("too many ':'")),
        };
        if range.step == 0 {
            return Err(refuse("the step must be at least 1"));
        }
        if range.stop.is_some_and(|b| b <= range.start) {
            return Err(refuse("the stop must be after the start"));
        }
        Ok(range)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_print_back_to_what_parses_to_them() {
        for s in ["0:", "3:9", "3:9:2", "0::4", "7:8"] {
            let r: FrameRange = s.parse().unwrap();
            assert_eq!(r.to_string().parse::<FrameRange>().unwrap(), r, "{s}");
        }
        assert_eq!("5".parse::<FrameRange>().unwrap().to_string(), "5:6");
    }

    #[test]
    fn selection_agrees_with_indices() {
        let r: FrameRange = "3:17:4".parse().unwrap();
        let by_contains: Vec<usize> = (0..30).filter(|&i| r.contains(i)).collect();
        assert_eq!(by_contains, r.indices(20).unwrap());
    }

    #[test]
    fn refusals_name_the_parameter_and_the_remedy() {
        for s in ["", "a:b", "1:2:3:4", "4:4", "2:1", "0:9:0", " -3 "] {
            let e = s.parse::<FrameRange>().unwrap_err();
            let m = e.to_string();
            assert!(
                matches!(e, CoreError::Parameter { name: "frames", .. }),
                "{s}: {m}"
            );
            assert!(m.contains("A:B[:STEP]"), "{s}: {m}");
        }
        let e = FrameRange::ALL.check(0).unwrap_err().to_string();
        assert!(e.contains("holds no frame"), "{e}");
    }
}
