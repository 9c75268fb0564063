//! FLIR sequences (`.seq`, and `.csq` whose frames are JPEG-LS): FFF frames back to back,
//! indexed once from their headers and directories without decoding a pixel, then read at
//! random or as a range decoded in parallel and delivered in order (layout: docs/formats.md).

use super::flir_file::{decode_fff_bytes, FlirContainer, FlirFile, Visible};
use super::flir_meta::{
    announced_record, check_raw_head, parse_camera_info, CameraInfo, FlirDateTime,
    RECORD_CAMERA_INFO, RECORD_RAW,
};
use super::radiometry::Calibration;
use super::stream::{in_frame, StreamError};
use super::{fff_extent, FffExtent};
use super::{DecodeLimits, FrameRange};
use photonlab_core::error::{CoreError, Result};
use rayon::prelude::*;
use serde::Serialize;
use std::collections::VecDeque;
use std::fs::File;
use std::io::{Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Where one frame lies in the file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct FrameEntry {
    /// Byte offset of the frame's FFF header.
    pub offset: u64,
    /// Bytes the frame occupies (its header, directory and records).
    pub len: u64,
}

/// How the file ends after its last complete frame.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum SequenceEnd {
    /// The last frame ends at the end of the file.
    Complete,
    /// The file ends inside frame `frame`, which has `have` of the `need` bytes it announces.
    Truncated {
        /// Index of the cut frame (the number of complete frames).
        frame: usize,
        /// Its byte offset.
        offset: u64,
        /// Bytes present.
        have: u64,
        /// Bytes its header and directory announce (a lower bound when even those are cut).
        need: u64,
    },
    /// Frame `frame` has no readable FFF header or directory.
    Corrupt {
        /// Index of the bad frame.
        frame: usize,
        /// Its byte offset.
        offset: u64,
        /// What is wrong.
        reason: String,
    },
}

enum Bytes {
    File(PathBuf),
    Memory(Arc<Vec<u8>>),
}

trait Source: Read + Seek + Send {}
impl<T: Read + Seek + Send> Source for T {}

/// The frame index of a FLIR `.seq`/`.csq`, and the frames read through it.
///
/// ```
/// use photonlab_io::{flir::FlirSequence, FrameRange};
/// let t420 = std::fs::read(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/infrared/flir_t420.fff"))?;
/// let seq = FlirSequence::from_bytes("three.seq".as_ref(), [t420.clone(), t420.clone(), t420].concat(), Default::default())?;
/// assert_eq!(seq.len(), 3);
/// let f = seq.frame(2)?;
/// assert_eq!((f.metadata.frame_index, f.counts.width()), (Some(2), 320));
/// let picked: Vec<_> = seq.frames("1:".parse()?)?.collect::<Result<_, _>>()?;
/// assert_eq!(picked.len(), 2);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Clone)]
pub struct FlirSequence {
    inner: Arc<Inner>,
}

struct Inner {
    path: PathBuf,
    bytes: Bytes,
    entries: Vec<FrameEntry>,
    end: SequenceEnd,
    limits: DecodeLimits,
}

impl std::fmt::Debug for FlirSequence {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FlirSequence")
            .field("path", &self.inner.path)
            .field("frames", &self.inner.entries.len())
            .field("end", &self.inner.end)
            .finish()
    }
}

impl FlirSequence {
    /// Indexes the `.seq`/`.csq` at `path` under the default limits. A file whose first frame
    /// is unreadable is refused; a later bad or cut frame ends the index ([`Self::end`]).
    ///
    /// ```no_run
    /// let seq = photonlab_io::flir::FlirSequence::open("flight.csq".as_ref())?;
    /// println!("{} frames", seq.len());
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn open(path: &Path) -> Result<Self> {
        Self::open_with(path, DecodeLimits::default())
    }

    /// [`Self::open`] under `limits` (each frame's announced size is checked against them).
    ///
    /// ```
    /// use photonlab_io::{flir::FlirSequence, DecodeLimits};
    /// let p = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/infrared/flir_t420.fff");
    /// let tight = DecodeLimits { max_dimension: 64, max_bytes: 1 << 10 };
    /// assert!(FlirSequence::open_with(p.as_ref(), tight).is_err());
    /// assert_eq!(FlirSequence::open_with(p.as_ref(), DecodeLimits::default())?.len(), 1);
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn open_with(path: &Path, limits: DecodeLimits) -> Result<Self> {
        Self::index_file(path, limits)?.refuse_empty()
    }

    /// The index of the file at `path`, which may hold no complete frame (a stream reader
    /// delivers nothing, then [`Self::end_error`]).
    pub(crate) fn index_file(path: &Path, limits: DecodeLimits) -> Result<Self> {
        let meta = super::check_input_file(path)?;
        let mut f = File::open(path).map_err(|e| CoreError::io(path, e))?;
        let mut head = Vec::with_capacity(4096);
        (&mut f)
            .take(4096)
            .read_to_end(&mut head)
            .map_err(|e| CoreError::io(path, e))?;
        if let Some(e) = super::refused_format(path, &head) {
            return Err(e);
        }
        let (entries, end) = build_index(&mut f, meta.len(), limits, path)?;
        Ok(Self::build(
            path,
            Bytes::File(path.to_path_buf()),
            entries,
            end,
            limits,
        ))
    }

    /// Indexes a sequence held in memory; `name` only names errors.
    ///
    /// ```
    /// use photonlab_io::flir::{FlirSequence, SequenceEnd};
    /// let t420 = std::fs::read(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/infrared/flir_t420.fff"))?;
    /// let cut = [t420.clone(), t420[..1000].to_vec()].concat();
    /// let seq = FlirSequence::from_bytes("cut.seq".as_ref(), cut, Default::default())?;
    /// assert_eq!(seq.len(), 1);
    /// assert!(matches!(seq.end(), SequenceEnd::Truncated { frame: 1, have: 1000, .. }));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn from_bytes(name: &Path, bytes: Vec<u8>, limits: DecodeLimits) -> Result<Self> {
        if let Some(e) = super::refused_format(name, &bytes) {
            return Err(e);
        }
        let len = bytes.len() as u64;
        let bytes = Arc::new(bytes);
        let mut cursor = std::io::Cursor::new(bytes.as_slice());
        let (entries, end) = build_index(&mut cursor, len, limits, name)?;
        Self::build(name, Bytes::Memory(bytes), entries, end, limits).refuse_empty()
    }

    fn build(
        path: &Path,
        bytes: Bytes,
        entries: Vec<FrameEntry>,
        end: SequenceEnd,
        limits: DecodeLimits,
    ) -> Self {
        FlirSequence {
            inner: Arc::new(Inner {
                path: path.to_path_buf(),
                bytes,
                entries,
                end,
                limits,
            }),
        }
    }

    fn refuse_empty(self) -> Result<Self> {
        let (seq, path) = (&self, &self.inner.path);
        if seq.is_empty() {
            return Err(match seq.end_error() {
                Some(StreamError::Core(e)) => e,
                Some(t @ StreamError::Truncated { .. }) => {
                    CoreError::decoding(path, format!("not a complete FLIR sequence: {t}"))
                }
                None => CoreError::decoding(path, "the sequence holds no frame"),
            });
        }
        Ok(self)
    }

    /// The file (or name) the sequence was read from.
    ///
    /// ```
    /// # let t420 = std::fs::read(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/infrared/flir_t420.fff"))?;
    /// let seq = photonlab_io::flir::FlirSequence::from_bytes("a.seq".as_ref(), t420, Default::default())?;
    /// assert_eq!(seq.path(), std::path::Path::new("a.seq"));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn path(&self) -> &Path {
        &self.inner.path
    }

    pub(crate) fn limits(&self) -> DecodeLimits {
        self.inner.limits
    }

    /// The number of complete frames.
    ///
    /// ```
    /// # let t420 = std::fs::read(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/infrared/flir_t420.fff"))?;
    /// let seq = photonlab_io::flir::FlirSequence::from_bytes("a.seq".as_ref(), t420, Default::default())?;
    /// assert_eq!(seq.len(), 1);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn len(&self) -> usize {
        self.inner.entries.len()
    }

    /// True when no frame is complete (never, for an opened sequence).
    ///
    /// ```
    /// # let t420 = std::fs::read(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/infrared/flir_t420.fff"))?;
    /// let seq = photonlab_io::flir::FlirSequence::from_bytes("a.seq".as_ref(), t420, Default::default())?;
    /// assert!(!seq.is_empty());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn is_empty(&self) -> bool {
        self.inner.entries.is_empty()
    }

    /// Where each complete frame lies.
    ///
    /// ```
    /// # let t420 = std::fs::read(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/infrared/flir_t420.fff"))?;
    /// let n = t420.len() as u64;
    /// let seq = photonlab_io::flir::FlirSequence::from_bytes("a.seq".as_ref(), [t420.clone(), t420].concat(), Default::default())?;
    /// assert_eq!(seq.entries()[1].offset, n);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn entries(&self) -> &[FrameEntry] {
        &self.inner.entries
    }

    /// How the file ends after the last complete frame.
    ///
    /// ```
    /// # let t420 = std::fs::read(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/infrared/flir_t420.fff"))?;
    /// let seq = photonlab_io::flir::FlirSequence::from_bytes("a.seq".as_ref(), t420, Default::default())?;
    /// assert_eq!(seq.end(), &photonlab_io::flir::SequenceEnd::Complete);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn end(&self) -> &SequenceEnd {
        &self.inner.end
    }

    /// The error a reader of every frame meets after the last complete one, if the file does
    /// not end cleanly: [`StreamError::Truncated`] or a decoding error naming the frame.
    ///
    /// ```
    /// # let t420 = std::fs::read(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/infrared/flir_t420.fff"))?;
    /// let bad = [t420.clone(), b"FFF\0 not a header at all, but long enough to be read as one....".to_vec()].concat();
    /// let seq = photonlab_io::flir::FlirSequence::from_bytes("b.seq".as_ref(), bad, Default::default())?;
    /// let e = seq.end_error().unwrap().to_string();
    /// assert!(e.contains("frame 1 (counted from 0)"), "{e}");
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn end_error(&self) -> Option<StreamError> {
        let path = &self.inner.path;
        match &self.inner.end {
            SequenceEnd::Complete => None,
            SequenceEnd::Truncated {
                frame, have, need, ..
            } => Some(StreamError::Truncated {
                complete: *frame,
                extra: *have as usize,
                frame_bytes: *need as usize,
            }),
            SequenceEnd::Corrupt {
                frame,
                offset,
                reason,
            } => Some(StreamError::Core(in_frame(
                path,
                *frame,
                Some(*offset),
                CoreError::decoding(path, reason.clone()),
            ))),
        }
    }

    fn entry(&self, index: usize) -> Result<FrameEntry> {
        self.inner.entries.get(index).copied().ok_or_else(|| {
            FrameRange {
                start: index,
                stop: None,
                step: 1,
            }
            .check(self.len())
            .err()
            .unwrap_or_else(|| CoreError::param("frames", format!("no frame {index}")))
        })
    }

    fn open_source(&self) -> Result<Box<dyn Source>> {
        Ok(match &self.inner.bytes {
            Bytes::File(p) => Box::new(File::open(p).map_err(|e| CoreError::io(p, e))?),
            Bytes::Memory(b) => Box::new(std::io::Cursor::new(SharedBytes(b.clone()))),
        })
    }

    fn read_at(&self, src: &mut dyn Source, offset: u64, len: usize) -> Result<Vec<u8>> {
        let path = &self.inner.path;
        let mut buf = vec![0u8; len];
        src.seek(SeekFrom::Start(offset))
            .and_then(|_| src.read_exact(&mut buf))
            .map_err(|e| CoreError::io(path, e))?;
        Ok(buf)
    }

    fn decode(&self, index: usize, bytes: &[u8]) -> Result<FlirFile> {
        let (path, limits) = (&self.inner.path, self.inner.limits);
        let offset = self.inner.entries[index].offset;
        let mut f = decode_fff_bytes(path, bytes, FlirContainer::SeqFrame, Visible::Skip, limits)
            .map_err(|e| in_frame(path, index, Some(offset), e))?;
        f.metadata.frame_index = Some(index);
        Ok(f)
    }

    /// Frame `index` (counted from 0), decoded, with its own calibration.
    ///
    /// ```
    /// # let t420 = std::fs::read(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/infrared/flir_t420.fff"))?;
    /// let seq = photonlab_io::flir::FlirSequence::from_bytes("a.seq".as_ref(), t420, Default::default())?;
    /// assert_eq!(seq.frame(0)?.counts.min_max(), (17899.0, 19192.0));
    /// assert!(seq.frame(1).unwrap_err().to_string().contains("holds 1 frame"));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn frame(&self, index: usize) -> Result<FlirFile> {
        let e = self.entry(index)?;
        let mut src = self.open_source()?;
        let bytes = self.read_at(&mut *src, e.offset, e.len as usize)?;
        self.decode(index, &bytes)
    }

    /// The camera-info record of frame `index` (its calibration and timestamp), read without
    /// the frame's pixels: what `ir info` lists for every frame.
    ///
    /// ```
    /// # let t420 = std::fs::read(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/infrared/flir_t420.fff"))?;
    /// let seq = photonlab_io::flir::FlirSequence::from_bytes("a.seq".as_ref(), t420, Default::default())?;
    /// let cam = seq.camera(0)?.unwrap();
    /// assert_eq!(cam.calibration.unwrap().planck_o, -5588.0);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn camera(&self, index: usize) -> Result<Option<CameraInfo>> {
        let mut src = self.open_source()?;
        self.camera_from(&mut *src, index)
    }

    /// [`Self::camera`] for every frame of `range`, through one open file.
    ///
    /// ```
    /// # let t420 = std::fs::read(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/infrared/flir_t420.fff"))?;
    /// let seq = photonlab_io::flir::FlirSequence::from_bytes("a.seq".as_ref(), [t420.clone(), t420].concat(), Default::default())?;
    /// assert_eq!(seq.cameras(Default::default())?.len(), 2);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn cameras(&self, range: FrameRange) -> Result<Vec<Option<CameraInfo>>> {
        let mut src = self.open_source()?;
        range
            .indices(self.len())?
            .into_iter()
            .map(|i| self.camera_from(&mut *src, i))
            .collect()
    }

    fn camera_from(&self, src: &mut dyn Source, index: usize) -> Result<Option<CameraInfo>> {
        let e = self.entry(index)?;
        let path = &self.inner.path;
        let place = |err| in_frame(path, index, Some(e.offset), err);
        let head_len = header_and_directory_len(src, e, path)?;
        let head = self.read_at(src, e.offset, head_len)?;
        check_raw(src, e, &head, path, self.inner.limits).map_err(place)?;
        let Some((off, len, _)) =
            announced_record(path, &head, RECORD_CAMERA_INFO).map_err(place)?
        else {
            return Ok(None);
        };
        if off.checked_add(len).is_none_or(|end| end as u64 > e.len) {
            return Err(place(CoreError::decoding(
                path,
                "the camera-info record lies outside the frame",
            )));
        }
        let data = self.read_at(src, e.offset + off as u64, len)?;
        parse_camera_info(path, &data).map(Some).map_err(place)
    }

    /// The frames of `range`, decoded in parallel batches of a few frames on the current
    /// rayon pool and delivered in order; memory holds one batch whatever the length. When the
    /// range runs to the end of a file that does not end cleanly, the last item is that
    /// error ([`Self::end_error`]).
    ///
    /// ```
    /// # let t420 = std::fs::read(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/infrared/flir_t420.fff"))?;
    /// let seq = photonlab_io::flir::FlirSequence::from_bytes("a.seq".as_ref(), vec![t420; 5].concat(), Default::default())?;
    /// let idx: Vec<_> = seq.frames("0::2".parse()?)?.map(|f| f.unwrap().metadata.frame_index.unwrap()).collect();
    /// assert_eq!(idx, vec![0, 2, 4]);
    /// assert!(seq.frames("4:9".parse()?).is_err());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn frames(&self, range: FrameRange) -> Result<SequenceFrames> {
        let indices = range.indices(self.len())?;
        let reaches_end = range.stop.is_none();
        Ok(SequenceFrames {
            seq: self.clone(),
            indices: indices.into(),
            ready: VecDeque::new(),
            batch: 2 * rayon::current_num_threads().max(1),
            source: None,
            tail: reaches_end && self.inner.end != SequenceEnd::Complete,
            done: false,
        })
    }
}

/// One frame of a sequence as `ir info` lists it: where it lies and what its camera-info
/// record says, read without its pixels ([`FlirSequence::frame_infos`]).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FrameInfo {
    /// The frame's index (counted from 0).
    pub index: usize,
    /// Byte offset of its FFF header.
    pub offset: u64,
    /// Bytes it occupies.
    pub bytes: u64,
    /// When it was taken (`None` without a camera-info record or a date in it).
    pub timestamp: Option<FlirDateTime>,
    /// Its calibration, only when it differs from the first listed frame's.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub calibration: Option<Calibration>,
}

impl FrameInfo {
    /// The frame rate (frames per second) the timestamps of `frames` show, from the first and
    /// last dated frames; `None` when fewer than two are dated or no time passes.
    ///
    /// ```
    /// # let t420 = std::fs::read(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/infrared/flir_t420.fff"))?;
    /// let seq = photonlab_io::flir::FlirSequence::from_bytes("a.seq".as_ref(), vec![t420; 3].concat(), Default::default())?;
    /// let info = seq.frame_infos(Default::default())?;
    /// // Three copies of one frame carry one timestamp: no rate to show.
    /// assert_eq!(photonlab_io::flir::FrameInfo::frame_rate(&info), None);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn frame_rate(frames: &[FrameInfo]) -> Option<f64> {
        let ms = |f: &FrameInfo| {
            f.timestamp.as_ref().map(|t| {
                (
                    f.index,
                    t.unix_seconds as f64 * 1e3 + f64::from(t.milliseconds),
                )
            })
        };
        let first = frames.iter().find_map(ms)?;
        let last = frames.iter().rev().find_map(ms)?;
        let dt = (last.1 - first.1) / 1e3;
        (last.0 > first.0 && dt > 0.0).then(|| (last.0 - first.0) as f64 / dt)
    }
}

impl FlirSequence {
    /// [`FrameInfo`] of every frame of `range`, from the camera-info records alone: what
    /// `ir info` lists without decoding a pixel.
    ///
    /// ```
    /// # let t420 = std::fs::read(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/infrared/flir_t420.fff"))?;
    /// let seq = photonlab_io::flir::FlirSequence::from_bytes("a.seq".as_ref(), vec![t420; 4].concat(), Default::default())?;
    /// let info = seq.frame_infos("1::2".parse()?)?;
    /// assert_eq!(info.iter().map(|f| f.index).collect::<Vec<_>>(), vec![1, 3]);
    /// assert_eq!(info[1].timestamp.as_ref().unwrap().iso8601, "2024-08-23T14:29:24.092+00:00");
    /// assert!(info[1].calibration.is_none()); // the same as the first listed
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn frame_infos(&self, range: FrameRange) -> Result<Vec<FrameInfo>> {
        let indices = range.indices(self.len())?;
        let cameras = self.cameras(range)?;
        let mut first: Option<Option<Calibration>> = None;
        Ok(indices
            .into_iter()
            .zip(cameras)
            .map(|(index, cam)| {
                let e = self.inner.entries[index];
                let (timestamp, cal) = match cam {
                    Some(c) => (c.date_time_original, c.calibration),
                    None => (None, None),
                };
                let differs = first.get_or_insert_with(|| cal.clone()) != &cal;
                FrameInfo {
                    index,
                    offset: e.offset,
                    bytes: e.len,
                    timestamp,
                    calibration: if differs { cal } else { None },
                }
            })
            .collect())
    }
}

/// The first bytes a raw thermal record's checks need: its header and the JPEG-LS marker
/// segments before the scan.
const RAW_HEAD_BYTES: usize = 4096;

/// Checks the raw thermal record of frame `e` (whose header and directory are `head`) from its
/// first bytes: what a decoder would refuse before decoding, found without decoding.
fn check_raw(
    src: &mut dyn Source,
    e: FrameEntry,
    head: &[u8],
    path: &Path,
    limits: DecodeLimits,
) -> Result<()> {
    let Some((off, len, subtype)) = announced_record(path, head, RECORD_RAW)? else {
        return Err(CoreError::decoding(
            path,
            "the FLIR FFF has no raw thermal image record (type 1)",
        ));
    };
    if off.checked_add(len).is_none_or(|end| end as u64 > e.len) {
        return Err(CoreError::decoding(
            path,
            "the raw thermal record lies outside the frame",
        ));
    }
    let mut first = vec![0u8; len.min(RAW_HEAD_BYTES)];
    src.seek(SeekFrom::Start(e.offset + off as u64))
        .and_then(|_| src.read_exact(&mut first))
        .map_err(|err| CoreError::io(path, err))?;
    check_raw_head(path, &first, len, subtype, limits)
}

/// The bytes of a frame's header and directory (from its header).
fn header_and_directory_len(src: &mut dyn Source, e: FrameEntry, path: &Path) -> Result<usize> {
    let mut head = [0u8; 64];
    src.seek(SeekFrom::Start(e.offset))
        .and_then(|_| src.read_exact(&mut head))
        .map_err(|err| CoreError::io(path, err))?;
    match fff_extent(&head) {
        Ok(FffExtent::NeedAtLeast(n)) => Ok(n.min(e.len as usize)),
        _ => Ok(64),
    }
}

/// Frames of a [`FlirSequence`] range, in order ([`FlirSequence::frames`]).
pub struct SequenceFrames {
    seq: FlirSequence,
    indices: VecDeque<usize>,
    ready: VecDeque<std::result::Result<FlirFile, StreamError>>,
    batch: usize,
    source: Option<Box<dyn Source>>,
    tail: bool,
    done: bool,
}

impl std::fmt::Debug for SequenceFrames {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SequenceFrames")
            .field("sequence", &self.seq)
            .field("remaining", &self.indices.len())
            .finish()
    }
}

impl SequenceFrames {
    /// Frames still to deliver (the trailing error, if any, not counted).
    ///
    /// ```
    /// # let t420 = std::fs::read(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/infrared/flir_t420.fff"))?;
    /// let seq = photonlab_io::flir::FlirSequence::from_bytes("a.seq".as_ref(), vec![t420; 3].concat(), Default::default())?;
    /// let mut frames = seq.frames(Default::default())?;
    /// frames.next();
    /// assert_eq!(frames.remaining(), 2);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn remaining(&self) -> usize {
        self.indices.len() + self.ready.len()
    }

    fn refill(&mut self) -> Result<()> {
        if self.source.is_none() {
            self.source = Some(self.seq.open_source()?);
        }
        let take = self.batch.min(self.indices.len());
        let mut raw = Vec::with_capacity(take);
        for _ in 0..take {
            let i = self.indices.pop_front().unwrap_or_default();
            let e = self.seq.inner.entries[i];
            let src = self.source.as_deref_mut().ok_or_else(|| {
                CoreError::io(&self.seq.inner.path, std::io::ErrorKind::NotFound.into())
            })?;
            raw.push((i, self.seq.read_at(src, e.offset, e.len as usize)?));
        }
        // Reading stays sequential (one file position); decoding is where the time goes.
        let decoded: Vec<_> = raw
            .into_par_iter()
            .map(|(i, b)| self.seq.decode(i, &b).map_err(StreamError::from))
            .collect();
        self.ready.extend(decoded);
        Ok(())
    }
}

impl Iterator for SequenceFrames {
    type Item = std::result::Result<FlirFile, StreamError>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.done {
            return None;
        }
        if self.ready.is_empty() && !self.indices.is_empty() {
            if let Err(e) = self.refill() {
                self.done = true;
                return Some(Err(e.into()));
            }
        }
        match self.ready.pop_front() {
            Some(Ok(f)) => Some(Ok(f)),
            Some(Err(e)) => {
                self.done = true;
                Some(Err(e))
            }
            None => {
                self.done = true;
                if self.tail {
                    self.seq.end_error().map(Err)
                } else {
                    None
                }
            }
        }
    }

    fn size_hint(&self) -> (usize, Option<usize>) {
        let n = self.remaining();
        (n.min(1), Some(n + usize::from(self.tail)))
    }
}

/// A shared in-memory sequence as a `Cursor` target.
struct SharedBytes(Arc<Vec<u8>>);

impl AsRef<[u8]> for SharedBytes {
    fn as_ref(&self) -> &[u8] {
        self.0.as_slice()
    }
}

/// Walks the frames' headers and directories from the start of the file: their extents, and
/// how the file ends. I/O failures are errors; a bad or cut frame ends the index.
fn build_index(
    src: &mut dyn Source,
    total: u64,
    limits: DecodeLimits,
    path: &Path,
) -> Result<(Vec<FrameEntry>, SequenceEnd)> {
    let mut entries = Vec::new();
    let mut pos = 0u64;
    let mut buf = Vec::new();
    while pos < total {
        let frame = entries.len();
        let avail = total - pos;
        src.seek(SeekFrom::Start(pos))
            .map_err(|e| CoreError::io(path, e))?;
        buf.clear();
        let mut need = 64usize;
        let len = loop {
            let want = (need as u64).min(avail) as usize;
            if want > buf.len() {
                let have = buf.len();
                buf.resize(want, 0);
                src.read_exact(&mut buf[have..])
                    .map_err(|e| CoreError::io(path, e))?;
            }
            let announced = match fff_extent(&buf) {
                Err(reason) => {
                    let reason = format!("not a readable FLIR FFF frame: {reason}");
                    return Ok((entries, corrupt(frame, pos, reason)));
                }
                Ok(FffExtent::Frame(n)) => n,
                Ok(FffExtent::NeedAtLeast(n)) if n <= buf.len() => {
                    // The header says it needs no more than it has: not a valid FFF.
                    let reason = "its header announces no directory".to_string();
                    return Ok((entries, corrupt(frame, pos, reason)));
                }
                Ok(FffExtent::NeedAtLeast(n)) => n,
            };
            if announced as u64 > limits.max_bytes {
                let reason = format!(
                    "its header announces {announced} bytes, more than the {}-byte limit",
                    limits.max_bytes
                );
                return Ok((entries, corrupt(frame, pos, reason)));
            }
            if announced as u64 > avail {
                let end = SequenceEnd::Truncated {
                    frame,
                    offset: pos,
                    have: avail,
                    need: announced as u64,
                };
                return Ok((entries, end));
            }
            match fff_extent(&buf) {
                Ok(FffExtent::Frame(n)) => break n,
                _ => need = announced,
            }
        };
        entries.push(FrameEntry {
            offset: pos,
            len: len as u64,
        });
        pos += len as u64;
    }
    Ok((entries, SequenceEnd::Complete))
}

fn corrupt(frame: usize, offset: u64, reason: String) -> SequenceEnd {
    SequenceEnd::Corrupt {
        frame,
        offset,
        reason,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::flir_meta::{
        build_fff, encode_fff_frame, encode_raw_record, CameraInfo, FffRecordData, RawEncoding,
    };
    use photonlab_core::image::Image;

    fn t420() -> Vec<u8> {
        std::fs::read(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../assets/infrared/flir_t420.fff"
        ))
        .unwrap()
    }

    /// A JPEG-LS frame of `counts` with the T420 calibration, its Planck O shifted by `shift`.
    fn csq_frame(counts: &Image, shift: f64) -> Vec<u8> {
        let seq = FlirSequence::from_bytes("t.seq".as_ref(), t420(), Default::default()).unwrap();
        let mut cal = seq.frame(0).unwrap().calibration().unwrap().clone();
        cal.planck_o += shift;
        let info = CameraInfo::from_calibration(cal, counts.width(), counts.height());
        encode_fff_frame(&info, counts, RawEncoding::JpegLs).unwrap()
    }

    fn ramp(w: usize, h: usize, k: usize) -> Image {
        let v: Vec<u16> = (0..w * h)
            .map(|i| ((i * 131 + k * 7919) % 65536) as u16)
            .collect();
        Image::from_u16(w, h, 1, &v).unwrap()
    }

    #[test]
    fn jpeg_ls_frames_round_trip_with_their_own_calibration_in_order() {
        let frames: Vec<Image> = (0..7).map(|k| ramp(23, 11, k)).collect();
        let bytes: Vec<u8> = frames
            .iter()
            .enumerate()
            .flat_map(|(k, f)| csq_frame(f, k as f64))
            .collect();
        let seq = FlirSequence::from_bytes("s.csq".as_ref(), bytes, Default::default()).unwrap();
        assert_eq!(seq.len(), 7);
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(3)
            .build()
            .unwrap();
        let got: Vec<FlirFile> = pool.install(|| {
            seq.frames(FrameRange::ALL)
                .unwrap()
                .collect::<std::result::Result<_, _>>()
                .unwrap()
        });
        for (k, f) in got.iter().enumerate() {
            assert_eq!(f.counts, frames[k]);
            assert_eq!(f.metadata.frame_index, Some(k));
            assert_eq!(f.metadata.raw_encoding, RawEncoding::JpegLs);
            let o = f.calibration().unwrap().planck_o;
            assert_eq!(
                o,
                seq.camera(k)
                    .unwrap()
                    .unwrap()
                    .calibration
                    .unwrap()
                    .planck_o
            );
        }
        assert_eq!(
            got[3].calibration().unwrap().planck_o - got[0].calibration().unwrap().planck_o,
            3.0
        );
        assert_eq!(seq.frame(5).unwrap().counts, frames[5]);
    }

    #[test]
    fn a_corrupt_jpeg_ls_frame_is_reported_by_index_after_the_good_ones() {
        let good = csq_frame(&ramp(16, 8, 0), 0.0);
        // A record whose JPEG-LS scan is cut in the middle, its directory consistent.
        let mut rec = encode_raw_record(&ramp(16, 8, 1), RawEncoding::JpegLs).unwrap();
        rec.truncate(rec.len() / 2);
        let cut = build_fff(
            "photonlab",
            false,
            &[FffRecordData {
                record_type: 1,
                subtype: 4,
                version: 100,
                data: rec,
            }],
        )
        .unwrap();
        let bytes = [good.clone(), good, cut].concat();
        let seq = FlirSequence::from_bytes("b.csq".as_ref(), bytes, Default::default()).unwrap();
        assert_eq!(seq.len(), 3);
        let items: Vec<_> = seq.frames(FrameRange::ALL).unwrap().collect();
        assert_eq!(items.len(), 3);
        assert!(items[0].is_ok() && items[1].is_ok());
        let e = items[2].as_ref().unwrap_err().to_string();
        assert!(
            e.contains("frame 2 (counted from 0)") && e.contains("JPEG-LS"),
            "{e}"
        );
    }

    #[test]
    fn a_cut_last_frame_ends_the_index_and_the_full_range_reports_it() {
        let t = t420();
        let bytes = [t.clone(), t.clone(), t[..t.len() - 10].to_vec()].concat();
        let seq = FlirSequence::from_bytes("c.seq".as_ref(), bytes, Default::default()).unwrap();
        assert_eq!(seq.len(), 2);
        let all: Vec<_> = seq.frames(FrameRange::ALL).unwrap().collect();
        assert_eq!(all.len(), 3);
        assert!(matches!(
            all[2],
            Err(StreamError::Truncated { complete: 2, .. })
        ));
        // A range that stops before the end does not meet the cut frame.
        let some: Vec<_> = seq.frames("0:2".parse().unwrap()).unwrap().collect();
        assert!(some.iter().all(|f| f.is_ok()) && some.len() == 2);
    }

    #[test]
    fn a_file_whose_first_frame_is_unreadable_is_refused() {
        for bytes in [b"FFF\0".repeat(20), vec![0u8; 200], t420()[..500].to_vec()] {
            assert!(FlirSequence::from_bytes("x.seq".as_ref(), bytes, Default::default()).is_err());
        }
    }

    #[test]
    fn the_index_is_the_same_from_a_file_and_from_memory() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("four.seq");
        let bytes = vec![t420(); 4].concat();
        std::fs::write(&p, &bytes).unwrap();
        let a = FlirSequence::open(&p).unwrap();
        let b = FlirSequence::from_bytes(&p, bytes, Default::default()).unwrap();
        assert_eq!(a.entries(), b.entries());
        assert_eq!(a.frame(3).unwrap().counts, b.frame(3).unwrap().counts);
    }
}
