//! Writes FLIR `.csq` sequences (JPEG-LS frames) with photonlab's FFF builders and the
//! `pure_jpegls` encoder:
//!
//! ```text
//! cargo run -p photonlab-tools --bin make_csq -- assets/infrared           # the fixtures
//! cargo run -p photonlab-tools --bin make_csq -- --bench /tmp/big.csq 200  # 640x512 frames
//! ```
//!
//! The fixtures are `flir_t420_3frames.csq` (the bundled T420 counts, a calibration and a
//! timestamp per frame) and `synthetic_16bit.csq` (64x48: near-constant, full-range noise,
//! gradient, 12-bit); `crates/photonlab-io/tests/csq.rs` checks that the committed files are
//! what this writes. `--bench` writes a large sequence for the benchmarks (not committed).

#[path = "../../../crates/photonlab-io/tests/support/csq_fixtures.rs"]
mod csq_fixtures;

use std::io::Write;
use std::path::PathBuf;

fn fail(e: impl std::fmt::Display) -> ! {
    eprintln!("make_csq: {e}");
    std::process::exit(1);
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.as_slice() {
        [flag, out, n] if flag == "--bench" => {
            let n: usize = n
                .parse()
                .unwrap_or_else(|_| fail("--bench OUT N: N frames"));
            let file = std::fs::File::create(out).unwrap_or_else(|e| fail(e));
            let mut w = std::io::BufWriter::new(file);
            for k in 0..n {
                let frame = csq_fixtures::bench_frame(k).unwrap_or_else(|e| fail(e));
                let bytes = csq_fixtures::csq(&[frame]).unwrap_or_else(|e| fail(e));
                w.write_all(&bytes).unwrap_or_else(|e| fail(e));
            }
            w.flush().unwrap_or_else(|e| fail(e));
            println!("wrote {n} frames of 640x512 to {out}");
        }
        [dir] => {
            let dir = PathBuf::from(dir);
            let fixtures =
                csq_fixtures::fixtures(&photonlab_tools::assets()).unwrap_or_else(|e| fail(e));
            for (name, bytes) in fixtures {
                std::fs::write(dir.join(name), &bytes).unwrap_or_else(|e| fail(e));
                println!("wrote {name} ({} bytes)", bytes.len());
            }
        }
        _ => {
            eprintln!("usage: make_csq DIRECTORY | make_csq --bench OUT.csq FRAMES");
            std::process::exit(2);
        }
    }
}
