//! `photonlab nuc video`: streaming, flicker-free NUC of infrared sequences.

use crate::commands::nuc::AxisArg;
use crate::common::closed;
use crate::error::{CliError, CliResult};
use crate::output::{Kind, OutDir, OutFile, Outputs};
use crate::print::print_json;
use photonlab_core::io::stream::{FrameSink, FrameSource, StreamError};
use photonlab_core::io::{DecodeLimits, RawSpec};
use photonlab_core::Image;
use photonlab_nuc::video::{ScalePolicy, VideoConfig, VideoCorrector};
use photonlab_nuc::Scale;
use serde::Serialize;
use std::path::PathBuf;
use std::time::Instant;

/// `photonlab nuc video`.
#[derive(Debug, clap::Args)]
#[command(
    after_help = "Each frame is corrected alone by MIRE (no ghosts), then specified onto the Gaussian-weighted \
midway of the global histograms of frames t-W..t+W (t-W..t with --causal), which removes the flicker. The window \
never straddles a scene cut. At most 2W+1 frames are held in memory.

Examples:
  photonlab nuc video --input seq.tiff --out seq_nuc.tiff --window 8
  photonlab nuc video --input frames/ --out corrected/ --s fixed --json
  cat stream.raw | photonlab nuc video --input - --raw 640x512:u16le --causal --out live.tiff"
)]
pub struct VideoArgs {
    /// Input: multi-page .tif/.tiff, a directory of numbered frames, a FLIR .seq, or with --raw a
    /// raw stream (`-` for standard input).
    #[arg(long)]
    pub input: PathBuf,
    /// Frames of the raw stream: WIDTHxHEIGHT:u8|u16le|u16be|f32le, concatenated.
    #[arg(long, value_name = "WxH:TYPE")]
    pub raw: Option<RawSpec>,
    /// Output: a multi-page .tif/.tiff, or a directory of frames (see --frame-ext).
    #[arg(long)]
    pub out: PathBuf,
    /// File type of directory output frames: png, tif/tiff, pgm or raw.
    #[arg(long, default_value = "tiff", value_parser = ["png", "tif", "tiff", "pgm", "raw"])]
    pub frame_ext: String,
    /// Which lines carry their own transfer function.
    #[arg(long, value_enum, default_value = "columns")]
    pub axis: AxisArg,
    /// `auto` (scan every frame), `fixed` (scan the first frame, reuse its s*: the fast path)
    /// or a scale value in [0, 1024] lines.
    #[arg(long, default_value = "auto", value_parser = parse_policy, value_name = "auto|fixed|S")]
    pub s: ScalePolicy,
    /// Half-width W of the temporal window, 0 to 1000 frames (0: no temporal midway; 2W+1
    /// frames are held in memory).
    #[arg(long, default_value_t = 8, value_parser = clap::value_parser!(u32).range(0..=1000))]
    pub window: u32,
    /// Use past frames only (live streams, no latency).
    #[arg(long)]
    pub causal: bool,
    /// ADMIRE (with DCT denoising) instead of MIRE.
    #[arg(long)]
    pub denoise: bool,
    /// Also write an animated GIF for people (contrast-stretched with the first frame's range).
    #[arg(long)]
    pub display_video: Option<PathBuf>,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

#[derive(Serialize)]
struct Report {
    frames: usize,
    width: usize,
    height: usize,
    window: usize,
    s_per_frame: Vec<f64>,
    fps: f64,
    flicker_before: f64,
    flicker_after: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    truncated: Option<String>,
}

fn flicker(means: &[f64]) -> f64 {
    if means.len() < 2 {
        return 0.0;
    }
    means.windows(2).map(|w| (w[1] - w[0]).abs()).sum::<f64>() / (means.len() - 1) as f64
}

fn global_mean(img: &Image) -> f64 {
    (0..img.channels()).map(|c| img.mean(c)).sum::<f64>() / img.channels() as f64
}

fn parse_policy(s: &str) -> Result<ScalePolicy, String> {
    match s.trim() {
        "auto" => Ok(ScalePolicy::PerFrame),
        "fixed" => Ok(ScalePolicy::FixedFromFirst { frames: 1 }),
        v => v
            .parse::<f64>()
            .ok()
            .and_then(|x| closed(0.0, photonlab_nuc::mire::MAX_SCALE).check(x).ok())
            .map(ScalePolicy::Given)
            .ok_or_else(|| "expected auto, fixed or a scale in [0, 1024] lines, e.g. 2.5".into()),
    }
}

/// Where the corrected frames go: a staged multi-page TIFF or a staged directory.
#[derive(Clone, Copy)]
enum Target {
    File(OutFile),
    Dir(OutDir),
}

/// Runs `photonlab nuc video`.
pub fn run(a: VideoArgs) -> CliResult {
    let cfg = VideoConfig {
        axis: a.axis.into(),
        scan: Scale::default(),
        policy: a.s,
        window: a.window as usize,
        causal: a.causal,
        denoise: a.denoise,
    };
    let mut corrector = VideoCorrector::new(cfg)?;
    let mut outputs = Outputs::new();
    outputs.input("--input", &a.input);
    let is_tiff = matches!(
        photonlab_core::io::extension(&a.out).as_deref(),
        Ok("tif" | "tiff")
    );
    let target = if is_tiff {
        Target::File(outputs.file("--out", &a.out, Kind::Image)?)
    } else {
        Target::Dir(outputs.dir("--out", &a.out)?)
    };
    let gif_out = a
        .display_video
        .as_ref()
        .map(|p| outputs.file("--display-video", p, Kind::Gif))
        .transpose()?;
    let source = FrameSource::open(&a.input, a.raw, DecodeLimits::default())
        .map_err(|e| CliError::from(e).context("--input"))?;
    let started = Instant::now();
    let bar = crate::progress::spinner("frames");
    // Decoding and encoding run on their own threads, overlapping the correction; the
    // channels hold two frames each, so memory stays bounded.
    let (frames_tx, frames_rx) = std::sync::mpsc::sync_channel(2);
    let reader = std::thread::spawn(move || {
        for item in source {
            if frames_tx.send(item).is_err() {
                break;
            }
        }
    });
    let mut sink: Option<SinkThread> = None;
    let mut gif: Option<GifOut> = None;
    let (mut means_in, mut means_out, mut s_per_frame) = (Vec::new(), Vec::new(), Vec::new());
    let mut size = (0, 0);
    let mut truncated = None;
    loop {
        let loaded = match frames_rx.recv().ok() {
            None => break,
            Some(Ok(l)) => l,
            Some(Err(StreamError::Truncated {
                complete,
                extra,
                frame_bytes,
            })) => {
                truncated = Some(format!(
                    "the stream ends inside frame {complete}: {extra} of {frame_bytes} bytes"
                ));
                break;
            }
            Some(Err(StreamError::Core(e))) => return Err(e.into()),
        };
        if sink.is_none() {
            // Same bit depth as the input: the corrected counts are rounded for integer data.
            size = (loaded.image.width(), loaded.image.height());
            let staging = match target {
                Target::File(f) => outputs.staging(f),
                Target::Dir(d) => outputs.dir_path(d),
            };
            sink = Some(SinkThread::spawn(FrameSink::create_staged(
                &a.out,
                staging,
                loaded.format,
                &a.frame_ext,
            )?));
            if gif_out.is_some() {
                gif = Some(GifOut::new(loaded.image.min_max()));
            }
        }
        means_in.push(global_mean(&loaded.image));
        let ready = corrector.push(&loaded.image)?;
        emit(ready, &mut sink, &mut gif, &mut means_out, &mut s_per_frame)?;
        bar.inc(1);
    }
    emit(
        corrector.finish()?,
        &mut sink,
        &mut gif,
        &mut means_out,
        &mut s_per_frame,
    )?;
    bar.finish_and_clear();
    drop(frames_rx);
    let _ = reader.join();
    let Some(sink) = sink else {
        return Err(CliError::usage(format!(
            "{}: the input holds no frame",
            a.input.display()
        )));
    };
    let (_, frames) = sink.finish()?;
    if let (Some(g), Some(f)) = (gif, gif_out) {
        outputs.write(f, &g.finish()?)?;
    }
    outputs.commit()?;
    let out = &a.out;
    let elapsed = started.elapsed().as_secs_f64();
    let report = Report {
        frames,
        width: size.0,
        height: size.1,
        window: a.window as usize,
        s_per_frame,
        fps: frames as f64 / elapsed.max(1e-9),
        flicker_before: flicker(&means_in),
        flicker_after: flicker(&means_out),
        truncated: truncated.clone(),
    };
    if a.json {
        print_json(&report)?;
    } else {
        println!(
            "{frames} frames {}x{} at {:.1} fps; flicker |Δ mean| {:.3} -> {:.3}; wrote {}",
            size.0,
            size.1,
            report.fps,
            report.flicker_before,
            report.flicker_after,
            out.display()
        );
    }
    match truncated {
        Some(t) => Err(CliError::Failed(format!(
            "{t}; the {frames} complete frames were corrected and written"
        ))),
        None => Ok(()),
    }
}

/// The output sink on its own thread.
struct SinkThread {
    tx: std::sync::mpsc::SyncSender<Image>,
    handle: std::thread::JoinHandle<photonlab_core::Result<(PathBuf, usize)>>,
}

impl SinkThread {
    fn spawn(mut sink: FrameSink) -> Self {
        let (tx, rx) = std::sync::mpsc::sync_channel::<Image>(2);
        let handle = std::thread::spawn(move || {
            for frame in rx {
                sink.push(&frame)?;
            }
            let n = sink.written();
            Ok((sink.finish()?, n))
        });
        SinkThread { tx, handle }
    }

    /// Queues a frame; a failed writer reports its error here or at `finish`.
    fn push(&self, frame: Image) -> bool {
        self.tx.send(frame).is_ok()
    }

    fn finish(self) -> CliResult<(PathBuf, usize)> {
        drop(self.tx);
        match self.handle.join() {
            Ok(r) => Ok(r?),
            Err(_) => Err(CliError::Failed("the output thread panicked".into())),
        }
    }
}

fn emit(
    frames: Vec<photonlab_nuc::video::CorrectedFrame>,
    sink: &mut Option<SinkThread>,
    gif: &mut Option<GifOut>,
    means: &mut Vec<f64>,
    s: &mut Vec<f64>,
) -> CliResult {
    for f in frames {
        if let Some(g) = gif.as_mut() {
            g.push(&f.image);
        }
        means.push(global_mean(&f.image));
        s.push(f.s);
        let failed = sink.as_ref().is_some_and(|w| !w.push(f.image));
        if failed {
            // The writer stopped on an error: collect it.
            if let Some(w) = sink.take() {
                w.finish()?;
            }
            return Err(CliError::Failed("the output writer stopped".into()));
        }
    }
    Ok(())
}

/// An animated GIF of the corrected frames, for people.
struct GifOut {
    range: (f32, f32),
    frames: Vec<image::Frame>,
}

impl GifOut {
    fn new(range: (f32, f32)) -> Self {
        GifOut {
            range,
            frames: Vec::new(),
        }
    }

    fn push(&mut self, img: &Image) {
        let (lo, hi) = self.range;
        let k = if hi > lo { 255.0 / (hi - lo) } else { 0.0 };
        let grey = img.to_grey();
        let rgba: Vec<u8> = grey
            .plane(0)
            .iter()
            .flat_map(|&v| {
                let g = ((v - lo) * k).round().clamp(0.0, 255.0) as u8;
                [g, g, g, 255]
            })
            .collect();
        if let Some(buf) = image::RgbaImage::from_raw(img.width() as u32, img.height() as u32, rgba)
        {
            self.frames.push(image::Frame::new(buf));
        }
    }

    fn finish(self) -> CliResult<Vec<u8>> {
        let mut bytes = Vec::new();
        {
            let mut enc = image::codecs::gif::GifEncoder::new(&mut bytes);
            enc.set_repeat(image::codecs::gif::Repeat::Infinite)
                .map_err(|e| CliError::Failed(format!("gif: {e}")))?;
            enc.encode_frames(self.frames)
                .map_err(|e| CliError::Failed(format!("gif: {e}")))?;
        }
        Ok(bytes)
    }
}
