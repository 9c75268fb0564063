//! `photonlab nuc video`: streaming, flicker-free NUC of infrared sequences.

use crate::common::library;
use crate::error::{CliError, CliResult};
use crate::print::print_json;
use photonlab_app::output::{Kind, OutDir, OutFile, Outputs};
use photonlab_app::video_stream::{correct_stream, FrameConsumer, Truncation};
use photonlab_io::gif::GifWriter;
use photonlab_io::stream::{frame_count_hint, FrameSink, FrameSource, StreamError};
use photonlab_io::{DecodeLimits, Loaded, RawSpec};
use photonlab_nuc::video::{CorrectedFrame, ScalePolicy, VideoConfig};
use photonlab_nuc::{Axis, Scale};
use serde::Serialize;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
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
  photonlab nuc video --input seq.tiff --out seq_keyed.tiff --s fixed --map-every 8
  cat stream.raw | photonlab nuc video --input - --raw 640x512:u16le --causal --out live.tiff
  photonlab nuc video --input flight.seq --temperature --out flight_celsius.tiff --json
  photonlab nuc video --input seq.tiff --out seq_nuc.zarr
  photonlab nuc video --input flight.seq --frames 1:3 --out part.tiff

--frames A:B[:STEP] corrects frames A to B-1 (counted from 0), every STEP-th; A: to the end;
A alone. A .seq/.csq reads them at random through its frame index (decoded in parallel);
a TIFF, a directory or a raw stream skips the others without decoding them. A stream cut
inside a frame keeps its complete frames (exit 2, naming the frame); a corrupt frame
writes nothing (exit 2, naming the frame and its byte offset).

A .tif/.tiff output is a classic TIFF when the input's frames fit in 4 GiB and a BigTIFF when
they would not, or when the length is unknown (standard input, a pipe). A .zarr output is a
Zarr v3 array [t, y, x], one chunk per frame, for Dask, napari and xarray."
)]
pub struct VideoArgs {
    /// Input: multi-page .tif/.tiff, a directory of numbered frames, a FLIR .seq/.csq, or with
    /// --raw a raw stream (`-` for standard input).
    #[arg(long)]
    pub input: PathBuf,
    /// Only these frames of the input: A:B, A:B:STEP, A:, :B or A (all by default).
    #[arg(long, value_parser = crate::common::library::<photonlab_io::FrameRange>, value_name = "A:B[:STEP]")]
    pub frames: Option<photonlab_io::FrameRange>,
    /// Frames of the raw stream: WIDTHxHEIGHT:u8|u16le|u16be|f32le, concatenated.
    #[arg(long, value_name = "WxH:TYPE")]
    pub raw: Option<RawSpec>,
    /// Output: a multi-page .tif/.tiff (BigTIFF past 4 GiB), a Zarr v3 store .zarr (one chunk
    /// per frame, the input's sample format), or a directory of frames (see --frame-ext).
    #[arg(long)]
    pub out: PathBuf,
    /// File type of directory output frames: png, tif/tiff, pgm or raw.
    #[arg(long, default_value = "tiff", value_parser = ["png", "tif", "tiff", "pgm", "raw"])]
    pub frame_ext: String,
    /// Which lines carry their own transfer function.
    #[arg(long, value_enum, default_value = "columns")]
    pub axis: Axis,
    /// `auto` (scan every frame), `fixed` (scan the first frame, reuse its s*: the fast path),
    /// `tracked` (scan every frame, but only 2 steps each side of the previous s*; the whole
    /// scan on the first frame, every 30 frames, at scene cuts and when the minimum is on the
    /// window's edge; `tracked:R:N` for R steps and every N frames, N = 0 never on schedule)
    /// or a scale value in [0, 1024] lines.
    #[arg(long, default_value_t = ScalePolicy::default(), value_parser = library::<ScalePolicy>, value_name = "auto|fixed|tracked|S")]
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
    /// Run MIRE on every N-th frame only (and after a scene cut) and correct the frames in
    /// between with that key frame's column maps, one look-up per pixel: an approximation,
    /// see docs/video.md ("Key-frame column maps"). 1 to 1000; 1 (default) is MIRE on every frame.
    #[arg(long, default_value_t = 1, value_name = "N",
          value_parser = clap::value_parser!(u32).range(1..=photonlab_nuc::video::MAX_MAP_EVERY as i64))]
    pub map_every: u32,
    /// Also write an animated GIF for people (contrast-stretched with the first frame's range).
    #[arg(long)]
    pub display_video: Option<PathBuf>,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
    /// With a FLIR .seq: correct the raw counts, then write float32 temperatures, each frame
    /// converted with its own calibration (the correction never sees temperatures).
    #[command(flatten)]
    pub thermal: crate::common::thermal::ThermalArgs,
}

#[derive(Serialize)]
struct Report {
    frames: usize,
    width: usize,
    height: usize,
    window: usize,
    s_per_frame: Vec<f64>,
    /// `--map-every`, and the frames MIRE corrected (the key frames).
    map_every: usize,
    key_frames: usize,
    fps: f64,
    flicker_before: f64,
    flicker_after: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    truncated: Option<String>,
    /// With --temperature: the unit and the parameters used for each frame.
    #[serde(skip_serializing_if = "Option::is_none")]
    temperature: Option<VideoTemperature>,
}

#[derive(Serialize)]
struct VideoTemperature {
    unit: photonlab_io::radiometry::TemperatureUnit,
    per_frame: Vec<photonlab_io::radiometry::UsedParameters>,
    undefined_pixels: Vec<usize>,
}

/// Where the corrected frames go: a staged multi-page TIFF or a staged directory.
#[derive(Clone, Copy)]
enum Target {
    File(OutFile),
    Dir(OutDir),
}

/// Encodes the corrected frames into the staged outputs (the frames at the input's depth; the
/// GIF preview stretched with the first frame's range).
struct Writers<'a> {
    out: &'a Path,
    /// The input and its raw layout: how many frames to expect ([`frame_count_hint`]) when
    /// the source does not know (`expected`).
    input: &'a Path,
    expected: Option<u64>,
    raw: Option<RawSpec>,
    staging: PathBuf,
    frame_ext: &'a str,
    gif_staging: Option<PathBuf>,
    sink: Option<FrameSink>,
    gif: Option<GifWriter<BufWriter<File>>>,
    bar: indicatif::ProgressBar,
}

impl FrameConsumer for Writers<'_> {
    fn start(&mut self, first: &Loaded) -> photonlab_nuc::Result<()> {
        let mut sink =
            FrameSink::create_staged(self.out, &self.staging, first.format, self.frame_ext)?;
        let hint = || frame_count_hint(self.input, self.raw, &first.image);
        if let Some(n) = self.expected.or_else(hint) {
            sink.expect_frames(n);
        }
        sink.set_attribute(
            "photonlab",
            serde_json::json!({
                "command": "nuc video",
                "input": self.input.file_name().map(|n| n.to_string_lossy().into_owned()),
            }),
        );
        self.sink = Some(sink);
        if let Some(p) = &self.gif_staging {
            let file = std::fs::OpenOptions::new()
                .write(true)
                .truncate(true)
                .open(p)
                .map_err(|e| photonlab_core::CoreError::io(p, e))?;
            self.gif = Some(GifWriter::new(
                BufWriter::new(file),
                first.image.min_max(),
                p,
            )?);
        }
        Ok(())
    }

    fn frame(&mut self, f: &CorrectedFrame) -> photonlab_nuc::Result<()> {
        if let Some(sink) = self.sink.as_mut() {
            sink.push_with(&f.image, serde_json::json!({"s": f.s}))?;
        }
        if let Some(g) = self.gif.as_mut() {
            g.push(&f.image)?;
        }
        self.bar.inc(1);
        Ok(())
    }
}

/// The frames of `--frames` (all without it); a range outside the input names `--frames`.
fn select(source: FrameSource, frames: Option<photonlab_io::FrameRange>) -> CliResult<FrameSource> {
    match frames {
        None => Ok(source),
        Some(r) => Ok(source.select(r)?),
    }
}

/// Runs `photonlab nuc video`.
pub fn run(a: VideoArgs) -> CliResult {
    let cfg = VideoConfig {
        axis: a.axis,
        scan: Scale::default(),
        policy: a.s,
        window: a.window as usize,
        causal: a.causal,
        denoise: a.denoise,
        map_every: a.map_every as usize,
    };
    // Settings that clap cannot check alone (--map-every with --denoise), before any output.
    cfg.validate()?;
    let mut outputs = Outputs::new();
    outputs.input("input", &a.input);
    let is_tiff = matches!(
        photonlab_io::extension(&a.out).as_deref(),
        Ok("tif" | "tiff")
    );
    let target = if is_tiff {
        Target::File(outputs.file("out", &a.out, Kind::Image)?)
    } else {
        Target::Dir(outputs.dir("out", &a.out)?)
    };
    let gif_out = a
        .display_video
        .as_ref()
        .map(|p| outputs.file("display_video", p, Kind::Gif))
        .transpose()?;
    let thermal = a.thermal.options()?;
    let started = Instant::now();
    let writers = Writers {
        out: &a.out,
        input: &a.input,
        expected: None,
        raw: a.raw,
        staging: match target {
            Target::File(f) => outputs.staging(f).to_path_buf(),
            Target::Dir(d) => outputs.dir_path(d).to_path_buf(),
        },
        frame_ext: &a.frame_ext,
        gif_staging: gif_out.map(|f| outputs.staging(f).to_path_buf()),
        sink: None,
        gif: None,
        bar: crate::progress::spinner("frames"),
    };
    let input_error = |e: photonlab_nuc::NucError| match e {
        photonlab_nuc::NucError::Parameter {
            name: "input",
            reason,
        } => CliError::usage(format!("--input {}: {reason}", a.input.display())),
        // A frame's calibration at fault: the file and frame, with the remedy.
        photonlab_nuc::NucError::Core(c @ photonlab_core::CoreError::BadCalibration { .. }) => {
            crate::common::thermal::input_fault(c, &a.input)
        }
        other => CliError::from(other).context("--input"),
    };
    let (outcome, mut writers, temperature) = match &thermal {
        None => {
            let source = FrameSource::open(&a.input, a.raw, DecodeLimits::default())
                .map_err(|e| CliError::from(e).context("--input"))?;
            let source = select(source, a.frames)?;
            let mut writers = writers;
            // An indexed sequence or a directory knows how many frames it will deliver.
            writers.expected = source.remaining().map(|n| n as u64);
            let outcome =
                correct_stream(source, cfg, &mut writers, &mut |_| {}).map_err(input_error)?;
            (outcome, writers, None)
        }
        Some(opts) => {
            let is_seq = photonlab_app::per_file::is_sequence(&a.input);
            if !is_seq || a.raw.is_some() {
                return Err(CliError::usage(format!(
                    "--input {}: --temperature needs a FLIR .seq or .csq (its frames carry \
                     their calibration); for one frame use `photonlab nuc mire --temperature`",
                    a.input.display()
                )));
            }
            if matches!(a.frame_ext.as_str(), "png" | "pgm")
                && !is_tiff
                && !photonlab_io::stream::is_zarr(&a.out)
            {
                return Err(CliError::usage(
                    "--frame-ext: temperatures are float32; use tiff or raw",
                ));
            }
            // The frames with their calibrations; a stream cut inside a frame ends the
            // frames there, and the run keeps (and reports) the complete ones, as without
            // --temperature.
            let source = FrameSource::open(&a.input, None, DecodeLimits::default())
                .map_err(|e| CliError::from(e).context("--input"))?;
            let source = select(source, a.frames)?;
            let mut writers = writers;
            writers.expected = source.remaining().map(|n| n as u64);
            let frames = source
                .into_flir_frames()
                .map_err(|e| CliError::from(e).context("--input"))?;
            let cut = std::sync::Arc::new(std::sync::Mutex::new(None));
            let cut_seen = std::sync::Arc::clone(&cut);
            let frames = frames.map_while(move |f| match f {
                Ok(f) => Some(Ok(f)),
                Err(StreamError::Truncated {
                    complete,
                    extra,
                    frame_bytes,
                }) => {
                    if let Ok(mut c) = cut_seen.lock() {
                        *c = Some(Truncation {
                            complete,
                            reason: format!(
                                "the stream ends inside frame {complete}: {extra} of {frame_bytes} bytes"
                            ),
                        });
                    }
                    None
                }
                Err(StreamError::Core(e)) => Some(Err(e)),
            });
            let (source, calibrations) = photonlab_app::thermal::calibrated_frames(frames);
            let mut consumer = photonlab_app::thermal::TemperatureConsumer::new(
                writers,
                calibrations,
                opts.clone(),
            );
            let mut outcome =
                correct_stream(source, cfg, &mut consumer, &mut |_| {}).map_err(input_error)?;
            if outcome.truncated.is_none() {
                outcome.truncated = cut.lock().ok().and_then(|mut c| c.take());
            }
            let t = VideoTemperature {
                unit: opts.unit,
                per_frame: std::mem::take(&mut consumer.parameters),
                undefined_pixels: std::mem::take(&mut consumer.undefined_pixels),
            };
            (outcome, consumer.into_inner(), Some(t))
        }
    };
    writers.bar.finish_and_clear();
    if let Some(mut sink) = writers.sink.take() {
        if let Some(t) = &temperature {
            // A Zarr store keeps the unit and each frame's object parameters.
            sink.set_attribute("temperature", serde_json::to_value(t)?);
        }
        sink.finish()?;
    }
    if let Some(g) = writers.gif.take() {
        g.finish()?;
    }
    outputs.commit()?;
    let elapsed = started.elapsed().as_secs_f64();
    let truncated = outcome.truncated.as_ref().map(|t| t.reason.clone());
    let report = Report {
        frames: outcome.frames,
        width: outcome.width,
        height: outcome.height,
        window: a.window as usize,
        s_per_frame: outcome.s_per_frame,
        map_every: a.map_every as usize,
        key_frames: outcome.key_frames,
        fps: outcome.frames as f64 / elapsed.max(1e-9),
        flicker_before: outcome.flicker_before,
        flicker_after: outcome.flicker_after,
        truncated: truncated.clone(),
        temperature,
    };
    if a.json {
        print_json(&report)?;
    } else {
        println!(
            "{} frames {}x{} at {:.1} fps; flicker |Δ mean| {:.3} -> {:.3}; wrote {}",
            report.frames,
            report.width,
            report.height,
            report.fps,
            report.flicker_before,
            report.flicker_after,
            a.out.display()
        );
        if let Some(t) = &report.temperature {
            let undefined: usize = t.undefined_pixels.iter().sum();
            let frames = t.undefined_pixels.iter().filter(|&&n| n > 0).count();
            let note = crate::common::thermal::undefined_note(undefined);
            let place = if undefined > 0 {
                format!(", in {frames} of {} frames", report.frames)
            } else {
                String::new()
            };
            println!("temperatures in {}{note}{place}", t.unit);
        }
    }
    match truncated {
        // The input's fault (exit 2); the complete frames are kept: the one documented
        // exception to "all outputs or none", as a stream cut short is still worth its frames.
        Some(t) => Err(CliError::Usage(format!(
            "{t}; the {} complete frames were corrected and written",
            report.frames
        ))),
        None => Ok(()),
    }
}
