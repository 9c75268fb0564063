//! Helpers shared by the CLI test modules: run the built binary, parse its output.
#![allow(dead_code)]

use std::process::{Command, Output};

/// A bundled asset (`assets/<rel>`), as a string argument.
pub fn asset(rel: &str) -> String {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets")
        .join(rel)
        .to_string_lossy()
        .into_owned()
}

/// A bundled asset (`assets/<rel>`), as a path.
pub fn asset_path(rel: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets")
        .join(rel)
}

/// The bundled FLIR T420 frame.
pub fn t420() -> std::path::PathBuf {
    asset_path("infrared/flir_t420.fff")
}

/// The radiometric JPEG of the io crate's test data.
pub fn rjpeg() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../photonlab-io/tests/data/rjpeg/t420_raw.jpg")
}

/// A path as a command-line argument.
pub fn s(p: &std::path::Path) -> &str {
    p.to_str().expect("UTF-8 path")
}

/// The path of the `photonlab` binary under test.
pub fn bin() -> &'static str {
    env!("CARGO_BIN_EXE_photonlab")
}

/// Runs `photonlab args…` and returns its output.
pub fn run(args: &[&str]) -> Output {
    Command::new(bin())
        .args(args)
        .output()
        .expect("cannot run the photonlab binary")
}

/// Runs and asserts success; returns standard output.
pub fn ok(args: &[&str]) -> String {
    let out = run(args);
    assert!(
        out.status.success(),
        "photonlab {args:?} failed ({:?}):\n{}",
        out.status.code(),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).expect("stdout is not UTF-8")
}

/// Runs and parses standard output as JSON.
pub fn json(args: &[&str]) -> serde_json::Value {
    let s = ok(args);
    serde_json::from_str(&s).unwrap_or_else(|e| panic!("photonlab {args:?}: bad JSON ({e}):\n{s}"))
}

/// Runs, asserts exit code `code`, and returns standard error.
pub fn fails(args: &[&str], code: i32) -> String {
    let out = run(args);
    assert_eq!(
        out.status.code(),
        Some(code),
        "photonlab {args:?}: stdout {}\nstderr {}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stderr).expect("stderr is not UTF-8")
}

/// A `f64` field of a JSON object.
pub fn num(v: &serde_json::Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("field {key} is not a number in {v}"))
}

/// Runs and asserts success with environment variables set (`RAYON_NUM_THREADS`); returns
/// standard output.
pub fn ok_with_env(args: &[&str], env: &[(&str, &str)]) -> String {
    let out = Command::new(bin())
        .args(args)
        .envs(env.iter().copied())
        .output()
        .expect("cannot run the photonlab binary");
    assert!(
        out.status.success(),
        "photonlab {args:?} {env:?} failed ({:?}):\n{}",
        out.status.code(),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).expect("stdout is not UTF-8")
}
