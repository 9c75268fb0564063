//! The output rules on every kind of path a user can give: devices, dangling links, hard
//! links, foreign folders, refused and interrupted batches (docs/cli.md, "Errors, inputs and
//! outputs").

use crate::cli_support::{asset, bin, fails, ok};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

fn s(p: &Path) -> &str {
    p.to_str().expect("test step")
}

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .expect("test step")
        .map(|e| {
            e.expect("test step")
                .file_name()
                .to_string_lossy()
                .into_owned()
        })
        .collect();
    v.sort();
    v
}

/// A folder `in/` of `n` small PNG frames (copies of one bundled image).
fn frames(root: &Path, n: usize) -> PathBuf {
    let dir = root.join("in");
    std::fs::create_dir(&dir).expect("test step");
    let png = std::fs::read(asset("images/camera.png")).expect("test step");
    for i in 0..n {
        std::fs::write(dir.join(format!("f{i:03}.png")), &png).expect("test step");
    }
    dir
}

#[cfg(unix)]
#[test]
fn an_output_that_links_to_a_device_is_refused_and_the_device_kept() {
    use std::os::unix::fs::FileTypeExt;
    let d = tempfile::tempdir().expect("test step");
    let link = d.path().join("out.tiff");
    std::os::unix::fs::symlink("/dev/null", &link).expect("test step");
    let input = asset("infrared/flir_t420.fff");
    for (flag, args) in [
        (
            "--out",
            vec!["ir", "temperature", "--input", &input, "--out", s(&link)],
        ),
        (
            "--out",
            vec!["nuc", "mire", "--input", &input, "--out", s(&link)],
        ),
        (
            "--spectrum",
            vec!["snr", "--code", "agrawal", "--spectrum", "/dev/null"],
        ),
    ] {
        let e = fails(&args, 2);
        assert!(e.contains(flag) && e.contains("is a device"), "{e}");
        assert_eq!(e.trim().lines().count(), 1, "{e}");
    }
    assert!(std::fs::metadata("/dev/null")
        .expect("test step")
        .file_type()
        .is_char_device());
    assert!(std::fs::symlink_metadata(&link)
        .expect("test step")
        .file_type()
        .is_symlink());
}

#[cfg(unix)]
#[test]
fn a_dangling_link_to_the_out_file_is_the_same_output() {
    let d = tempfile::tempdir().expect("test step");
    let out = d.path().join("o.png");
    let display = d.path().join("d.png");
    std::os::unix::fs::symlink(&out, &display).expect("test step");
    let input = asset("infrared/flir_t420.fff");
    let e = fails(
        &[
            "nuc",
            "mire",
            "--input",
            &input,
            "--out",
            s(&out),
            "--display",
            s(&display),
        ],
        2,
    );
    assert!(
        e.contains("--display") && e.contains("same path as --out"),
        "{e}"
    );
    assert_eq!(names(d.path()), ["d.png"]);
}

#[test]
fn a_batch_never_writes_into_a_users_folder() {
    let d = tempfile::tempdir().expect("test step");
    let input = frames(d.path(), 2);
    let user = d.path().join("user");
    std::fs::create_dir(&user).expect("test step");
    std::fs::write(user.join("f000.png"), b"precious").expect("test step");
    let pattern = format!("{}/*.png", input.display());
    let e = fails(
        &["nuc", "tvline", "--input", &pattern, "--out", s(&user)],
        2,
    );
    assert!(
        e.contains("--out") && e.contains("not a photonlab output"),
        "{e}"
    );
    assert_eq!(
        std::fs::read(user.join("f000.png")).expect("test step"),
        b"precious"
    );
    // `.` is the folder the user works in: refused the same way.
    let out = Command::new(bin())
        .current_dir(&user)
        .args(["nuc", "tvline", "--input", &pattern, "--out", "."])
        .output()
        .expect("test step");
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(names(&user), ["f000.png"]);
    // A new folder is made and marked; the next run may write into it again.
    let fresh = d.path().join("fresh");
    ok(&["nuc", "tvline", "--input", &pattern, "--out", s(&fresh)]);
    ok(&["nuc", "tvline", "--input", &pattern, "--out", s(&fresh)]);
    assert_eq!(names(&fresh), [".photonlab-output", "f000.png", "f001.png"]);
}

#[test]
fn a_hard_link_to_an_input_in_out_stops_the_batch_before_it_starts() {
    let d = tempfile::tempdir().expect("test step");
    let input = frames(d.path(), 3);
    let pattern = format!("{}/*.png", input.display());
    let out = d.path().join("out");
    ok(&["nuc", "tvline", "--input", &pattern, "--out", s(&out)]);
    for f in ["f000.png", "f001.png", "f002.png"] {
        std::fs::remove_file(out.join(f)).expect("test step");
    }
    std::fs::hard_link(input.join("f001.png"), out.join("f001.png")).expect("test step");
    let before = std::fs::read(input.join("f001.png")).expect("test step");
    let e = fails(&["nuc", "mire", "--input", &pattern, "--out", s(&out)], 2);
    assert!(
        e.contains("--out") && e.contains("hard link to the input"),
        "{e}"
    );
    assert_eq!(names(&out), [".photonlab-output", "f001.png"]);
    assert_eq!(
        std::fs::read(input.join("f001.png")).expect("test step"),
        before
    );
}

#[test]
fn a_refused_or_wholly_failed_batch_creates_no_folder() {
    let d = tempfile::tempdir().expect("test step");
    let input = frames(d.path(), 1);
    // Two inputs with one output name: refused up front.
    std::fs::copy(input.join("f000.png"), input.join("f000.pgm")).expect("test step");
    let out = d.path().join("out");
    let dir = s(&input).to_string();
    let e = fails(
        &[
            "nuc",
            "tvline",
            "--input",
            &dir,
            "--out",
            s(&out),
            "--format",
            "tiff",
        ],
        2,
    );
    assert!(e.contains("would both be written"), "{e}");
    assert!(!out.exists());
    // Every file fails: nothing was written, so no folder either.
    let bad = d.path().join("bad");
    std::fs::create_dir(&bad).expect("test step");
    std::fs::write(bad.join("a.png"), b"not a png").expect("test step");
    std::fs::write(bad.join("b.png"), b"nor this").expect("test step");
    let e = fails(&["nuc", "tvline", "--input", s(&bad), "--out", s(&out)], 1);
    assert!(e.contains("2 failed"), "{e}");
    assert!(!out.exists());
}

#[cfg(unix)]
#[test]
fn an_interrupted_batch_says_exactly_what_it_kept() {
    let d = tempfile::tempdir().expect("test step");
    let input = frames(d.path(), 400);
    let out = d.path().join("out");
    let child = Command::new(bin())
        .args([
            "nuc",
            "admire",
            "--input",
            s(&input),
            "--out",
            s(&out),
            "--jobs",
            "1",
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("test step");
    let started = std::time::Instant::now();
    while !out.join("f000.png").exists() {
        assert!(started.elapsed().as_secs() < 120, "no output appeared");
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    let pid = child.id().to_string();
    assert!(Command::new("kill")
        .args(["-INT", &pid])
        .status()
        .expect("test step")
        .success());
    let done = child.wait_with_output().expect("test step");
    assert_eq!(
        done.status.code(),
        Some(130),
        "the batch ended before the signal"
    );
    let err = String::from_utf8(done.stderr).expect("test step");
    let kept: Vec<String> = names(&out)
        .into_iter()
        .filter(|n| !n.starts_with('.'))
        .collect();
    assert!(!kept.is_empty() && kept.len() < 400);
    let said = format!("kept what finished ({} finished output", kept.len());
    assert!(err.contains(&said), "{err}\nfiles: {}", kept.len());
    assert!(err.contains("--skip-existing"), "{err}");
    assert!(
        names(&out).iter().all(|n| !n.ends_with(".tmp")),
        "{:?}",
        names(&out)
    );
}

/// Every output flag of every command that writes, with `OUT` where the output goes: a file
/// output's extension, or `None` for a directory output.
fn every_output() -> Vec<(Vec<&'static str>, &'static str, Option<&'static str>)> {
    let one = |args: &[&'static str], flag, ext| (args.to_vec(), flag, ext);
    vec![
        one(
            &["nuc", "mire", "--input", "a.png", "--out", "OUT"],
            "--out",
            Some("png"),
        ),
        one(
            &[
                "nuc",
                "mire",
                "--input",
                "a.png",
                "--out",
                "o.png",
                "--display",
                "OUT",
            ],
            "--display",
            Some("png"),
        ),
        one(
            &["nuc", "admire", "--input", "a.png", "--out", "OUT"],
            "--out",
            Some("png"),
        ),
        one(
            &["nuc", "tvline", "--input", "a.png", "--out", "OUT"],
            "--out",
            Some("png"),
        ),
        one(
            &["nuc", "colstats", "--input", "a.png", "--out", "OUT"],
            "--out",
            Some("tiff"),
        ),
        one(
            &["denoise", "dct", "--input", "a.png", "--out", "OUT"],
            "--out",
            Some("png"),
        ),
        one(
            &["nuc", "simulate", "--input", "a.png", "--out", "OUT"],
            "--out",
            Some("png"),
        ),
        one(
            &[
                "nuc", "simulate", "--input", "a.png", "--out", "n.png", "--truth", "OUT",
            ],
            "--truth",
            Some("png"),
        ),
        one(
            &["nuc", "video", "--input", "a.png", "--out", "OUT"],
            "--out",
            Some("tiff"),
        ),
        one(
            &["nuc", "video", "--input", "a.png", "--out", "OUT"],
            "--out",
            None,
        ),
        one(
            &[
                "nuc",
                "video",
                "--input",
                "a.png",
                "--out",
                "v.tiff",
                "--display-video",
                "OUT",
            ],
            "--display-video",
            Some("gif"),
        ),
        one(
            &["ir", "temperature", "--input", "f.fff", "--out", "OUT"],
            "--out",
            Some("tiff"),
        ),
        one(
            &[
                "deblur",
                "--input",
                "a.png",
                "--code",
                "agrawal",
                "--velocity",
                "1",
                "--out",
                "OUT",
            ],
            "--out",
            Some("png"),
        ),
        one(
            &["simulate", "--code", "agrawal", "--out", "OUT"],
            "--out",
            None,
        ),
        one(&["demo", "--quick", "--out", "OUT"], "--out", None),
        one(
            &[
                "design",
                "--density",
                "gaussian",
                "--sigma",
                "1",
                "--out",
                "OUT",
            ],
            "--out",
            Some("txt"),
        ),
        one(
            &[
                "design",
                "--density",
                "gaussian",
                "--sigma",
                "1",
                "--efficiency",
                "OUT",
            ],
            "--efficiency",
            Some("csv"),
        ),
        one(
            &[
                "design",
                "--density",
                "gaussian",
                "--sigma",
                "1",
                "--plot",
                "OUT",
            ],
            "--plot",
            Some("svg"),
        ),
        one(
            &["reverse", "--code", "agrawal", "--out", "OUT"],
            "--out",
            Some("csv"),
        ),
        one(
            &["reverse", "--code", "agrawal", "--plot", "OUT"],
            "--plot",
            Some("png"),
        ),
        one(
            &["snr", "--code", "agrawal", "--spectrum", "OUT"],
            "--spectrum",
            Some("csv"),
        ),
        one(
            &["snapshot", "--sweep", "0.3:1.8", "--plot", "OUT"],
            "--plot",
            Some("svg"),
        ),
        one(
            &["code", "show", "agrawal", "--spectrum", "OUT"],
            "--spectrum",
            Some("csv"),
        ),
        one(
            &["code", "show", "agrawal", "--plot", "OUT"],
            "--plot",
            Some("png"),
        ),
        one(
            &[
                "estimate-velocity",
                "--input",
                "a.png",
                "--code",
                "agrawal",
                "--per-line",
                "OUT",
            ],
            "--per-line",
            Some("csv"),
        ),
    ]
}

#[cfg(unix)]
#[test]
fn every_output_flag_refuses_devices_pipes_and_foreign_folders() {
    use std::os::unix::fs::FileTypeExt;
    let d = tempfile::tempdir().expect("test step");
    let p = d.path();
    std::fs::copy(asset("images/camera.png"), p.join("a.png")).expect("test step");
    std::fs::copy(asset("infrared/flir_t420.fff"), p.join("f.fff")).expect("test step");
    let run = |args: &[String]| {
        let out = Command::new(bin())
            .args(args)
            .current_dir(p)
            .stdin(Stdio::null())
            .output()
            .expect("test step");
        (
            out.status.code(),
            String::from_utf8_lossy(&out.stderr).into_owned(),
        )
    };
    for (args, flag, ext) in every_output() {
        let suffix = ext.map_or(String::new(), |e| format!(".{e}"));
        let null = format!("null{suffix}");
        let fifo = format!("fifo{suffix}");
        let folder = format!("folder{suffix}");
        std::os::unix::fs::symlink("/dev/null", p.join(&null)).expect("test step");
        assert!(Command::new("mkfifo")
            .arg(p.join(&fifo))
            .status()
            .expect("test step")
            .success());
        std::fs::create_dir(p.join(&folder)).expect("test step");
        std::fs::write(p.join(&folder).join("mine.txt"), b"keep").expect("test step");
        let expected = |kind: &str| match (ext, kind) {
            (Some(_), "null") => "is a device",
            (Some(_), "fifo") => "is a named pipe",
            (Some(_), _) => "is a directory",
            (None, "folder") => "not a photonlab output",
            (None, _) => "not a directory",
        };
        for (kind, out) in [("null", &null), ("fifo", &fifo), ("folder", &folder)] {
            let full: Vec<String> = args
                .iter()
                .map(|a| {
                    if *a == "OUT" {
                        out.clone()
                    } else {
                        a.to_string()
                    }
                })
                .collect();
            let (code, err) = run(&full);
            assert_eq!(code, Some(2), "{full:?}: {err}");
            assert_eq!(err.trim().lines().count(), 1, "{full:?}: {err}");
            assert!(
                err.contains(flag) && err.contains(expected(kind)),
                "{full:?}: expected {flag} and {:?}: {err}",
                expected(kind)
            );
        }
        assert!(std::fs::symlink_metadata(p.join(&null))
            .expect("test step")
            .file_type()
            .is_symlink());
        assert!(std::fs::metadata(p.join(&fifo))
            .expect("test step")
            .file_type()
            .is_fifo());
        assert_eq!(
            std::fs::read(p.join(&folder).join("mine.txt")).expect("test step"),
            b"keep"
        );
        for n in [&null, &fifo] {
            std::fs::remove_file(p.join(n)).expect("test step");
        }
        std::fs::remove_dir_all(p.join(&folder)).expect("test step");
        let left: Vec<String> = names(p)
            .into_iter()
            .filter(|n| n != "a.png" && n != "f.fff")
            .collect();
        assert!(left.is_empty(), "{args:?} left {left:?}");
    }
    assert!(std::fs::metadata("/dev/null")
        .expect("test step")
        .file_type()
        .is_char_device());
}
