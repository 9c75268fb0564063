//! The streaming pipeline of video NUC: a frame source (multi-page TIFF, directory, raw
//! stream, FLIR `.seq`) is decoded on one thread, corrected by a [`VideoCorrector`] on the
//! caller's thread and handed to a [`FrameConsumer`] (an encoder, usually) on a third, so that
//! decoding and encoding overlap the correction. The channels between them hold two frames
//! each: memory stays bounded (2W+1 frames in the corrector plus four in flight) whatever the
//! stream's length.

use photonlab_core::{Image, SampleFormat};
use photonlab_io::stream::StreamError;
use photonlab_io::Loaded;
use photonlab_nuc::video::{CorrectedFrame, VideoConfig, VideoCorrector};
use photonlab_nuc::{NucError, Result};
use std::sync::mpsc::{sync_channel, Receiver};

/// Where the corrected frames go.
pub trait FrameConsumer: Send {
    /// Called once, before any frame, with the first input frame (its size and sample
    /// format: outputs usually keep the input's depth).
    fn start(&mut self, first: &Loaded) -> Result<()>;
    /// Called with every corrected frame, in order.
    fn frame(&mut self, frame: &CorrectedFrame) -> Result<()>;
}

/// How a stream that ended inside a frame ended.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Truncation {
    /// Complete frames before the truncation (all corrected and consumed).
    pub complete: usize,
    /// What the source said about the incomplete frame.
    pub reason: String,
}

/// What a stream run measured.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct StreamOutcome {
    /// Frames corrected and consumed.
    pub frames: usize,
    /// Frame width in pixels.
    pub width: usize,
    /// Frame height in pixels.
    pub height: usize,
    /// The input's sample format.
    #[serde(skip)]
    pub format: Option<SampleFormat>,
    /// The MIRE scale of each frame.
    pub s_per_frame: Vec<f64>,
    /// The frames MIRE corrected ([`VideoConfig::map_every`]: the key frames; every frame
    /// when it is 1).
    pub key_frames: usize,
    /// [`flicker`] of the input frames.
    pub flicker_before: f64,
    /// [`flicker`] of the corrected frames.
    pub flicker_after: f64,
    /// Set when the source ended inside a frame.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub truncated: Option<Truncation>,
}

/// The mean over planes of the frame's mean grey level.
///
/// ```
/// use photonlab_core::Image;
/// use photonlab_app::video_stream::global_mean;
/// let rgb = Image::from_u8(2, 1, 3, &[0, 10, 20, 2, 12, 22])?; // plane means 1, 11, 21
/// assert_eq!(global_mean(&rgb), 11.0);
/// # Ok::<(), photonlab_core::CoreError>(())
/// ```
pub fn global_mean(img: &Image) -> f64 {
    (0..img.channels()).map(|c| img.mean(c)).sum::<f64>() / img.channels() as f64
}

/// The flicker of a sequence: the mean absolute change of the global mean from one frame to
/// the next (0 for fewer than two frames).
///
/// ```
/// use photonlab_app::video_stream::flicker;
/// assert_eq!(flicker(&[10.0, 12.0, 11.0]), 1.5);
/// assert_eq!(flicker(&[5.0]), 0.0);
/// ```
///
/// ```
/// use photonlab_app::video_stream::flicker;
/// // A steady sequence does not flicker.
/// assert_eq!(flicker(&[10.0, 10.0, 10.0]), 0.0);
/// assert!(flicker(&[10.0, 12.0, 10.0, 12.0]) > 0.0);
/// ```
pub fn flicker(means: &[f64]) -> f64 {
    if means.len() < 2 {
        return 0.0;
    }
    means.windows(2).map(|w| (w[1] - w[0]).abs()).sum::<f64>() / (means.len() - 1) as f64
}

/// Corrects every frame of `source` with `cfg` and hands them to `consumer`, in order;
/// `progress` is called with the number of frames read so far.
///
/// A source error ends the run with that error (nothing more is consumed); a stream that
/// ends inside a frame is not an error: every complete frame is corrected and consumed, and
/// the outcome says where it stopped. An empty source is an error (`input`).
///
/// ```
/// use photonlab_io::Loaded;
/// use photonlab_core::{Image, SampleFormat};
/// use photonlab_nuc::video::{CorrectedFrame, VideoConfig};
/// use photonlab_app::video_stream::{correct_stream, FrameConsumer};
///
/// struct Count(usize);
/// impl FrameConsumer for Count {
///     fn start(&mut self, _: &Loaded) -> photonlab_nuc::Result<()> { Ok(()) }
///     fn frame(&mut self, _: &CorrectedFrame) -> photonlab_nuc::Result<()> { self.0 += 1; Ok(()) }
/// }
/// let frame = |k: usize| Loaded {
///     image: Image::grey(8, 6, (0..48).map(|i| ((i * 7 + k) % 13) as f32).collect()).unwrap(),
///     format: SampleFormat::U8,
/// };
/// let source = (0..5).map(|k| Ok(frame(k)));
/// let mut sink = Count(0);
/// let out = correct_stream(source, VideoConfig::default(), &mut sink, &mut |_| {})?;
/// assert_eq!((out.frames, sink.0), (5, 5));
/// # Ok::<(), photonlab_nuc::NucError>(())
/// ```
pub fn correct_stream<I, C>(
    source: I,
    cfg: VideoConfig,
    consumer: &mut C,
    progress: &mut dyn FnMut(usize),
) -> Result<StreamOutcome>
where
    I: Iterator<Item = std::result::Result<Loaded, StreamError>> + Send,
    C: FrameConsumer,
{
    let mut corrector = VideoCorrector::new(cfg)?;
    std::thread::scope(|scope| {
        let (frames_tx, frames_rx) = sync_channel(2);
        // The reader also takes each input frame's mean (the flicker before), off the
        // corrector's thread.
        scope.spawn(move || {
            for item in source {
                let item = item.map(|l| {
                    let mean = global_mean(&l.image);
                    (l, mean)
                });
                if frames_tx.send(item).is_err() {
                    break;
                }
            }
        });
        let mut out = StreamOutcome {
            frames: 0,
            width: 0,
            height: 0,
            format: None,
            s_per_frame: Vec::new(),
            key_frames: 0,
            flicker_before: 0.0,
            flicker_after: 0.0,
            truncated: None,
        };
        let mut means_in = Vec::new();
        let mut sink: Option<(std::sync::mpsc::SyncSender<CorrectedFrame>, _)> = None;
        let mut consumer = Some(consumer);
        let result = (|| -> Result<()> {
            let mut read = 0;
            loop {
                let (loaded, mean_in) = match frames_rx.recv() {
                    Err(_) => break,
                    Ok(Ok(l)) => l,
                    Ok(Err(StreamError::Truncated {
                        complete,
                        extra,
                        frame_bytes,
                    })) => {
                        out.truncated = Some(Truncation {
                            complete,
                            reason: format!(
                                "the stream ends inside frame {complete}: {extra} of {frame_bytes} bytes"
                            ),
                        });
                        break;
                    }
                    Ok(Err(StreamError::Core(e))) => return Err(e.into()),
                };
                if sink.is_none() {
                    let c = consumer.take().ok_or_else(|| {
                        NucError::param("consumer", "the consumer was already started")
                    })?;
                    c.start(&loaded)?;
                    out.width = loaded.image.width();
                    out.height = loaded.image.height();
                    out.format = Some(loaded.format);
                    let (tx, rx) = sync_channel::<CorrectedFrame>(2);
                    let handle = scope.spawn(move || consume(c, rx));
                    sink = Some((tx, handle));
                }
                means_in.push(mean_in);
                let ready = corrector.push_owned(loaded.image)?;
                emit(ready, &sink, &mut out.s_per_frame)?;
                read += 1;
                progress(read);
            }
            emit(corrector.finish()?, &sink, &mut out.s_per_frame)
        })();
        // Closing the channels stops both threads; the consumer's error (if any) wins, as it
        // is the cause of a failed send.
        drop(frames_rx);
        let consumed = match sink {
            Some((tx, handle)) => {
                drop(tx);
                Some(handle.join().unwrap_or_else(|_| {
                    Err(NucError::param("consumer", "the frame consumer panicked"))
                }))
            }
            None => None,
        };
        let means_out = match (result, consumed) {
            (_, Some(Err(e))) => return Err(e),
            (Err(e), _) => return Err(e),
            (Ok(()), None) => {
                return Err(NucError::param("input", "the stream holds no frame"));
            }
            (Ok(()), Some(Ok(means))) => means,
        };
        out.frames = means_out.len();
        out.key_frames = corrector.key_frames();
        out.flicker_before = flicker(&means_in);
        out.flicker_after = flicker(&means_out);
        Ok(out)
    })
}

/// Hands every frame to `c`; returns the mean of each (the flicker after), taken on this
/// thread rather than the corrector's.
fn consume<C: FrameConsumer>(c: &mut C, rx: Receiver<CorrectedFrame>) -> Result<Vec<f64>> {
    let mut means = Vec::new();
    for f in rx {
        c.frame(&f)?;
        means.push(global_mean(&f.image));
    }
    Ok(means)
}

fn emit<H>(
    frames: Vec<CorrectedFrame>,
    sink: &Option<(std::sync::mpsc::SyncSender<CorrectedFrame>, H)>,
    s: &mut Vec<f64>,
) -> Result<()> {
    for f in frames {
        s.push(f.s);
        if let Some((tx, _)) = sink {
            if tx.send(f).is_err() {
                // The consumer stopped on an error: it is reported by the caller.
                return Err(NucError::param("consumer", "the frame consumer stopped"));
            }
        }
    }
    Ok(())
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use photonlab_nuc::video::{simulate_sequence, ScalePolicy};

    struct Keep(Vec<Image>, Option<SampleFormat>);

    impl FrameConsumer for Keep {
        fn start(&mut self, first: &Loaded) -> Result<()> {
            self.1 = Some(first.format);
            Ok(())
        }
        fn frame(&mut self, f: &CorrectedFrame) -> Result<()> {
            assert_eq!(f.index, self.0.len());
            self.0.push(f.image.clone());
            Ok(())
        }
    }

    fn scene() -> Image {
        Image::grey(
            64,
            40,
            (0..64 * 40)
                .map(|i| ((i % 64) as f32 * 0.4).sin() * 40.0 + (i / 64) as f32 + 100.0)
                .collect(),
        )
        .unwrap()
    }

    #[test]
    fn the_pipeline_equals_the_corrector_frame_for_frame() {
        let (frames, _) = simulate_sequence(&scene(), None, 12, 40, 32, None, 3).unwrap();
        let cfg = VideoConfig {
            window: 3,
            policy: ScalePolicy::FixedFromFirst { frames: 1 },
            ..VideoConfig::default()
        };
        let mut direct = VideoCorrector::new(cfg).unwrap();
        let mut expected = Vec::new();
        for f in &frames {
            expected.extend(direct.push(f).unwrap().into_iter().map(|c| c.image));
        }
        expected.extend(direct.finish().unwrap().into_iter().map(|c| c.image));
        let source = frames.iter().map(|f| {
            Ok(Loaded {
                image: f.clone(),
                format: SampleFormat::U16,
            })
        });
        let mut keep = Keep(Vec::new(), None);
        let mut seen = 0;
        let out = correct_stream(source, cfg, &mut keep, &mut |n| seen = n).unwrap();
        assert_eq!(keep.0, expected);
        assert_eq!((out.frames, seen, out.width, out.height), (12, 12, 40, 32));
        assert_eq!(keep.1, Some(SampleFormat::U16));
        assert!(out.flicker_after < out.flicker_before);
    }

    #[test]
    fn truncation_keeps_the_complete_frames_and_errors_stop_the_run() {
        let (frames, _) = simulate_sequence(&scene(), None, 4, 40, 32, None, 5).unwrap();
        let loaded = |f: &Image| Loaded {
            image: f.clone(),
            format: SampleFormat::U16,
        };
        let mut items: Vec<std::result::Result<Loaded, StreamError>> =
            frames.iter().map(|f| Ok(loaded(f))).collect();
        items.push(Err(StreamError::Truncated {
            complete: 4,
            extra: 3,
            frame_bytes: 2560,
        }));
        let mut keep = Keep(Vec::new(), None);
        let out = correct_stream(
            items.into_iter(),
            VideoConfig::default(),
            &mut keep,
            &mut |_| {},
        )
        .unwrap();
        assert_eq!(keep.0.len(), 4);
        assert_eq!(out.truncated.unwrap().complete, 4);
        let bad = vec![
            Ok(loaded(&frames[0])),
            Err(StreamError::Core(photonlab_core::CoreError::decoding(
                "x.seq", "corrupt",
            ))),
        ];
        let mut keep = Keep(Vec::new(), None);
        assert!(correct_stream(
            bad.into_iter(),
            VideoConfig::default(),
            &mut keep,
            &mut |_| {}
        )
        .is_err());
        let mut keep = Keep(Vec::new(), None);
        let e = correct_stream(
            std::iter::empty(),
            VideoConfig::default(),
            &mut keep,
            &mut |_| {},
        )
        .unwrap_err();
        assert!(e.to_string().contains("no frame"), "{e}");
    }

    struct Failing;
    impl FrameConsumer for Failing {
        fn start(&mut self, _: &Loaded) -> Result<()> {
            Ok(())
        }
        fn frame(&mut self, _: &CorrectedFrame) -> Result<()> {
            Err(NucError::param("out", "disk full"))
        }
    }

    #[test]
    fn a_failing_consumer_reports_its_own_error() {
        let (frames, _) = simulate_sequence(&scene(), None, 20, 40, 32, None, 2).unwrap();
        let source = frames.into_iter().map(|image| {
            Ok(Loaded {
                image,
                format: SampleFormat::U16,
            })
        });
        let e =
            correct_stream(source, VideoConfig::default(), &mut Failing, &mut |_| {}).unwrap_err();
        assert!(e.to_string().contains("disk full"), "{e}");
    }
}
