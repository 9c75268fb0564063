//! Decodes every frame of a FLIR `.seq`/`.csq` with photonlab's sequence reader and writes
//! the counts, u16 little-endian, frame after frame (for `bench/csq_decode.py`, which checks
//! them against CharLS), or only decodes them when no output is given (the decode timing):
//!
//! ```text
//! cargo run --release -p photonlab-tools --bin csq_counts -- IN.csq [OUT.u16]
//! ```
//!
//! Frames are decoded in parallel on the rayon pool (`RAYON_NUM_THREADS`), delivered in order.

use photonlab_io::flir::FlirSequence;
use photonlab_io::FrameRange;
use std::io::Write;

fn fail(e: impl std::fmt::Display) -> ! {
    eprintln!("csq_counts: {e}");
    std::process::exit(2);
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (input, output) = match args.as_slice() {
        [i] => (i, None),
        [i, o] => (i, Some(o)),
        _ => fail("usage: csq_counts IN.csq [OUT.u16]"),
    };
    let seq = FlirSequence::open(input.as_ref()).unwrap_or_else(|e| fail(e));
    let mut out = output
        .map(|o| std::io::BufWriter::new(std::fs::File::create(o).unwrap_or_else(|e| fail(e))));
    let mut n = 0usize;
    for frame in seq.frames(FrameRange::ALL).unwrap_or_else(|e| fail(e)) {
        let f = frame.unwrap_or_else(|e| fail(e));
        if let Some(w) = out.as_mut() {
            let bytes: Vec<u8> = f
                .counts
                .to_u16_interleaved()
                .iter()
                .flat_map(|v| v.to_le_bytes())
                .collect();
            w.write_all(&bytes).unwrap_or_else(|e| fail(e));
        }
        n += 1;
    }
    if let Some(mut w) = out {
        w.flush().unwrap_or_else(|e| fail(e));
    }
    eprintln!("{n} frames");
}
