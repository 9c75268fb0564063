//! Frame streams: multi-page TIFF, a directory of numbered frames, raw binary streams (files
//! or standard input) and FLIR `.seq`/`.csq` files, read one frame at a time or as a
//! [`FrameRange`](crate::FrameRange) ([`FrameSource`], in `stream/source.rs`); and frame sinks
//! (multi-page TIFF or a directory) that appear atomically when finished.
//!
//! A source holds at most a few frames (a `.seq`/`.csq` file decodes a batch in parallel):
//! memory is bounded whatever the stream length. Every frame must have the size, channel
//! count and sample format of the first: a stream that changes is refused at the first frame
//! that differs, never converted silently.
//!
//! Two ways a stream can be wrong are told apart:
//! - it ends inside a frame (the last frame is cut short): every complete frame is
//!   delivered, then [`StreamError::Truncated`] says how many bytes that frame has and how
//!   many it needs (for a `.seq`/`.csq`, from the frame's own header);
//! - a frame is corrupt (its header or directory is invalid): a [`CoreError::Decoding`]
//!   naming the frame's index and byte offset.

mod source;

pub use source::{FlirFrames, FrameSource};

use super::tiff_io;
use super::{extension, AtomicDir};
use photonlab_core::error::{CoreError, Result};
use photonlab_core::image::{Image, SampleFormat};
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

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
    ///
    /// ```
    /// use photonlab_io::{count_tiff_pages, stream::FrameSink};
    /// use photonlab_core::{Image, SampleFormat};
    /// let dir = tempfile::tempdir().unwrap();
    /// let out = dir.path().join("movie.tiff");
    /// let mut sink = FrameSink::create(&out, SampleFormat::U16, "png")?;
    /// for k in 0..3 {
    ///     sink.push(&Image::constant(4, 2, k as f32)?)?;
    /// }
    /// assert!(!out.exists()); // nothing appears before finish
    /// assert_eq!(sink.finish()?, out);
    /// assert_eq!(count_tiff_pages(&out)?, 3);
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn create(path: &Path, format: SampleFormat, frame_ext: &str) -> Result<Self> {
        let is_tiff = matches!(extension(path).as_deref(), Ok("tif" | "tiff"));
        let kind = if is_tiff {
            let dir = match path.parent() {
                Some(p) if !p.as_os_str().is_empty() => p,
                _ => Path::new("."),
            };
            let tmp = super::atomic::temp_builder(".photonlab-", ".tmp", super::atomic::FILE_MODE)
                .tempfile_in(dir)
                .map_err(|e| super::atomic::temp_error(path, e))?;
            let (file, tmp) = tmp.into_parts();
            let enc = tiff::encoder::TiffEncoder::new(BufWriter::new(file))
                .map_err(|e| tiff_io::encode_error(path, e))?;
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
    ///
    /// ```
    /// use photonlab_io::{read_image, stream::FrameSink};
    /// use photonlab_core::{Image, SampleFormat};
    /// let dir = tempfile::tempdir().unwrap();
    /// let (target, staging) = (dir.path().join("frames"), dir.path().join(".staged"));
    /// std::fs::create_dir(&staging).unwrap(); // the caller's plan made it
    /// let mut sink = FrameSink::create_staged(&target, &staging, SampleFormat::U8, "png")?;
    /// sink.push(&Image::constant(2, 2, 7.0)?)?;
    /// assert_eq!(sink.finish()?, target); // only flushed: the caller moves it
    /// assert!(!target.exists());
    /// assert_eq!(read_image(&staging.join("frame_00000.png"))?.image.plane(0), &[7.0; 4]);
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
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
    ///
    /// ```
    /// use photonlab_io::{read_image_page, stream::FrameSink};
    /// use photonlab_core::{Image, SampleFormat};
    /// let dir = tempfile::tempdir().unwrap();
    /// let out = dir.path().join("t.tiff");
    /// let mut sink = FrameSink::create(&out, SampleFormat::F32, "tiff")?;
    /// sink.push(&Image::grey(2, 1, vec![0.25, -3.5])?)?;
    /// sink.push(&Image::grey(2, 1, vec![1.0, 2.0])?)?;
    /// sink.finish()?;
    /// assert_eq!(read_image_page(&out, 1)?.image.plane(0), &[1.0, 2.0]);
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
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
    ///
    /// ```
    /// use photonlab_io::stream::FrameSink;
    /// use photonlab_core::{Image, SampleFormat};
    /// let dir = tempfile::tempdir().unwrap();
    /// let mut sink = FrameSink::create(&dir.path().join("d"), SampleFormat::U8, "png")?;
    /// sink.push(&Image::constant(1, 1, 0.0)?)?;
    /// assert_eq!(sink.written(), 1);
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn written(&self) -> usize {
        self.written
    }

    /// Moves the output into place.
    ///
    /// ```
    /// use photonlab_io::stream::FrameSink;
    /// use photonlab_core::{Image, SampleFormat};
    /// let dir = tempfile::tempdir().unwrap();
    /// let out = dir.path().join("frames");
    /// let mut sink = FrameSink::create(&out, SampleFormat::U8, "png")?;
    /// sink.push(&Image::constant(2, 2, 1.0)?)?;
    /// let done = sink.finish()?;
    /// assert!(done.join("frame_00000.png").is_file());
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn finish(self) -> Result<PathBuf> {
        match self.kind {
            SinkKind::Tiff { enc, tmp } => {
                // Dropping the encoder flushes the buffered tail of the last page.
                drop(enc);
                tmp.persist(&self.path)
                    .map_err(|e| super::atomic::temp_error(&self.path, e.error))?;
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
    use crate::flir::FlirFile;
    use crate::raw::RawSample;
    use crate::{DecodeLimits, Loaded, RawSpec};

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
