//! Where an output path really lands: its parent resolved, symbolic links followed even when
//! the last one dangles, hard links compared by inode, and what kind of file is there now.

use photonlab_core::{CoreError, Result};
use std::path::{Path, PathBuf};

/// The (device, inode) of an existing file, to see hard links to one file.
#[cfg(unix)]
pub(crate) fn inode(p: &Path) -> Option<(u64, u64)> {
    use std::os::unix::fs::MetadataExt;
    std::fs::metadata(p).ok().map(|m| (m.dev(), m.ino()))
}

#[cfg(not(unix))]
pub(crate) fn inode(_: &Path) -> Option<(u64, u64)> {
    None
}

/// The directory a path's file lives in (`.` for a bare name).
pub(crate) fn parent_of(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// The kernel's own limit on a chain of symbolic links.
const MAX_LINKS: usize = 40;

/// Resolves an output path to the file a write would create or replace: absolute, parent
/// canonicalised, every symbolic link followed, including a last one that dangles (so two
/// outputs that will be the same file are seen as such before either exists).
pub(crate) fn resolve(name: &'static str, path: &Path) -> Result<PathBuf> {
    let refuse = |reason: String| CoreError::output_path(name, path, reason);
    let Some(file) = path.file_name() else {
        // `.`, `..` or `/`: an existing directory, resolved whole.
        return path
            .canonicalize()
            .map_err(|_| refuse("not a file name".into()));
    };
    let parent = parent_of(path);
    let dir = parent.canonicalize().map_err(|_| {
        refuse(format!(
            "the directory {} does not exist; create it first",
            parent.display()
        ))
    })?;
    if !dir.is_dir() {
        return Err(refuse(format!("{} is not a directory", parent.display())));
    }
    let mut at = dir.join(file);
    for _ in 0..MAX_LINKS {
        let is_link = std::fs::symlink_metadata(&at).is_ok_and(|m| m.file_type().is_symlink());
        if !is_link {
            return Ok(at);
        }
        if let Ok(c) = at.canonicalize() {
            return Ok(c);
        }
        // A dangling link: the output is the file it names, in a directory that must exist.
        let link = std::fs::read_link(&at).map_err(|e| CoreError::io(path, e))?;
        let next = parent_of(&at).join(link);
        let (Some(d), Some(f)) = (next.parent(), next.file_name()) else {
            return Err(refuse(format!(
                "is a symbolic link to {}, which is not a file name",
                next.display()
            )));
        };
        let d = d.canonicalize().map_err(|_| {
            refuse(format!(
                "is a symbolic link to {}, in a directory that does not exist",
                next.display()
            ))
        })?;
        at = d.join(f);
    }
    Err(refuse(
        "is a loop of symbolic links; give a file name".into(),
    ))
}

/// What kind of non-regular file `m` is, in words.
fn kind_of(m: &std::fs::Metadata) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        let t = m.file_type();
        if t.is_char_device() || t.is_block_device() {
            return "a device";
        }
        if t.is_fifo() {
            return "a named pipe";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    if m.is_dir() {
        "a directory"
    } else {
        "not a regular file"
    }
}

/// Refuses a resolved file target that exists and is not a regular file: a write replaces the
/// file, and a device, pipe, socket or directory is never replaced.
pub(crate) fn check_file_target(name: &'static str, shown: &Path, target: &Path) -> Result<()> {
    match std::fs::metadata(target) {
        Ok(m) if !m.is_file() => Err(CoreError::output_path(
            name,
            shown,
            format!(
                "is {}; an output is a regular file or a new name",
                kind_of(&m)
            ),
        )),
        _ => Ok(()),
    }
}

/// A failure to create a file or directory in `dir`: the user's when the location is not
/// writable (read-only, permissions), the system's otherwise.
pub(crate) fn create_error(
    name: &'static str,
    shown: &Path,
    dir: &Path,
    e: std::io::Error,
) -> CoreError {
    match e.kind() {
        std::io::ErrorKind::PermissionDenied | std::io::ErrorKind::ReadOnlyFilesystem => {
            CoreError::output_path(
                name,
                shown,
                format!(
                    "cannot write in {} ({e}); choose a directory you can write to",
                    dir.display()
                ),
            )
        }
        _ => CoreError::io(shown, e),
    }
}
