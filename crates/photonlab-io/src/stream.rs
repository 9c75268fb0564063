//! Frame streams: multi-page TIFF, a directory of numbered frames, raw binary streams (files
//! or standard input) and FLIR `.seq`/`.csq` files, read one frame at a time or as a
//! [`FrameRange`](crate::FrameRange) ([`FrameSource`], in `stream/source.rs`); and frame sinks
//! (multi-page TIFF or BigTIFF, a Zarr array or a directory, `crate::sink`, re-exported
//! here) that appear atomically when finished.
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

use photonlab_core::error::CoreError;
use std::path::Path;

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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::flir::FlirFile;
    use crate::raw::RawSample;
    use crate::{DecodeLimits, Loaded, RawSpec};
    use photonlab_core::image::{Image, SampleFormat};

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
