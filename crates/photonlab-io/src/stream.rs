//! Frame streams: multi-page TIFF, a directory of numbered frames, raw binary streams (files
//! or standard input) and FLIR `.seq` files, read one frame at a time; and frame sinks
//! (multi-page TIFF or BigTIFF, a Zarr array or a directory, `crate::sink`, re-exported
//! here) that appear atomically when finished.
//!
//! A source never holds more than one frame: memory is bounded whatever the stream length.
//! Every frame must have the size, channel count and sample format of the first: a stream
//! that changes is refused at the first frame that differs, never converted silently.
//!
//! Two ways a stream can be wrong are told apart:
//! - it ends inside a frame (the last frame is cut short): every complete frame is
//!   delivered, then [`StreamError::Truncated`] says how many bytes that frame has and how
//!   many it needs (for a `.seq`, from the frame's own header);
//! - a frame is corrupt (its header or directory is invalid): a [`CoreError::Decoding`]
//!   naming the frame's index and byte offset.

use super::flir::{fff_extent, FffExtent};
use super::flir_file::{decode_fff_bytes, FlirContainer, FlirFile, Visible};
use super::raw::RawSpec;
use super::tiff_io::{self, Backing};
use super::{decode_image, decode_raw, extension, DecodeLimits, Loaded};
use photonlab_core::error::{CoreError, Result};
use photonlab_core::image::SampleFormat;
use std::fs::File;
use std::io::{BufReader, Read};
use std::path::{Path, PathBuf};

pub use super::sink::{
    frame_count_hint, is_zarr, needs_big_tiff, tiff_bytes, FrameSink, TiffFlavour,
    CLASSIC_TIFF_MAX_BYTES,
};

/// What can end a stream early.
#[derive(Debug, thiserror::Error)]
pub enum StreamError {
    /// The stream ended inside a frame: the complete frames before were delivered.
    #[error(
        "truncated stream: frame {complete} (counted from 0) has {extra} of the {frame_bytes} \
         bytes it needs"
    )]
    Truncated {
        /// Complete frames delivered before the truncation (the index of the cut frame).
        complete: usize,
        /// The bytes of the cut frame that are present.
        extra: usize,
        /// The bytes that frame needs: the raw frame size, or for a `.seq` the size its own
        /// header and directory announce (when even those are cut short, the bytes needed
        /// to read them, a lower bound).
        frame_bytes: usize,
    },
    /// Any other failure.
    #[error(transparent)]
    Core(#[from] CoreError),
}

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
    Seq {
        reader: Box<dyn Read + Send>,
        /// Byte offset of the next frame in the stream.
        pos: u64,
        buf: Vec<u8>,
    },
}

/// What every frame of a stream must share with the first.
#[derive(Clone, Debug, PartialEq, Eq)]
struct Layout {
    width: usize,
    height: usize,
    channels: usize,
    format: SampleFormat,
}

impl Layout {
    fn of(l: &Loaded) -> Self {
        Layout {
            width: l.image.width(),
            height: l.image.height(),
            channels: l.image.channels(),
            format: l.format,
        }
    }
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
            .field("delivered", &self.delivered)
            .finish()
    }
}

const FRAME_EXTENSIONS: [&str; 10] = [
    "png", "tif", "tiff", "pgm", "ppm", "pnm", "fff", "img", "jpg", "jpeg",
];

impl FrameSource {
    /// Opens `path`: a directory (its image files in name order), a `.tif/.tiff` (every page),
    /// a `.seq` (FLIR FFF frames back to back), or — with `raw` — a raw stream (`-` for
    /// standard input).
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
                let meta = std::fs::metadata(path).map_err(|e| super::open_error(path, e))?;
                if meta.is_dir() {
                    return Err(CoreError::input_path(
                        path,
                        "is a directory, not a raw stream",
                    ));
                }
                Box::new(BufReader::new(
                    File::open(path).map_err(|e| super::open_error(path, e))?,
                ))
            };
            return Self::raw_reader(path, reader, spec, limits);
        }
        let meta = std::fs::metadata(path).map_err(|e| super::open_error(path, e))?;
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
                    super::check_input_file(path)?;
                    let f = File::open(path).map_err(|e| super::open_error(path, e))?;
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
                    super::check_input_file(path)?;
                    let f = File::open(path).map_err(|e| super::open_error(path, e))?;
                    return Ok(Self::seq_reader(path, Box::new(BufReader::new(f)), limits));
                }
                other => {
                    if let Some(e) = super::refused_format(path, &[]) {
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

    /// A FLIR `.seq` stream (FFF frames back to back) read from `reader`; `name` only names
    /// errors. Each frame's length is read from its own header and directory (the end of
    /// its furthest record), and the next frame must start right after it.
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
            delivered: 0,
            done: false,
            first: None,
            current: None,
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

    fn next_frame(&mut self) -> std::result::Result<Option<Loaded>, StreamError> {
        let limits = self.limits;
        let path = self.path.clone();
        let index = self.delivered;
        match &mut self.kind {
            Kind::Tiff { dec, first } => {
                if !*first {
                    if !dec.more_images() {
                        return Ok(None);
                    }
                    dec.next_image().map_err(|e| {
                        in_frame(
                            &path,
                            index,
                            None,
                            tiff_io::map_error(&path, e, Backing::File),
                        )
                    })?;
                }
                *first = false;
                let l = tiff_io::decode_page(&path, dec, limits, Backing::File)
                    .map_err(|e| in_frame(&path, index, None, e))?;
                Ok(Some(l))
            }
            Kind::Directory(files) => match files.next() {
                None => Ok(None),
                Some(p) => {
                    let bytes = super::read_input_file(&p, limits.max_bytes)?;
                    let loaded = match extension(&p)?.as_str() {
                        // The one FLIR decoder, as `.seq` frames and `ir` use.
                        "fff" => {
                            let f = decode_fff_bytes(
                                &p,
                                &bytes,
                                FlirContainer::Fff,
                                Visible::Skip,
                                limits,
                            )?;
                            Loaded {
                                image: f.counts,
                                format: SampleFormat::U16,
                            }
                        }
                        "img" => super::decode_megawave(&p, &bytes, limits)?,
                        _ => decode_image(&p, &bytes, limits)?,
                    };
                    self.current = Some(p);
                    Ok(Some(loaded))
                }
            },
            Kind::Raw { reader, spec, buf } => {
                let mut got = 0;
                while got < buf.len() {
                    match reader.read(&mut buf[got..]) {
                        Ok(0) => break,
                        Ok(n) => got += n,
                        Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                        Err(e) => return Err(CoreError::io(&path, e).into()),
                    }
                }
                if got == 0 {
                    return Ok(None);
                }
                if got < buf.len() {
                    return Err(StreamError::Truncated {
                        complete: index,
                        extra: got,
                        frame_bytes: buf.len(),
                    });
                }
                Ok(Some(decode_raw(&path, buf, *spec, limits)?))
            }
            Kind::Seq { reader, pos, buf } => Ok(read_seq_frame(
                reader, pos, buf, &path, index, limits,
            )?
            .map(|f| Loaded {
                image: f.counts,
                format: SampleFormat::U16,
            })),
        }
    }

    /// Refuses a frame whose layout differs from the first frame's.
    fn check_layout(&mut self, l: &Loaded) -> Result<()> {
        self.check_layout_of(Layout::of(l))
    }

    /// [`Self::check_layout`] of a frame's layout.
    fn check_layout_of(&mut self, here: Layout) -> Result<()> {
        let origin = match &self.current {
            Some(p) => p.display().to_string(),
            None => format!(
                "{}, frame {} (counted from 0)",
                self.path.display(),
                self.delivered
            ),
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

/// Reads the next frame of a FLIR `.seq` from `reader` (at byte `pos`, advanced past it):
/// `None` at the clean end, [`StreamError::Truncated`] when the stream ends inside a frame.
fn read_seq_frame(
    reader: &mut Box<dyn Read + Send>,
    pos: &mut u64,
    buf: &mut Vec<u8>,
    path: &Path,
    index: usize,
    limits: DecodeLimits,
) -> std::result::Result<Option<FlirFile>, StreamError> {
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
    // The one FLIR decoder (raw counts in either byte order or PNG, the
    // calibration), without the visible photo a sequence frame rarely needs.
    let mut f = decode_fff_bytes(
        path,
        &buf[..len],
        FlirContainer::SeqFrame,
        Visible::Skip,
        limits,
    )
    .map_err(|e| in_frame(path, index, Some(start), e))?;
    f.metadata.frame_index = Some(index);
    *pos = start + len as u64;
    Ok(Some(f))
}

/// Attaches a frame's index (and byte offset, for a `.seq`) to an error about it.
pub(crate) fn in_frame(path: &Path, index: usize, offset: Option<u64>, e: CoreError) -> CoreError {
    let at = match offset {
        Some(o) => format!("frame {index} (counted from 0) at byte offset {o}"),
        None => format!("frame {index} (counted from 0)"),
    };
    // Messages of the other variants start with the path: keep it first.
    let prefix = format!("{}: ", path.display());
    let place = |m: String| match m.strip_prefix(&prefix) {
        Some(rest) => format!("{prefix}{at}: {rest}"),
        None => format!("{prefix}{at}: {m}"),
    };
    match e {
        CoreError::Decoding { reason, .. } => CoreError::decoding(path, format!("{at}: {reason}")),
        CoreError::Limits(m) => CoreError::Limits(place(m)),
        CoreError::Unsupported(m) => CoreError::Unsupported(place(m)),
        other => other,
    }
}

impl Iterator for FrameSource {
    type Item = std::result::Result<Loaded, StreamError>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.done {
            return None;
        }
        let frame = self.next_frame().and_then(|f| match f {
            Some(l) => {
                self.check_layout(&l)?;
                Ok(Some(l))
            }
            None => Ok(None),
        });
        match frame {
            Ok(Some(l)) => {
                self.delivered += 1;
                Some(Ok(l))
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
}

/// The frames of a FLIR `.seq` with their metadata and calibration ([`FlirFile`]), read one
/// at a time by [`FrameSource::into_flir_frames`]: the radiometric chain of video NUC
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
    /// This `.seq` source as [`FlirFile`] frames (counts, calibration, metadata); any other
    /// kind of source is refused (`input`).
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
            Kind::Seq { .. } => Ok(FlirFrames(self)),
            _ => Err(CoreError::param(
                "input",
                format!(
                    "{}: only a FLIR .seq carries a calibration per frame",
                    self.path.display()
                ),
            )),
        }
    }
}

impl Iterator for FlirFrames {
    type Item = std::result::Result<FlirFile, StreamError>;

    fn next(&mut self) -> Option<Self::Item> {
        let src = &mut self.0;
        if src.done {
            return None;
        }
        let (path, index, limits) = (src.path.clone(), src.delivered, src.limits);
        let frame = match &mut src.kind {
            Kind::Seq { reader, pos, buf } => {
                read_seq_frame(reader, pos, buf, &path, index, limits).and_then(|f| match f {
                    Some(f) => {
                        src.check_layout_of(Layout {
                            width: f.counts.width(),
                            height: f.counts.height(),
                            channels: f.counts.channels(),
                            format: SampleFormat::U16,
                        })?;
                        Ok(Some(f))
                    }
                    None => Ok(None),
                })
            }
            // `into_flir_frames` admits `.seq` sources only.
            _ => Ok(None),
        };
        match frame {
            Ok(Some(f)) => {
                src.delivered += 1;
                Some(Ok(f))
            }
            Ok(None) => {
                src.done = true;
                None
            }
            Err(e) => {
                src.done = true;
                Some(Err(e))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::raw::RawSample;
    use photonlab_core::image::Image;

    fn frame(k: u16) -> Image {
        let d: Vec<u16> = (0..24).map(|i| i * 100 + k).collect();
        Image::from_u16(6, 4, 1, &d).unwrap()
    }

    #[test]
    fn multipage_tiff_and_directory_round_trip() {
        let dir = tempfile::tempdir().unwrap();
        for target in ["seq.tiff", "frames"] {
            let p = dir.path().join(target);
            let mut sink = FrameSink::create(&p, SampleFormat::U16, "png").unwrap();
            for k in 0..5 {
                sink.push(&frame(k)).unwrap();
            }
            assert!(!p.exists(), "the output must not appear before finish");
            sink.finish().unwrap();
            let frames: Vec<Loaded> = FrameSource::open(&p, None, DecodeLimits::default())
                .unwrap()
                .collect::<std::result::Result<_, _>>()
                .unwrap();
            assert_eq!(frames.len(), 5);
            for (k, f) in frames.iter().enumerate() {
                assert_eq!(f.image, frame(k as u16));
                assert_eq!(f.format, SampleFormat::U16);
            }
        }
    }

    #[test]
    fn truncated_raw_stream_delivers_complete_frames_then_reports() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("s.raw");
        let mut bytes = Vec::new();
        for k in 0..3u16 {
            for v in frame(k).to_u16_interleaved() {
                bytes.extend_from_slice(&v.to_le_bytes());
            }
        }
        bytes.extend_from_slice(&[1, 2, 3]);
        std::fs::write(&p, &bytes).unwrap();
        let spec = RawSpec {
            width: 6,
            height: 4,
            sample: RawSample::U16Le,
        };
        let mut src = FrameSource::open(&p, Some(spec), DecodeLimits::default()).unwrap();
        for k in 0..3u16 {
            assert_eq!(src.next().unwrap().unwrap().image, frame(k));
        }
        match src.next() {
            Some(Err(StreamError::Truncated {
                complete: 3,
                extra: 3,
                frame_bytes: 48,
            })) => {}
            other => panic!("expected a truncation, got {other:?}"),
        }
        assert!(src.next().is_none());
        // An empty stream yields nothing.
        std::fs::write(&p, b"").unwrap();
        assert_eq!(
            FrameSource::open(&p, Some(spec), DecodeLimits::default())
                .unwrap()
                .count(),
            0
        );
    }

    #[test]
    fn seq_and_fff_frames_use_the_flir_decoder_for_every_raw_encoding() {
        // PNG and big-endian raw records, which the older FFF decoder did not read: in a `.seq`
        // (frame by frame, as counts and as FLIR files) and as `.fff` files of a directory.
        use crate::flir_meta::{build_fff, encode_raw_record, raw_subtype, FffRecordData};
        use crate::flir_meta::{RawEncoding, RECORD_RAW};
        let frames: Vec<Image> = (0..3u16)
            .map(|k| {
                let data: Vec<u16> = (0..40 * 30)
                    .map(|i| 9000 + (i % 97) as u16 * 3 + k)
                    .collect();
                Image::from_u16(40, 30, 1, &data).unwrap()
            })
            .collect();
        // (A plain-order PNG needs the camera-info median to be told from a swapped one;
        // these frames carry no camera info.)
        let encodings = [
            RawEncoding::PngSwapped,
            RawEncoding::U16Be,
            RawEncoding::U16Le,
        ];
        let fffs: Vec<Vec<u8>> = frames
            .iter()
            .zip(encodings)
            .map(|(f, e)| {
                let record = FffRecordData {
                    record_type: RECORD_RAW,
                    subtype: raw_subtype(e),
                    version: 100,
                    data: encode_raw_record(f, e).unwrap(),
                };
                build_fff("photonlab", false, &[record]).unwrap()
            })
            .collect();
        let seq = fffs.concat();
        let limits = DecodeLimits::default();
        let counts: Vec<Image> = FrameSource::seq_reader(
            Path::new("t.seq"),
            Box::new(std::io::Cursor::new(seq.clone())),
            limits,
        )
        .map(|l| l.unwrap().image)
        .collect();
        assert_eq!(counts, frames);
        let files: Vec<FlirFile> = FrameSource::seq_reader(
            Path::new("t.seq"),
            Box::new(std::io::Cursor::new(seq)),
            limits,
        )
        .into_flir_frames()
        .unwrap()
        .map(|f| f.unwrap())
        .collect();
        assert_eq!(files.len(), 3);
        for (k, f) in files.iter().enumerate() {
            assert_eq!(f.counts, frames[k]);
            assert_eq!(f.metadata.frame_index, Some(k));
        }
        let dir = tempfile::tempdir().unwrap();
        for (k, b) in fffs.iter().enumerate() {
            std::fs::write(dir.path().join(format!("f{k}.fff")), b).unwrap();
        }
        let from_dir: Vec<Image> = FrameSource::open(dir.path(), None, limits)
            .unwrap()
            .map(|l| l.unwrap().image)
            .collect();
        assert_eq!(from_dir, frames);
        // Only a `.seq` yields FLIR files.
        assert!(FrameSource::open(dir.path(), None, limits)
            .unwrap()
            .into_flir_frames()
            .is_err());
    }
}
