//! Atomic outputs: a file appears whole or not at all; an output directory likewise.

use photonlab_core::error::{CoreError, Result};
use std::io::Write;
use std::path::{Path, PathBuf};

fn parent_of(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// The I/O error of a temporary file or directory, reported against the user's path.
///
/// `tempfile` attaches the temporary's own name (`.photonlab-XXXX.tmp`) to its errors; the
/// user never chose that name and it no longer exists, so only the operating system's
/// reason is kept.
pub(crate) fn temp_error(path: &Path, e: std::io::Error) -> CoreError {
    CoreError::io(path, without_temp_name(e))
}

fn without_temp_name(e: std::io::Error) -> std::io::Error {
    if e.get_ref().is_none() {
        // A bare operating-system error: no path in it.
        return e;
    }
    let kind = e.kind();
    // tempfile's wrapper displays as "<reason> at path <temporary>" and hides the
    // operating system's error from `source()`: keep the reason, drop the path.
    let text = e.to_string();
    match text.rsplit_once(" at path ") {
        Some((reason, _)) => std::io::Error::new(kind, reason.to_string()),
        None if text.contains(".photonlab") => std::io::Error::from(kind),
        None => e,
    }
}

/// Writes `bytes` to `path` through a temporary file in the same directory and a rename.
///
/// ```
/// use photonlab_io::write_atomic;
/// let dir = tempfile::tempdir().unwrap();
/// let p = dir.path().join("report.json");
/// write_atomic(&p, b"{}")?;
/// assert_eq!(std::fs::read(&p).unwrap(), b"{}");
/// // Only the file itself is left: the temporary was renamed onto it.
/// assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
/// # Ok::<(), photonlab_core::CoreError>(())
/// ```
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = parent_of(path);
    let mut tmp = temp_builder(".photonlab-", ".tmp", FILE_MODE)
        .tempfile_in(dir)
        .map_err(|e| temp_error(path, e))?;
    // No fsync: the rename makes the file appear whole or not at all to every reader, which
    // is the guarantee wanted here; durability across a power cut is not, and fsync would
    // dominate the run time of small outputs.
    tmp.write_all(bytes).map_err(|e| temp_error(path, e))?;
    tmp.persist(path).map_err(|e| temp_error(path, e.error))?;
    Ok(())
}

/// The mode of a new output file before the umask (as any program's `creat`).
pub(crate) const FILE_MODE: u32 = 0o666;
/// The mode of a new output directory before the umask.
pub(crate) const DIR_MODE: u32 = 0o777;

/// A tempfile builder whose files get the ordinary permissions of an output — `mode` masked
/// by the process umask — instead of tempfile's private rw-------, which would surprise
/// whoever reads (or is sent) the results.
pub(crate) fn temp_builder<'a>(
    prefix: &'a str,
    suffix: &'a str,
    mode: u32,
) -> tempfile::Builder<'a, 'a> {
    let mut b = tempfile::Builder::new();
    b.prefix(prefix).suffix(suffix);
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        b.permissions(std::fs::Permissions::from_mode(mode));
    }
    #[cfg(not(unix))]
    let _ = mode;
    b
}

/// An output directory that appears only when [`AtomicDir::commit`] is called.
///
/// Files are written into a hidden temporary directory beside the target; `commit` renames it
/// into place (replacing an existing directory of that name). Dropping it uncommitted removes
/// everything, so a failed run leaves no partial output directory.
#[derive(Debug)]
pub struct AtomicDir {
    target: PathBuf,
    tmp: Option<tempfile::TempDir>,
}

/// The file every committed output directory carries: it tells a later run that the
/// directory is photonlab's to replace (a directory without it, e.g. `--out .`, is refused).
pub const OUTPUT_MARKER: &str = ".photonlab-output";

impl AtomicDir {
    /// Prepares the temporary directory for `target`.
    ///
    /// The commit replaces `target` whole, so an existing `target` must be empty or a previous
    /// photonlab output (it holds [`OUTPUT_MARKER`]); anything else is refused, never wiped.
    ///
    /// ```
    /// use photonlab_io::{AtomicDir, OUTPUT_MARKER};
    /// let dir = tempfile::tempdir().unwrap();
    /// let target = dir.path().join("out");
    /// let staged = AtomicDir::new(&target)?;
    /// std::fs::write(staged.path("a.txt"), "a").unwrap();
    /// assert!(!target.exists()); // nothing is visible before the commit
    /// assert_eq!(staged.target(), target.as_path());
    /// let done = staged.commit()?;
    /// assert!(done.join("a.txt").is_file() && done.join(OUTPUT_MARKER).is_file());
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn new(target: &Path) -> Result<Self> {
        if target.exists() && !target.is_dir() {
            return Err(CoreError::param(
                "out",
                format!("{} exists and is not a directory", target.display()),
            ));
        }
        if target.is_dir() && !target.join(OUTPUT_MARKER).is_file() {
            let mut entries = std::fs::read_dir(target).map_err(|e| CoreError::io(target, e))?;
            if entries.next().is_some() {
                return Err(CoreError::param(
                    "out",
                    format!(
                        "{} exists, is not empty and is not a photonlab output; the output \
                         directory is replaced whole, so choose a new one or remove it",
                        target.display()
                    ),
                ));
            }
        }
        let parent = parent_of(target);
        std::fs::create_dir_all(parent).map_err(|e| CoreError::io(parent, e))?;
        let tmp = temp_builder(".photonlab-out-", "", DIR_MODE)
            .tempdir_in(parent)
            .map_err(|e| temp_error(target, e))?;
        Ok(AtomicDir {
            target: target.to_path_buf(),
            tmp: Some(tmp),
        })
    }

    /// The path where a file named `name` should be written before the commit.
    ///
    /// ```
    /// use photonlab_io::AtomicDir;
    /// let dir = tempfile::tempdir().unwrap();
    /// let staged = AtomicDir::new(&dir.path().join("out"))?;
    /// let p = staged.path("frame_0001.png");
    /// assert!(p.ends_with("frame_0001.png") && !p.starts_with(staged.target()));
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn path(&self, name: &str) -> PathBuf {
        match &self.tmp {
            Some(t) => t.path().join(name),
            None => self.target.join(name),
        }
    }

    /// The final directory.
    ///
    /// ```
    /// use photonlab_io::AtomicDir;
    /// let dir = tempfile::tempdir().unwrap();
    /// let target = dir.path().join("frames");
    /// assert_eq!(AtomicDir::new(&target)?.target(), target.as_path());
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Moves the directory into place.
    ///
    /// ```
    /// use photonlab_io::AtomicDir;
    /// let dir = tempfile::tempdir().unwrap();
    /// let target = dir.path().join("out");
    /// let first = AtomicDir::new(&target)?;
    /// std::fs::write(first.path("old.txt"), "1").unwrap();
    /// first.commit()?;
    /// // A second run replaces the previous output whole (it carries the marker).
    /// let second = AtomicDir::new(&target)?;
    /// std::fs::write(second.path("new.txt"), "2").unwrap();
    /// let done = second.commit()?;
    /// assert!(done.join("new.txt").is_file() && !done.join("old.txt").exists());
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn commit(mut self) -> Result<PathBuf> {
        let Some(tmp) = self.tmp.take() else {
            return Ok(self.target.clone());
        };
        write_atomic(
            &tmp.path().join(OUTPUT_MARKER),
            b"Written by photonlab: the next run with this output directory replaces it whole.\n",
        )?;
        let staged = tmp.keep();
        if self.target.exists() {
            // Swap: move the old directory aside first so the rename cannot fail on a
            // non-empty target, then delete it.
            let old =
                parent_of(&self.target).join(format!(".photonlab-old-{}", std::process::id()));
            std::fs::rename(&self.target, &old).map_err(|e| CoreError::io(&self.target, e))?;
            if let Err(e) = std::fs::rename(&staged, &self.target) {
                let _ = std::fs::rename(&old, &self.target);
                let _ = std::fs::remove_dir_all(&staged);
                return Err(CoreError::io(&self.target, e));
            }
            let _ = std::fs::remove_dir_all(&old);
        } else if let Err(e) = std::fs::rename(&staged, &self.target) {
            let _ = std::fs::remove_dir_all(&staged);
            return Err(CoreError::io(&self.target, e));
        }
        Ok(self.target.clone())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_name_the_users_path_not_the_temporary() {
        let root = tempfile::tempdir().unwrap();
        let target = root.path().join("missing").join("x.png");
        let e = write_atomic(&target, b"x").unwrap_err();
        let msg = e.to_string();
        assert!(matches!(e, CoreError::Io { .. }), "{msg}");
        assert!(msg.contains("missing/x.png"), "{msg}");
        assert!(!msg.contains(".photonlab"), "{msg}");
        assert!(!msg.contains("at path"), "{msg}");
    }

    #[test]
    fn directory_appears_only_on_commit() {
        let root = tempfile::tempdir().unwrap();
        let target = root.path().join("out");
        {
            let d = AtomicDir::new(&target).unwrap();
            write_atomic(&d.path("a.txt"), b"x").unwrap();
        }
        assert!(!target.exists());
        let d = AtomicDir::new(&target).unwrap();
        write_atomic(&d.path("a.txt"), b"y").unwrap();
        d.commit().unwrap();
        assert_eq!(std::fs::read(target.join("a.txt")).unwrap(), b"y");
        // Replacing an existing directory.
        let d = AtomicDir::new(&target).unwrap();
        write_atomic(&d.path("b.txt"), b"z").unwrap();
        d.commit().unwrap();
        assert!(!target.join("a.txt").exists());
        assert!(target.join("b.txt").exists());
        assert_eq!(std::fs::read_dir(root.path()).unwrap().count(), 1);
    }

    #[test]
    fn a_foreign_directory_is_refused_not_wiped() {
        let root = tempfile::tempdir().unwrap();
        let precious = root.path().join("home");
        std::fs::create_dir(&precious).unwrap();
        std::fs::write(precious.join("thesis.tex"), b"keep").unwrap();
        let e = AtomicDir::new(&precious).unwrap_err();
        assert!(e.to_string().contains("not a photonlab output"), "{e}");
        assert!(precious.join("thesis.tex").exists());
        // An empty directory is fine, and its output can be replaced by the next run.
        let empty = root.path().join("empty");
        std::fs::create_dir(&empty).unwrap();
        let d = AtomicDir::new(&empty).unwrap();
        write_atomic(&d.path("a.txt"), b"x").unwrap();
        d.commit().unwrap();
        assert!(empty.join(OUTPUT_MARKER).is_file());
        AtomicDir::new(&empty).unwrap().commit().unwrap();
    }
}
