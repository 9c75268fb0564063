//! Profiles and probes video NUC on a sequence, frames held in memory:
//!
//! ```text
//! cargo run --release -p photonlab-experiments --bin video_hd -- profile SEQ.tiff [FRAMES]
//! cargo run --release -p photonlab-experiments --bin video_hd -- latency SEQ.tiff FPS WINDOW [causal] [auto|fixed|tracked] [mapN]
//! cargo run --release -p photonlab-experiments --bin video_hd -- compare [WxH]
//! cargo run --release -p photonlab-experiments --bin video_hd -- gate [WxH]
//! cargo run --release -p photonlab-experiments --bin video_hd -- keyframes [WxH] [WINDOW]
//! cargo run --release -p photonlab-experiments --bin video_hd -- pushes SEQ.tiff [fixed|tracked] [mapN] [GAP_MS] [each]
//! ```
//!
//! `keyframes`: `map_every` (MIRE on key frames, their column maps in between) against MIRE
//! on every frame, six panning scenes under steady NU: RMSE^CI to the clean frames, the
//! difference to MIRE on every frame, time per frame.
//!
//! `gate`: MIRE's coherence test frame by frame against the gate open, and a Schmitt gate
//! held open below 0.12 (docs/video.md, "The coherence gate along a sequence"), RMSE^CI against the
//! clean frames of six scenes under weak to strong NU.
//!
//! `compare`: the tracked scan against the exact one on a sequence whose s* moves (six
//! scenes, NU strength ramping within each): frames with another s*, max |Δ|, full scans.
//!
//! `profile`: CPU time (all threads, from /proc/self/task/*/schedstat) and wall time per frame
//! of each stage (decode, MIRE fixed / automatic / tracked, knots + specification, encode)
//! and of the whole corrector per policy, and the tracked scan's difference to the exact one
//! (max |Δ|, frames with another s*, full scans). `latency`: the frames are handed to
//! `correct_stream` at FPS frames per second (as a camera delivers them); the time from a
//! frame's arrival to its corrected frame reaching the consumer, minus the W frame periods
//! the non-causal window waits for, is reported (median, 95%, max).
//! Timings on a loaded machine are upper bounds.

use photonlab_app::video_stream::{correct_stream, FrameConsumer};
use photonlab_core::SampleFormat;
use photonlab_io::stream::{FrameSink, FrameSource};
use photonlab_io::{DecodeLimits, Loaded};
use photonlab_nuc::mire::MireContext;
use photonlab_nuc::video::{
    quantile_knots, specify_by_knots, CorrectedFrame, ScalePolicy, VideoConfig, VideoCorrector,
    TRACKED_DEFAULT,
};
use photonlab_nuc::{Axis, MireConfig};
use std::path::Path;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

type Res<T> = Result<T, Box<dyn std::error::Error>>;

/// CPU time of every thread of the process so far, in seconds.
fn cpu_seconds() -> f64 {
    let mut ns = 0u64;
    if let Ok(dir) = std::fs::read_dir("/proc/self/task") {
        for t in dir.flatten() {
            if let Ok(s) = std::fs::read_to_string(t.path().join("schedstat")) {
                ns += s
                    .split_whitespace()
                    .next()
                    .and_then(|v| v.parse().ok())
                    .unwrap_or(0);
            }
        }
    }
    ns as f64 * 1e-9
}

/// Runs `f`, prints its CPU and wall time per frame.
fn stage<T>(name: &str, n: usize, f: impl FnOnce() -> Res<T>) -> Res<T> {
    let (c0, t0) = (cpu_seconds(), Instant::now());
    let out = f()?;
    let (cpu, wall) = (cpu_seconds() - c0, t0.elapsed().as_secs_f64());
    println!(
        "{name:<34} cpu {:7.2} ms/frame   wall {:7.2} ms/frame",
        cpu * 1e3 / n as f64,
        wall * 1e3 / n as f64
    );
    Ok(out)
}

fn read(path: &str, limit: usize) -> Res<Vec<Loaded>> {
    Ok(
        FrameSource::open(Path::new(path), None, DecodeLimits::default())?
            .take(limit)
            .collect::<Result<Vec<_>, _>>()?,
    )
}

fn run_policy(frames: &[Loaded], policy: ScalePolicy) -> Res<(Vec<CorrectedFrame>, usize)> {
    let mut v = VideoCorrector::new(VideoConfig {
        policy,
        ..VideoConfig::default()
    })?;
    let mut out = Vec::with_capacity(frames.len());
    for f in frames {
        out.extend(v.push(&f.image)?);
    }
    out.extend(v.finish()?);
    Ok((out, v.full_scans()))
}

fn profile(path: &str, limit: usize) -> Res<()> {
    let n0 = read(path, 1)?.len();
    if n0 == 0 {
        return Err("empty sequence".into());
    }
    let frames = stage("decode (TIFF, into memory)", limit, || read(path, limit))?;
    let n = frames.len();
    let (w, h) = (frames[0].image.width(), frames[0].image.height());
    println!(
        "{n} frames {w}x{h}, rayon threads {}",
        rayon::current_num_threads()
    );
    let mut ctx = MireContext::new();
    let s_fixed = ctx.mire(&frames[0].image, &MireConfig::default())?.s_star;
    let fixed = stage(&format!("MIRE at s = {s_fixed}"), n, || {
        let mut ctx = MireContext::new();
        Ok(frames
            .iter()
            .map(|f| ctx.mire_at(&f.image, Axis::Columns, s_fixed))
            .collect::<Result<Vec<_>, _>>()?)
    })?;
    stage("MIRE automatic (17 scales)", n, || {
        let mut ctx = MireContext::new();
        for f in &frames {
            std::hint::black_box(ctx.mire(&f.image, &MireConfig::default())?);
        }
        Ok(())
    })?;
    stage("quantile knots", n, || {
        for f in &fixed {
            std::hint::black_box(quantile_knots(f.plane(0)));
        }
        Ok(())
    })?;
    let knots: Vec<Vec<f32>> = fixed.iter().map(|f| quantile_knots(f.plane(0))).collect();
    let mut planes: Vec<Vec<f32>> = fixed.iter().map(|f| f.plane(0).to_vec()).collect();
    stage("specification", n, || {
        for (i, p) in planes.iter_mut().enumerate() {
            specify_by_knots(p, &knots[i], &knots[(i + 1) % n]);
        }
        Ok(())
    })?;
    let out = std::env::temp_dir().join("photonlab_video_hd_profile.tiff");
    stage("encode (16-bit TIFF, file)", n, || {
        let mut sink = FrameSink::create(&out, SampleFormat::U16, "tiff")?;
        for f in &fixed {
            sink.push(f)?;
        }
        sink.finish()?;
        Ok(())
    })?;
    let _ = std::fs::remove_file(&out);
    let (exact, _) = stage("corrector W=8 --s auto", n, || {
        run_policy(&frames, ScalePolicy::PerFrame)
    })?;
    stage("corrector W=8 --s fixed", n, || {
        run_policy(&frames, ScalePolicy::FixedFromFirst { frames: 1 })
    })?;
    let (tracked, full) = stage("corrector W=8 --s tracked", n, || {
        run_policy(&frames, TRACKED_DEFAULT)
    })?;
    let mut max_d = 0.0f32;
    let mut other_s = 0;
    for (e, t) in exact.iter().zip(&tracked) {
        if e.s != t.s {
            other_s += 1;
        }
        for (a, b) in e.image.plane(0).iter().zip(t.image.plane(0)) {
            max_d = max_d.max((a - b).abs());
        }
    }
    println!(
        "tracked vs auto: {full} full scans of {n} frames, {other_s} frames with another s*, max |delta| {max_d}"
    );
    Ok(())
}

/// A sequence whose s* moves: six bundled scenes, 20 frames each (five scene cuts), each
/// panning under drifting column NU whose strength ramps from 10% to 100% of
/// `simulate_sequence`'s within the scene; 16-bit-like integer counts.
fn varied_sequence(w: usize, h: usize) -> Res<Vec<Loaded>> {
    Ok(scene_sequence(w, h, &SCENES, 20, |t| 0.1 + 0.9 * t as f32 / 19.0)?.0)
}

/// The six scenes of [`varied_sequence`].
const SCENES: [&str; 6] = ["camera", "brick", "moon", "astronaut", "gravel", "text"];

/// `frames` frames of each of `scenes` (mirror-tiled to `w`x`h` plus the pan), under
/// `simulate_sequence`'s drifting column NU scaled by `strength(t)` at frame t of a scene;
/// 16-bit-like counts 4000 + 32 v, and the clean frames on the same scale.
fn scene_sequence(
    w: usize,
    h: usize,
    scenes: &[&str],
    frames: usize,
    strength: impl Fn(usize) -> f32,
) -> Res<(Vec<Loaded>, Vec<photonlab_core::Image>)> {
    let dir = photonlab_experiments::io::asset_path("images");
    let (mut out, mut truth) = (Vec::new(), Vec::new());
    for (k, name) in scenes.iter().enumerate() {
        let img = photonlab_io::read_image(&dir.join(format!("{name}.png")))?.image;
        let g = img.to_grey();
        // Mirror-tile the scene to the frame size plus the pan.
        let (sw, sh) = (w + frames / 2 + 1, h);
        let (gw, gh) = (g.width(), g.height());
        let m = |i: usize, n: usize| {
            let q = i % (2 * n);
            if q < n {
                q
            } else {
                2 * n - 1 - q
            }
        };
        let data = (0..sw * sh)
            .map(|i| g.get(0, m(i % sw, gw), m(i / sw, gh)))
            .collect();
        let scene = photonlab_core::Image::grey(sw, sh, data)?;
        let (bad, clean) = photonlab_nuc::video::simulate_sequence(
            &scene,
            None,
            frames,
            w,
            h,
            None,
            11 + k as u64,
        )?;
        for (t, (b, c)) in bad.iter().zip(&clean).enumerate() {
            let a = strength(t);
            truth.push(photonlab_core::Image::grey(
                w,
                h,
                c.plane(0).iter().map(|&c| 4000.0 + 32.0 * c).collect(),
            )?);
            let data = b
                .plane(0)
                .iter()
                .zip(c.plane(0))
                .map(|(&b, &c)| {
                    (4000.0 + 32.0 * (c + a * (b - c)))
                        .round()
                        .clamp(0.0, 65535.0)
                })
                .collect();
            out.push(Loaded {
                image: photonlab_core::Image::grey(w, h, data)?,
                format: SampleFormat::U16,
            });
        }
    }
    Ok((out, truth))
}

/// The tracked scans against the exact one on [`varied_sequence`].
fn compare(w: usize, h: usize) -> Res<()> {
    let frames = varied_sequence(w, h)?;
    let n = frames.len();
    let (exact, _) = stage("corrector W=8 --s auto", n, || {
        run_policy(&frames, ScalePolicy::PerFrame)
    })?;
    let mut distinct: Vec<f64> = exact.iter().map(|f| f.s).collect();
    distinct.sort_by(f64::total_cmp);
    distinct.dedup();
    println!(
        "{n} frames {w}x{h}; exact s* takes {} values: {distinct:?}",
        distinct.len()
    );
    for policy in [
        TRACKED_DEFAULT,
        ScalePolicy::Tracked {
            radius: 1,
            refresh: 30,
        },
        ScalePolicy::Tracked {
            radius: 1,
            refresh: 0,
        },
        ScalePolicy::Tracked {
            radius: 3,
            refresh: 0,
        },
    ] {
        let (tracked, full) = stage(&format!("corrector W=8 {policy:?}"), n, || {
            run_policy(&frames, policy)
        })?;
        let (mut max_d, mut other_s) = (0.0f32, 0);
        for (e, t) in exact.iter().zip(&tracked) {
            other_s += usize::from(e.s != t.s);
            for (a, b) in e.image.plane(0).iter().zip(t.image.plane(0)) {
                max_d = max_d.max((a - b).abs());
            }
        }
        println!("  {policy:?}: {full} full scans of {n} frames, {other_s} frames with another s*, max |delta| {max_d}");
    }
    Ok(())
}

/// `--map-every N` against MIRE on every frame on [`scene_sequence`] (six scenes of 20
/// frames, panning under drifting NU of steady strength 1, so five scene cuts), at a given
/// policy and window: per N, the key frames, RMSE^CI to the clean frames (mean, worst
/// frame), the difference to N = 1 (mean and max |Δ|, in counts), and the time per frame.
fn keyframes(w: usize, h: usize, window: usize) -> Res<()> {
    use photonlab_core::metrics::rmse_ci;
    let (frames, truth) = scene_sequence(w, h, &SCENES, 20, |_| 1.0)?;
    let n = frames.len();
    let input: f64 = frames
        .iter()
        .zip(&truth)
        .map(|(f, t)| rmse_ci(t, &f.image, 0))
        .sum::<Result<f64, _>>()?
        / n as f64;
    println!("{n} frames {w}x{h}, W = {window}, six scenes; RMSE^CI of the input {input:.2}");
    for policy in [
        ScalePolicy::FixedFromFirst { frames: 1 },
        ScalePolicy::PerFrame,
    ] {
        let mut exact: Option<Vec<CorrectedFrame>> = None;
        for every in [1usize, 2, 4, 8, 16, 32] {
            let cfg = VideoConfig {
                policy,
                window,
                map_every: every,
                ..VideoConfig::default()
            };
            let t0 = Instant::now();
            let mut v = VideoCorrector::new(cfg)?;
            let mut out = Vec::new();
            for f in &frames {
                out.extend(v.push(&f.image)?);
            }
            out.extend(v.finish()?);
            let per_frame = t0.elapsed().as_secs_f64() * 1e3 / n as f64;
            let scores: Vec<f64> = out
                .iter()
                .zip(&truth)
                .map(|(f, t)| rmse_ci(t, &f.image, 0))
                .collect::<Result<_, _>>()?;
            let mean = scores.iter().sum::<f64>() / n as f64;
            let worst = scores.iter().copied().fold(0.0, f64::max);
            let (mut max_d, mut sum_d, mut count) = (0.0f32, 0.0f64, 0usize);
            if let Some(e) = &exact {
                for (a, b) in e.iter().zip(&out) {
                    for (x, y) in a.image.plane(0).iter().zip(b.image.plane(0)) {
                        let d = (x - y).abs();
                        max_d = max_d.max(d);
                        sum_d += f64::from(d);
                        count += 1;
                    }
                }
            }
            println!(
                "  {policy:?} map_every {every:>2}: {:>3} key frames, RMSE^CI mean {mean:.3} worst {worst:.3}, |delta| to map_every 1 mean {:.3} max {max_d:.1}, {per_frame:.2} ms/frame",
                v.key_frames().max(if every == 1 { n } else { 0 }),
                if count > 0 { sum_d / count as f64 } else { 0.0 },
            );
            if every == 1 {
                exact = Some(out);
            }
        }
    }
    Ok(())
}

/// One frame of [`gate`]: the input's line coherence, RMSE^CI of the input and of MIRE with
/// the gate closed (a still's test) and open, and the two s*.
struct GateRow {
    coherence: f64,
    input: f64,
    closed: f64,
    open: f64,
    s_closed: f64,
    s_open: f64,
}

/// The coherence gate along sequences: per frame, the input's line coherence and RMSE^CI
/// against the clean frame of MIRE with the gate of a still (identity below 0.12) and with
/// the gate open; then, for a hold threshold, the Schmitt gate (opens at 0.12, stays open
/// while the coherence is at least the hold): frames gated, gate changes, mean RMSE^CI.
fn gate(w: usize, h: usize) -> Res<()> {
    use photonlab_core::metrics::rmse_ci;
    use photonlab_nuc::metrics::line_coherence;
    let enter = photonlab_nuc::metrics::DEFAULT_COHERENCE;
    let mut ctx = MireContext::new();
    // The NU strength at frame t of a scene.
    type Strength = fn(usize) -> f32;
    let cases: [(&str, Strength); 6] = [
        ("ramp 0.1..1", |t| 0.1 + 0.9 * t as f32 / 19.0),
        ("steady 0", |_| 0.0),
        ("steady 0.05", |_| 0.05),
        ("steady 0.1", |_| 0.1),
        ("steady 0.15", |_| 0.15),
        ("steady 0.25", |_| 0.25),
    ];
    for (name, strength) in cases {
        let (frames, truth) = scene_sequence(w, h, &SCENES, 20, strength)?;
        let mut rows = Vec::new();
        for (f, t) in frames.iter().zip(&truth) {
            let c = line_coherence(&f.image, Axis::Columns)?.unwrap_or(f64::NAN);
            let closed = ctx.mire(&f.image, &MireConfig::default())?;
            let open = ctx.mire(
                &f.image,
                &MireConfig {
                    coherence: 0.0,
                    ..MireConfig::default()
                },
            )?;
            rows.push(GateRow {
                coherence: c,
                input: rmse_ci(t, &f.image, 0)?,
                closed: rmse_ci(t, &closed.image, 0)?,
                open: rmse_ci(t, &open.image, 0)?,
                s_closed: closed.s_star,
                s_open: open.s_star,
            });
        }
        let n = rows.len() as f64;
        let m = |k: fn(&GateRow) -> f64| rows.iter().map(k).sum::<f64>() / n;
        println!(
            "{name}: {} frames, coherence {:.3}..{:.3}, RMSE^CI input {:.3}, still gate {:.3}, open {:.3}",
            rows.len(),
            rows.iter().map(|r| r.coherence).fold(f64::INFINITY, f64::min),
            rows.iter().map(|r| r.coherence).fold(f64::NEG_INFINITY, f64::max),
            m(|r| r.input),
            m(|r| r.closed),
            m(|r| r.open)
        );
        for (scene, chunk) in SCENES.iter().zip(rows.chunks(20)) {
            let k = chunk.len() as f64;
            let m = |k2: fn(&GateRow) -> f64| chunk.iter().map(k2).sum::<f64>() / k;
            println!(
                "  {scene:<10} coherence {:6.3}  RMSE^CI input {:8.3}  still gate {:8.3}  open {:8.3}  mean s* open {:.2}",
                m(|r| r.coherence),
                m(|r| r.input),
                m(|r| r.closed),
                m(|r| r.open),
                m(|r| r.s_open)
            );
        }
        for hold in [enter, 0.10, 0.08, 0.06, 0.04] {
            let (mut open, mut changes, mut gated, mut sum, mut worst) = (false, 0, 0, 0.0, 0.0f64);
            let mut last_identity = None;
            for r in &rows {
                open = r.coherence >= enter || (open && r.coherence >= hold);
                let (e, s) = if open {
                    (r.open, r.s_open)
                } else {
                    (r.closed, r.s_closed)
                };
                let identity = s < 0.25;
                gated += usize::from(identity && r.s_open >= 0.25);
                changes += usize::from(last_identity.is_some_and(|l| l != identity));
                last_identity = Some(identity);
                sum += e;
                worst = worst.max(e / r.open);
            }
            println!(
                "  hold {hold:.2}: {gated} frames kept at the identity by the gate, {changes} changes identity <-> correction, mean RMSE^CI {:.3}, worst ratio to open {worst:.3}",
                sum / n
            );
        }
    }
    Ok(())
}

/// Records when each corrected frame reaches it.
struct Stamp(Arc<Mutex<Vec<Instant>>>);

impl FrameConsumer for Stamp {
    fn start(&mut self, _: &Loaded) -> photonlab_nuc::Result<()> {
        Ok(())
    }
    fn frame(&mut self, _: &CorrectedFrame) -> photonlab_nuc::Result<()> {
        if let Ok(mut v) = self.0.lock() {
            v.push(Instant::now());
        }
        Ok(())
    }
}

fn latency(
    path: &str,
    fps: f64,
    window: usize,
    causal: bool,
    policy: ScalePolicy,
    map_every: usize,
) -> Res<()> {
    let frames = read(path, 150)?;
    let n = frames.len();
    let period = Duration::from_secs_f64(1.0 / fps);
    let arrived = Arc::new(Mutex::new(Vec::with_capacity(n)));
    let done = Arc::new(Mutex::new(Vec::with_capacity(n)));
    let start = Instant::now() + Duration::from_millis(50);
    let arr = Arc::clone(&arrived);
    // The camera: frame k exists at start + k periods (never earlier).
    let source = frames.into_iter().enumerate().map(move |(k, f)| {
        let due = start + period * k as u32;
        if let Some(wait) = due.checked_duration_since(Instant::now()) {
            std::thread::sleep(wait);
        }
        if let Ok(mut v) = arr.lock() {
            v.push((due, Instant::now()));
        }
        Ok(f)
    });
    let cfg = VideoConfig {
        window,
        causal,
        policy,
        map_every,
        ..VideoConfig::default()
    };
    let mut sink = Stamp(Arc::clone(&done));
    correct_stream(source, cfg, &mut sink, &mut |_| {})?;
    let (arrived, done) = (
        arrived.lock().map_err(|_| "lock")?,
        done.lock().map_err(|_| "lock")?,
    );
    let wait = if causal { 0.0 } else { window as f64 / fps };
    // Frame k leaves once frame k + W has arrived: its latency beyond the W periods.
    let mut extra: Vec<f64> = (0..n)
        .map(|k| done[k].duration_since(arrived[k].0).as_secs_f64() - wait)
        .collect();
    let late_frames = arrived
        .iter()
        .enumerate()
        .filter(|&(_, &(due, read))| read > due + Duration::from_millis(1))
        .count();
    // The last W frames are flushed at the end, without waiting for future frames.
    let steady = if causal { n } else { n.saturating_sub(window) };
    extra.truncate(steady.max(1));
    extra.sort_by(f64::total_cmp);
    let q = |p: f64| extra[((extra.len() - 1) as f64 * p).round() as usize] * 1e3;
    println!(
        "{n} frames at {fps} fps, W = {window}{}, {policy:?}, map_every {map_every}: latency beyond {:.1} ms (W frames): median {:.1} ms, 95% {:.1} ms, max {:.1} ms ({late_frames} frames delivered late by the reader)",
        if causal { " causal" } else { "" },
        wait * 1e3,
        q(0.5),
        q(0.95),
        q(1.0)
    );
    Ok(())
}

/// `pushes SEQ [fixed|tracked] [mapN] [GAP_MS] [each]`: the wall time of each `VideoCorrector::push` (W = 8),
/// key frames apart, frames 16 on (after the first scans); `GAP_MS` sleeps between pushes, as
/// a camera's frame period would (the caches and the idle cores go cold); `each` also prints
/// every push's time (stderr).
fn pushes(path: &str, policy: ScalePolicy, map_every: usize, gap_ms: u64, each: bool) -> Res<()> {
    let frames = read(path, 80)?;
    let mut v = VideoCorrector::new(VideoConfig {
        policy,
        window: 8,
        map_every,
        ..VideoConfig::default()
    })?;
    let (mut key, mut other) = (Vec::new(), Vec::new());
    for (k, f) in frames.into_iter().enumerate() {
        std::thread::sleep(Duration::from_millis(gap_ms));
        let before = v.key_frames();
        let t = Instant::now();
        let out = v.push_owned(f.image)?;
        let ms = t.elapsed().as_secs_f64() * 1e3;
        drop(out);
        if each {
            eprintln!("push {k}: {ms:.2} ms, key frames {}", v.key_frames());
        }
        if k >= 16 {
            if map_every > 1 && v.key_frames() > before {
                key.push(ms);
            } else {
                other.push(ms);
            }
        }
    }
    let show = |name: &str, v: &mut Vec<f64>| {
        if v.is_empty() {
            return;
        }
        v.sort_by(f64::total_cmp);
        print!(
            "{name} pushes: median {:.2} ms ({:.2}-{:.2}, {})  ",
            v[v.len() / 2],
            v[0],
            v[v.len() - 1],
            v.len()
        );
    };
    println!("{policy:?}, map_every {map_every}, {gap_ms} ms between pushes:");
    show("key", &mut key);
    show("other", &mut other);
    println!();
    Ok(())
}

/// The policy named among the arguments: `fixed`, `tracked`, else `--s auto`.
fn policy_of(a: &[String]) -> ScalePolicy {
    if a.iter().any(|s| s == "fixed") {
        ScalePolicy::FixedFromFirst { frames: 1 }
    } else if a.iter().any(|s| s == "tracked") {
        TRACKED_DEFAULT
    } else {
        ScalePolicy::PerFrame
    }
}

/// `mapN` among the arguments: key frames every N frames (`--map-every N`; 1 without).
fn map_every_of(a: &[String]) -> usize {
    a.iter()
        .find_map(|s| s.strip_prefix("map").and_then(|n| n.parse().ok()))
        .unwrap_or(1)
}

const USAGE: &str = "usage: video_hd profile SEQ.tiff [FRAMES] \
                     | pushes SEQ.tiff [fixed|tracked] [mapN] [GAP_MS] [each] \
                     | latency SEQ.tiff FPS WINDOW [causal] [fixed|tracked] [mapN] \
                     | compare [WxH] | gate [WxH] | keyframes [WxH] [WINDOW]";

fn main() -> Res<()> {
    let a = photonlab_experiments::args(USAGE);
    let arg = |i: usize| a.get(i).map(String::as_str);
    let size = photonlab_experiments::parse_size;
    match (arg(0), arg(1)) {
        (Some("compare"), s) => {
            let (w, h) = size(s, (320, 256))?;
            compare(w, h)
        }
        (Some("gate"), s) => {
            let (w, h) = size(s, (320, 256))?;
            gate(w, h)
        }
        (Some("keyframes"), s) => {
            let (w, h) = size(s, (640, 512))?;
            keyframes(w, h, arg(2).map_or(Ok(8), str::parse)?)
        }
        (Some("pushes"), Some(p)) => {
            let gap = a.iter().skip(2).find_map(|s| s.parse().ok()).unwrap_or(0);
            let each = a.iter().any(|s| s == "each");
            pushes(p, policy_of(&a), map_every_of(&a), gap, each)
        }
        (Some("profile"), Some(p)) => profile(p, arg(2).map_or(Ok(usize::MAX), str::parse)?),
        (Some("latency"), Some(p)) => {
            let fps: f64 = arg(2).map_or(Ok(30.0), str::parse)?;
            let window: usize = arg(3).map_or(Ok(8), str::parse)?;
            let causal = a.iter().any(|s| s == "causal");
            latency(p, fps, window, causal, policy_of(&a), map_every_of(&a))
        }
        _ => Err(USAGE.into()),
    }
}
