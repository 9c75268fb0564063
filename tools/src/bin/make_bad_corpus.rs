//! Writes the corpus of bad inputs into the directory given as argument:
//!
//! ```text
//! cargo run -p photonlab-tools --bin make_bad_corpus -- tests/corpus/bad
//! ```
//!
//! The directory is emptied first (it holds nothing but the corpus); `MANIFEST.md` lists
//! every file, what is wrong with it and the exit code a command reading it must give.
//! `crates/photonlab-io/tests/bad_corpus.rs` checks that the committed corpus is what this
//! writes.

#[path = "../../../crates/photonlab-io/tests/support/synth.rs"]
mod synth;

#[path = "../../../crates/photonlab-io/tests/support/bad_corpus.rs"]
mod bad_corpus;

use std::path::PathBuf;

fn main() -> std::io::Result<()> {
    let Some(root) = std::env::args_os().nth(1).map(PathBuf::from) else {
        eprintln!("usage: make_bad_corpus DIRECTORY");
        std::process::exit(2);
    };
    if root.exists() {
        std::fs::remove_dir_all(&root)?;
    }
    std::fs::create_dir_all(&root)?;
    let entries = bad_corpus::write(&root)?;
    std::fs::write(root.join("MANIFEST.md"), bad_corpus::manifest(&entries))?;
    println!("wrote {} entries to {}", entries.len(), root.display());
    Ok(())
}
