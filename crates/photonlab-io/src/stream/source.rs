//! [`FrameSource`]: the frames of a multi-page TIFF, a directory, a raw stream or a FLIR
//! `.seq`/`.csq`, in order, optionally only those of a [`FrameRange`] (error semantics: the
//! module docs of [`crate::stream`]).

use super::{in_frame, StreamError};
use crate::flir::{fff_extent, FffExtent};
use crate::flir_file::{decode_fff_bytes, FlirContainer, FlirFile, Visible};
use crate::flir_seq::{FlirSequence, SequenceFrames};
use crate::raw::RawSpec;
use crate::tiff_io::{self, Backing};
use crate::{decode_image, decode_raw, extension, DecodeLimits, FrameRange, Loaded};
use photonlab_core::error::{CoreError, Result};
use photonlab_core::image::SampleFormat;
use std::fs::File;
use std::io::{BufReader, Read};
use std::path::{Path, PathBuf};

enum Kind {
    Tiff {
        dec: Box<tiff::decoder::Decoder<BufReader<File>>>,
        first: bool,
    },
    Directory(std::vec::IntoIter<PathBuf>),
    Raw {
        reader: Box<dyn Read + Send>,
        spec: RawSpec,
        buf: Vec<u8>,
    },
    /// A `.seq` read front to back from a reader that cannot seek (standard input).
    Seq {
        reader: Box<dyn Read + Send>,
        /// Byte offset of the next frame in the stream.
        pos: u64,
        buf: Vec<u8>,
    },
    /// A `.seq`/`.csq` file through its index: random access, decoded in parallel.
    Indexed {
        seq: FlirSequence,
        /// `None` when the file holds no complete frame.
        frames: Option<SequenceFrames>,
        /// What ends a file without complete frames.
        pending: Option<StreamError>,
    },
}

/// One frame as a kind delivers it.
enum Frame {
    Plain(Loaded),
    Flir(Box<FlirFile>),
}

impl Frame {
    fn layout(&self) -> Layout {
        match self {
            Frame::Plain(l) => Layout {
                width: l.image.width(),
                height: l.image.height(),
                channels: l.image.channels(),
                format: l.format,
            },
            Frame::Flir(f) => Layout {
                width: f.counts.width(),
                height: f.counts.height(),
                channels: f.counts.channels(),
                format: SampleFormat::U16,
            },
        }
    }

    fn into_loaded(self) -> Loaded {
        match self {
            Frame::Plain(l) => l,
            Frame::Flir(f) => Loaded {
                image: f.counts,
                format: SampleFormat::U16,
            },
        }
    }
}

/// What one step of a sequential kind met.
enum Step {
    End,
    Skipped,
    Frame(Frame),
}

/// What every frame of a stream must share with the first.
#[derive(Clone, Debug, PartialEq, Eq)]
struct Layout {
    width: usize,
    height: usize,
    channels: usize,
    format: SampleFormat,
}

impl std::fmt::Display for Layout {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let depth = match self.format {
            SampleFormat::U8 => "8-bit",
            SampleFormat::U16 => "16-bit",
            SampleFormat::F32 => "32-bit float",
        };
        let colour = match self.channels {
            1 => "grey".to_string(),
            3 => "RGB".to_string(),
            n => format!("{n}-channel"),
        };
        write!(f, "{}x{} {depth} {colour}", self.width, self.height)
    }
}

/// A source of frames.
pub struct FrameSource {
    kind: Kind,
    path: PathBuf,
    limits: DecodeLimits,
    /// The frames to deliver.
    range: FrameRange,
    /// Index in the stream of the next frame a sequential kind reads.
    next: usize,
    delivered: usize,
    done: bool,
    /// The first frame's layout, and where it came from.
    first: Option<(Layout, String)>,
    /// The file of the frame being read, for a directory.
    current: Option<PathBuf>,
}

impl std::fmt::Debug for FrameSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FrameSource")
            .field("path", &self.path)
            .field("range", &self.range)
            .field("delivered", &self.delivered)
            .finish()
    }
}

const FRAME_EXTENSIONS: [&str; 10] = [
    "png", "tif", "tiff", "pgm", "ppm", "pnm", "fff", "img", "jpg", "jpeg",
];

impl FrameSource {
    /// Opens `path`: a directory (its image files in name order), a `.tif/.tiff` (every page),
    /// a `.seq`/`.csq` (FLIR FFF frames back to back, indexed once and decoded in parallel
    /// batches), or — with `raw` — a raw stream (`-` for standard input).
    ///
    /// A path that does not exist, a directory with no image file, or a `.tif`/`.seq` that is
    /// not a regular file is refused with [`CoreError::InputPath`].
    ///
    /// ```
    /// use photonlab_io::{stream::FrameSource, DecodeLimits, RawSpec};
    /// let dir = tempfile::tempdir().unwrap();
    /// // Two 2x1 frames of little-endian u16 samples, back to back.
    /// let raw = dir.path().join("two.raw");
    /// std::fs::write(&raw, [1u8, 0, 2, 0, 3, 0, 4, 0]).unwrap();
    /// let spec: RawSpec = "2x1:u16le".parse()?;
    /// let frames: Vec<_> = FrameSource::open(&raw, Some(spec), DecodeLimits::default())?.collect();
    /// assert_eq!(frames.len(), 2);
    /// assert_eq!(frames[1].as_ref().unwrap().image.plane(0), &[3.0, 4.0]);
    /// // A path that does not exist is the caller's mistake.
    /// let e = FrameSource::open(&dir.path().join("none.tiff"), None, DecodeLimits::default()).unwrap_err();
    /// assert!(e.is_input_error());
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn open(path: &Path, raw: Option<RawSpec>, limits: DecodeLimits) -> Result<Self> {
        if let Some(spec) = raw {
            let reader: Box<dyn Read + Send> = if path == Path::new("-") {
                Box::new(std::io::stdin())
            } else {
                // Pipes and devices are fine for a raw stream (memory is bounded per frame);
                // a directory or a missing path is not.
                let meta = std::fs::metadata(path).map_err(|e| crate::open_error(path, e))?;
                if meta.is_dir() {
                    return Err(CoreError::input_path(
                        path,
                        "is a directory, not a raw stream",
                    ));
                }
                Box::new(BufReader::new(
                    File::open(path).map_err(|e| crate::open_error(path, e))?,
                ))
            };
            return Self::raw_reader(path, reader, spec, limits);
        }
        let meta = std::fs::metadata(path).map_err(|e| crate::open_error(path, e))?;
        let kind = if meta.is_dir() {
            let mut files: Vec<PathBuf> = std::fs::read_dir(path)
                .map_err(|e| CoreError::io(path, e))?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| {
                    p.is_file()
                        && extension(p)
                            .map(|e| FRAME_EXTENSIONS.contains(&e.as_str()))
                            .unwrap_or(false)
                })
                .collect();
            if files.is_empty() {
                return Err(CoreError::input_path(
                    path,
                    format!(
                        "the directory holds no frame (no .{} file)",
                        FRAME_EXTENSIONS.join(", .")
                    ),
                ));
            }
            files.sort();
            Kind::Directory(files.into_iter())
        } else {
            match extension(path)?.as_str() {
                "tif" | "tiff" => {
                    crate::check_input_file(path)?;
                    let f = File::open(path).map_err(|e| crate::open_error(path, e))?;
                    Kind::Tiff {
                        dec: Box::new(tiff_io::open(
                            path,
                            BufReader::new(f),
                            limits,
                            Backing::File,
                        )?),
                        first: true,
                    }
                }
                "seq" | "csq" => {
                    let seq = FlirSequence::index_file(path, limits)?;
                    return Ok(Self::from_sequence(seq));
                }
                other => {
                    if let Some(e) = crate::refused_format(path, &[]) {
                        return Err(e);
                    }
                    return Err(CoreError::Unsupported(format!(
                        "{}: .{other} is not a frame stream; use a multi-page .tiff, a directory of frames, a FLIR .seq/.csq or raw samples (`raw`)",
                        path.display()
                    )));
                }
            }
        };
        Ok(Self::with_kind(kind, path, limits))
    }

    /// The frames of an indexed FLIR sequence, decoded in parallel batches on the current
    /// rayon pool and delivered in order.
    ///
    /// ```
    /// use photonlab_io::{flir::FlirSequence, stream::FrameSource};
    /// let t420 = std::fs::read(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/infrared/flir_t420.fff"))?;
    /// let seq = FlirSequence::from_bytes("two.csq".as_ref(), [t420.clone(), t420].concat(), Default::default())?;
    /// assert_eq!(FrameSource::from_sequence(seq).count(), 2);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn from_sequence(seq: FlirSequence) -> Self {
        let (frames, pending) = if seq.is_empty() {
            (None, seq.end_error())
        } else {
            // The full range of a non-empty sequence is always valid.
            (seq.frames(FrameRange::ALL).ok(), None)
        };
        let (path, limits) = (seq.path().to_path_buf(), seq.limits());
        let kind = Kind::Indexed {
            seq,
            frames,
            pending,
        };
        Self::with_kind(kind, &path, limits)
    }

    /// A raw stream of `spec` frames read from `reader`; `name` only names errors.
    ///
    /// ```
    /// use photonlab_io::{stream::FrameSource, DecodeLimits, RawSpec};
    /// let bytes: &'static [u8] = &[10, 20, 30, 40, 50, 60];
    /// let spec: RawSpec = "3x1:u8".parse()?;
    /// let src = FrameSource::raw_reader("camera".as_ref(), Box::new(bytes), spec, DecodeLimits::default())?;
    /// let planes: Vec<Vec<f32>> = src.map(|f| f.unwrap().image.plane(0).to_vec()).collect();
    /// assert_eq!(planes, vec![vec![10.0, 20.0, 30.0], vec![40.0, 50.0, 60.0]]);
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn raw_reader(
        name: &Path,
        reader: Box<dyn Read + Send>,
        spec: RawSpec,
        limits: DecodeLimits,
    ) -> Result<Self> {
        let frame = spec
            .byte_len()
            .ok_or_else(|| CoreError::Limits(format!("{spec}: frame size overflows")))?;
        if frame as u64 > limits.max_bytes {
            return Err(CoreError::Limits(format!(
                "{spec}: a frame exceeds {} bytes",
                limits.max_bytes
            )));
        }
        let kind = Kind::Raw {
            reader,
            spec,
            buf: vec![0; frame],
        };
        Ok(Self::with_kind(kind, name, limits))
    }

    /// A FLIR `.seq`/`.csq` stream (FFF frames back to back) read front to back from
    /// `reader`, for readers that cannot seek (standard input); `name` only names errors. Each
    /// frame's length is read from its own header and directory (the end of its furthest
    /// record), and the next frame must start right after it. A file is better opened with
    /// [`FrameSource::open`], which indexes it and decodes in parallel.
    ///
    /// ```
    /// use photonlab_io::{stream::FrameSource, DecodeLimits};
    /// let t420 = std::fs::read(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/infrared/flir_t420.fff")).unwrap();
    /// let seq = [t420.clone(), t420].concat();
    /// let src = FrameSource::seq_reader("flight.seq".as_ref(), Box::new(std::io::Cursor::new(seq)), DecodeLimits::default());
    /// let frames: Vec<_> = src.collect::<Result<_, _>>().unwrap();
    /// assert_eq!(frames.len(), 2);
    /// assert_eq!(frames[0].image, frames[1].image);
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn seq_reader(name: &Path, reader: Box<dyn Read + Send>, limits: DecodeLimits) -> Self {
        let kind = Kind::Seq {
            reader,
            pos: 0,
            buf: Vec::new(),
        };
        Self::with_kind(kind, name, limits)
    }

    fn with_kind(kind: Kind, path: &Path, limits: DecodeLimits) -> Self {
        FrameSource {
            kind,
            path: path.to_path_buf(),
            limits,
            range: FrameRange::ALL,
            next: 0,
            delivered: 0,
            done: false,
            first: None,
            current: None,
        }
    }

    /// Only the frames of `range`, in order. A `.seq`/`.csq` file reads them at random through
    /// its index; a directory skips the files, a raw stream the bytes and a TIFF the pages of
    /// the frames left out, without decoding them. A range past the end is refused here when
    /// the length is known (a directory, an indexed sequence), else reported after the last
    /// frame, with the same words ([`FrameRange::check`]). Call it before the first frame.
    ///
    /// ```
    /// use photonlab_io::{stream::FrameSource, DecodeLimits, RawSpec};
    /// let bytes: &'static [u8] = &[0, 1, 2, 3, 4, 5];
    /// let spec: RawSpec = "1x1:u8".parse()?;
    /// let src = FrameSource::raw_reader("s".as_ref(), Box::new(bytes), spec, DecodeLimits::default())?;
    /// let got: Vec<f32> = src.select("1::2".parse()?)?.map(|f| f.unwrap().image.plane(0)[0]).collect();
    /// assert_eq!(got, vec![1.0, 3.0, 5.0]);
    /// // Past the end of a stream of unknown length: the error comes after the frames.
    /// let src = FrameSource::raw_reader("s".as_ref(), Box::new(bytes), spec, DecodeLimits::default())?;
    /// let got: Vec<_> = src.select("4:9".parse()?)?.collect();
    /// assert_eq!(got.len(), 3);
    /// assert!(got[2].as_ref().unwrap_err().to_string().contains("holds 6 frames"));
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn select(mut self, range: FrameRange) -> Result<FrameSource> {
        if self.next > 0 || self.delivered > 0 {
            return Err(CoreError::param(
                "frames",
                format!(
                    "{}: a range is chosen before the first frame is read",
                    self.path.display()
                ),
            ));
        }
        match &mut self.kind {
            Kind::Indexed { seq, frames, .. } => {
                if seq.is_empty() {
                    if !range.is_all() {
                        range.check(0)?;
                    }
                } else {
                    *frames = Some(seq.frames(range)?);
                }
            }
            Kind::Directory(files) => range.check(files.len())?,
            _ => {}
        }
        self.range = range;
        Ok(self)
    }

    /// The number of frames still to deliver when known without reading them (an indexed
    /// `.seq`/`.csq`, a directory), for a sink told the length of what is coming.
    ///
    /// ```
    /// let t420 = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/infrared/flir_t420.fff");
    /// let d = tempfile::tempdir()?;
    /// std::fs::copy(t420, d.path().join("a.fff"))?;
    /// std::fs::copy(t420, d.path().join("b.fff"))?;
    /// let src = photonlab_io::stream::FrameSource::open(d.path(), None, Default::default())?;
    /// assert_eq!(src.remaining(), Some(2));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn remaining(&self) -> Option<usize> {
        match &self.kind {
            Kind::Indexed { frames, .. } => Some(frames.as_ref().map_or(0, |f| f.remaining())),
            Kind::Directory(files) => {
                let r = &self.range;
                Some(
                    (self.next..self.next + files.len())
                        .filter(|&i| r.contains(i))
                        .count(),
                )
            }
            _ => None,
        }
    }

    /// Frames delivered so far.
    ///
    /// ```
    /// use photonlab_io::{stream::FrameSource, DecodeLimits, RawSpec};
    /// let bytes: &'static [u8] = &[1, 2, 3, 4];
    /// let mut src = FrameSource::raw_reader("s".as_ref(), Box::new(bytes), "2x1:u8".parse::<RawSpec>()?, DecodeLimits::default())?;
    /// assert_eq!(src.delivered(), 0);
    /// src.next();
    /// assert_eq!(src.delivered(), 1);
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn delivered(&self) -> usize {
        self.delivered
    }

    /// The next frame of the range, its layout checked against the first.
    fn next_any(&mut self) -> Option<std::result::Result<Frame, StreamError>> {
        if self.done {
            return None;
        }
        let frame = self.next_frame().and_then(|f| match f {
            Some((index, f)) => {
                self.check_layout(index, f.layout())?;
                Ok(Some(f))
            }
            None => Ok(None),
        });
        match frame {
            Ok(Some(f)) => {
                self.delivered += 1;
                Some(Ok(f))
            }
            Ok(None) => {
                self.done = true;
                None
            }
            Err(e) => {
                self.done = true;
                Some(Err(e))
            }
        }
    }

    /// The next selected frame and its index in the stream.
    fn next_frame(&mut self) -> std::result::Result<Option<(usize, Frame)>, StreamError> {
        if let Kind::Indexed {
            frames, pending, ..
        } = &mut self.kind
        {
            let item = match frames {
                Some(f) => f.next(),
                None => pending.take().map(Err),
            };
            return match item {
                None => Ok(None),
                Some(Err(e)) => Err(e),
                Some(Ok(f)) => Ok(Some((
                    f.metadata.frame_index.unwrap_or(self.delivered),
                    Frame::Flir(Box::new(f)),
                ))),
            };
        }
        loop {
            let index = self.next;
            if self.range.is_past(index) {
                return Ok(None);
            }
            match self.step(index, self.range.contains(index))? {
                Step::End => {
                    // A stream of unknown length: a range past its end is told now.
                    if !self.range.is_all() {
                        self.range.check(index)?;
                    }
                    return Ok(None);
                }
                Step::Skipped => self.next += 1,
                Step::Frame(f) => {
                    self.next += 1;
                    return Ok(Some((index, f)));
                }
            }
        }
    }

    /// Reads frame `index` of a sequential kind, decoding it when `wanted`.
    fn step(&mut self, index: usize, wanted: bool) -> std::result::Result<Step, StreamError> {
        let limits = self.limits;
        let path = &self.path;
        match &mut self.kind {
            Kind::Tiff { dec, first } => {
                if !*first {
                    if !dec.more_images() {
                        return Ok(Step::End);
                    }
                    dec.next_image().map_err(|e| {
                        in_frame(
                            path,
                            index,
                            None,
                            tiff_io::map_error(path, e, Backing::File),
                        )
                    })?;
                }
                *first = false;
                if !wanted {
                    return Ok(Step::Skipped);
                }
                let l = tiff_io::decode_page(path, dec, limits, Backing::File)
                    .map_err(|e| in_frame(path, index, None, e))?;
                Ok(Step::Frame(Frame::Plain(l)))
            }
            Kind::Directory(files) => match files.next() {
                None => Ok(Step::End),
                Some(_) if !wanted => Ok(Step::Skipped),
                Some(p) => {
                    let loaded = decode_frame_file(&p, limits)?;
                    self.current = Some(p);
                    Ok(Step::Frame(Frame::Plain(loaded)))
                }
            },
            Kind::Raw { reader, spec, buf } => {
                let mut got = 0;
                while got < buf.len() {
                    match reader.read(&mut buf[got..]) {
                        Ok(0) => break,
                        Ok(n) => got += n,
                        Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                        Err(e) => return Err(CoreError::io(path, e).into()),
                    }
                }
                if got == 0 {
                    return Ok(Step::End);
                }
                if got < buf.len() {
                    return Err(StreamError::Truncated {
                        complete: index,
                        extra: got,
                        frame_bytes: buf.len(),
                    });
                }
                if !wanted {
                    return Ok(Step::Skipped);
                }
                let l = decode_raw(path, buf, *spec, limits)?;
                Ok(Step::Frame(Frame::Plain(l)))
            }
            Kind::Seq { reader, pos, buf } => {
                let Some((start, len)) = read_seq_frame(reader, pos, buf, path, index, limits)?
                else {
                    return Ok(Step::End);
                };
                if !wanted {
                    return Ok(Step::Skipped);
                }
                // The one FLIR decoder, as the index and `ir` use.
                let mut f = decode_fff_bytes(
                    path,
                    &buf[..len],
                    FlirContainer::SeqFrame,
                    Visible::Skip,
                    limits,
                )
                .map_err(|e| in_frame(path, index, Some(start), e))?;
                f.metadata.frame_index = Some(index);
                Ok(Step::Frame(Frame::Flir(Box::new(f))))
            }
            Kind::Indexed { .. } => Ok(Step::End),
        }
    }

    /// Refuses a frame whose layout differs from the first frame's.
    fn check_layout(&mut self, index: usize, here: Layout) -> Result<()> {
        let origin = match &self.current {
            Some(p) => p.display().to_string(),
            None => format!("{}, frame {index} (counted from 0)", self.path.display()),
        };
        match &self.first {
            None => {
                self.first = Some((here, origin));
                Ok(())
            }
            Some((first, first_origin)) if *first != here => Err(CoreError::Unsupported(format!(
                "{origin} is {here}, unlike the first frame ({first_origin}: {first}); every frame \
                 of a stream must have the same size, channels and bit depth"
            ))),
            Some(_) => Ok(()),
        }
    }
}

/// One frame file of a directory.
fn decode_frame_file(p: &Path, limits: DecodeLimits) -> Result<Loaded> {
    let bytes = crate::read_input_file(p, limits.max_bytes)?;
    Ok(match extension(p)?.as_str() {
        // The one FLIR decoder, as `.seq` frames and `ir` use.
        "fff" => {
            let f = decode_fff_bytes(p, &bytes, FlirContainer::Fff, Visible::Skip, limits)?;
            Loaded {
                image: f.counts,
                format: SampleFormat::U16,
            }
        }
        "img" => crate::decode_megawave(p, &bytes, limits)?,
        _ => decode_image(p, &bytes, limits)?,
    })
}

/// Reads the bytes of the next frame of a FLIR `.seq` from `reader` into `buf` (at byte
/// `pos`, advanced past it): its offset and length, `None` at the clean end,
/// [`StreamError::Truncated`] when the stream ends inside the frame.
fn read_seq_frame(
    reader: &mut Box<dyn Read + Send>,
    pos: &mut u64,
    buf: &mut Vec<u8>,
    path: &Path,
    index: usize,
    limits: DecodeLimits,
) -> std::result::Result<Option<(u64, usize)>, StreamError> {
    let start = *pos;
    buf.clear();
    // Read the header, then the directory, then the records: each step says how
    // many bytes the frame needs, so a cut frame is told apart from a bad one.
    let mut need = 64;
    let len = loop {
        let missing = (need - buf.len()) as u64;
        reader
            .by_ref()
            .take(missing)
            .read_to_end(buf)
            .map_err(|e| CoreError::io(path, e))?;
        if buf.is_empty() {
            return Ok(None);
        }
        let ended = buf.len() < need;
        match fff_extent(buf) {
            Err(reason) => {
                return Err(in_frame(
                    path,
                    index,
                    Some(start),
                    CoreError::decoding(path, format!("not a readable FLIR FFF frame: {reason}")),
                )
                .into())
            }
            Ok(FffExtent::Frame(n)) if n <= buf.len() => break n,
            Ok(FffExtent::NeedAtLeast(n) | FffExtent::Frame(n)) => {
                if ended {
                    return Err(StreamError::Truncated {
                        complete: index,
                        extra: buf.len(),
                        frame_bytes: n,
                    });
                }
                if n as u64 > limits.max_bytes {
                    return Err(in_frame(
                        path,
                        index,
                        Some(start),
                        CoreError::Limits(format!(
                            "its header announces {n} bytes, more than the {}-byte limit",
                            limits.max_bytes
                        )),
                    )
                    .into());
                }
                need = n;
            }
        }
    };
    *pos = start + len as u64;
    Ok(Some((start, len)))
}

impl Iterator for FrameSource {
    type Item = std::result::Result<Loaded, StreamError>;

    fn next(&mut self) -> Option<Self::Item> {
        self.next_any().map(|f| f.map(Frame::into_loaded))
    }
}

/// The frames of a FLIR `.seq`/`.csq` with their metadata and calibration ([`FlirFile`]),
/// from [`FrameSource::into_flir_frames`]: the radiometric chain of video NUC
/// (`nuc video --temperature`) needs each frame's own calibration. As with
/// [`FrameSource`], a stream that ends inside a frame yields the complete frames, then
/// [`StreamError::Truncated`], and stops.
pub struct FlirFrames(FrameSource);

impl std::fmt::Debug for FlirFrames {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_tuple("FlirFrames").field(&self.0).finish()
    }
}

impl FrameSource {
    /// This `.seq`/`.csq` source as [`FlirFile`] frames (counts, calibration, metadata), its
    /// range kept; any other kind of source is refused (`input`).
    ///
    /// ```
    /// use photonlab_io::stream::{FrameSource, StreamError};
    /// use photonlab_io::DecodeLimits;
    /// let t420 = std::fs::read(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/infrared/flir_t420.fff"))?;
    /// // Two frames and the first half of a third.
    /// let seq = [t420.clone(), t420.clone(), t420[..t420.len() / 2].to_vec()].concat();
    /// let src = FrameSource::seq_reader("cut.seq".as_ref(), Box::new(std::io::Cursor::new(seq)), DecodeLimits::default());
    /// let frames: Vec<_> = src.into_flir_frames()?.collect();
    /// assert_eq!(frames.len(), 3);
    /// assert_eq!(frames[1].as_ref().unwrap().metadata.frame_index, Some(1));
    /// assert!(frames[1].as_ref().unwrap().calibration().is_ok());
    /// assert!(matches!(frames[2], Err(StreamError::Truncated { complete: 2, .. })));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn into_flir_frames(self) -> Result<FlirFrames> {
        match self.kind {
            Kind::Seq { .. } | Kind::Indexed { .. } => Ok(FlirFrames(self)),
            _ => Err(CoreError::param(
                "input",
                format!(
                    "{}: only a FLIR .seq or .csq carries a calibration per frame",
                    self.path.display()
                ),
            )),
        }
    }
}

impl Iterator for FlirFrames {
    type Item = std::result::Result<FlirFile, StreamError>;

    fn next(&mut self) -> Option<Self::Item> {
        let path = self.0.path.clone();
        self.0.next_any().map(|f| match f? {
            Frame::Flir(f) => Ok(*f),
            // `into_flir_frames` admits FLIR sequences only, whose frames are FLIR files.
            Frame::Plain(_) => Err(CoreError::decoding(&path, "not a FLIR frame").into()),
        })
    }
}

#[cfg(test)]
#[path = "source_tests.rs"]
mod tests;
