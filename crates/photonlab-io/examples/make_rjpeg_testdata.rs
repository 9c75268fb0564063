//! Writes the radiometric-JPEG test files of `tests/data/rjpeg/` from the bundled assets
//! (`cargo run -p photonlab-core --example make_rjpeg_testdata`); `tests/rjpeg.rs` checks
//! that the committed files are exactly what this produces.

#[path = "../tests/common/rjpeg_testdata.rs"]
mod rjpeg_testdata;

use std::path::Path;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let out = root.join("tests/data/rjpeg");
    std::fs::create_dir_all(&out)?;
    for (name, bytes) in rjpeg_testdata::generate(&root.join("../../assets")) {
        photonlab_io::write_atomic(&out.join(name), &bytes)?;
        println!("wrote tests/data/rjpeg/{name} ({} bytes)", bytes.len());
    }
    Ok(())
}
