//! The process-wide record of staged outputs and batch folders, the signal handler that
//! cleans them up, and the all-or-none commit that moves staged files into place.

use super::resolve::parent_of;
use photonlab_core::{CoreError, Result};
use photonlab_io::OUTPUT_MARKER;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Mutex, MutexGuard};

/// What a signal must clean up or report. Commits hold the lock while they rename, so a
/// signal never interrupts a half-done commit, and the count of a batch's finished outputs
/// it prints is the number of files in the folder.
#[derive(Default)]
pub(crate) struct Pending {
    /// Staged files and directories, removed on a signal.
    pub(crate) staged: Vec<PathBuf>,
    /// Output folders of running batches, and whether this run created them.
    pub(crate) folders: Vec<(PathBuf, bool)>,
}

static PENDING: Mutex<Pending> = Mutex::new(Pending {
    staged: Vec::new(),
    folders: Vec::new(),
});

/// Distinct staging names within the process.
static COUNTER: AtomicU64 = AtomicU64::new(0);

pub(crate) fn pending() -> MutexGuard<'static, Pending> {
    PENDING.lock().unwrap_or_else(|e| e.into_inner())
}

pub(crate) fn remove_path(p: &Path) {
    if p.is_dir() {
        let _ = std::fs::remove_dir_all(p);
    } else {
        let _ = std::fs::remove_file(p);
    }
}

/// A hidden name beside `target` that no other run or call can pick.
pub(crate) fn staging_name(target: &Path) -> PathBuf {
    let name = target
        .file_name()
        .map_or_else(|| "out".into(), |n| n.to_string_lossy().into_owned());
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.subsec_nanos());
    parent_of(target).join(format!(
        ".{name}.photonlab-{}-{n}-{nanos:08x}.tmp",
        std::process::id()
    ))
}

/// The finished outputs in a batch folder: its visible files other than the marker.
pub(crate) fn finished_outputs(dir: &Path) -> usize {
    std::fs::read_dir(dir).map_or(0, |entries| {
        entries
            .filter_map(|e| e.ok())
            .filter(|e| {
                let n = e.file_name();
                let n = n.to_string_lossy();
                !n.starts_with('.') && n != OUTPUT_MARKER
            })
            .count()
    })
}

/// What to say when a signal stops the run, after the staged files are gone.
fn interrupted_message(p: &Pending, resume: &str) -> String {
    let mut kept = Vec::new();
    for (dir, created) in &p.folders {
        let n = finished_outputs(dir);
        if n == 0 && *created {
            remove_path(dir);
        } else if n > 0 {
            kept.push(format!(
                "{n} finished output{} in {}",
                if n == 1 { "" } else { "s" },
                dir.display()
            ));
        }
    }
    if kept.is_empty() {
        "interrupted; no output was written".into()
    } else {
        format!(
            "interrupted; kept what finished ({}) and removed the file being written; {resume}",
            kept.join(", ")
        )
    }
}

/// Installs the handler that, on SIGINT, SIGTERM or SIGHUP, removes every staged output,
/// removes a batch folder this run created if nothing finished in it, prints one line saying
/// exactly what was written (`program: interrupted; …`, ending with `resume`, how to go on
/// from a partly written batch) and exits with status 130. Call once, at start-up.
///
/// ```no_run
/// photonlab_app::output::install_signal_handler("photonlab", "run again with --skip-existing to resume");
/// ```
pub fn install_signal_handler(program: &'static str, resume: &'static str) {
    // A failure to install (another handler already set) only loses the cleanup.
    let _ = ctrlc::set_handler(move || {
        let p = pending();
        for s in &p.staged {
            remove_path(s);
        }
        eprintln!("{program}: {}", interrupted_message(&p, resume));
        std::process::exit(130);
    });
}

/// One output of a plan, for [`commit_all`].
pub(crate) struct Move<'a> {
    pub(crate) name: &'static str,
    pub(crate) shown: &'a Path,
    pub(crate) target: &'a Path,
    pub(crate) staging: &'a Path,
    pub(crate) dir: bool,
}

/// Renames every staged item onto its target, moving existing targets aside first, and
/// restores everything if one step fails. A target that became something other than a
/// regular file (or, for a directory output, a directory) since it was planned is not
/// replaced.
pub(crate) fn commit_all(items: &[Move<'_>]) -> Result<()> {
    let mut done: Vec<(&Move<'_>, Option<PathBuf>)> = Vec::new();
    let mut failure: Option<(&Move<'_>, CoreError)> = None;
    for item in items {
        let backup = match std::fs::symlink_metadata(item.target) {
            Ok(m) => {
                let replaceable = if item.dir { m.is_dir() } else { m.is_file() };
                if !replaceable {
                    failure = Some((
                        item,
                        CoreError::output_path(
                            item.name,
                            item.shown,
                            "was replaced by something that is not a regular file while \
                             photonlab ran; nothing was written",
                        ),
                    ));
                    break;
                }
                let b = staging_name(item.target);
                if let Err(e) = std::fs::rename(item.target, &b) {
                    failure = Some((item, CoreError::io(item.shown, e)));
                    break;
                }
                Some(b)
            }
            Err(_) => None,
        };
        if let Err(e) = std::fs::rename(item.staging, item.target) {
            if let Some(b) = &backup {
                let _ = std::fs::rename(b, item.target);
            }
            failure = Some((item, CoreError::io(item.shown, e)));
            break;
        }
        done.push((item, backup));
    }
    if let Some((_, e)) = failure {
        for (d, backup) in done.iter().rev() {
            // Back to the staging name (removed below), the old content back in place.
            let _ = std::fs::rename(d.target, d.staging);
            if let Some(b) = backup {
                let _ = std::fs::rename(b, d.target);
            }
        }
        for i in items {
            remove_path(i.staging);
        }
        return Err(e);
    }
    for (_, backup) in done {
        if let Some(b) = backup {
            remove_path(&b);
        }
    }
    Ok(())
}
