//! Frame sinks: a multi-page TIFF (classic, or BigTIFF when it would pass 4 GiB), a
//! directory of numbered frames, or a Zarr v3 array (`.zarr`), each appearing whole at
//! [`FrameSink::finish`] or not at all. Layouts and the BigTIFF rule: docs/formats.md
//! ("Outputs").

#[cfg(test)]
mod tests;
mod zarr;

use super::tiff_io;
use super::{extension, AtomicDir};
use photonlab_core::error::{CoreError, Result};
use photonlab_core::image::{Image, SampleFormat};
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use tiff::encoder::{TiffEncoder, TiffKindBig};
use zarr::ZarrWriter;

/// The largest classic TIFF a sink writes: classic offsets are 32-bit, so every byte must lie
/// below 4 GiB; the 32 MiB margin (tifffile's) covers the header, the page directories and
/// their tags beyond what [`tiff_bytes`] counts.
pub const CLASSIC_TIFF_MAX_BYTES: u64 = (1 << 32) - (32 << 20);

/// Which TIFF a multi-page sink writes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum TiffFlavour {
    /// Classic TIFF when the frames announced by [`FrameSink::expect_frames`] fit under
    /// [`CLASSIC_TIFF_MAX_BYTES`], BigTIFF when they would not, or when no count was
    /// announced (a stream of unknown length: a live stream must never fail at 4 GiB).
    #[default]
    Auto,
    /// Always classic TIFF (readable everywhere); a page that would pass the limit is refused.
    Classic,
    /// Always BigTIFF (64-bit offsets).
    Big,
}

/// An upper bound of the bytes `frames` pages of `height` rows and `page_bytes` samples take
/// in a TIFF: the samples, plus per page a directory and tags (4 KiB) and the strip tables
/// (at most one offset and one count per row).
///
/// ```
/// use photonlab_io::stream::tiff_bytes;
/// assert_eq!(tiff_bytes(2, 100, 10), 2 * (100 + 4096 + 80));
/// assert_eq!(tiff_bytes(u64::MAX, 1, 1), u64::MAX); // saturates
/// ```
pub fn tiff_bytes(frames: u64, page_bytes: u64, height: u64) -> u64 {
    let page = page_bytes
        .saturating_add(4096)
        .saturating_add(height.saturating_mul(8));
    frames.saturating_mul(page)
}

/// Whether `flavour` writes a BigTIFF for `expected` frames (`None`: unknown) of
/// `page_bytes` samples and `height` rows each.
///
/// ```
/// use photonlab_io::stream::{needs_big_tiff, TiffFlavour};
/// let page = 640 * 512 * 4; // a float32 frame
/// assert!(!needs_big_tiff(TiffFlavour::Auto, Some(3000), page, 512));
/// assert!(needs_big_tiff(TiffFlavour::Auto, Some(4000), page, 512)); // past 4 GiB
/// assert!(needs_big_tiff(TiffFlavour::Auto, None, page, 512)); // length unknown
/// assert!(!needs_big_tiff(TiffFlavour::Classic, None, page, 512));
/// ```
pub fn needs_big_tiff(
    flavour: TiffFlavour,
    expected: Option<u64>,
    page_bytes: u64,
    height: u64,
) -> bool {
    match flavour {
        TiffFlavour::Big => true,
        TiffFlavour::Classic => false,
        TiffFlavour::Auto => {
            expected.is_none_or(|n| tiff_bytes(n, page_bytes, height) > CLASSIC_TIFF_MAX_BYTES)
        }
    }
}

/// At most how many frames a stream opened from `input` (as [`crate::stream::FrameSource::open`]
/// takes it) delivers, for [`FrameSink::expect_frames`], from what the file system says: the
/// pages of a TIFF, the entries of a directory, a raw file's size over its frame size, a
/// `.seq`'s size over the 16-bit samples of its `first` frame (exact for uncompressed
/// frames). `None` for standard input, a pipe or a device: a stream of unknown length.
///
/// ```
/// use photonlab_io::stream::frame_count_hint;
/// use photonlab_core::Image;
/// let dir = tempfile::tempdir().unwrap();
/// let raw = dir.path().join("s.raw");
/// std::fs::write(&raw, [0u8; 12]).unwrap();
/// let first = Image::constant(2, 1, 0.0)?;
/// assert_eq!(frame_count_hint(&raw, Some("2x1:u16le".parse()?), &first), Some(3));
/// assert_eq!(frame_count_hint("-".as_ref(), Some("2x1:u8".parse()?), &first), None);
/// # Ok::<(), photonlab_core::CoreError>(())
/// ```
pub fn frame_count_hint(input: &Path, raw: Option<crate::RawSpec>, first: &Image) -> Option<u64> {
    if input == Path::new("-") {
        return None;
    }
    let meta = std::fs::metadata(input).ok()?;
    if meta.is_dir() {
        return Some(std::fs::read_dir(input).ok()?.count() as u64);
    }
    if !meta.is_file() {
        return None;
    }
    if let Some(spec) = raw {
        return Some(meta.len().div_ceil(spec.byte_len()?.max(1) as u64));
    }
    match extension(input).ok()?.as_str() {
        "tif" | "tiff" => crate::count_tiff_pages(input).ok().map(|n| n as u64),
        "seq" => {
            let frame = (first.len() as u64).saturating_mul(2).max(1);
            Some(meta.len().div_ceil(frame))
        }
        _ => None,
    }
}

/// The bytes of one frame's samples as a sink stores them.
fn sample_bytes(frame: &Image, format: SampleFormat) -> u64 {
    let per = match format {
        SampleFormat::U8 => 1,
        SampleFormat::U16 => 2,
        SampleFormat::F32 => 4,
    };
    (frame.len() as u64)
        .saturating_mul(frame.channels() as u64)
        .saturating_mul(per)
}

/// The encoder, chosen at the first page.
enum TiffEnc {
    /// Before the first page: the file the encoder will write.
    Pending(BufWriter<File>),
    Classic(TiffEncoder<BufWriter<File>>),
    Big(TiffEncoder<BufWriter<File>, TiffKindBig>),
    /// Only while switching from `Pending`.
    Empty,
}

/// A multi-page TIFF being written.
struct TiffOut {
    enc: TiffEnc,
    /// The caller's temporary file (renamed at finish), or `None` for a staged file.
    tmp: Option<tempfile::TempPath>,
    /// The bound of the bytes written so far ([`tiff_bytes`]).
    bytes: u64,
}

enum SinkKind {
    Tiff(TiffOut),
    Directory {
        dir: AtomicDir,
        ext: String,
    },
    /// Written straight into a caller's staging directory.
    StagedDirectory {
        dir: PathBuf,
        ext: String,
    },
    /// A Zarr store, in an atomic directory of its own or a caller's staging directory.
    Zarr {
        // Boxed: the writer's state is large next to the other sinks'.
        writer: Box<ZarrWriter>,
        dir: Option<AtomicDir>,
    },
}

/// A destination of frames, by the target's extension: a multi-page TIFF (`.tif/.tiff`,
/// BigTIFF past 4 GiB, see [`TiffFlavour`]), a Zarr v3 array (`.zarr`, one chunk per frame,
/// per-frame metadata as attributes), or else a directory of numbered frames
/// (`frame_00000.png`, …, in the format of `--frame-ext`). Nothing appears until
/// [`FrameSink::finish`].
pub struct FrameSink {
    kind: SinkKind,
    path: PathBuf,
    format: SampleFormat,
    written: usize,
    flavour: TiffFlavour,
    expected: Option<u64>,
}

impl std::fmt::Debug for FrameSink {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FrameSink")
            .field("path", &self.path)
            .field("written", &self.written)
            .finish()
    }
}

/// True when `path` names a Zarr store (`.zarr`).
///
/// ```
/// use photonlab_io::stream::is_zarr;
/// assert!(is_zarr("out/t.ZARR".as_ref()) && !is_zarr("t.tiff".as_ref()));
/// ```
pub fn is_zarr(path: &Path) -> bool {
    matches!(extension(path).as_deref(), Ok("zarr"))
}

fn is_tiff(path: &Path) -> bool {
    matches!(extension(path).as_deref(), Ok("tif" | "tiff"))
}

impl FrameSink {
    /// Creates the sink; `frame_ext` is the file type of directory frames. An existing `.zarr`
    /// or directory is replaced only if it is empty or a previous photonlab output.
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
        let kind = if is_tiff(path) {
            let dir = match path.parent() {
                Some(p) if !p.as_os_str().is_empty() => p,
                _ => Path::new("."),
            };
            let tmp = super::atomic::temp_builder(".photonlab-", ".tmp", super::atomic::FILE_MODE)
                .tempfile_in(dir)
                .map_err(|e| super::atomic::temp_error(path, e))?;
            let (file, tmp) = tmp.into_parts();
            SinkKind::Tiff(TiffOut {
                enc: TiffEnc::Pending(BufWriter::new(file)),
                tmp: Some(tmp),
                bytes: 0,
            })
        } else if is_zarr(path) {
            let dir = AtomicDir::new(path)?;
            SinkKind::Zarr {
                writer: Box::new(ZarrWriter::new(&dir.path(""), path, format)),
                dir: Some(dir),
            }
        } else {
            SinkKind::Directory {
                dir: AtomicDir::new(path)?,
                ext: frame_ext.to_string(),
            }
        };
        Ok(Self::with_kind(kind, path, format))
    }

    fn with_kind(kind: SinkKind, path: &Path, format: SampleFormat) -> Self {
        FrameSink {
            kind,
            path: path.to_path_buf(),
            format,
            written: 0,
            flavour: TiffFlavour::Auto,
            expected: None,
        }
    }

    /// Creates a sink for `target` (a multi-page `.tif/.tiff`, a `.zarr`, else a directory of
    /// frames) that writes straight into `staging` — an existing file for a TIFF, or an
    /// existing empty directory — for callers that stage their outputs and move them into
    /// place together. [`FrameSink::finish`] then only flushes (and for a `.zarr` writes the
    /// array's metadata).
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
        let kind = if is_tiff(target) {
            let file = std::fs::OpenOptions::new()
                .write(true)
                .truncate(true)
                .open(staging)
                .map_err(|e| CoreError::io(target, e))?;
            SinkKind::Tiff(TiffOut {
                enc: TiffEnc::Pending(BufWriter::new(file)),
                tmp: None,
                bytes: 0,
            })
        } else if is_zarr(target) {
            SinkKind::Zarr {
                writer: Box::new(ZarrWriter::new(staging, target, format)),
                dir: None,
            }
        } else {
            SinkKind::StagedDirectory {
                dir: staging.to_path_buf(),
                ext: frame_ext.to_string(),
            }
        };
        Ok(Self::with_kind(kind, target, format))
    }

    /// Announces the number of frames the caller will push (an upper bound is fine), so that
    /// a TIFF sink can choose classic TIFF or BigTIFF before its first page
    /// ([`TiffFlavour::Auto`]). Without it a TIFF sink writes BigTIFF; after the first page it
    /// changes nothing. Other sinks ignore it.
    ///
    /// ```
    /// use photonlab_io::stream::FrameSink;
    /// use photonlab_core::{Image, SampleFormat};
    /// let dir = tempfile::tempdir().unwrap();
    /// let out = dir.path().join("short.tiff");
    /// let mut sink = FrameSink::create(&out, SampleFormat::U8, "png")?;
    /// sink.expect_frames(2);
    /// sink.push(&Image::constant(4, 4, 1.0)?)?;
    /// sink.finish()?;
    /// assert_eq!(&std::fs::read(&out).unwrap()[2..4], &[42, 0]); // classic: version 42
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn expect_frames(&mut self, frames: u64) {
        self.expected = Some(frames);
    }

    /// Chooses the TIFF flavour (default [`TiffFlavour::Auto`]); before the first page only.
    ///
    /// ```
    /// use photonlab_io::stream::{FrameSink, TiffFlavour};
    /// use photonlab_core::{Image, SampleFormat};
    /// let dir = tempfile::tempdir().unwrap();
    /// let out = dir.path().join("big.tiff");
    /// let mut sink = FrameSink::create(&out, SampleFormat::U16, "png")?;
    /// sink.set_tiff_flavour(TiffFlavour::Big);
    /// sink.push(&Image::constant(4, 4, 9.0)?)?;
    /// sink.finish()?;
    /// assert_eq!(&std::fs::read(&out).unwrap()[2..4], &[43, 0]); // BigTIFF: version 43
    /// assert_eq!(photonlab_io::read_image(&out)?.image.plane(0), &[9.0; 16]);
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn set_tiff_flavour(&mut self, flavour: TiffFlavour) {
        self.flavour = flavour;
    }

    /// Sets a top-level attribute of a Zarr array (e.g. the calibration of the sequence);
    /// other sinks have nowhere to keep it and ignore it.
    ///
    /// ```
    /// use photonlab_io::stream::FrameSink;
    /// use photonlab_core::{Image, SampleFormat};
    /// let dir = tempfile::tempdir().unwrap();
    /// let out = dir.path().join("t.zarr");
    /// let mut sink = FrameSink::create(&out, SampleFormat::F32, "tiff")?;
    /// sink.set_attribute("unit", serde_json::json!("C"));
    /// sink.push(&Image::constant(2, 2, 20.5)?)?;
    /// sink.finish()?;
    /// let meta = std::fs::read_to_string(out.join("zarr.json")).unwrap();
    /// assert!(meta.contains("\"unit\": \"C\""));
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn set_attribute(&mut self, key: &str, value: serde_json::Value) {
        if let SinkKind::Zarr { writer, .. } = &mut self.kind {
            writer.set_attribute(key, value);
        }
    }

    /// Appends a frame (with no metadata of its own).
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
        self.push_with(frame, serde_json::Value::Null)
    }

    /// Appends a frame with its metadata (a JSON object, e.g. its timestamp and calibration):
    /// a Zarr sink keeps it as the frame's entry of the `frames` attribute, with the frame's
    /// `index` first; TIFF and directory sinks have no place for it and drop it.
    ///
    /// ```
    /// use photonlab_io::stream::FrameSink;
    /// use photonlab_core::{Image, SampleFormat};
    /// let dir = tempfile::tempdir().unwrap();
    /// let out = dir.path().join("v.zarr");
    /// let mut sink = FrameSink::create(&out, SampleFormat::U16, "tiff")?;
    /// sink.push_with(&Image::constant(3, 2, 7.0)?, serde_json::json!({"timestamp": "12:00:00"}))?;
    /// sink.finish()?;
    /// let meta: serde_json::Value =
    ///     serde_json::from_slice(&std::fs::read(out.join("zarr.json")).unwrap()).unwrap();
    /// assert_eq!(meta["shape"], serde_json::json!([1, 2, 3]));
    /// assert_eq!(meta["attributes"]["frames"][0]["timestamp"], "12:00:00");
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn push_with(&mut self, frame: &Image, metadata: serde_json::Value) -> Result<()> {
        let name = format!("frame_{:05}", self.written);
        match &mut self.kind {
            SinkKind::Tiff(out) => {
                let page = sample_bytes(frame, self.format);
                let height = frame.height() as u64;
                if let TiffEnc::Pending(_) = out.enc {
                    let big = needs_big_tiff(self.flavour, self.expected, page, height);
                    let TiffEnc::Pending(w) = std::mem::replace(&mut out.enc, TiffEnc::Empty)
                    else {
                        unreachable!("checked above")
                    };
                    out.enc = open_encoder(&self.path, w, big)?;
                }
                out.bytes = out.bytes.saturating_add(tiff_bytes(1, page, height));
                if matches!(out.enc, TiffEnc::Classic(_)) && out.bytes > CLASSIC_TIFF_MAX_BYTES {
                    return Err(classic_limit_error(&self.path, self.written, self.expected));
                }
                match &mut out.enc {
                    TiffEnc::Classic(enc) => {
                        tiff_io::write_page(&self.path, enc, frame, self.format)?
                    }
                    TiffEnc::Big(enc) => tiff_io::write_page(&self.path, enc, frame, self.format)?,
                    TiffEnc::Pending(_) | TiffEnc::Empty => unreachable!("opened above"),
                }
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
            SinkKind::Zarr { writer, .. } => writer.push(frame, metadata)?,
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

    /// Finishes the output (a Zarr array's metadata, with its final shape, is written here)
    /// and moves it into place; a staged output is left for the caller to move.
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
            SinkKind::Tiff(mut out) => {
                if let TiffEnc::Pending(w) = std::mem::replace(&mut out.enc, TiffEnc::Empty) {
                    // No page: the header alone, as a classic TIFF.
                    out.enc = open_encoder(&self.path, w, false)?;
                }
                // Dropping the encoder flushes the buffered tail of the last page.
                drop(out.enc);
                if let Some(tmp) = out.tmp {
                    tmp.persist(&self.path)
                        .map_err(|e| super::atomic::temp_error(&self.path, e.error))?;
                }
                Ok(self.path)
            }
            SinkKind::Directory { dir, .. } => dir.commit(),
            SinkKind::StagedDirectory { .. } => Ok(self.path),
            SinkKind::Zarr { writer, dir } => {
                writer.finish()?;
                match dir {
                    Some(d) => d.commit(),
                    None => Ok(self.path),
                }
            }
        }
    }
}

fn open_encoder(path: &Path, w: BufWriter<File>, big: bool) -> Result<TiffEnc> {
    let map = |e| tiff_io::encode_error(path, e);
    Ok(if big {
        TiffEnc::Big(TiffEncoder::new_big(w).map_err(map)?)
    } else {
        TiffEnc::Classic(TiffEncoder::new(w).map_err(map)?)
    })
}

fn classic_limit_error(path: &Path, index: usize, expected: Option<u64>) -> CoreError {
    let announced = match expected {
        Some(n) => format!(" ({n} frames were announced)"),
        None => String::new(),
    };
    CoreError::param(
        "out",
        format!(
            "{}: frame {index} would take the TIFF past the 4 GiB a classic TIFF can hold{announced}; \
             write a .zarr store instead (e.g. --out {}), or a BigTIFF",
            path.display(),
            path.with_extension("zarr").display()
        ),
    )
}
