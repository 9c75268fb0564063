//! The committed corpus of bad inputs (`tests/corpus/bad/`) is exactly what its generator
//! writes, and every file in it is refused (or read) by the library as its manifest says.
#![allow(clippy::unwrap_used)]

#[path = "support/synth.rs"]
mod synth;

#[path = "support/bad_corpus.rs"]
mod bad_corpus;

use photonlab_io::raw::RawSpec;
use photonlab_io::stream::{FrameSource, StreamError};
use photonlab_io::{read_image, read_raw, DecodeLimits};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

fn committed() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/corpus/bad")
}

/// Every file under `root`, by relative path.
fn files(root: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![root.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                let rel = p
                    .strip_prefix(root)
                    .unwrap()
                    .to_string_lossy()
                    .replace('\\', "/");
                out.insert(rel, std::fs::read(&p).unwrap());
            }
        }
    }
    out
}

#[test]
fn the_committed_corpus_is_what_the_generator_writes() {
    let tmp = tempfile::tempdir().unwrap();
    let entries = bad_corpus::write(tmp.path()).unwrap();
    std::fs::write(
        tmp.path().join("MANIFEST.md"),
        bad_corpus::manifest(&entries),
    )
    .unwrap();
    let want = files(tmp.path());
    let have = files(&committed());
    let names = |m: &BTreeMap<String, Vec<u8>>| m.keys().cloned().collect::<Vec<_>>();
    assert_eq!(
        names(&have),
        names(&want),
        "regenerate: cargo run -p photonlab-tools --bin make_bad_corpus -- tests/corpus/bad"
    );
    for (name, bytes) in &want {
        assert!(
            &have[name] == bytes,
            "{name} differs from the generator's; regenerate the corpus"
        );
    }
    let total: usize = have.values().map(Vec::len).sum();
    assert!(
        total < 100_000,
        "the corpus is {total} bytes; keep it small"
    );
}

#[test]
fn the_library_refuses_every_bad_image_as_an_input_error() {
    let root = committed();
    for e in bad_corpus::write(tempfile::tempdir().unwrap().path()).unwrap() {
        let p = root.join(e.path.trim_end_matches('/'));
        if e.read_as.starts_with("image input (") && e.exit == "2" {
            let err = read_image(&p).unwrap_err();
            assert!(err.is_input_error(), "{}: {err:?}", e.path);
            let msg = err.to_string();
            assert!(!msg.contains('\n'), "{}: {msg}", e.path);
            assert!(msg.contains(e.path), "{}: {msg}", e.path);
        }
    }
    let err = read_image(&root.join("dir.png")).unwrap_err();
    assert!(err.is_input_error() && err.to_string().contains("is a directory"));
    let err = read_image(&root.join("two_pages.tiff")).unwrap_err();
    assert!(err.to_string().contains("2 pages"), "{err}");
    assert!(read_image(&root.join("valid_16bit.png")).is_ok());
    let nan = read_image(&root.join("nan.tiff")).unwrap();
    assert!(nan.image.check_finite().is_err());
}

#[test]
fn the_library_refuses_every_bad_stream() {
    let root = committed();
    let open = |name: &str| FrameSource::open(&root.join(name), None, DecodeLimits::default());
    // Empty: no frame at all.
    assert_eq!(open("empty.seq").unwrap().count(), 0);
    let last = |name: &str| open(name).unwrap().last().unwrap();
    assert!(matches!(
        last("truncated.seq"),
        Err(StreamError::Truncated {
            complete: 2,
            extra: 124,
            frame_bytes: 224
        })
    ));
    for name in ["corrupt_middle.seq", "garbage.seq", "mixed_depth"] {
        match last(name) {
            Err(StreamError::Core(e)) => assert!(e.is_input_error(), "{name}: {e:?}"),
            other => panic!("{name}: {other:?}"),
        }
    }
    assert_eq!(
        open("two_pages.tiff")
            .unwrap()
            .collect::<Result<Vec<_>, _>>()
            .unwrap()
            .len(),
        2
    );
    let spec: RawSpec = bad_corpus::RAW_SPEC.parse().unwrap();
    let e = read_raw(&root.join("not_multiple.raw"), spec).unwrap_err();
    assert!(e.is_input_error() && e.to_string().contains("250"), "{e}");
    let got: Vec<_> = FrameSource::open(
        &root.join("not_multiple.raw"),
        Some(spec),
        DecodeLimits::default(),
    )
    .unwrap()
    .collect();
    assert!(matches!(
        got.last(),
        Some(Err(StreamError::Truncated {
            complete: 2,
            extra: 58,
            frame_bytes: 96
        }))
    ));
}
