//! Output files and folders: the one place that enforces photonlab's output rules for every
//! front end (docs/cli.md, "Errors, inputs and outputs"). A run declares its inputs and
//! outputs to an [`Outputs`] plan before it computes anything, writes every output into a
//! staging file beside its target and [`Outputs::commit`]s them together; a batch's folder is
//! an [`OutputFolder`]. Refusals are [`CoreError::OutputPath`]s naming the parameter.
//!
//! - an output is a regular file or a new name, never a device, pipe, socket or directory,
//!   and never (by path, symbolic link, dangling or not, or hard link) an input or another
//!   output;
//! - an output directory never contains the current directory or an input, and replaces or
//!   receives into an existing directory only if it is empty or a previous photonlab output;
//! - all outputs or none: the commit moves existing targets aside, renames every staged file
//!   into place and puts everything back if one rename fails;
//! - staged files are removed on error (`Drop`) and on SIGINT, SIGTERM or SIGHUP
//!   ([`install_signal_handler`]); they are created with the process umask.

mod commit;
mod folder;
mod resolve;
#[cfg(test)]
mod tests;

pub use commit::install_signal_handler;
pub use folder::OutputFolder;
pub(crate) use resolve::inode;

use commit::{commit_all, pending, remove_path, staging_name, Move};
use photonlab_core::{CoreError, Image, Result, SampleFormat};
use photonlab_io::{encode_image, OUTPUT_MARKER};
use resolve::{check_file_target, create_error, parent_of, resolve};
use std::io::Write;
use std::path::{Path, PathBuf};

/// File types an output parameter accepts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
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

/// A planned output of either kind, for writers that take both: a file, or a directory
/// (a Zarr store, `.zarr`, is a directory).
#[derive(Clone, Copy, Debug)]
pub enum Planned {
    /// A planned file.
    File(OutFile),
    /// A planned directory.
    Dir(OutDir),
}

impl From<OutFile> for Planned {
    fn from(f: OutFile) -> Self {
        Planned::File(f)
    }
}

impl From<OutDir> for Planned {
    fn from(d: OutDir) -> Self {
        Planned::Dir(d)
    }
}

#[derive(Debug)]
struct Input {
    name: &'static str,
    shown: PathBuf,
    canonical: PathBuf,
    inode: Option<(u64, u64)>,
}

#[derive(Debug)]
struct Item {
    name: &'static str,
    shown: PathBuf,
    /// The resolved final path (see [`resolve`]).
    target: PathBuf,
    staging: PathBuf,
    dir: bool,
}

/// The inputs and outputs of one run (see the module documentation). Parameters are named
/// as the library names them (`out`, `display`); a front end shows them as its flags.
///
/// ```
/// use photonlab_app::output::{Kind, Outputs};
/// let d = tempfile::tempdir()?;
/// let input = d.path().join("in.png");
/// std::fs::write(&input, b"x")?;
/// let mut plan = Outputs::new();
/// plan.input("input", &input);
/// assert!(plan.file("out", &input, Kind::Image).is_err()); // never an input
/// let f = plan.file("out", &d.path().join("out.png"), Kind::Image)?;
/// plan.write(f, b"bytes")?;
/// assert!(!d.path().join("out.png").exists()); // nothing before the commit
/// plan.commit()?;
/// assert_eq!(std::fs::read(d.path().join("out.png"))?, b"bytes");
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Default)]
pub struct Outputs {
    inputs: Vec<Input>,
    items: Vec<Item>,
}

impl Outputs {
    /// An empty plan.
    pub fn new() -> Self {
        Outputs::default()
    }

    /// Declares an input file or directory (`-`, standard input, is ignored). Outputs may
    /// not resolve to it, and output directories may not contain it.
    pub fn input(&mut self, name: &'static str, path: &Path) {
        if path == Path::new("-") {
            return;
        }
        if let Ok(canonical) = path.canonicalize() {
            self.inputs.push(Input {
                name,
                shown: path.to_path_buf(),
                inode: inode(&canonical),
                canonical,
            });
        }
    }

    fn check_against_inputs(&self, name: &'static str, shown: &Path, target: &Path) -> Result<()> {
        let target_inode = inode(target);
        for i in &self.inputs {
            if i.canonical == target || (target_inode.is_some() && target_inode == i.inode) {
                return Err(CoreError::output_path(
                    name,
                    shown,
                    format!(
                        "is the input `{}` {}: photonlab never overwrites an input; choose \
                         another output name",
                        i.name,
                        i.shown.display()
                    ),
                ));
            }
        }
        Ok(())
    }

    fn check_against_outputs(&self, name: &'static str, shown: &Path, target: &Path) -> Result<()> {
        for o in &self.items {
            let clash = o.target == target
                || (o.dir && target.starts_with(&o.target))
                || (o.target.starts_with(target) && target != o.target && target.is_dir());
            if clash {
                return Err(CoreError::output_path(
                    name,
                    shown,
                    format!(
                        "is the same path as `{}` {}: give each output its own name",
                        o.name,
                        o.shown.display()
                    ),
                ));
            }
        }
        Ok(())
    }

    fn stage(
        &mut self,
        name: &'static str,
        path: &Path,
        target: PathBuf,
        dir: bool,
    ) -> Result<usize> {
        let staging = staging_name(&target);
        let mut p = pending();
        let made = if dir {
            std::fs::create_dir(&staging)
        } else {
            std::fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(&staging)
                .map(drop)
        };
        made.map_err(|e| create_error(name, path, parent_of(&target), e))?;
        p.staged.push(staging.clone());
        drop(p);
        self.items.push(Item {
            name,
            shown: path.to_path_buf(),
            target,
            staging,
            dir,
        });
        Ok(self.items.len() - 1)
    }

    /// Plans an output file of `kind` for parameter `name`; creates its (empty) staging file.
    pub fn file(&mut self, name: &'static str, path: &Path, kind: Kind) -> Result<OutFile> {
        let exts = kind.extensions();
        if !exts.is_empty() {
            let ext = path
                .extension()
                .and_then(|e| e.to_str())
                .map(str::to_ascii_lowercase)
                .unwrap_or_default();
            if !exts.contains(&ext.as_str()) {
                let what = if ext.is_empty() {
                    "extension-less".to_string()
                } else {
                    format!(".{ext}")
                };
                return Err(CoreError::output_path(
                    name,
                    path,
                    format!("cannot write {what} files; {}", kind.remedy()),
                ));
            }
        }
        if path.is_dir() {
            return Err(CoreError::output_path(
                name,
                path,
                "is a directory; give a file name",
            ));
        }
        let target = resolve(name, path)?;
        check_file_target(name, path, &target)?;
        self.check_against_inputs(name, path, &target)?;
        self.check_against_outputs(name, path, &target)?;
        self.stage(name, path, target, false).map(OutFile)
    }

    /// Plans an output directory for parameter `name`; creates its (empty) staging directory.
    ///
    /// The commit replaces the directory whole, so an existing one must be empty or a previous
    /// photonlab output (it holds the marker file), and it may contain neither the current
    /// directory nor an input.
    pub fn dir(&mut self, name: &'static str, path: &Path) -> Result<OutDir> {
        let target = resolve(name, path)?;
        self.check_against_inputs(name, path, &target)?;
        if let Ok(m) = std::fs::metadata(&target) {
            if !m.is_dir() {
                return Err(CoreError::output_path(
                    name,
                    path,
                    "exists and is not a directory",
                ));
            }
        }
        let refuse = |reason: String| Err(CoreError::output_path(name, path, reason));
        if let Ok(cwd) = std::env::current_dir().and_then(|c| c.canonicalize()) {
            if cwd.starts_with(&target) {
                return refuse(format!(
                    "the output directory is replaced whole and it contains the current \
                     directory; choose a new directory, e.g. `{name}` out"
                ));
            }
        }
        for i in &self.inputs {
            if i.canonical.starts_with(&target) {
                return refuse(format!(
                    "the output directory is replaced whole and it contains the input `{}` {}; \
                     choose another output directory",
                    i.name,
                    i.shown.display()
                ));
            }
        }
        self.check_against_outputs(name, path, &target)?;
        if target.is_dir()
            && !folder::is_empty_or_marked(&target).map_err(|e| CoreError::io(path, e))?
        {
            return refuse(
                "exists, is not empty and is not a photonlab output; the output directory is \
                 replaced whole, so choose a new one or remove it"
                    .into(),
            );
        }
        self.stage(name, path, target, true).map(OutDir)
    }

    /// Plans `path` for parameter `name`: a Zarr store (`.zarr`) by the directory rules of
    /// [`Outputs::dir`] (an existing store is replaced only if it is empty or a previous
    /// photonlab output), anything else as a file of `kind`.
    ///
    /// ```
    /// use photonlab_app::output::{Kind, Outputs, Planned};
    /// let d = tempfile::tempdir()?;
    /// let user = d.path().join("user.zarr");
    /// std::fs::create_dir(&user)?;
    /// std::fs::write(user.join("zarr.json"), b"{}")?;
    /// let mut plan = Outputs::new();
    /// assert!(plan.file_or_store("out", &user, Kind::Image).is_err()); // a user's store
    /// let new = plan.file_or_store("out", &d.path().join("t.zarr"), Kind::Image)?;
    /// assert!(matches!(new, Planned::Dir(_)) && plan.staged(new).is_dir());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn file_or_store(
        &mut self,
        name: &'static str,
        path: &Path,
        kind: Kind,
    ) -> Result<Planned> {
        if photonlab_io::stream::is_zarr(path) {
            self.dir(name, path).map(Planned::Dir)
        } else {
            self.file(name, path, kind).map(Planned::File)
        }
    }

    /// The staging path of a planned file or directory: where its writer writes.
    pub fn staged(&self, p: Planned) -> &Path {
        match p {
            Planned::File(f) => self.staging(f),
            Planned::Dir(d) => self.dir_path(d),
        }
    }

    /// The path of a planned file or directory as it was given.
    pub fn shown(&self, p: Planned) -> &Path {
        match p {
            Planned::File(OutFile(i)) | Planned::Dir(OutDir(i)) => &self.items[i].shown,
        }
    }

    /// The staging path of a planned file, for writers that need a path.
    pub fn staging(&self, f: OutFile) -> &Path {
        &self.items[f.0].staging
    }

    /// The path of a planned file as it was given (it names the file type).
    pub fn target(&self, f: OutFile) -> &Path {
        &self.items[f.0].shown
    }

    /// The staging directory of a planned output directory: write its files here.
    pub fn dir_path(&self, d: OutDir) -> &Path {
        &self.items[d.0].staging
    }

    /// Writes `bytes` as the content of a planned file.
    pub fn write(&self, f: OutFile, bytes: &[u8]) -> Result<()> {
        let item = &self.items[f.0];
        let fail = |e: std::io::Error| CoreError::io(&item.shown, e);
        let mut file = std::fs::OpenOptions::new()
            .write(true)
            .truncate(true)
            .open(&item.staging)
            .map_err(fail)?;
        file.write_all(bytes).map_err(fail)?;
        file.flush().map_err(fail)
    }

    /// Encodes `image` as `format` in the file type of the planned file's extension.
    pub fn write_image(&self, f: OutFile, image: &Image, format: SampleFormat) -> Result<()> {
        let bytes = encode_image(&self.items[f.0].shown, image, format)?;
        self.write(f, &bytes)
    }

    /// Moves every planned output into place, all or none.
    pub fn commit(mut self) -> Result<()> {
        let mut p = pending();
        for item in self.items.iter().filter(|i| i.dir) {
            let marker = item.staging.join(OUTPUT_MARKER);
            std::fs::write(&marker, folder::MARKER_TEXT).map_err(|e| CoreError::io(&marker, e))?;
        }
        let moves: Vec<Move<'_>> = self
            .items
            .iter()
            .map(|i| Move {
                name: i.name,
                shown: &i.shown,
                target: &i.target,
                staging: &i.staging,
                dir: i.dir,
            })
            .collect();
        let result = commit_all(&moves);
        // Committed or rolled back: the staging paths no longer hold pending outputs.
        let mine: Vec<PathBuf> = self.items.iter().map(|i| i.staging.clone()).collect();
        p.staged.retain(|s| !mine.contains(s));
        drop(p);
        if result.is_ok() {
            self.items.clear();
        }
        result
    }
}

impl Drop for Outputs {
    fn drop(&mut self) {
        if self.items.is_empty() {
            return;
        }
        let mut p = pending();
        for item in &self.items {
            remove_path(&item.staging);
            p.staged.retain(|s| s != &item.staging);
        }
    }
}
