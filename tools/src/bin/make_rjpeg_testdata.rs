//! Writes the radiometric-JPEG test files of `crates/photonlab-io/tests/data/rjpeg/` from the
//! bundled assets (`cargo run -p photonlab-tools --bin make_rjpeg_testdata`);
//! `crates/photonlab-io/tests/rjpeg.rs` checks that the committed files are exactly what this
//! produces.

#[path = "../../../crates/photonlab-io/tests/common/rjpeg_testdata.rs"]
mod rjpeg_testdata;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = photonlab_tools::repo_root().join("crates/photonlab-io/tests/data/rjpeg");
    std::fs::create_dir_all(&out)?;
    for (name, bytes) in rjpeg_testdata::generate(&photonlab_tools::assets()) {
        photonlab_io::write_atomic(&out.join(name), &bytes)?;
        println!(
            "wrote crates/photonlab-io/tests/data/rjpeg/{name} ({} bytes)",
            bytes.len()
        );
    }
    Ok(())
}
