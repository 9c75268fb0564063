//! The documentation and every `--help` example, executed: the tour of `docs/cli.md` runs and
//! prints the numbers and field names it shows, the `snr --all` table of
//! `docs/flutter/theory.md` and the demo summary of `docs/cli.md` are the program's own output,
//! the README quotes them, and every `Examples:` line of every `--help` runs. The documents are
//! parsed here: their numbers are never copied into the test, so they cannot drift from the
//! program.
#![allow(clippy::unwrap_used)]

use crate::cli_support::bin;
use photonlab_core::{Image, SampleFormat};
use photonlab_io::stream::FrameSink;
use photonlab_io::{read_image, write_image};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The documents whose examples and numbers are checked, one after the other.
const DOCUMENTS: [&str; 2] = ["docs/cli.md", "docs/flutter/theory.md"];

fn documented() -> String {
    DOCUMENTS
        .iter()
        .map(|d| std::fs::read_to_string(repo().join(d)).unwrap_or_else(|e| panic!("{d}: {e}")))
        .collect::<Vec<_>>()
        .join("\n")
}

fn readme() -> String {
    std::fs::read_to_string(repo().join("README.md")).expect("README.md")
}

/// A working directory as a user has it: the bundled `assets/`, and the files the examples
/// name (an IR sequence, raw frames, a noisy image, a code file, a density histogram).
struct Fixture {
    dir: tempfile::TempDir,
}

impl Fixture {
    fn path(&self) -> &Path {
        self.dir.path()
    }

    fn new() -> Self {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path();
        let assets = repo().join("assets").canonicalize().unwrap();
        std::os::unix::fs::symlink(&assets, p.join("assets")).unwrap();
        let flir = read_image(&assets.join("infrared/flir_t420.fff"))
            .unwrap()
            .image;
        // A 640x512 frame mirror-tiled from the FLIR one, and sequences with a drifting gain.
        let big = tile(&flir, 640, 512);
        let frames: Vec<Image> = (0..10)
            .map(|k| {
                big.map_planes(|q| {
                    q.iter()
                        .map(|v| (v * (1.0 + 0.002 * k as f32)).min(65535.0))
                        .collect()
                })
                .unwrap()
            })
            .collect();
        let mut sink = FrameSink::create(&p.join("seq.tiff"), SampleFormat::U16, "tiff").unwrap();
        for f in &frames {
            sink.push(f).unwrap();
        }
        sink.finish().unwrap();
        // A FLIR sequence: the T420 frame three times.
        let t420 = std::fs::read(assets.join("infrared/flir_t420.fff")).unwrap();
        std::fs::write(p.join("flight.seq"), [&t420[..], &t420, &t420].concat()).unwrap();
        std::fs::create_dir(p.join("frames")).unwrap();
        for (k, f) in frames.iter().take(5).enumerate() {
            write_image(&p.join(format!("frames/f{k:02}.png")), f, SampleFormat::U16).unwrap();
        }
        let raw = |f: &Image| -> Vec<u8> {
            f.to_u16_interleaved()
                .iter()
                .flat_map(|v| v.to_le_bytes())
                .collect()
        };
        std::fs::write(p.join("frame.raw"), raw(&frames[0])).unwrap();
        std::fs::write(
            p.join("stream.raw"),
            frames.iter().take(6).flat_map(raw).collect::<Vec<u8>>(),
        )
        .unwrap();
        // The camera with Gaussian-looking noise (a fixed pseudo-random sequence), and a
        // simulated non-uniformity.
        let camera = read_image(&assets.join("images/camera.png")).unwrap().image;
        let mut state = 12345u64;
        let noisy = camera
            .map_planes(|q| {
                q.iter()
                    .map(|v| {
                        let mut s = 0.0;
                        for _ in 0..4 {
                            state = state
                                .wrapping_mul(6364136223846793005)
                                .wrapping_add(1442695040888963407);
                            s += (state >> 40) as f32 / (1u64 << 24) as f32 - 0.5;
                        }
                        (v + 17.3 * s).clamp(0.0, 255.0)
                    })
                    .collect()
            })
            .unwrap();
        write_image(&p.join("noisy.png"), &noisy, SampleFormat::U8).unwrap();
        write_image(&p.join("noisy.tiff"), &noisy, SampleFormat::F32).unwrap();
        let nu = photonlab_nuc::simulate_nu(
            &camera,
            SampleFormat::U8,
            &photonlab_nuc::SimulationConfig::default(),
        )
        .unwrap();
        write_image(&p.join("nu.png"), &nu.corrupted, SampleFormat::U8).unwrap();
        std::fs::write(
            p.join("my_code.txt"),
            "# a code\n1 0 1 1 0 0 1 0 1 1 1 0 1 1\n",
        )
        .unwrap();
        std::fs::write(
            p.join("code.txt"),
            "1,1,0,1,0,0,1,1,1,0,1,0,1,1,0,0,1,0,1,1,1,1,0,1\n",
        )
        .unwrap();
        std::fs::write(
            p.join("velocities.csv"),
            "velocity,weight\n0,0.5\n0.4,0.2\n-0.7,0.2\n1.5,0.1\n",
        )
        .unwrap();
        let f = Fixture { dir };
        let out = f.sh("photonlab simulate --code agrawal --velocity 1.3 --out sim");
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        f
    }

    /// Runs a command line in the fixture with `sh`, `photonlab` on the PATH.
    fn sh(&self, line: &str) -> Output {
        let bin_dir = Path::new(bin()).parent().unwrap();
        let path = format!(
            "{}:{}",
            bin_dir.display(),
            std::env::var("PATH").unwrap_or_default()
        );
        Command::new("sh")
            .arg("-c")
            .arg(line)
            .current_dir(self.path())
            .env("PATH", path)
            .output()
            .unwrap()
    }

    /// Runs and asserts success; returns standard output.
    fn ok(&self, line: &str) -> String {
        let out = self.sh(line);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "`{line}` failed: {err}");
        assert!(!err.contains("panicked"), "`{line}`: {err}");
        String::from_utf8(out.stdout).unwrap()
    }
}

fn tile(img: &Image, w: usize, h: usize) -> Image {
    let (sw, sh) = (img.width(), img.height());
    let fold = |i: usize, n: usize| {
        let m = i % (2 * n);
        if m < n {
            m
        } else {
            2 * n - 1 - m
        }
    };
    let data = (0..w * h)
        .map(|i| img.get(0, fold(i % w, sw), fold(i / w, sh)))
        .collect();
    Image::grey(w, h, data).unwrap()
}

/// Every number in a text, as (value, decimals shown); `−` is read as a minus sign.
fn numbers(text: &str) -> Vec<(f64, usize)> {
    let text = text.replace('−', "-");
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let starts =
            b[i].is_ascii_digit() || (b[i] == b'-' && i + 1 < b.len() && b[i + 1].is_ascii_digit());
        let glued = i > 0 && (b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_');
        if starts && !glued {
            let mut j = i + 1;
            while j < b.len() && (b[j].is_ascii_digit() || b[j] == b'.') {
                j += 1;
            }
            if j < b.len() && (b[j] == b'e' || b[j] == b'E') {
                let mut k = j + 1;
                if k < b.len() && (b[k] == b'-' || b[k] == b'+') {
                    k += 1;
                }
                if k < b.len() && b[k].is_ascii_digit() {
                    j = k;
                    while j < b.len() && b[j].is_ascii_digit() {
                        j += 1;
                    }
                }
            }
            let s = text[i..j].trim_end_matches('.');
            if let Ok(v) = s.parse::<f64>() {
                let decimals = s.split_once('.').map_or(0, |(_, f)| {
                    f.chars().take_while(char::is_ascii_digit).count()
                });
                out.push((v, decimals));
            }
            i = j;
        } else {
            i += 1;
        }
    }
    out
}

/// True when some number of `output` rounds to `x` at `decimals` decimals.
fn shows(output: &[(f64, usize)], x: f64, decimals: usize) -> bool {
    let half = 0.5 * 10f64.powi(-(decimals as i32)) * (1.0 + 1e-9);
    output.iter().any(|&(y, _)| (y - x).abs() <= half)
}

/// Splits a markdown table row on its unescaped `|`.
fn cells(row: &str) -> Vec<String> {
    let mut out = vec![String::new()];
    let mut chars = row.trim().trim_matches('|').chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '\\' if chars.peek() == Some(&'|') => {
                out.last_mut().unwrap().push('|');
                chars.next();
            }
            '|' => out.push(String::new()),
            c => out.last_mut().unwrap().push(c),
        }
    }
    out.into_iter().map(|c| c.trim().to_string()).collect()
}

/// The `…`-delimited code spans of a cell.
fn code_spans(cell: &str) -> Vec<String> {
    cell.split('`')
        .enumerate()
        .filter(|(i, _)| i % 2 == 1)
        .map(|(_, s)| s.to_string())
        .collect()
}

fn is_field(word: &str) -> bool {
    !word.is_empty()
        && word
            .chars()
            .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
        && word.starts_with(|c: char| c.is_ascii_lowercase())
}

/// The JSON value of `key` in an object or in the first element of an array.
fn json_field<'a>(v: &'a serde_json::Value, key: &str) -> Option<&'a serde_json::Value> {
    match v {
        serde_json::Value::Array(a) => a.first().and_then(|o| o.get(key)),
        o => o.get(key),
    }
}

fn json_numbers(v: &serde_json::Value) -> Vec<(f64, usize)> {
    numbers(&v.to_string())
}

#[test]
fn the_documented_tour_prints_what_the_docs_say() {
    let text = documented();
    let start = text.find("## A tour of the CLI").expect("tour section");
    let section = &text[start..];
    let rows: Vec<&str> = section
        .lines()
        .skip_while(|l| !l.starts_with("| task"))
        .skip(2)
        .take_while(|l| l.starts_with('|'))
        .collect();
    assert!(rows.len() >= 18, "the tour has {} rows", rows.len());
    let f = Fixture::new();
    let mut checked_numbers = 0;
    let mut checked_fields = 0;
    for row in rows {
        let c = cells(row);
        let command = code_spans(&c[1])
            .into_iter()
            .next()
            .unwrap_or_else(|| panic!("no command in {row}"));
        let stdout = f.ok(&command);
        let shown = numbers(&stdout);
        let json: Option<serde_json::Value> = serde_json::from_str(&stdout).ok();
        let prints = &c[2];
        // Files named after "writes" must exist in the command's output directory.
        if let Some(after) = prints.split("writes").nth(1) {
            let out_dir = command
                .split_whitespace()
                .skip_while(|w| *w != "--out")
                .nth(1)
                .unwrap_or(".");
            for span in code_spans(after) {
                for name in span.split(", ") {
                    let p = f.path().join(out_dir).join(name.trim());
                    assert!(p.is_file(), "`{command}` did not write {}", p.display());
                }
            }
        }
        let before_writes = prints.split("writes").next().unwrap_or("");
        for span in code_spans(before_writes) {
            for item in span.split([',', ';']) {
                let item = item.trim();
                let first = item.split_whitespace().next().unwrap_or("");
                let field_like = is_field(first)
                    && (item.split_whitespace().count() == 1
                        || numbers(&item[first.len()..]).len() == 1);
                if field_like && (first.contains('_') || json.is_some()) {
                    // A JSON field (and its value when the docs show one).
                    let v = match &json {
                        Some(v) => v.clone(),
                        None => serde_json::from_str(&f.ok(&format!("{command} --json")))
                            .unwrap_or_else(|e| panic!("`{command} --json`: {e}")),
                    };
                    let value = json_field(&v, first)
                        .unwrap_or_else(|| panic!("`{command}` has no field {first}: {v}"));
                    checked_fields += 1;
                    for (x, d) in numbers(&item[first.len()..]) {
                        assert!(
                            shows(&json_numbers(value), x, d),
                            "`{command}`: {first} is {value}, the docs say {x}"
                        );
                        checked_numbers += 1;
                    }
                } else {
                    for (x, d) in numbers(item) {
                        assert!(
                            shows(&shown, x, d),
                            "`{command}` does not print {x} (docs: `{item}`):\n{stdout}"
                        );
                        checked_numbers += 1;
                    }
                }
            }
        }
    }
    assert!(
        checked_numbers >= 15,
        "only {checked_numbers} numbers checked"
    );
    assert!(checked_fields >= 40, "only {checked_fields} fields checked");
}

/// The lines of the fenced block that follows `marker` in `text`.
fn block_after(text: &str, marker: &str) -> Vec<String> {
    let at = text
        .find(marker)
        .unwrap_or_else(|| panic!("the docs have no {marker}"));
    let rest = &text[at..];
    let open = rest.find("```").expect("a fenced block") + 3;
    let body = &rest[open..];
    let body = &body[body.find('\n').unwrap() + 1..];
    let close = body.find("```").expect("closing fence");
    body[..close].lines().map(str::to_string).collect()
}

#[test]
fn the_documented_snr_table_is_the_programs() {
    let text = documented();
    let marker = "`photonlab snr --all --velocity 1 --dt 1` prints";
    let block = block_after(&text, marker);
    assert!(block.len() >= 8, "{block:?}");
    let f = Fixture {
        dir: tempfile::tempdir().unwrap(),
    };
    let out = f.ok("photonlab snr --all --velocity 1 --dt 1");
    let lines: Vec<&str> = out.lines().collect();
    let first = lines
        .iter()
        .position(|l| *l == block[0])
        .unwrap_or_else(|| panic!("the table header is not printed:\n{out}"));
    for (k, want) in block.iter().enumerate() {
        assert_eq!(
            lines.get(first + k).copied(),
            Some(want.as_str()),
            "row {k}"
        );
    }
}

#[test]
fn the_documented_demo_summary_is_the_programs() {
    let text = documented();
    let block = block_after(&text, "prints a summary:");
    let f = Fixture {
        dir: tempfile::tempdir().unwrap(),
    };
    std::os::unix::fs::symlink(
        repo().join("assets").canonicalize().unwrap(),
        f.path().join("assets"),
    )
    .unwrap();
    // The README's main job, `cargo run --release -- demo`, is this binary's `demo`.
    let out = f.ok("photonlab demo");
    let lines: Vec<&str> = out.lines().collect();
    let mut at = 0;
    for want in &block {
        let want = want.as_str();
        if want.trim() == "…" {
            continue;
        }
        let matches = |got: &str| {
            if want.starts_with("photonlab demo on the bundled data in ") {
                // The path and the time are the machine's.
                got.starts_with("photonlab demo on the bundled data in ") && got.ends_with(" s)")
            } else {
                got == want
            }
        };
        let found = lines[at..]
            .iter()
            .position(|g| matches(g))
            .unwrap_or_else(|| panic!("the demo does not print {want:?}:\n{out}"));
        at += found + 1;
    }
}

#[test]
fn the_readme_quotes_the_docs() {
    // The README's short tour and demo summary are excerpts of what the tests above run:
    // every command of its tour is in the docs, and its summary lines are the docs' in order.
    let (docs, text) = (documented(), readme());
    let start = text.find("## A short tour").expect("short tour section");
    let rows: Vec<&str> = text[start..]
        .lines()
        .skip_while(|l| !l.starts_with("| task"))
        .skip(2)
        .take_while(|l| l.starts_with('|'))
        .collect();
    assert!(
        rows.len() >= 12,
        "the README's tour has {} rows",
        rows.len()
    );
    for row in rows {
        let command = code_spans(&cells(row)[1])
            .into_iter()
            .next()
            .unwrap_or_else(|| panic!("no command in {row}"));
        assert!(
            docs.contains(&format!("`{command}`")) || docs.contains(&format!("`{command} --json`")),
            "the README's `{command}` is not a command of the docs"
        );
    }
    let quoted = block_after(&text, "It prints a summary:");
    let shown = block_after(&docs, "prints a summary:");
    let mut at = 0;
    for line in quoted.iter().filter(|l| l.trim() != "…") {
        let found = shown[at..]
            .iter()
            .position(|l| l == line)
            .unwrap_or_else(|| panic!("the README's demo line {line:?} is not the docs'"));
        at += found + 1;
    }
}

/// The `Examples:` lines of a help text.
fn examples(help: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut inside = false;
    for line in help.lines() {
        if line.trim() == "Examples:" {
            inside = true;
            continue;
        }
        if inside {
            let t = line.trim();
            if t.starts_with("photonlab ") || t.starts_with("cargo run ") || t.starts_with("cat ") {
                out.push(t.to_string());
            } else {
                inside = false;
            }
        }
    }
    out
}

/// The subcommand names listed under `Commands:`.
fn subcommands(help: &str) -> Vec<String> {
    help.lines()
        .skip_while(|l| l.trim() != "Commands:")
        .skip(1)
        .take_while(|l| l.starts_with("  "))
        .filter_map(|l| l.split_whitespace().next().map(str::to_string))
        .filter(|n| n != "help")
        .collect()
}

#[test]
fn every_help_example_runs() {
    let f = Fixture::new();
    let mut paths = vec![String::new()];
    let mut all: Vec<String> = Vec::new();
    let mut leaves_without = Vec::new();
    while let Some(path) = paths.pop() {
        let help = f.ok(&format!("photonlab {path} --help"));
        let subs = subcommands(&help);
        let ex = examples(&help);
        if subs.is_empty() && ex.is_empty() {
            leaves_without.push(path.clone());
        }
        for line in &ex {
            assert!(
                !line.contains("  (") && !line.ends_with(')'),
                "`{line}`: prose in an example line is not copy-paste safe"
            );
            if !all.contains(line) {
                all.push(line.clone());
            }
        }
        for s in subs.into_iter().rev() {
            paths.push(format!("{path} {s}").trim().to_string());
        }
    }
    assert!(
        leaves_without.is_empty(),
        "subcommands without examples: {leaves_without:?}"
    );
    assert!(all.len() >= 50, "only {} examples", all.len());
    for line in &all {
        // A help example's `cargo run --release -- X` is the built binary's `X`.
        let runnable = line.replacen("cargo run --release -- ", "photonlab ", 1);
        let out = f.sh(&runnable);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            out.status.success(),
            "help example `{line}` exits {:?}: {err}",
            out.status.code()
        );
        assert!(!err.contains("panicked"), "`{line}`: {err}");
    }
}
