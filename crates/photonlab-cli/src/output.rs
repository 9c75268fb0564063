//! Output files: the one place that enforces photonlab's output rules (docs/cli.md, "Errors,
//! inputs and outputs"). A command declares its inputs and outputs to an [`Outputs`] plan before it
//! computes anything, writes every output into a staging file beside its target, and
//! [`Outputs::commit`]s them together:
//!
//! - every output path is checked first: a file name with a writable extension, a parent that
//!   exists and is a writable directory (proven by creating the staging file in it);
//! - no output resolves (canonicalised, symlinks followed, hard links compared by inode) to an
//!   input, and no two outputs resolve to the same file;
//! - an output directory never contains the current directory or an input, and replaces an
//!   existing directory only if it is empty or a previous photonlab output;
//! - a command writes all its outputs or none: the commit moves any existing targets aside,
//!   renames every staged file into place and, if one rename fails, puts everything back;
//! - staged files and directories are removed on error (`Drop`) and on SIGINT, SIGTERM or
//!   SIGHUP ([`install_signal_handler`]); they are created with the process umask, like any
//!   file the user makes.

use crate::error::{CliError, CliResult};
use photonlab_core::{Image, SampleFormat};
use photonlab_io::{encode_image, OUTPUT_MARKER};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;

/// Every staged path of this process that a signal must remove. The commit holds the lock
/// while it renames, so a signal never interrupts a half-done commit.
static STAGED: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// Distinct staging names within the process.
static COUNTER: AtomicU64 = AtomicU64::new(0);

fn staged_lock() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    STAGED.lock().unwrap_or_else(|e| e.into_inner())
}

fn remove_path(p: &Path) {
    if p.is_dir() {
        let _ = std::fs::remove_dir_all(p);
    } else {
        let _ = std::fs::remove_file(p);
    }
}

/// Installs the handler that removes staged outputs on SIGINT, SIGTERM and SIGHUP and exits
/// with status 130. Call once, at start-up.
pub fn install_signal_handler() {
    // A failure to install (another handler already set) only loses the cleanup.
    let _ = ctrlc::set_handler(|| {
        let staged = staged_lock();
        for p in staged.iter() {
            remove_path(p);
        }
        eprintln!("photonlab: interrupted; no output was written");
        std::process::exit(130);
    });
}

/// File types an output flag accepts.
#[derive(Clone, Copy, Debug)]
pub enum Kind {
    /// An image: PNG, TIFF, PGM/PPM/PNM or headerless raw.
    Image,
    /// A plot: PNG or SVG.
    Plot,
    /// A table of numbers (any extension).
    Text,
    /// An animated GIF.
    Gif,
}

impl Kind {
    fn extensions(self) -> &'static [&'static str] {
        match self {
            Kind::Image => &["png", "tif", "tiff", "pgm", "ppm", "pnm", "raw", "bin"],
            Kind::Plot => &["png", "svg"],
            Kind::Text => &[],
            Kind::Gif => &["gif"],
        }
    }

    fn remedy(self) -> &'static str {
        match self {
            Kind::Image => "use .png, .tif/.tiff, .pgm/.ppm or .raw",
            Kind::Plot => "use .png or .svg",
            Kind::Text => "",
            Kind::Gif => "use .gif",
        }
    }
}

/// A planned output file.
#[derive(Clone, Copy, Debug)]
pub struct OutFile(usize);

/// A planned output directory.
#[derive(Clone, Copy, Debug)]
pub struct OutDir(usize);

#[derive(Debug)]
struct Input {
    flag: &'static str,
    shown: PathBuf,
    canonical: PathBuf,
    inode: Option<(u64, u64)>,
}

#[derive(Debug)]
struct Item {
    flag: &'static str,
    shown: PathBuf,
    /// The resolved final path (absolute, parent canonicalised, symlink target if it exists).
    target: PathBuf,
    staging: PathBuf,
    dir: bool,
}

/// The inputs and outputs of one command run (see the module documentation).
#[derive(Debug, Default)]
pub struct Outputs {
    inputs: Vec<Input>,
    items: Vec<Item>,
}

#[cfg(unix)]
fn inode(p: &Path) -> Option<(u64, u64)> {
    use std::os::unix::fs::MetadataExt;
    std::fs::metadata(p).ok().map(|m| (m.dev(), m.ino()))
}

#[cfg(not(unix))]
fn inode(_: &Path) -> Option<(u64, u64)> {
    None
}

fn parent_of(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// A user-caused failure to create a file (exit 2) or an operating-system one (exit 1).
fn create_error(flag: &str, shown: &Path, dir: &Path, e: &std::io::Error) -> CliError {
    let msg = format!(
        "{flag} {}: cannot write in {} ({e})",
        shown.display(),
        dir.display()
    );
    match e.kind() {
        std::io::ErrorKind::PermissionDenied | std::io::ErrorKind::ReadOnlyFilesystem => {
            CliError::usage(format!("{msg}; choose a directory you can write to"))
        }
        _ => CliError::Failed(msg),
    }
}

impl Outputs {
    /// An empty plan.
    pub fn new() -> Self {
        Outputs::default()
    }

    /// Declares an input file or directory (`-`, standard input, is ignored). Outputs may
    /// not resolve to it, and output directories may not contain it.
    pub fn input(&mut self, flag: &'static str, path: &Path) {
        if path == Path::new("-") {
            return;
        }
        if let Ok(canonical) = path.canonicalize() {
            self.inputs.push(Input {
                flag,
                shown: path.to_path_buf(),
                inode: inode(&canonical),
                canonical,
            });
        }
    }

    fn check_against_inputs(&self, flag: &str, shown: &Path, target: &Path) -> CliResult {
        let target_inode = inode(target);
        for i in &self.inputs {
            let same = i.canonical == target || (target_inode.is_some() && target_inode == i.inode);
            if same {
                return Err(CliError::usage(format!(
                    "{flag} {} is the input {} {}: photonlab never overwrites an input; choose \
                     another output name",
                    shown.display(),
                    i.flag,
                    i.shown.display()
                )));
            }
        }
        Ok(())
    }

    fn check_against_outputs(&self, flag: &str, shown: &Path, target: &Path) -> CliResult {
        for o in &self.items {
            let clash = o.target == target
                || (o.dir && target.starts_with(&o.target))
                || target_is_dir_containing(target, &o.target);
            if clash {
                return Err(CliError::usage(format!(
                    "{flag} {} and {} {} are the same path: give each output its own name",
                    shown.display(),
                    o.flag,
                    o.shown.display()
                )));
            }
        }
        Ok(())
    }

    fn staging_name(target: &Path) -> PathBuf {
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

    /// Resolves an output path: its parent must exist and be a directory.
    fn resolve(flag: &str, path: &Path) -> CliResult<PathBuf> {
        let Some(name) = path.file_name() else {
            // `.`, `..` or `/`: an existing directory, resolved whole.
            return path.canonicalize().map_err(|_| {
                CliError::usage(format!("{flag} {}: not a file name", path.display()))
            });
        };
        let parent = parent_of(path);
        let parent = parent.canonicalize().map_err(|_| {
            CliError::usage(format!(
                "{flag} {}: the directory {} does not exist; create it first",
                path.display(),
                parent.display()
            ))
        })?;
        if !parent.is_dir() {
            return Err(CliError::usage(format!(
                "{flag} {}: {} is not a directory",
                path.display(),
                parent.display()
            )));
        }
        let joined = parent.join(name);
        // An existing target (or symlink) resolves to the file it names.
        Ok(joined.canonicalize().unwrap_or(joined))
    }

    /// Plans an output file of `kind` for `flag`; creates its (empty) staging file.
    pub fn file(&mut self, flag: &'static str, path: &Path, kind: Kind) -> CliResult<OutFile> {
        let exts = kind.extensions();
        if !exts.is_empty() {
            let ext = path
                .extension()
                .and_then(|e| e.to_str())
                .map(str::to_ascii_lowercase)
                .unwrap_or_default();
            if !exts.contains(&ext.as_str()) {
                return Err(CliError::usage(format!(
                    "{flag} {}: cannot write {} files; {}",
                    path.display(),
                    if ext.is_empty() {
                        "extension-less".to_string()
                    } else {
                        format!(".{ext}")
                    },
                    kind.remedy()
                )));
            }
        }
        if path.is_dir() {
            return Err(CliError::usage(format!(
                "{flag} {}: is a directory; give a file name",
                path.display()
            )));
        }
        let target = Self::resolve(flag, path)?;
        self.check_against_inputs(flag, path, &target)?;
        self.check_against_outputs(flag, path, &target)?;
        let staging = Self::staging_name(&target);
        let mut staged = staged_lock();
        std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&staging)
            .map_err(|e| create_error(flag, path, parent_of(&target), &e))?;
        staged.push(staging.clone());
        drop(staged);
        self.items.push(Item {
            flag,
            shown: path.to_path_buf(),
            target,
            staging,
            dir: false,
        });
        Ok(OutFile(self.items.len() - 1))
    }

    /// Plans an output directory for `flag`; creates its (empty) staging directory.
    ///
    /// The commit replaces the directory whole, so an existing one must be empty or a previous
    /// photonlab output (it holds the marker file), and it may contain neither the current
    /// directory nor an input.
    pub fn dir(&mut self, flag: &'static str, path: &Path) -> CliResult<OutDir> {
        let target = Self::resolve(flag, path)?;
        self.check_against_inputs(flag, path, &target)?;
        if path.exists() && !path.is_dir() {
            return Err(CliError::usage(format!(
                "{flag} {}: exists and is not a directory",
                path.display()
            )));
        }
        if let Ok(cwd) = std::env::current_dir().and_then(|c| c.canonicalize()) {
            if cwd.starts_with(&target) {
                return Err(CliError::usage(format!(
                    "{flag} {}: the output directory is replaced whole and it contains the \
                     current directory; choose a new directory, e.g. {flag} out",
                    path.display()
                )));
            }
        }
        for i in &self.inputs {
            if i.canonical.starts_with(&target) {
                return Err(CliError::usage(format!(
                    "{flag} {}: the output directory is replaced whole and it contains the \
                     input {} {}; choose another output directory",
                    path.display(),
                    i.flag,
                    i.shown.display()
                )));
            }
        }
        self.check_against_outputs(flag, path, &target)?;
        if target.is_dir() && !target.join(OUTPUT_MARKER).is_file() {
            let mut entries = std::fs::read_dir(&target)
                .map_err(|e| CliError::Failed(format!("{flag} {}: {e}", path.display())))?;
            if entries.next().is_some() {
                return Err(CliError::usage(format!(
                    "{flag} {}: exists, is not empty and is not a photonlab output; the output \
                     directory is replaced whole, so choose a new one or remove it",
                    path.display()
                )));
            }
        }
        let staging = Self::staging_name(&target);
        let mut staged = staged_lock();
        std::fs::create_dir(&staging)
            .map_err(|e| create_error(flag, path, parent_of(&target), &e))?;
        staged.push(staging.clone());
        drop(staged);
        self.items.push(Item {
            flag,
            shown: path.to_path_buf(),
            target,
            staging,
            dir: true,
        });
        Ok(OutDir(self.items.len() - 1))
    }

    /// The staging path of a planned file, for writers that need a path.
    pub fn staging(&self, f: OutFile) -> &Path {
        &self.items[f.0].staging
    }

    /// The staging directory of a planned output directory: write its files here.
    pub fn dir_path(&self, d: OutDir) -> &Path {
        &self.items[d.0].staging
    }

    /// Writes `bytes` as the content of a planned file.
    pub fn write(&self, f: OutFile, bytes: &[u8]) -> CliResult {
        let item = &self.items[f.0];
        let fail = |e: std::io::Error| {
            CliError::Failed(format!(
                "{} {}: cannot write: {e}",
                item.flag,
                item.shown.display()
            ))
        };
        let mut file = std::fs::OpenOptions::new()
            .write(true)
            .truncate(true)
            .open(&item.staging)
            .map_err(fail)?;
        file.write_all(bytes).map_err(fail)?;
        file.flush().map_err(fail)
    }

    /// Encodes `image` as `format` in the file type of the planned file's extension.
    pub fn write_image(&self, f: OutFile, image: &Image, format: SampleFormat) -> CliResult {
        let item = &self.items[f.0];
        let bytes = encode_image(&item.shown, image, format)?;
        self.write(f, &bytes)
    }

    /// Moves every planned output into place, all or none.
    pub fn commit(mut self) -> CliResult {
        let mut staged = staged_lock();
        for item in self.items.iter().filter(|i| i.dir) {
            let marker = item.staging.join(OUTPUT_MARKER);
            std::fs::write(
                &marker,
                b"Written by photonlab: the next run with this output directory replaces it whole.\n",
            )
            .map_err(|e| CliError::Failed(format!("{}: {e}", marker.display())))?;
        }
        let result = commit_all(&self.items);
        // Committed or rolled back: the staging paths no longer hold pending outputs.
        let mine: Vec<PathBuf> = self.items.iter().map(|i| i.staging.clone()).collect();
        staged.retain(|p| !mine.contains(p));
        drop(staged);
        if result.is_ok() {
            self.items.clear();
        }
        result
    }
}

fn target_is_dir_containing(target: &Path, other: &Path) -> bool {
    other.starts_with(target) && target != other && target.is_dir()
}

/// Renames every staged item onto its target, moving existing targets aside first, and
/// restores everything if one step fails.
fn commit_all(items: &[Item]) -> CliResult {
    // (target, backup of the previous content) for each item moved so far.
    let mut done: Vec<(&Item, Option<PathBuf>)> = Vec::new();
    let mut failure = None;
    for item in items {
        let backup = if item.target.exists() {
            let b = Outputs::staging_name(&item.target);
            if let Err(e) = std::fs::rename(&item.target, &b) {
                failure = Some((item, e));
                break;
            }
            Some(b)
        } else {
            None
        };
        if let Err(e) = std::fs::rename(&item.staging, &item.target) {
            if let Some(b) = &backup {
                let _ = std::fs::rename(b, &item.target);
            }
            failure = Some((item, e));
            break;
        }
        done.push((item, backup));
    }
    if let Some((item, e)) = failure {
        for (d, backup) in done.iter().rev() {
            // Back to the staging name (so Drop removes it), the old content back in place.
            let _ = std::fs::rename(&d.target, &d.staging);
            if let Some(b) = backup {
                let _ = std::fs::rename(b, &d.target);
            }
        }
        for i in items {
            remove_path(&i.staging);
        }
        return Err(CliError::Failed(format!(
            "{} {}: cannot move the output into place ({e}); nothing was written",
            item.flag,
            item.shown.display()
        )));
    }
    for (_, backup) in done {
        if let Some(b) = backup {
            remove_path(&b);
        }
    }
    Ok(())
}

impl Drop for Outputs {
    fn drop(&mut self) {
        if self.items.is_empty() {
            return;
        }
        let mut staged = staged_lock();
        for item in &self.items {
            remove_path(&item.staging);
            staged.retain(|p| p != &item.staging);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn outputs_appear_together_and_only_on_commit() {
        let d = tempfile::tempdir().unwrap();
        let a = d.path().join("a.png");
        let b = d.path().join("b.csv");
        let mut o = Outputs::new();
        let fa = o.file("--out", &a, Kind::Image).unwrap();
        let fb = o.file("--csv", &b, Kind::Text).unwrap();
        o.write(fa, b"1").unwrap();
        o.write(fb, b"2").unwrap();
        assert!(!a.exists() && !b.exists());
        o.commit().unwrap();
        assert_eq!(std::fs::read(&a).unwrap(), b"1");
        assert_eq!(std::fs::read(&b).unwrap(), b"2");
        assert_eq!(std::fs::read_dir(d.path()).unwrap().count(), 2);
    }

    #[test]
    fn a_dropped_plan_leaves_nothing() {
        let d = tempfile::tempdir().unwrap();
        {
            let mut o = Outputs::new();
            let f = o
                .file("--out", &d.path().join("a.png"), Kind::Image)
                .unwrap();
            o.write(f, b"1").unwrap();
            o.dir("--dir", &d.path().join("sim")).unwrap();
        }
        assert_eq!(std::fs::read_dir(d.path()).unwrap().count(), 0);
        // The registry the signal handler cleans is process-wide and other tests run in
        // parallel: none of this plan's temporaries may be left in it.
        let root = d.path().canonicalize().unwrap();
        assert!(!staged_lock()
            .iter()
            .any(|p| p.starts_with(&root) || p.starts_with(d.path())));
    }

    #[test]
    fn outputs_never_resolve_to_inputs_or_each_other() {
        let d = tempfile::tempdir().unwrap();
        let input = d.path().join("in.png");
        std::fs::write(&input, b"x").unwrap();
        let link = d.path().join("link.png");
        #[cfg(unix)]
        std::os::unix::fs::symlink(&input, &link).unwrap();
        let hard = d.path().join("hard.png");
        std::fs::hard_link(&input, &hard).unwrap();
        let mut o = Outputs::new();
        o.input("--input", &input);
        for p in [&input, &link, &hard] {
            let e = o.file("--out", p, Kind::Image).unwrap_err();
            assert!(e.to_string().contains("never overwrites an input"), "{e}");
        }
        let dotted = d.path().join(".").join("in.png");
        assert!(o.file("--out", &dotted, Kind::Image).is_err());
        o.file("--out", &d.path().join("x.png"), Kind::Image)
            .unwrap();
        let e = o
            .file("--display", &d.path().join("x.png"), Kind::Image)
            .unwrap_err();
        assert!(e.to_string().contains("same path"), "{e}");
        // An output directory may not contain an input.
        let e = o.dir("--out", d.path()).unwrap_err();
        assert!(e.to_string().contains("contains the input"), "{e}");
        assert_eq!(std::fs::read(&input).unwrap(), b"x");
    }

    #[test]
    fn bad_paths_are_refused_before_anything_is_written() {
        let d = tempfile::tempdir().unwrap();
        let mut o = Outputs::new();
        let e = o
            .file("--plot", &d.path().join("p.xyz"), Kind::Plot)
            .unwrap_err();
        assert!(e.to_string().contains("use .png or .svg"), "{e}");
        let e = o
            .file("--out", Path::new("/nonexistent/x.png"), Kind::Image)
            .unwrap_err();
        assert!(e.to_string().contains("does not exist"), "{e}");
        assert_eq!(e.exit_code(), 2);
        let e = o.file("--out", d.path(), Kind::Text).unwrap_err();
        assert!(e.to_string().contains("is a directory"), "{e}");
        assert_eq!(std::fs::read_dir(d.path()).unwrap().count(), 0);
    }

    #[test]
    fn a_failed_commit_restores_every_previous_file() {
        let d = tempfile::tempdir().unwrap();
        let a = d.path().join("a.txt");
        std::fs::write(&a, b"old").unwrap();
        let b = d.path().join("b.txt");
        let mut o = Outputs::new();
        let fa = o.file("--a", &a, Kind::Text).unwrap();
        let fb = o.file("--b", &b, Kind::Text).unwrap();
        o.write(fa, b"new").unwrap();
        o.write(fb, b"new").unwrap();
        // Make the second rename fail: its staging file disappears.
        std::fs::remove_file(o.staging(fb)).unwrap();
        assert!(o.commit().is_err());
        assert_eq!(std::fs::read(&a).unwrap(), b"old");
        assert!(!b.exists());
        let names: Vec<_> = std::fs::read_dir(d.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from("a.txt")]);
    }

    #[test]
    fn output_directories_replace_only_photonlab_outputs() {
        let d = tempfile::tempdir().unwrap();
        let out = d.path().join("sim");
        let mut o = Outputs::new();
        let od = o.dir("--out", &out).unwrap();
        std::fs::write(o.dir_path(od).join("r.json"), b"{}").unwrap();
        o.commit().unwrap();
        assert!(out.join(OUTPUT_MARKER).is_file());
        let mut o = Outputs::new();
        let od = o.dir("--out", &out).unwrap();
        std::fs::write(o.dir_path(od).join("s.json"), b"{}").unwrap();
        o.commit().unwrap();
        assert!(!out.join("r.json").exists() && out.join("s.json").exists());
        let foreign = d.path().join("home");
        std::fs::create_dir(&foreign).unwrap();
        std::fs::write(foreign.join("thesis.tex"), b"keep").unwrap();
        let e = Outputs::new().dir("--out", &foreign).unwrap_err();
        assert!(e.to_string().contains("not a photonlab output"), "{e}");
    }
}
