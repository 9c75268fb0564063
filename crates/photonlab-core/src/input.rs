//! Reading an input file whole: regular files only, under a size cap, failures split by whose
//! fault they are (the user's path or the operating system).

use crate::error::{CoreError, Result};
use std::path::Path;

/// Checks that `path` names an existing regular file, the only kind of input photonlab
/// reads whole, and returns its metadata (symbolic links are followed).
///
/// A missing path, a directory, a device, a pipe or a socket is the user's mistake
/// ([`CoreError::InputPath`]); the operating system refusing to look (e.g. permission
/// denied) is [`CoreError::Io`].
///
/// ```
/// use photonlab_core::input::check_input_file;
/// use std::path::Path;
/// assert!(check_input_file(Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/infrared/flir_t420.fff"))).is_ok());
/// // A directory is not an input frame: the user's mistake.
/// assert!(check_input_file(Path::new(env!("CARGO_MANIFEST_DIR"))).unwrap_err().is_input_error());
/// ```
pub fn check_input_file(path: &Path) -> Result<std::fs::Metadata> {
    let meta = std::fs::metadata(path).map_err(|e| open_error(path, e))?;
    let ty = meta.file_type();
    if ty.is_file() {
        return Ok(meta);
    }
    let what = if ty.is_dir() {
        "is a directory, not a file"
    } else {
        special_file_kind(&ty)
    };
    Err(CoreError::input_path(path, what))
}

#[cfg(unix)]
fn special_file_kind(ty: &std::fs::FileType) -> &'static str {
    use std::os::unix::fs::FileTypeExt;
    if ty.is_fifo() {
        "is a named pipe, not a regular file (inputs are read from regular files)"
    } else if ty.is_char_device() || ty.is_block_device() {
        "is a device, not a regular file (inputs are read from regular files)"
    } else if ty.is_socket() {
        "is a socket, not a regular file (inputs are read from regular files)"
    } else {
        "is not a regular file (inputs are read from regular files)"
    }
}

#[cfg(not(unix))]
fn special_file_kind(_: &std::fs::FileType) -> &'static str {
    "is not a regular file (inputs are read from regular files)"
}

/// Classifies a failure to open or stat an input: a path that names nothing (missing, through
/// a file, a symbolic link that loops, a name too long) is the user's mistake, anything else
/// the operating system's.
pub fn open_error(path: &Path, e: std::io::Error) -> CoreError {
    if is_symlink_loop(&e) {
        return CoreError::input_path(
            path,
            "cannot be resolved: a symbolic link on it points back to itself (a loop); \
             give the path of the file itself, or fix the link",
        );
    }
    match e.kind() {
        std::io::ErrorKind::NotFound => CoreError::input_path(path, "does not exist"),
        std::io::ErrorKind::NotADirectory => CoreError::input_path(
            path,
            "does not exist (a component of the path is a file, not a directory)",
        ),
        std::io::ErrorKind::IsADirectory => {
            CoreError::input_path(path, "is a directory, not a file")
        }
        std::io::ErrorKind::InvalidFilename => CoreError::input_path(
            path,
            "is not a valid path here (a name too long for the file system)",
        ),
        _ => CoreError::io(path, e),
    }
}

/// `ELOOP`: too many levels of symbolic links. The standard library's `ErrorKind` for it
/// is not stable, so the raw code is compared (its value differs between systems).
fn is_symlink_loop(e: &std::io::Error) -> bool {
    #[cfg(any(target_os = "linux", target_os = "android"))]
    const ELOOP: Option<i32> = Some(40);
    #[cfg(any(
        target_os = "macos",
        target_os = "ios",
        target_os = "freebsd",
        target_os = "netbsd",
        target_os = "openbsd",
        target_os = "dragonfly"
    ))]
    const ELOOP: Option<i32> = Some(62);
    #[cfg(not(any(
        target_os = "linux",
        target_os = "android",
        target_os = "macos",
        target_os = "ios",
        target_os = "freebsd",
        target_os = "netbsd",
        target_os = "openbsd",
        target_os = "dragonfly"
    )))]
    const ELOOP: Option<i32> = None;
    ELOOP.is_some_and(|code| e.raw_os_error() == Some(code))
}

/// Reads a whole input file, refusing anything but a regular file (see
/// [`check_input_file`]) and more than `max_bytes` bytes.
///
/// The cap holds even when the size the file system reports is wrong (files of `/proc`
/// report 0): at most `max_bytes + 1` bytes are ever read.
///
/// ```
/// use photonlab_core::input::read_input_file;
/// let p = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/infrared/flir_t420.fff"));
/// let bytes = read_input_file(p, 10_000_000)?;
/// assert_eq!(&bytes[..4], b"FFF\0");
/// assert!(read_input_file(p, 100).is_err()); // larger than the cap
/// # Ok::<(), photonlab_core::CoreError>(())
/// ```
pub fn read_input_file(path: &Path, max_bytes: u64) -> Result<Vec<u8>> {
    use std::io::Read;
    let too_big = || {
        CoreError::Limits(format!(
            "{}: larger than the {max_bytes}-byte limit for this input",
            path.display()
        ))
    };
    let meta = check_input_file(path)?;
    if meta.len() > max_bytes {
        return Err(too_big());
    }
    let file = std::fs::File::open(path).map_err(|e| open_error(path, e))?;
    // The reported length sizes the buffer (bounded by the cap); `take` enforces the cap.
    let mut bytes = Vec::with_capacity(usize::try_from(meta.len()).unwrap_or(0));
    file.take(max_bytes.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(|e| CoreError::io(path, e))?;
    if bytes.len() as u64 > max_bytes {
        return Err(too_big());
    }
    Ok(bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[cfg(unix)]
    #[test]
    fn a_looping_symlink_is_the_users_path() {
        let d = tempfile::tempdir().expect("tempdir");
        let p = d.path().join("loop.png");
        std::os::unix::fs::symlink("loop.png", &p).expect("symlink");
        for e in [
            check_input_file(&p).expect_err("a loop"),
            read_input_file(&p, 100).expect_err("a loop"),
            read_input_file(&p.join("x.png"), 100).expect_err("a loop"),
        ] {
            assert!(e.is_input_error(), "{e}");
            assert!(e.to_string().contains("symbolic link"), "{e}");
        }
    }

    #[test]
    fn a_name_too_long_is_the_users_path() {
        let d = tempfile::tempdir().expect("tempdir");
        let e = check_input_file(&d.path().join("x".repeat(5000))).expect_err("too long");
        assert!(e.is_input_error(), "{e}");
    }
}
