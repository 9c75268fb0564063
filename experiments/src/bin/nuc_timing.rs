//! Rough phase timings of MIRE / ADMIRE on the 640x512 bench frame (medians of 15 runs), for
//! profiling; the reported figures come from the criterion bench
//! `crates/photonlab-nuc/benches/nuc.rs`. Modes: `auto-min N`, `ctx-min N` (min and median of
//! N automatic MIREs, fresh or with one reused context), `serve` (one MIRE per stdin line, for
//! `bench/py_overhead.py`), `conv` (the u16 conversions), `mire-loop N`, `admire-loop N`,
//! `s0-loop N` (N calls, for perf / callgrind); without a mode, every phase once.
//!
//! `cargo run --release -p photonlab-experiments --bin nuc_timing -- [MODE [N]]`

use photonlab_core::Image;
use photonlab_experiments::Res;
use photonlab_nuc::{admire, dct_denoise, mire, AdmireConfig, DctConfig, MireConfig, Scale};
use std::time::Instant;

const USAGE: &str = "usage: nuc_timing [auto-min N | ctx-min N | serve | conv | mire-loop N | \
                     admire-loop N | s0-loop N]";

fn median_ms(mut f: impl FnMut()) -> f64 {
    let mut t: Vec<f64> = (0..15)
        .map(|_| {
            let s = Instant::now();
            f();
            s.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    t.sort_by(f64::total_cmp);
    eprint!("[min {:.2}] ", t[0]);
    t[7]
}

fn main() -> Res<()> {
    let a = photonlab_experiments::args(USAGE);
    let mode = a.first().map(String::as_str);
    let t = photonlab_experiments::io::asset("infrared/flir_t420.fff")?;
    let (tw, th) = (t.width(), t.height());
    let m = |i: usize, n: usize| {
        if i % (2 * n) < n {
            i % (2 * n)
        } else {
            2 * n - 1 - i % (2 * n)
        }
    };
    let (w, h) = (640, 512);
    let f = Image::grey(
        w,
        h,
        (0..w * h)
            .map(|i| t.get(0, m(i % w, tw), m(i / w, th)))
            .collect(),
    )?;
    // `mire-loop N`, `admire-loop N`, `s0-loop N`: N calls (for perf / callgrind).
    let count = |default: usize| a.get(1).and_then(|v| v.parse().ok()).unwrap_or(default);
    // `auto-min N`: min and median of N automatic MIREs (robust on a shared machine).
    if mode == Some("auto-min") {
        let mut t: Vec<f64> = (0..count(30))
            .map(|_| {
                let s = Instant::now();
                drop(mire(&f, &MireConfig::default()));
                s.elapsed().as_secs_f64() * 1e3
            })
            .collect();
        t.sort_by(f64::total_cmp);
        println!(
            "mire auto: min {:.2} ms, median {:.2} ms",
            t[0],
            t[t.len() / 2]
        );
        return Ok(());
    }
    // `ctx-min N`: the same with one reused `MireContext` (as video NUC runs it).
    if mode == Some("ctx-min") {
        let mut ctx = photonlab_nuc::mire::MireContext::new();
        let mut t: Vec<f64> = (0..count(30))
            .map(|_| {
                let s = Instant::now();
                drop(ctx.mire(&f, &MireConfig::default()));
                s.elapsed().as_secs_f64() * 1e3
            })
            .collect();
        t.sort_by(f64::total_cmp);
        println!(
            "mire auto, reused context: min {:.2} ms, median {:.2} ms",
            t[0],
            t[t.len() / 2]
        );
        return Ok(());
    }
    // `serve`: one automatic MIRE per line read on stdin, its time (ms) printed on stdout, so
    // that bench/py_overhead.py can time blocks of library calls between its blocks of Python
    // calls (the host's drift then weighs on both alike).
    // A line `u16` instead times what a caller holding 16-bit samples pays in Rust too: the
    // samples to f32 planes, the call, and the rounding back to 16 bits.
    if mode == Some("serve") {
        use std::io::{BufRead, Write};
        let samples: Vec<u16> = f.plane(0).iter().map(|&v| v as u16).collect();
        let mut out = std::io::stdout().lock();
        for line in std::io::stdin().lock().lines() {
            let line = line?;
            let s = Instant::now();
            match line.trim() {
                "quit" => break,
                "u16" => {
                    let img = Image::grey(w, h, samples.iter().map(|&v| f32::from(v)).collect())?;
                    let r = mire(&img, &MireConfig::default())?;
                    std::hint::black_box(r.image.to_u16_interleaved());
                }
                _ => drop(mire(&f, &MireConfig::default())),
            }
            writeln!(out, "{:.6}", s.elapsed().as_secs_f64() * 1e3)?;
            out.flush()?;
        }
        return Ok(());
    }
    // `conv`: the dtype conversions a caller holding 16-bit samples adds to a MIRE call
    // (bench/py_overhead.py's `u16` series), each alone.
    if mode == Some("conv") {
        let samples: Vec<u16> = f.plane(0).iter().map(|&v| v as u16).collect();
        let from = median_ms(|| drop(std::hint::black_box(Image::from_u16(w, h, 1, &samples))));
        eprintln!("Image::from_u16 {w}x{h}: {from:.3} ms");
        let r = mire(&f, &MireConfig::default())?;
        let to = median_ms(|| drop(std::hint::black_box(r.image.to_u16_interleaved())));
        eprintln!("to_u16_interleaved of a MIRE output: {to:.3} ms");
        return Ok(());
    }
    if mode == Some("mire-loop") {
        for _ in 0..count(200) {
            drop(mire(&f, &MireConfig::default()));
        }
        return Ok(());
    }
    if mode == Some("admire-loop") {
        for _ in 0..count(20) {
            drop(admire(
                &f,
                &AdmireConfig {
                    denoise: false,
                    ..AdmireConfig::default()
                },
            ));
        }
        return Ok(());
    }
    if mode == Some("s0-loop") {
        for _ in 0..count(300) {
            drop(mire(
                &f,
                &MireConfig {
                    scale: Scale::Fixed(0.0),
                    ..MireConfig::default()
                },
            ));
        }
        return Ok(());
    }
    let fixed = |s: f64| MireConfig {
        scale: Scale::Fixed(s),
        ..MireConfig::default()
    };
    println!(
        "mire s=0 (sort + lookup only): {:.2} ms",
        median_ms(|| drop(mire(&f, &fixed(0.0))))
    );
    println!(
        "mire s=1: {:.2} ms",
        median_ms(|| drop(mire(&f, &fixed(1.0))))
    );
    println!(
        "mire s=8: {:.2} ms",
        median_ms(|| drop(mire(&f, &fixed(8.0))))
    );
    println!(
        "mire auto: {:.2} ms",
        median_ms(|| drop(mire(&f, &MireConfig::default())))
    );
    println!(
        "admire no denoise: {:.2} ms",
        median_ms(|| drop(admire(
            &f,
            &AdmireConfig {
                denoise: false,
                ..AdmireConfig::default()
            }
        )))
    );
    println!(
        "admire: {:.2} ms",
        median_ms(|| drop(admire(&f, &AdmireConfig::default())))
    );
    println!(
        "dct 640x512: {:.2} ms",
        median_ms(|| drop(dct_denoise(&f, &DctConfig::new(3.0))))
    );
    println!(
        "noise estimate 640x512: {:.2} ms",
        median_ms(|| {
            std::hint::black_box(photonlab_nuc::estimate_sigma(&f));
        })
    );
    Ok(())
}
