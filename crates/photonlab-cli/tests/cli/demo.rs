//! `photonlab demo`, tested as a person would use it: run it, open the report in a
//! headless browser, check that every figure loads and that the summary's numbers are shown.

use crate::cli_support::{bin, fails};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn s(p: &Path) -> &str {
    p.to_str().expect("UTF-8 path")
}

fn assets() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets")
}

/// The report's number format (`html::num` in the demo): 4 decimals, whole from 1000 up.
fn fmt(x: f64) -> String {
    if x.abs() >= 1000.0 {
        format!("{x:.0}")
    } else {
        format!("{x:.4}")
    }
}

fn field<'a>(v: &'a Value, key: &str) -> &'a Value {
    v.get(key)
        .unwrap_or_else(|| panic!("missing field {key} in {v}"))
}

fn f(v: &Value, key: &str) -> f64 {
    field(v, key)
        .as_f64()
        .unwrap_or_else(|| panic!("{key} is not a number in {v}"))
}

fn array<'a>(v: &'a Value, key: &str) -> &'a Vec<Value> {
    field(v, key)
        .as_array()
        .unwrap_or_else(|| panic!("{key} is not an array"))
}

/// Checks the fields the issue fixes and returns the strings the report must show.
fn check_summary(v: &Value) -> Vec<String> {
    let mut shown = Vec::new();
    let codes = array(v, "codes");
    assert_eq!(codes.len(), 7, "every built-in code");
    for c in codes {
        assert!(field(c, "code").is_string());
        let invertible = field(c, "invertible").as_bool().expect("invertible: bool");
        for k in ["gain_numerical", "gain_analog"] {
            match field(c, k).as_f64() {
                Some(g) => {
                    assert!(invertible && g > 0.0, "{k} in {c}");
                    shown.push(fmt(g));
                }
                None => assert!(field(c, k).is_null()),
            }
        }
        if !invertible {
            assert!(field(c, "gain_numerical").is_null());
        }
    }
    let sims = array(v, "simulations");
    assert_eq!(
        sims.len(),
        codes
            .iter()
            .filter(|c| c["invertible"].as_bool() == Some(true))
            .count(),
        "one simulation per invertible code"
    );
    for r in sims {
        assert!(field(r, "code").is_string());
        for k in ["rmse", "rmse_ci", "predicted_rmse"] {
            let x = f(r, k);
            assert!(x.is_finite() && x > 0.0, "{k} in {r}");
            shown.push(fmt(x));
        }
    }
    let designs = array(v, "designs");
    assert!(designs.len() >= 8, "{} designs", designs.len());
    for d in designs {
        assert!(field(d, "density").is_string() && field(d, "constraint").is_string());
        assert!(f(d, "exposure_factor") >= 1.0);
        for k in ["average_gain", "risk"] {
            shown.push(fmt(f(d, k)));
        }
    }
    for constraint in ["numerical", "binary"] {
        assert!(designs.iter().any(|d| d["constraint"] == constraint));
    }
    let ve = field(v, "velocity_estimate");
    let (truth, est) = (f(ve, "true_velocity"), f(ve, "estimated_velocity"));
    assert!(
        (est - truth).abs() < 0.05 * truth,
        "estimate {est} vs {truth}"
    );
    shown.push(fmt(est));
    let ir = array(v, "infrared");
    assert_eq!(ir.len(), 6, "2 frames x MIRE, ADMIRE, TV-line");
    for r in ir {
        assert!(field(r, "image").is_string() && field(r, "method").is_string());
        let (before, after) = (f(r, "tv_before"), f(r, "tv_after"));
        assert!(after <= before, "{r}");
        shown.push(fmt(before));
        shown.push(fmt(after));
        match field(r, "s_star").as_f64() {
            Some(s) => shown.push(format!("s* = {s}")),
            None => assert_eq!(r["method"], "tvline"),
        }
    }
    shown
}

/// The values of `attr="…"` in `html`.
fn attr_values(html: &str, attr: &str) -> Vec<String> {
    let pat = format!(" {attr}=\"");
    let mut out = Vec::new();
    let mut rest = html;
    while let Some(i) = rest.find(&pat) {
        rest = &rest[i + pat.len()..];
        let end = rest.find('"').expect("unterminated attribute");
        out.push(rest[..end].to_string());
        rest = &rest[end..];
    }
    out
}

/// The value of `name` on the element with id `id`.
fn attr_of(html: &str, id: &str, name: &str) -> Option<String> {
    let start = html.find(&format!("id=\"{id}\""))?;
    let tag_start = html[..start].rfind('<')?;
    let tag = &html[tag_start..tag_start + html[tag_start..].find('>')?];
    attr_values(tag, name).into_iter().next()
}

fn on_path(name: &str) -> Option<PathBuf> {
    std::env::var_os("PATH").and_then(|paths| {
        std::env::split_paths(&paths)
            .map(|d| d.join(name))
            .find(|p| p.is_file())
    })
}

/// Renders `page` in headless Chromium and returns the DOM after the scripts ran.
fn render(chromium: &Path, page: &Path, scratch: &Path) -> String {
    let profile = scratch.join("chromium-profile");
    let dump = scratch.join("dom.html");
    let url = format!("file://{}", s(&page.canonicalize().expect("report path")));
    let mut cmd = Command::new(chromium);
    cmd.args([
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-background-networking",
        "--no-first-run",
        "--virtual-time-budget=10000",
        "--dump-dom",
    ])
    .arg(format!("--user-data-dir={}", s(&profile)))
    .arg(&url)
    .stdin(Stdio::null())
    .stdout(std::fs::File::create(&dump).expect("dump file"))
    .stderr(Stdio::null());
    // Its own process group, so that a hung browser can be stopped with all its helpers.
    std::os::unix::process::CommandExt::process_group(&mut cmd, 0);
    let mut child = cmd.spawn().expect("cannot start chromium");
    let deadline = Instant::now() + Duration::from_secs(120);
    let status = loop {
        if let Some(st) = child.try_wait().expect("waiting for chromium") {
            break st;
        }
        if Instant::now() > deadline {
            let _ = Command::new("kill")
                .args(["-KILL", "--", &format!("-{}", child.id())])
                .status();
            let _ = child.wait();
            panic!("chromium did not finish rendering {url} within 120 s");
        }
        std::thread::sleep(Duration::from_millis(100));
    };
    assert!(status.success(), "chromium failed on {url}: {status}");
    std::fs::read_to_string(&dump).expect("chromium's DOM dump")
}

#[test]
fn quick_demo_writes_a_complete_report_that_renders() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("report");
    let t = Instant::now();
    let run = Command::new(bin())
        .args(["demo", "--quick", "--out", s(&out)])
        .output()
        .unwrap();
    let secs = t.elapsed().as_secs_f64();
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "demo failed: {stderr}");
    assert!(stderr.trim().is_empty(), "demo wrote to stderr: {stderr}");
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(stdout.contains("report.html"), "{stdout}");
    // The budget is 15 s on the 2-core machine; the test allows for a loaded one.
    assert!(secs < 60.0, "demo --quick took {secs:.1} s");

    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["quick"], true);
    let shown = check_summary(&summary);
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>"));
    for x in &shown {
        assert!(html.contains(x.as_str()), "report.html does not show {x}");
    }

    // Every link is relative and points at a file of the output directory: readable offline.
    let mut links = attr_values(&html, "src");
    let imgs = links.len();
    assert!(imgs >= 40, "only {imgs} images");
    links.extend(
        attr_values(&html, "href")
            .into_iter()
            .filter(|h| !h.starts_with('#')),
    );
    for l in &links {
        assert!(
            !l.contains("://") && !l.starts_with('/') && !l.contains(".."),
            "not a local relative link: {l}"
        );
        let p = out.join(l);
        assert!(
            p.is_file() && std::fs::metadata(&p).unwrap().len() > 0,
            "broken link {l}"
        );
    }
    // No leftover temporary files beside the output.
    let siblings: Vec<_> = std::fs::read_dir(d.path()).unwrap().collect();
    assert_eq!(siblings.len(), 1, "temporary files left beside the output");

    // A missing browser fails the test: only an explicit opt-out skips the rendering.
    let found = ["chromium", "chromium-browser", "google-chrome"]
        .iter()
        .find_map(|n| on_path(n));
    let Some(chromium) = found else {
        assert!(
            std::env::var_os("PHOTONLAB_SKIP_BROWSER").is_some_and(|v| v == "1"),
            "no chromium, chromium-browser or google-chrome on PATH: install one \
             (apt-get install chromium) or set PHOTONLAB_SKIP_BROWSER=1 to skip the rendering"
        );
        eprintln!("SKIPPED: the report was not rendered (PHOTONLAB_SKIP_BROWSER=1)");
        return;
    };
    let dom = render(&chromium, &out.join("report.html"), d.path());
    let total = attr_of(&dom, "image-check", "data-total").expect("image-check element");
    let broken = attr_of(&dom, "image-check", "data-broken").expect("image-check element");
    assert_eq!(
        total,
        imgs.to_string(),
        "the page script saw another image count"
    );
    assert_eq!(broken, "0", "{broken} of {total} images did not load");
    for x in &shown {
        assert!(
            dom.contains(x.as_str()),
            "the rendered report does not show {x}"
        );
    }
}

#[test]
fn json_mode_prints_the_summary_and_replaces_a_previous_report() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("demo");
    std::fs::create_dir(&out).unwrap();
    // A previous demo's output is replaced whole.
    std::fs::write(out.join("report.html"), "old").unwrap();
    std::fs::write(out.join("summary.json"), "{}").unwrap();
    std::fs::write(out.join("stale.png"), "old").unwrap();
    std::fs::write(out.join(photonlab_io::OUTPUT_MARKER), "").unwrap();
    let demo = |threads: &str, out: &Path| {
        let run = Command::new(bin())
            .args([
                "--threads",
                threads,
                "demo",
                "--quick",
                "--json",
                "--out",
                s(out),
            ])
            .output()
            .unwrap();
        assert!(
            run.status.success(),
            "{}",
            String::from_utf8_lossy(&run.stderr)
        );
        assert!(
            run.stderr.is_empty(),
            "{}",
            String::from_utf8_lossy(&run.stderr)
        );
        run.stdout
    };
    let stdout = demo("1", &out);
    let printed: Value = serde_json::from_slice(&stdout).expect("stdout is JSON");
    let written: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(printed, written);
    check_summary(&printed);
    check_gains_against_the_library(&printed);
    assert!(!out.join("stale.png").exists());
    // Bit-identical whatever the thread count: explicit counts 1, 2 and 3 (the default is 1
    // on a one-core runner). Every output but the page, which shows the run time.
    fn walk(root: &Path, dir: &Path, acc: &mut Vec<(String, Vec<u8>)>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(root, &p, acc);
            } else if p.file_name().is_some_and(|n| n != "report.html") {
                let name = p.strip_prefix(root).unwrap().to_string_lossy().into_owned();
                acc.push((name, std::fs::read(&p).unwrap()));
            }
        }
    }
    let files = |dir: &Path| -> Vec<(String, Vec<u8>)> {
        let mut v = Vec::new();
        walk(dir, dir, &mut v);
        v.sort();
        v
    };
    let reference = files(&out);
    assert!(reference.len() > 40, "{} files", reference.len());
    for threads in ["2", "3"] {
        let other = d.path().join(format!("demo{threads}"));
        assert_eq!(
            String::from_utf8_lossy(&demo(threads, &other)),
            String::from_utf8_lossy(&stdout),
            "summary with {threads} threads"
        );
        let got = files(&other);
        assert_eq!(got.len(), reference.len());
        for ((na, a), (nb, b)) in reference.iter().zip(&got) {
            assert_eq!(na, nb);
            assert!(a == b, "{na} differs with {threads} threads");
        }
    }
}

/// The code table of the summary against the library: the numerical gain of every invertible
/// code, and the analog gain only for codes whose gains lie in [0, 1] — `null` for the codes
/// with negative gains (random, mip, sinc, mip-ideal), which an analog shutter cannot realise.
#[allow(clippy::unwrap_used)] // a test helper
fn check_gains_against_the_library(v: &Value) {
    use photonlab_flutter::catalog::BuiltinCode;
    use photonlab_flutter::snr::{gain_vs_best_snapshot, ShutterKind};
    let codes = array(v, "codes");
    let mut negative = Vec::new();
    for c in codes {
        let name = field(c, "code").as_str().unwrap();
        let code = BuiltinCode::from_name(name).unwrap().code(1.0).unwrap();
        let has_negative = code.coeffs().iter().any(|&a| a < 0.0);
        let invertible = field(c, "invertible").as_bool().unwrap();
        let close = |got: &Value, want: f64| {
            let g = got
                .as_f64()
                .unwrap_or_else(|| panic!("{name}: {got} is not a number"));
            assert!((g - want).abs() < 1e-9 * want, "{name}: {g} vs {want}");
        };
        if invertible {
            close(
                field(c, "gain_numerical"),
                gain_vs_best_snapshot(&code, 1.0, ShutterKind::Numerical).unwrap(),
            );
        }
        if has_negative {
            negative.push(name.to_string());
            assert!(field(c, "gain_analog").is_null(), "{name}: {c}");
        } else if invertible {
            close(
                field(c, "gain_analog"),
                gain_vs_best_snapshot(&code, 1.0, ShutterKind::Analog).unwrap(),
            );
        } else {
            assert!(field(c, "gain_analog").is_null(), "{name}: {c}");
        }
    }
    assert_eq!(negative, ["random", "mip", "sinc", "mip-ideal"]);
}

#[test]
fn missing_bundled_data_exits_2_naming_the_file_and_the_remedy() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("out");
    let empty = d.path().join("assets");
    std::fs::create_dir(&empty).unwrap();
    let err = fails(
        &["demo", "--quick", "--assets", s(&empty), "--out", s(&out)],
        2,
    );
    assert!(
        err.contains("images/camera.png") && err.contains("missing") && err.contains("--assets"),
        "{err}"
    );
    assert_eq!(err.trim().lines().count(), 1, "one line: {err}");
    assert!(!out.exists(), "no output on failure");

    let err = fails(
        &[
            "demo",
            "--assets",
            s(&d.path().join("nowhere")),
            "--out",
            s(&out),
        ],
        2,
    );
    assert!(err.contains("not a directory"), "{err}");
}

#[test]
fn a_damaged_bundled_file_exits_2() {
    let d = tempfile::tempdir().unwrap();
    let copy = d.path().join("assets");
    for rel in [
        "images/camera.png",
        "infrared/flir_t420.fff",
        "infrared/megawave_infrared.img",
    ] {
        let to = copy.join(rel);
        std::fs::create_dir_all(to.parent().unwrap()).unwrap();
        std::fs::copy(assets().join(rel), &to).unwrap();
    }
    // A truncated FLIR frame, as a broken download would leave it.
    let fff = copy.join("infrared/flir_t420.fff");
    let bytes = std::fs::read(&fff).unwrap();
    std::fs::write(&fff, &bytes[..bytes.len() / 3]).unwrap();
    let out = d.path().join("out");
    let err = fails(&["demo", "--assets", s(&copy), "--out", s(&out)], 2);
    assert!(
        err.contains("flir_t420.fff") && err.contains("unreadable"),
        "{err}"
    );
    assert!(!out.exists());
}

#[test]
fn refuses_to_replace_a_directory_that_is_not_a_demo_output() {
    let d = tempfile::tempdir().unwrap();
    std::fs::write(d.path().join("precious.txt"), "keep me").unwrap();
    let err = fails(&["demo", "--quick", "--out", s(d.path())], 2);
    assert!(err.contains("not a photonlab output"), "{err}");
    assert!(d.path().join("precious.txt").exists());
}
