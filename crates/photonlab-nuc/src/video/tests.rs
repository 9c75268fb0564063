use super::*;
use crate::mire::{mire, MireConfig};
use photonlab_core::metrics::rmse_ci;
use photonlab_io::read_image;
use std::path::PathBuf;

fn asset(name: &str) -> Image {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets/images")
        .join(name);
    read_image(&p).unwrap().image
}

fn mean_flicker(frames: &[Image]) -> (f64, f64) {
    // Mean |Δ global mean| and mean over deciles of |Δ percentile|.
    let stats: Vec<(f64, Vec<f32>)> = frames
        .iter()
        .map(|f| (f.mean(0), quantile_knots(f.plane(0))))
        .collect();
    let n = (stats.len() - 1) as f64;
    let dm = stats
        .windows(2)
        .map(|w| (w[1].0 - w[0].0).abs())
        .sum::<f64>()
        / n;
    let dp = stats
        .windows(2)
        .map(|w| {
            (1..10)
                .map(|d| {
                    let i = d * (KNOTS - 1) / 10;
                    f64::from((w[1].1[i] - w[0].1[i]).abs())
                })
                .sum::<f64>()
                / 9.0
        })
        .sum::<f64>()
        / n;
    (dm, dp)
}

fn run(cfg: VideoConfig, frames: &[Image]) -> Vec<CorrectedFrame> {
    let mut v = VideoCorrector::new(cfg).unwrap();
    let mut out = Vec::new();
    for f in frames {
        out.extend(v.push(f).unwrap());
        // Bounded memory: never more than 2W+1 frames held.
        assert!(v.window.pending().count() <= 2 * cfg.window + 1);
    }
    out.extend(v.finish().unwrap());
    assert_eq!(out.len(), frames.len());
    assert!(out.iter().enumerate().all(|(i, f)| f.index == i));
    out
}

#[test]
fn identical_at_any_thread_count() {
    // Explicit pools of 1, 2 and 3 workers; MIRE per frame with the temporal midway, the
    // frozen-scale fast path (causal), and ADMIRE.
    let scene = asset("camera.png").crop(100, 150, 300, 200).unwrap();
    let (frames, _) = simulate_sequence(&scene, None, 10, 96, 72, None, 5).unwrap();
    for cfg in [
        VideoConfig {
            window: 3,
            ..VideoConfig::default()
        },
        VideoConfig {
            window: 2,
            causal: true,
            policy: ScalePolicy::FixedFromFirst { frames: 3 },
            ..VideoConfig::default()
        },
        VideoConfig {
            window: 2,
            denoise: true,
            ..VideoConfig::default()
        },
        VideoConfig {
            window: 2,
            policy: ScalePolicy::Tracked {
                radius: 1,
                refresh: 4,
            },
            ..VideoConfig::default()
        },
        VideoConfig {
            window: 2,
            map_every: 3,
            ..VideoConfig::default()
        },
    ] {
        let runs: Vec<Vec<CorrectedFrame>> = [1, 2, 3]
            .into_iter()
            .map(|t| {
                rayon::ThreadPoolBuilder::new()
                    .num_threads(t)
                    .build()
                    .unwrap()
                    .install(|| run(cfg, &frames))
            })
            .collect();
        for r in &runs[1..] {
            for (a, b) in r.iter().zip(&runs[0]) {
                assert_eq!(a.image, b.image, "{cfg:?} frame {}", a.index);
                assert_eq!(a.s.to_bits(), b.s.to_bits(), "{cfg:?} frame {}", a.index);
            }
        }
    }
}

#[test]
fn key_frame_maps_cost_little_rmse_ci_and_follow_the_camera_gain() {
    // A panning scene under drifting column NU and a camera gain jittering by up to 4%
    // from frame to frame. MIRE on key frames and their column maps in between: the
    // frames between keys stay within a few percent of MIRE on every frame in RMSE^CI.
    let scene = asset("camera.png").crop(60, 100, 400, 300).unwrap();
    let (frames, clean) = simulate_sequence(&scene, None, 24, 256, 192, None, 9).unwrap();
    let score = |out: &[CorrectedFrame]| {
        out.iter()
            .zip(&clean)
            .map(|(f, c)| rmse_ci(c, &f.image, 0).unwrap())
            .sum::<f64>()
            / out.len() as f64
    };
    let input = frames
        .iter()
        .zip(&clean)
        .map(|(f, c)| rmse_ci(c, f, 0).unwrap())
        .sum::<f64>()
        / frames.len() as f64;
    // Without a window, and with one: then the frames between keys are mapped and
    // specified in one look-up per pixel (the specification folded into the maps).
    for window in [0, 4] {
        let cfg = |map_every| VideoConfig {
            window,
            policy: ScalePolicy::FixedFromFirst { frames: 1 },
            map_every,
            ..VideoConfig::default()
        };
        let exact = run(cfg(1), &frames);
        let e = score(&exact);
        for (every, allowed) in [(2, 1.02), (4, 1.04)] {
            let keyed = run(cfg(every), &frames);
            let k = score(&keyed);
            assert!(
                k <= allowed * e,
                "W {window} map_every {every}: {k} against {e} (input {input})"
            );
            // Key frames are MIRE's own frames, bit for bit (without a window: with
            // one, their midway takes in the neighbours' corrections).
            for i in (0..frames.len()).step_by(every).filter(|_| window == 0) {
                assert_eq!(keyed[i].image, exact[i].image, "key frame {i}");
            }
        }
        assert!(e < 0.7 * input, "W {window}: {e} {input}");
    }
}

#[test]
fn a_mapped_frames_knots_are_those_of_the_mapped_frame() {
    // The knots of a frame waiting for its key frame's maps come from its subsample
    // alone: they must be, bit for bit, the knots of the whole mapped frame.
    let scene = asset("camera.png").crop(60, 100, 400, 300).unwrap();
    let (frames, _) = simulate_sequence(&scene, None, 7, 256, 192, None, 4).unwrap();
    let mut v = VideoCorrector::new(VideoConfig {
        window: 3,
        policy: ScalePolicy::Given(2.0),
        map_every: 4,
        ..VideoConfig::default()
    })
    .unwrap();
    for f in &frames {
        v.push(f).unwrap();
    }
    let mut mapped = Vec::new();
    for p in v.window.pending() {
        if let Some(Stage::Mapped {
            input,
            maps,
            to_key,
        }) = &p.frame
        {
            let mut out = vec![0.0f32; input.width() * input.height()];
            maps[0].apply(*to_key, None, input.plane(0), &mut out);
            let bits = |k: &[f32]| k.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(
                bits(&p.knots[0]),
                bits(&quantile_knots(&out)),
                "frame {}",
                p.index
            );
            mapped.push(p.index);
        }
    }
    // Frames 5 and 6 wait for their maps (0..=3 have left; frame 4 is a key frame, taken
    // up two pushes later, on frame 6's: frame 5 was mapped then, its knots until then
    // those of frame 0's maps).
    assert_eq!(mapped, vec![5, 6]);
}

#[test]
fn a_frame_under_another_camera_gain_is_corrected_as_its_key_frame() {
    // The same striped frame, then through a camera gain 10% higher and an offset: the
    // key frame's maps, applied at the key frame's global scale, give the key frame's
    // correction through the same gain and offset.
    let scene = asset("camera.png").crop(100, 150, 300, 200).unwrap();
    let (frames, _) = simulate_sequence(&scene, None, 1, 96, 72, None, 8).unwrap();
    let brighter = Image::grey(
        96,
        72,
        frames[0].plane(0).iter().map(|v| 1.1 * v + 20.0).collect(),
    )
    .unwrap();
    let out = run(
        VideoConfig {
            window: 0,
            map_every: 2,
            policy: ScalePolicy::Given(3.0),
            ..VideoConfig::default()
        },
        &[frames[0].clone(), brighter],
    );
    let (key, mapped) = (out[0].image.plane(0), out[1].image.plane(0));
    let d: Vec<f32> = key
        .iter()
        .zip(mapped)
        .map(|(a, b)| (1.1 * a + 20.0 - b).abs())
        .collect();
    // Grey levels 0..255: the 10%/90% quantiles fix the affine to a fraction of a level;
    // the extreme 2% of each column's samples (at most 4% of the pixels) continue as an
    // offset where MIRE gave them their own targets.
    let mean = d.iter().map(|&x| f64::from(x)).sum::<f64>() / d.len() as f64;
    let far = d.iter().filter(|&&x| x > 2.0).count() as f64 / d.len() as f64;
    assert!(
        mean < 0.5 && far < 0.04,
        "mean {mean}, {far} beyond 2 levels"
    );
}

#[test]
fn key_frames_in_the_background_change_only_the_frames_before_them_and_little() {
    // The same stream with every key frame corrected on its own push: scheduled key
    // frames' MIRE taken up `key_lag` pushes later gives the same s, the same frames where
    // no provisional knots are in the window (causal, W = 0, every frame but the `key_lag`
    // that leave from a scheduled key frame's push to its take-up) and, in those, a
    // difference far below the NU.
    let a = asset("camera.png").crop(100, 150, 300, 200).unwrap();
    let b = asset("moon.png").crop(100, 150, 300, 200).unwrap();
    let (frames, _) = simulate_sequence(&a, Some(&b), 30, 96, 72, Some(17), 6).unwrap();
    let same = |a: &[CorrectedFrame], b: &[CorrectedFrame]| {
        for (a, b) in a.iter().zip(b) {
            assert_eq!((a.index, a.s, &a.image), (b.index, b.s, &b.image));
        }
    };
    let both = |cfg: VideoConfig| {
        // `waited`: whether each push comes as after a camera's frame period (a key frame's
        // MIRE then runs in the key pool) or at once (in the caller's pool).
        let run_waiting = |background, waited: bool| {
            let mut v = VideoCorrector::new(cfg).unwrap();
            v.keys.apart = background;
            let mut out = Vec::new();
            let mut keys = Vec::new();
            for (i, f) in frames.iter().enumerate() {
                let before = v.key_frames();
                let now = std::time::Instant::now();
                v.caller.returned = (!waited).then(|| now + std::time::Duration::from_secs(60));
                out.extend(v.push_owned(f.clone()).unwrap());
                assert_eq!(v.caller.waited, waited);
                if v.key_frames() > before {
                    keys.push(i);
                }
            }
            out.extend(v.finish().unwrap());
            assert_eq!(out.len(), frames.len());
            (out, keys)
        };
        let run_with = |background| run_waiting(background, true);
        let (fg, keys) = run_with(false);
        let (bg, bg_keys) = run_with(true);
        assert_eq!(keys, bg_keys);
        // Frames pushed back to back: the key frames' MIRE in the caller's pool, the same.
        let (at_once, _) = run_waiting(true, false);
        same(&bg, &at_once);
        // Pushed from a worker of a pool of one, MIRE runs on the push itself: the same.
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let (inside, _) = one.install(|| run_with(true));
        same(&bg, &inside);
        (fg, bg, keys)
    };
    for policy in [ScalePolicy::Given(2.0), ScalePolicy::PerFrame] {
        for (window, causal) in [(0, false), (3, true)] {
            let (fg, bg, _) = both(VideoConfig {
                window,
                causal,
                map_every: 4,
                policy,
                ..VideoConfig::default()
            });
            for (f, g) in fg.iter().zip(&bg) {
                assert_eq!((f.index, f.s), (g.index, g.s));
                assert_eq!(
                    f.image, g.image,
                    "frame {} ({policy:?}, W {window})",
                    f.index
                );
            }
        }
        let w = 2;
        // At s = 0 the previous key frame's maps are the identity, and the provisional
        // knots of a key frame (its input's) are its own: the same frames.
        let (fg, bg, _) = both(VideoConfig {
            window: w,
            map_every: 6,
            policy: ScalePolicy::Given(0.0),
            ..VideoConfig::default()
        });
        same(&fg, &bg);
        let cfg = VideoConfig {
            window: w,
            map_every: 6,
            policy,
            ..VideoConfig::default()
        };
        // At a fixed s, taken up on the next push; the scan's, half-way to the next one.
        let (scale, lag) = match policy {
            ScalePolicy::Given(s) => (Scale::Fixed(s), 1),
            _ => (cfg.scan, 2),
        };
        assert_eq!(VideoCorrector::new(cfg).unwrap().keys.key_lag(scale), lag);
        let (fg, bg, keys) = both(cfg);
        // 0, 6, 12, the cut at 17, then 23, 29.
        assert_eq!(keys, vec![0, 6, 12, 17, 23, 29]);
        let mut differ = Vec::new();
        for (f, g) in fg.iter().zip(&bg) {
            assert_eq!(f.s, g.s, "frame {}", f.index);
            if f.image != g.image {
                differ.push(f.index);
                let d: Vec<f32> = f
                    .image
                    .plane(0)
                    .iter()
                    .zip(g.image.plane(0))
                    .map(|(x, y)| (x - y).abs())
                    .collect();
                let max = d.iter().copied().fold(0.0f32, f32::max);
                let mean = d.iter().map(|&x| f64::from(x)).sum::<f64>() / d.len() as f64;
                // Grey levels 0..255 under NU of tens of levels. The frame that leaves on
                // the push after the key frame's has two provisional knots in its window (the
                // key frame's and the next frame's, from maps six frames older), and the
                // moon's histogram has gaps where the specification is steep: the bound on
                // the largest difference is loose, the mean's tight.
                assert!(
                    mean < 0.3 && max < 16.0,
                    "{policy:?} frame {}: mean |Δ| {mean}, max {max}",
                    f.index
                );
            }
        }
        // Only frames that leave from a scheduled key frame K's push (not the first, not
        // the cut's) to its take-up: K - W ..= K + lag - 1 - W.
        assert!(!differ.is_empty());
        assert!(
            differ.iter().all(|&t| [6, 12, 23, 29]
                .iter()
                .any(|&k| k <= t + w && t + w < k + lag)),
            "{policy:?}: {differ:?}"
        );
    }
}

#[test]
fn key_frames_fall_on_schedule_and_at_scene_cuts() {
    let a = asset("camera.png").crop(100, 150, 300, 200).unwrap();
    let b = asset("moon.png").crop(100, 150, 300, 200).unwrap();
    let (frames, _) = simulate_sequence(&a, Some(&b), 12, 96, 72, Some(5), 4).unwrap();
    let mut v = VideoCorrector::new(VideoConfig {
        window: 0,
        map_every: 4,
        policy: ScalePolicy::Given(2.0),
        ..VideoConfig::default()
    })
    .unwrap();
    let mut keys = Vec::new();
    for (i, f) in frames.iter().enumerate() {
        let before = v.key_frames();
        v.push(f).unwrap();
        if v.key_frames() > before {
            keys.push(i);
        }
    }
    // 0, 4, then the cut at 5 (a key frame at once), then 4 frames later: 9.
    assert_eq!(keys, vec![0, 4, 5, 9]);
}

#[test]
fn map_every_is_validated_naming_it() {
    for (cfg, needle) in [
        (
            VideoConfig {
                map_every: 0,
                ..VideoConfig::default()
            },
            "map_every",
        ),
        (
            VideoConfig {
                map_every: MAX_MAP_EVERY + 1,
                ..VideoConfig::default()
            },
            "map_every",
        ),
        (
            VideoConfig {
                map_every: 2,
                denoise: true,
                ..VideoConfig::default()
            },
            "`denoise`",
        ),
    ] {
        let e = VideoCorrector::new(cfg).unwrap_err().to_string();
        assert!(e.contains("map_every") && e.contains(needle), "{e}");
    }
    // A NaN frame between key frames is refused as MIRE refuses it.
    let mut v = VideoCorrector::new(VideoConfig {
        map_every: 4,
        window: 0,
        ..VideoConfig::default()
    })
    .unwrap();
    let good = Image::grey(16, 8, (0..128).map(|i| ((i * 7) % 40) as f32).collect()).unwrap();
    v.push(&good).unwrap();
    let mut bad = good.clone();
    bad.plane_mut(0)[5] = f32::NAN;
    assert!(v.push(&bad).is_err());
}

#[test]
fn temporal_midway_removes_flicker_and_keeps_per_frame_quality() {
    let scene = asset("camera.png").crop(100, 150, 300, 200).unwrap();
    let (corrupted, clean) = simulate_sequence(&scene, None, 40, 160, 120, None, 3).unwrap();
    let alone: Vec<Image> = corrupted
        .iter()
        .map(|f| mire(f, &MireConfig::default()).unwrap().image)
        .collect();
    let video: Vec<Image> = run(VideoConfig::default(), &corrupted)
        .into_iter()
        .map(|f| f.image)
        .collect();
    let (m_alone, p_alone) = mean_flicker(&alone);
    let (m_video, p_video) = mean_flicker(&video);
    assert!(
        m_video * 5.0 < m_alone,
        "mean flicker {m_video} vs per-frame MIRE {m_alone}"
    );
    assert!(
        p_video * 5.0 < p_alone,
        "percentile flicker {p_video} vs per-frame MIRE {p_alone}"
    );
    // RMSE^CI scales with the output's contrast, which the midway moves up and down with
    // the jitter: compare the mean over the sequence.
    let n = clean.len() as f64;
    let a = (0..clean.len())
        .map(|i| rmse_ci(&clean[i], &alone[i], 0).unwrap())
        .sum::<f64>()
        / n;
    let b = (0..clean.len())
        .map(|i| rmse_ci(&clean[i], &video[i], 0).unwrap())
        .sum::<f64>()
        / n;
    assert!(b <= a * 1.01, "mean RMSE^CI {b} vs per-frame MIRE {a}");
}

#[test]
fn a_scene_cut_is_corrected_in_the_next_frame() {
    let (a, b) = (
        asset("camera.png").crop(100, 150, 300, 200).unwrap(),
        asset("brick.png"),
    );
    let (corrupted, clean) = simulate_sequence(&a, Some(&b), 24, 160, 120, Some(12), 5).unwrap();
    for causal in [false, true] {
        let cfg = VideoConfig {
            causal,
            ..VideoConfig::default()
        };
        let video = run(cfg, &corrupted);
        let alone = mire(&corrupted[12], &MireConfig::default()).unwrap().image;
        let err_video = rmse_ci(&clean[12], &video[12].image, 0).unwrap();
        let err_alone = rmse_ci(&clean[12], &alone, 0).unwrap();
        let err_input = rmse_ci(&clean[12], &corrupted[12], 0).unwrap();
        assert!(!is_scene_cut(
            &quantile_knots(video[10].image.plane(0)),
            &quantile_knots(video[11].image.plane(0))
        ));
        assert!(
            err_video <= err_alone * 1.02 + 1e-3 && err_video < 0.8 * err_input,
            "causal={causal}: {err_video} vs alone {err_alone}, input {err_input}"
        );
    }
}

/// Runs `policy` and the exact per-frame scan on `frames`; returns the outputs and the
/// tracked run's number of full scans.
fn tracked_vs_exact(
    frames: &[Image],
    policy: ScalePolicy,
) -> (Vec<CorrectedFrame>, Vec<CorrectedFrame>, usize) {
    let exact = run(
        VideoConfig {
            window: 2,
            ..VideoConfig::default()
        },
        frames,
    );
    let cfg = VideoConfig {
        window: 2,
        policy,
        ..VideoConfig::default()
    };
    let mut v = VideoCorrector::new(cfg).unwrap();
    let mut out = Vec::new();
    for f in frames {
        out.extend(v.push(f).unwrap());
    }
    out.extend(v.finish().unwrap());
    (exact, out, v.full_scans())
}

#[test]
fn the_tracked_scan_equals_the_full_scan_on_simulated_sequences() {
    // Panning scene, drifting column NU, flicker, and a scene cut: the tracked scan
    // reproduces every frame of the full scan bit for bit while scanning the whole grid
    // on only a few frames (the first, the cut, the schedule, the window edges).
    let (a, b) = (
        asset("camera.png").crop(100, 150, 300, 200).unwrap(),
        asset("brick.png"),
    );
    let (frames, _) = simulate_sequence(&a, Some(&b), 40, 160, 120, Some(20), 9).unwrap();
    for policy in [
        TRACKED_DEFAULT,
        ScalePolicy::Tracked {
            radius: 1,
            refresh: 0,
        },
    ] {
        let (exact, tracked, full) = tracked_vs_exact(&frames, policy);
        for (e, t) in exact.iter().zip(&tracked) {
            assert_eq!(e.s.to_bits(), t.s.to_bits(), "{policy:?} frame {}", e.index);
            assert_eq!(e.image, t.image, "{policy:?} frame {}", e.index);
        }
        // The first frame and the cut at least; most frames scanned locally.
        assert!((2..=12).contains(&full), "{policy:?}: {full} full scans");
    }
}

#[test]
fn the_tracked_scan_rescans_on_schedule_at_cuts_and_on_window_edges() {
    let scene = asset("camera.png").crop(100, 150, 300, 200).unwrap();
    let (frames, _) = simulate_sequence(&scene, None, 12, 96, 72, None, 4).unwrap();
    // Every 3 frames: frames 0, 3, 6, 9 at least.
    let (_, _, full) = tracked_vs_exact(
        &frames,
        ScalePolicy::Tracked {
            radius: 2,
            refresh: 3,
        },
    );
    assert!(full >= 4, "{full}");
    // A window wider than the grid is a full scan on every frame.
    let (_, _, full) = tracked_vs_exact(
        &frames,
        ScalePolicy::Tracked {
            radius: 100,
            refresh: 0,
        },
    );
    assert_eq!(full, 12);
    // A jump of s* beyond the window without a cut: the frames alternate between an
    // untouched copy of the scene (s* = 0) and a heavily striped one; the local window
    // around 0 has its least TV-line on its inner edge, so it rescans and finds the
    // exact s* again.
    let clean = Image::grey(
        96,
        72,
        (0..96 * 72)
            .map(|i| ((i % 96) as f32 * 0.3).sin() * 30.0 + (i / 96) as f32 + 100.0)
            .collect(),
    )
    .unwrap();
    let striped = Image::grey(
        96,
        72,
        clean
            .plane(0)
            .iter()
            .enumerate()
            .map(|(i, &v)| v + if (i % 96) % 2 == 0 { 9.0 } else { -9.0 })
            .collect(),
    )
    .unwrap();
    let alternating: Vec<Image> = (0..8)
        .map(|t| {
            if t % 2 == 0 {
                clean.clone()
            } else {
                striped.clone()
            }
        })
        .collect();
    let (exact, tracked, _) = tracked_vs_exact(
        &alternating,
        ScalePolicy::Tracked {
            radius: 1,
            refresh: 0,
        },
    );
    for (e, t) in exact.iter().zip(&tracked) {
        assert_eq!(e.s.to_bits(), t.s.to_bits(), "frame {}", e.index);
        assert_eq!(e.image, t.image, "frame {}", e.index);
    }
}

#[test]
fn fixed_scale_is_frozen_and_specification_keeps_ties() {
    let scene = asset("camera.png");
    let (corrupted, _) = simulate_sequence(&scene, None, 6, 96, 64, None, 1).unwrap();
    let cfg = VideoConfig {
        policy: ScalePolicy::FixedFromFirst { frames: 2 },
        ..VideoConfig::default()
    };
    let out = run(cfg, &corrupted);
    let s_frozen = out[2].s;
    assert!(out[2..].iter().all(|f| f.s == s_frozen));
    // Ties stay ties.
    let mut p = vec![1.0f32, 1.0, 2.0, 5.0, 5.0, 9.0];
    let from = quantile_knots(&p);
    let to: Vec<f32> = from.iter().map(|v| 2.0 * v + 1.0).collect();
    specify_by_knots(&mut p, &from, &to);
    assert_eq!(p[0], p[1]);
    assert_eq!(p[3], p[4]);
    assert!((p[5] - 19.0).abs() < 1e-4);
    let bad = Image::grey(10, 10, vec![0.0; 100]).unwrap();
    let mut v = VideoCorrector::new(VideoConfig::default()).unwrap();
    v.push(&corrupted[0]).unwrap();
    assert!(v.push(&bad).is_err());
}
