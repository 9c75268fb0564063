//! Code files and velocity histograms are bounded in bytes and rows, refuse what is not a
//! regular file, and say which file and which limit.
#![allow(clippy::unwrap_used)]

use photonlab_core::CoreError;
use photonlab_flutter::code::MAX_CODE_FILE_BYTES;
use photonlab_flutter::density::{MAX_HISTOGRAM_FILE_BYTES, MAX_HISTOGRAM_ROWS};
use photonlab_flutter::{
    parse_coeffs, read_code_file, resolve_code, Code, FlutterError, VelocityDensity,
    MAX_CODE_LENGTH,
};
use std::path::Path;

fn numbers(n: usize) -> String {
    (0..n)
        .map(|k| if k % 2 == 0 { "1" } else { "0.5" })
        .collect::<Vec<_>>()
        .join(" ")
}

#[test]
fn codes_are_capped_at_max_code_length_wherever_they_are_built() {
    assert_eq!(MAX_CODE_LENGTH, 4096);
    assert_eq!(MAX_CODE_LENGTH, photonlab_flutter::design::MAX_DESIGN_LEN);
    assert_eq!(Code::new(vec![1.0; 4096], 1.0).unwrap().len(), 4096);
    let e = Code::new(vec![1.0; 4097], 1.0).unwrap_err();
    assert!(matches!(e, FlutterError::InvalidCode { .. }) && e.is_input_error());
    assert!(e.to_string().contains("at most 4096"), "{e}");
    assert_eq!(parse_coeffs(&numbers(4096)).unwrap().len(), 4096);
    let e = parse_coeffs(&numbers(5000)).unwrap_err().to_string();
    assert!(
        e.contains("more than 4096") && e.contains("at most 4096"),
        "{e}"
    );
    let e = resolve_code(&numbers(5000).replace(' ', ","), 1.0).unwrap_err();
    assert!(e.to_string().contains("4096"), "{e}");
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("long.txt");
    std::fs::write(&p, numbers(5000)).unwrap();
    let e = resolve_code(p.to_str().unwrap(), 1.0)
        .unwrap_err()
        .to_string();
    assert!(e.contains("long.txt") && e.contains("4096"), "{e}");
}

#[test]
fn non_finite_coefficients_are_named_with_their_line() {
    for (text, want) in [
        (
            "1\n1e400",
            "line 2: \"1e400\" is out of the range of a double",
        ),
        ("nan", "line 1: \"nan\" is not a finite number"),
        ("1 -inf", "line 1: \"-inf\" is not a finite number"),
        ("1 x", "line 1: \"x\" is not a number"),
    ] {
        let e = parse_coeffs(text).unwrap_err().to_string();
        assert!(e.contains(want), "{text:?}: {e}");
    }
}

#[test]
fn code_files_must_be_regular_files_of_bounded_size() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("missing.txt");
    let e = read_code_file(&missing).unwrap_err();
    assert!(e.is_input_error(), "{e:?}");
    assert!(e.to_string().contains("missing.txt: does not exist"), "{e}");
    let e = read_code_file(dir.path()).unwrap_err();
    assert!(
        e.is_input_error() && e.to_string().contains("is a directory"),
        "{e}"
    );
    // Through resolve_code too: an existing directory is not parsed as a list of numbers.
    let e = resolve_code(dir.path().to_str().unwrap(), 1.0).unwrap_err();
    assert!(e.to_string().contains("is a directory"), "{e}");
    #[cfg(unix)]
    {
        // A device never ends; it used to be read until the memory ran out.
        let e = read_code_file(Path::new("/dev/zero")).unwrap_err();
        assert!(
            matches!(e, FlutterError::Core(CoreError::InputPath { .. })),
            "{e:?}"
        );
        let e = resolve_code("/dev/zero", 1.0).unwrap_err().to_string();
        assert!(e.contains("is a device"), "{e}");
    }
    // One byte past the cap (a sparse file: nothing is written to disk).
    let big = dir.path().join("big.txt");
    let f = std::fs::File::create(&big).unwrap();
    f.set_len(MAX_CODE_FILE_BYTES + 1).unwrap();
    let e = read_code_file(&big).unwrap_err();
    assert!(e.is_input_error(), "{e:?}");
    let msg = e.to_string();
    assert!(
        msg.contains("big.txt") && msg.contains("16 MiB") && msg.contains("4096"),
        "{msg}"
    );
}

#[test]
fn histogram_files_must_be_regular_files_of_bounded_size() {
    let dir = tempfile::tempdir().unwrap();
    let e = VelocityDensity::read_histogram(&dir.path().join("h.csv")).unwrap_err();
    assert!(e.is_input_error(), "{e:?}");
    assert!(e.to_string().contains("h.csv: does not exist"), "{e}");
    #[cfg(unix)]
    {
        // `design --density file:/dev/zero` read 1 GB before failing.
        let e = VelocityDensity::read_histogram(Path::new("/dev/zero")).unwrap_err();
        assert!(
            e.is_input_error() && e.to_string().contains("is a device"),
            "{e}"
        );
    }
    let big = dir.path().join("big.csv");
    let f = std::fs::File::create(&big).unwrap();
    f.set_len(MAX_HISTOGRAM_FILE_BYTES + 1).unwrap();
    let msg = VelocityDensity::read_histogram(&big)
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("big.csv") && msg.contains("16 MiB") && msg.contains("100000 rows"),
        "{msg}"
    );
}

#[test]
fn histograms_are_capped_in_rows() {
    assert_eq!(MAX_HISTOGRAM_ROWS, 100_000);
    let rows = |n: usize| {
        (0..n)
            .map(|i| format!("{} 1\n", 1 + i % 7))
            .collect::<String>()
    };
    assert!(VelocityDensity::parse_histogram(&rows(MAX_HISTOGRAM_ROWS)).is_ok());
    let e = VelocityDensity::parse_histogram(&rows(MAX_HISTOGRAM_ROWS + 1))
        .unwrap_err()
        .to_string();
    assert!(e.contains("more than 100000 histogram rows"), "{e}");
}

#[test]
fn histogram_weights_are_relative_even_near_the_top_of_the_double_range() {
    // Their sum overflows to inf; the message used to be "every weight is zero".
    let d = VelocityDensity::parse_histogram("1 1e308\n2 1e308\n").unwrap();
    let atoms = d.atoms();
    assert_eq!(atoms.len(), 2);
    assert!(atoms.iter().all(|a| (a.1 - 0.5).abs() < 1e-15), "{atoms:?}");
    // Same density as with unit weights.
    assert_eq!(d, VelocityDensity::parse_histogram("1 1\n2 1\n").unwrap());
    let e = VelocityDensity::parse_histogram("1 0\n2 0\n").unwrap_err();
    assert!(e.to_string().contains("every weight is zero"), "{e}");
}

#[test]
fn non_finite_histogram_numbers_are_named_with_their_line() {
    for (text, want) in [
        (
            "v w\n1 1\nnan 1\n",
            "histogram line 3: \"nan\" is not a finite number",
        ),
        (
            "1 1e400\n",
            "histogram line 1: \"1e400\" is out of the range of a double",
        ),
        ("1 -1\n", "finite and non-negative"),
    ] {
        let e = VelocityDensity::parse_histogram(text)
            .unwrap_err()
            .to_string();
        assert!(e.contains(want), "{text:?}: {e}");
    }
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("nan.csv");
    std::fs::write(&p, "1 1\nnan 1\n").unwrap();
    let e = VelocityDensity::read_histogram(&p).unwrap_err().to_string();
    assert!(e.contains("nan.csv") && e.contains("line 2"), "{e}");
}
