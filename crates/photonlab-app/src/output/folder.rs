//! The output folder of a batch: checked before any work, created only once the batch is
//! planned, marked as photonlab's, and removed again if nothing was written in it.

use super::commit::{finished_outputs, pending, remove_path};
use super::resolve::{create_error, parent_of, resolve};
use photonlab_core::{CoreError, Result};
use photonlab_io::OUTPUT_MARKER;
use std::path::{Path, PathBuf};

/// What the marker file of an output folder says.
pub(crate) const MARKER_TEXT: &[u8] =
    b"Written by photonlab: the next run with this output directory may replace what is in it.\n";

/// True when `dir` holds nothing, or only what a previous photonlab run wrote (its marker).
pub(crate) fn is_empty_or_marked(dir: &Path) -> std::io::Result<bool> {
    if dir.join(OUTPUT_MARKER).is_file() {
        return Ok(true);
    }
    Ok(std::fs::read_dir(dir)?.next().is_none())
}

/// A batch's output folder (`out`). An existing folder is used only if it is empty or a
/// previous photonlab output, so a batch never replaces a user's files; a folder the batch
/// creates is removed again when no output was written in it.
///
/// ```
/// use photonlab_app::output::OutputFolder;
/// let d = tempfile::tempdir()?;
/// let user = d.path().join("user");
/// std::fs::create_dir(&user)?;
/// std::fs::write(user.join("camera.png"), b"precious")?;
/// assert!(OutputFolder::plan("out", &user).is_err()); // a user's folder
/// let out = d.path().join("out");
/// let mut folder = OutputFolder::plan("out", &out)?;
/// assert!(!out.exists()); // nothing before the batch is planned
/// folder.create()?;
/// assert!(out.is_dir());
/// drop(folder); // nothing written: removed again
/// assert!(!out.exists());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug)]
pub struct OutputFolder {
    name: &'static str,
    shown: PathBuf,
    path: PathBuf,
    created: bool,
    registered: bool,
}

impl OutputFolder {
    /// Checks `out` (parameter `name`) as a batch's output folder; creates nothing.
    pub fn plan(name: &'static str, out: &Path) -> Result<OutputFolder> {
        let refuse = |reason: &str| Err(CoreError::output_path(name, out, reason));
        let path = resolve(name, out)?;
        match std::fs::metadata(&path) {
            Ok(m) if !m.is_dir() => {
                return refuse(
                    "with a folder input, the output is a directory, and this exists and is \
                     not one; give a new folder name",
                );
            }
            Ok(_) => {
                if !is_empty_or_marked(&path).map_err(|e| CoreError::io(out, e))? {
                    return refuse(
                        "exists, is not empty and is not a photonlab output; a batch writes \
                         its files into it, so choose a new or empty folder",
                    );
                }
            }
            Err(_) => {}
        }
        Ok(OutputFolder {
            name,
            shown: out.to_path_buf(),
            path,
            created: false,
            registered: false,
        })
    }

    /// The folder, resolved.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Creates the folder if needed and marks it as photonlab's; from now on an interrupted
    /// run reports what finished in it. A location the user cannot write to is refused.
    pub fn create(&mut self) -> Result<()> {
        let mut p = pending();
        if !self.path.is_dir() {
            std::fs::create_dir(&self.path)
                .map_err(|e| create_error(self.name, &self.shown, parent_of(&self.path), e))?;
            self.created = true;
        }
        let marker = self.path.join(OUTPUT_MARKER);
        if !marker.is_file() {
            if let Err(e) = std::fs::write(&marker, MARKER_TEXT) {
                let e = create_error(self.name, &self.shown, &self.path, e);
                if self.created {
                    remove_path(&self.path);
                    self.created = false;
                }
                return Err(e);
            }
        }
        p.folders.push((self.path.clone(), self.created));
        self.registered = true;
        Ok(())
    }

    /// The outputs in the folder now (its visible files other than the marker).
    pub fn finished(&self) -> usize {
        finished_outputs(&self.path)
    }
}

impl Drop for OutputFolder {
    fn drop(&mut self) {
        let mut p = pending();
        if self.registered {
            p.folders.retain(|(d, _)| d != &self.path);
        }
        // A folder this run made and wrote nothing in: as if the batch never ran.
        if self.created && finished_outputs(&self.path) == 0 {
            remove_path(&self.path);
        }
    }
}
