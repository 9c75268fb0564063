//! Writers of photonlab's test data (`src/bin/*`): the bad-input corpus, the fuzz seeds, the
//! radiometric-JPEG fixtures and the synthetic benchmark sequence. Not a public API.

use std::path::{Path, PathBuf};

/// The repository root (this crate sits one level below it).
pub fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The bundled `assets/` directory.
pub fn assets() -> PathBuf {
    repo_root().join("assets")
}
