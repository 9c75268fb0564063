//! Frame streams: multi-page TIFF, a directory of numbered frames, raw binary streams (files
//! or standard input) and FLIR `.seq` files, read one frame at a time; and frame sinks
//! (multi-page TIFF or a directory) that appear atomically when finished.
//!
//! A source never holds more than one frame: memory is bounded whatever the stream length.
//! A stream that ends inside a frame yields every complete frame, then
//! [`StreamError::Truncated`].

use super::raw::RawSpec;
use super::{
    decode_fff, decode_image, decode_raw, extension, tiff_io, AtomicDir, DecodeLimits, Loaded,
};
use crate::error::{CoreError, Result};
use crate::image::{Image, SampleFormat};
use std::fs::File;
use std::io::{BufReader, BufWriter, Read};
use std::path::{Path, PathBuf};

/// What can end a stream early.
#[derive(Debug, thiserror::Error)]
pub enum StreamError {
    /// The stream ended inside a frame: the complete frames before were delivered.
    #[error("truncated stream: {extra} bytes after frame {complete} do not make a whole frame of {frame_bytes} bytes")]
    Truncated {
        /// Complete frames delivered before the truncation.
        complete: usize,
        /// Bytes left over.
        extra: usize,
        /// The size of one frame.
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
        bytes: Vec<u8>,
        pos: usize,
    },
}

/// A source of frames.
pub struct FrameSource {
    kind: Kind,
    path: PathBuf,
    limits: DecodeLimits,
    delivered: usize,
    done: bool,
}

impl std::fmt::Debug for FrameSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FrameSource")
            .field("path", &self.path)
            .field("delivered", &self.delivered)
            .finish()
    }
}

const FRAME_EXTENSIONS: [&str; 8] = ["png", "tif", "tiff", "pgm", "ppm", "pnm", "fff", "img"];

impl FrameSource {
    /// Opens `path`: a directory (its image files in name order), a `.tif/.tiff` (every page),
    /// a `.seq` (FLIR FFF frames back to back), or — with `raw` — a raw stream (`-` for
    /// standard input).
    pub fn open(path: &Path, raw: Option<RawSpec>, limits: DecodeLimits) -> Result<Self> {
        let kind = if let Some(spec) = raw {
            let reader: Box<dyn Read + Send> = if path == Path::new("-") {
                Box::new(std::io::stdin())
            } else {
                Box::new(BufReader::new(
                    File::open(path).map_err(|e| CoreError::io(path, e))?,
                ))
            };
            let frame = spec
                .byte_len()
                .ok_or_else(|| CoreError::Limits(format!("{spec}: frame size overflows")))?;
            if frame as u64 > limits.max_bytes {
                return Err(CoreError::Limits(format!(
                    "{spec}: a frame exceeds {} bytes",
                    limits.max_bytes
                )));
            }
            Kind::Raw {
                reader,
                spec,
                buf: vec![0; frame],
            }
        } else if path.is_dir() {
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
            files.sort();
            Kind::Directory(files.into_iter())
        } else {
            match extension(path)?.as_str() {
                "tif" | "tiff" => {
                    let f = File::open(path).map_err(|e| CoreError::io(path, e))?;
                    Kind::Tiff {
                        dec: Box::new(tiff_io::open(path, BufReader::new(f), limits)?),
                        first: true,
                    }
                }
                "seq" => Kind::Seq {
                    bytes: std::fs::read(path).map_err(|e| CoreError::io(path, e))?,
                    pos: 0,
                },
                other => {
                    return Err(CoreError::Unsupported(format!(
                        "{}: .{other} is not a frame stream; use a multi-page .tiff, a directory of frames, a FLIR .seq or --raw",
                        path.display()
                    )))
                }
            }
        };
        Ok(FrameSource {
            kind,
            path: path.to_path_buf(),
            limits,
            delivered: 0,
            done: false,
        })
    }

    /// Frames delivered so far.
    pub fn delivered(&self) -> usize {
        self.delivered
    }

    fn next_frame(&mut self) -> std::result::Result<Option<Loaded>, StreamError> {
        let limits = self.limits;
        let path = self.path.clone();
        match &mut self.kind {
            Kind::Tiff { dec, first } => {
                if !*first {
                    if !dec.more_images() {
                        return Ok(None);
                    }
                    dec.next_image()
                        .map_err(|e| CoreError::decoding(&path, e.to_string()))?;
                }
                *first = false;
                Ok(Some(tiff_io::decode_page(&path, dec, limits)?))
            }
            Kind::Directory(files) => match files.next() {
                None => Ok(None),
                Some(p) => {
                    let bytes = std::fs::read(&p).map_err(|e| CoreError::io(&p, e))?;
                    let loaded = match extension(&p)?.as_str() {
                        "fff" => decode_fff(&p, &bytes, limits)?,
                        "img" => super::decode_megawave(&p, &bytes, limits)?,
                        _ => decode_image(&p, &bytes, limits)?,
                    };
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
                        complete: self.delivered,
                        extra: got,
                        frame_bytes: buf.len(),
                    });
                }
                Ok(Some(decode_raw(&path, buf, *spec, limits)?))
            }
            Kind::Seq { bytes, pos } => {
                if *pos >= bytes.len() {
                    return Ok(None);
                }
                // The next frame starts at the next `FFF\0` magic after this one.
                let start = *pos;
                let end = bytes[start + 4.min(bytes.len() - start)..]
                    .windows(4)
                    .position(|w| w == b"FFF\0")
                    .map_or(bytes.len(), |i| start + 4 + i);
                *pos = end;
                match decode_fff(&path, &bytes[start..end], limits) {
                    Ok(l) => Ok(Some(l)),
                    Err(_) if self.delivered > 0 && end == bytes.len() => {
                        Err(StreamError::Truncated {
                            complete: self.delivered,
                            extra: end - start,
                            frame_bytes: 0,
                        })
                    }
                    Err(e) => Err(e.into()),
                }
            }
        }
    }
}

impl Iterator for FrameSource {
    type Item = std::result::Result<Loaded, StreamError>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.done {
            return None;
        }
        match self.next_frame() {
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

enum SinkKind {
    Tiff {
        enc: tiff::encoder::TiffEncoder<BufWriter<File>>,
        tmp: tempfile::TempPath,
    },
    Directory {
        dir: AtomicDir,
        ext: String,
    },
    /// Written straight into a caller's staging file; the caller moves it into place.
    StagedTiff {
        enc: tiff::encoder::TiffEncoder<BufWriter<File>>,
    },
    /// Written straight into a caller's staging directory.
    StagedDirectory {
        dir: PathBuf,
        ext: String,
    },
}

/// A destination of frames: a multi-page TIFF (by extension) or a directory of numbered frames
/// (`frame_00000.png`, …, in the format of `--frame-ext`). Nothing appears until
/// [`FrameSink::finish`].
pub struct FrameSink {
    kind: SinkKind,
    path: PathBuf,
    format: SampleFormat,
    written: usize,
}

impl std::fmt::Debug for FrameSink {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FrameSink")
            .field("path", &self.path)
            .field("written", &self.written)
            .finish()
    }
}

impl FrameSink {
    /// Creates the sink; `frame_ext` is the file type of directory frames.
    pub fn create(path: &Path, format: SampleFormat, frame_ext: &str) -> Result<Self> {
        let is_tiff = matches!(extension(path).as_deref(), Ok("tif" | "tiff"));
        let kind = if is_tiff {
            let dir = match path.parent() {
                Some(p) if !p.as_os_str().is_empty() => p,
                _ => Path::new("."),
            };
            let tmp = super::atomic::temp_builder(".photonlab-", ".tmp", super::atomic::FILE_MODE)
                .tempfile_in(dir)
                .map_err(|e| CoreError::io(dir, e))?;
            let (file, tmp) = tmp.into_parts();
            let enc = tiff::encoder::TiffEncoder::new(BufWriter::new(file))
                .map_err(|e| CoreError::decoding(path, e.to_string()))?;
            SinkKind::Tiff { enc, tmp }
        } else {
            SinkKind::Directory {
                dir: AtomicDir::new(path)?,
                ext: frame_ext.to_string(),
            }
        };
        Ok(FrameSink {
            kind,
            path: path.to_path_buf(),
            format,
            written: 0,
        })
    }

    /// Creates a sink for `target` (a multi-page `.tif/.tiff`, else a directory of frames)
    /// that writes straight into `staging` — an existing file, or an existing empty
    /// directory — for callers that stage their outputs and move them into place together.
    /// [`FrameSink::finish`] then only flushes.
    pub fn create_staged(
        target: &Path,
        staging: &Path,
        format: SampleFormat,
        frame_ext: &str,
    ) -> Result<Self> {
        let is_tiff = matches!(extension(target).as_deref(), Ok("tif" | "tiff"));
        let kind = if is_tiff {
            let file = std::fs::OpenOptions::new()
                .write(true)
                .truncate(true)
                .open(staging)
                .map_err(|e| CoreError::io(target, e))?;
            let enc = tiff::encoder::TiffEncoder::new(BufWriter::new(file))
                .map_err(|e| CoreError::decoding(target, e.to_string()))?;
            SinkKind::StagedTiff { enc }
        } else {
            SinkKind::StagedDirectory {
                dir: staging.to_path_buf(),
                ext: frame_ext.to_string(),
            }
        };
        Ok(FrameSink {
            kind,
            path: target.to_path_buf(),
            format,
            written: 0,
        })
    }

    /// Appends a frame.
    pub fn push(&mut self, frame: &Image) -> Result<()> {
        let name = format!("frame_{:05}", self.written);
        match &mut self.kind {
            SinkKind::Tiff { enc, .. } | SinkKind::StagedTiff { enc } => {
                tiff_io::write_page(&self.path, enc, frame, self.format)?
            }
            SinkKind::Directory { dir, ext } => {
                let p = dir.path(&format!("{name}.{ext}"));
                super::write_image(&p, frame, self.format)?;
            }
            SinkKind::StagedDirectory { dir, ext } => {
                // The directory itself is staged: its files need no rename of their own.
                let p = dir.join(format!("{name}.{ext}"));
                let bytes = super::encode_image(&p, frame, self.format)?;
                std::fs::write(&p, bytes).map_err(|e| CoreError::io(&p, e))?;
            }
        }
        self.written += 1;
        Ok(())
    }

    /// Frames written so far.
    pub fn written(&self) -> usize {
        self.written
    }

    /// Moves the output into place.
    pub fn finish(self) -> Result<PathBuf> {
        match self.kind {
            SinkKind::Tiff { enc, tmp } => {
                // Dropping the encoder flushes the buffered tail of the last page.
                drop(enc);
                tmp.persist(&self.path)
                    .map_err(|e| CoreError::io(&self.path, e.error))?;
                Ok(self.path)
            }
            SinkKind::Directory { dir, .. } => dir.commit(),
            SinkKind::StagedTiff { enc } => {
                // Dropping the encoder flushes the buffered tail of the last page.
                drop(enc);
                Ok(self.path)
            }
            SinkKind::StagedDirectory { .. } => Ok(self.path),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::raw::RawSample;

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
}
