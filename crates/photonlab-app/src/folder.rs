//! Batch processing of a folder of files: which inputs a directory or a file-name pattern
//! names ([`collect_inputs`]), where each result goes ([`plan_batch`]), and a parallel runner
//! generic over the per-file work ([`run_batch`]).
//!
//! The runner knows nothing about images or corrections: a front end (the CLI, the Python
//! package) passes a closure `input, output -> result`. Files are independent, so the
//! results are those of processing them one by one whatever the number of workers; the
//! runner only schedules them, keeps going when one fails, and reports every file in input
//! order.

use crate::output::{inode, OutputFolder};
use photonlab_core::error::{CoreError, Result};
use rayon::prelude::*;
use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// True when `text` holds a wildcard of [`collect_inputs`] patterns (`*`, `?`).
///
/// ```
/// assert!(photonlab_app::folder::has_wildcard("frames/*.fff"));
/// assert!(!photonlab_app::folder::has_wildcard("frames/a.fff"));
/// ```
pub fn has_wildcard(text: &str) -> bool {
    text.contains(['*', '?'])
}

/// Matches a file name against a pattern where `*` is any run of characters and `?` any
/// one character (no `/`: patterns name files of one directory).
///
/// ```
/// use photonlab_app::folder::name_matches;
/// assert!(name_matches("*.fff", "t420.fff"));
/// assert!(name_matches("frame_??.png", "frame_07.png"));
/// assert!(!name_matches("*.fff", "t420.fff.bak"));
/// ```
pub fn name_matches(pattern: &str, name: &str) -> bool {
    let p: Vec<char> = pattern.chars().collect();
    let n: Vec<char> = name.chars().collect();
    // Iterative wildcard matching with one backtrack point (the last `*`): linear in
    // practice, never exponential.
    let (mut i, mut j) = (0usize, 0usize);
    let mut star: Option<(usize, usize)> = None;
    while j < n.len() {
        if i < p.len() && (p[i] == '?' || p[i] == n[j]) {
            i += 1;
            j += 1;
        } else if i < p.len() && p[i] == '*' {
            star = Some((i, j));
            i += 1;
        } else if let Some((si, sj)) = star {
            i = si + 1;
            j = sj + 1;
            star = Some((si, sj + 1));
        } else {
            return false;
        }
    }
    while i < p.len() && p[i] == '*' {
        i += 1;
    }
    i == p.len()
}

fn lower_extension(path: &Path) -> Option<String> {
    path.extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
}

/// The input files a batch names: every regular file of the directory `input` whose
/// extension is one of `extensions` (lower case, without the dot), or, when the last
/// component of `input` holds `*` or `?`, the files of its directory matching that pattern
/// (and one of `extensions`). Hidden files (`.name`) are left out; sub-directories are not
/// searched. Sorted by path, so the order never depends on the file system.
///
/// ```
/// use photonlab_app::folder::collect_inputs;
/// let d = tempfile::tempdir()?;
/// for n in ["b.png", "a.png", "notes.txt", ".hidden.png"] {
///     std::fs::write(d.path().join(n), b"x")?;
/// }
/// let all = collect_inputs(d.path(), &["png"])?;
/// assert_eq!(all, vec![d.path().join("a.png"), d.path().join("b.png")]);
/// let some = collect_inputs(&d.path().join("b*"), &["png"])?;
/// assert_eq!(some, vec![d.path().join("b.png")]);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn collect_inputs(input: &Path, extensions: &[&str]) -> Result<Vec<PathBuf>> {
    let name = input
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let (dir, pattern) = if has_wildcard(&name) {
        let dir = match input.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        (dir, Some(name))
    } else {
        (input.to_path_buf(), None)
    };
    if has_wildcard(&dir.to_string_lossy()) {
        return Err(CoreError::param(
            "input",
            format!(
                "{}: only the file name may hold * or ?, not the directory",
                input.display()
            ),
        ));
    }
    // A missing or looping directory is the user's path, like a missing file.
    let meta = std::fs::metadata(&dir).map_err(|e| photonlab_core::input::open_error(&dir, e))?;
    if !meta.is_dir() {
        return Err(CoreError::input_path(&dir, "is not a directory"));
    }
    let entries = std::fs::read_dir(&dir).map_err(|e| CoreError::io(&dir, e))?;
    let mut found = Vec::new();
    for entry in entries {
        let entry = entry.map_err(|e| CoreError::io(&dir, e))?;
        let file_name = entry.file_name().to_string_lossy().into_owned();
        if file_name.starts_with('.') {
            continue;
        }
        let path = entry.path();
        if !path.is_file() {
            continue;
        }
        if let Some(p) = &pattern {
            if !name_matches(p, &file_name) {
                continue;
            }
        }
        if lower_extension(&path).is_some_and(|e| extensions.contains(&e.as_str())) {
            found.push(path);
        }
    }
    found.sort();
    if found.is_empty() {
        return Err(CoreError::input_path(
            input,
            format!(
                "names no input file (looked for .{} files)",
                extensions.join(", .")
            ),
        ));
    }
    Ok(found)
}

/// The extensions photonlab writes images in; a batch writes other inputs (`.fff`, `.jpg`,
/// `.img`) as TIFF.
pub const WRITABLE: [&str; 6] = ["png", "tif", "tiff", "pgm", "ppm", "pnm"];

/// The image inputs a batch of corrections collects from a directory.
pub const IMAGE_INPUTS: [&str; 10] = [
    "png", "tif", "tiff", "pgm", "ppm", "pnm", "fff", "img", "jpg", "jpeg",
];

/// The FLIR frames a batch collects when it writes temperatures of corrected counts (one
/// frame with its calibration: `.fff` and radiometric `.jpg`).
pub const RADIOMETRIC_INPUTS: [&str; 3] = ["fff", "jpg", "jpeg"];

/// The output file types a batch may be asked for (`format`).
pub const OUTPUT_FORMATS: [&str; 7] = ["png", "tif", "tiff", "pgm", "ppm", "pnm", "raw"];

/// Checks and normalises a batch's output `format` (`"PNG"`, `".tiff"` → `png`, `tiff`):
/// one of [`OUTPUT_FORMATS`]; with `float_only` (temperatures, float32 samples), TIFF or raw.
///
/// ```
/// use photonlab_app::folder::parse_format;
/// assert_eq!(parse_format(".TIF", false)?, "tif");
/// assert!(parse_format("bmp", false).is_err());
/// assert!(parse_format("png", true).is_err()); // PNG holds integers, temperatures are floats
/// # Ok::<(), photonlab_core::CoreError>(())
/// ```
pub fn parse_format(format: &str, float_only: bool) -> Result<String> {
    let e = format.trim().trim_start_matches('.').to_ascii_lowercase();
    if !OUTPUT_FORMATS.contains(&e.as_str()) {
        return Err(CoreError::param(
            "format",
            format!("{format:?}: expected png, tiff, pgm, ppm or raw"),
        ));
    }
    if float_only && !matches!(e.as_str(), "tif" | "tiff" | "raw") {
        return Err(CoreError::param(
            "format",
            format!("{format:?}: temperatures are float32; use tiff or raw"),
        ));
    }
    Ok(e)
}

/// The output extension of `input` in a batch: `format` when given, else `fixed` when given
/// (e.g. `tiff` for temperatures), else the input's own when photonlab writes it
/// ([`WRITABLE`]), else `tiff`.
///
/// ```
/// use photonlab_app::folder::output_extension;
/// use std::path::Path;
/// assert_eq!(output_extension(Path::new("a.PNG"), None, None), "png");
/// assert_eq!(output_extension(Path::new("a.fff"), None, None), "tiff");
/// assert_eq!(output_extension(Path::new("a.png"), Some("raw"), Some("tiff")), "raw");
/// ```
pub fn output_extension(input: &Path, format: Option<&str>, fixed: Option<&str>) -> String {
    if let Some(f) = format.or(fixed) {
        return f.to_string();
    }
    match lower_extension(input) {
        Some(e) if WRITABLE.contains(&e.as_str()) => e,
        _ => "tiff".into(),
    }
}

/// Plans a batch into the folder `out` before any work: checks the folder
/// ([`OutputFolder::plan`]: new, empty or a previous photonlab output), names every output
/// ([`plan_batch`]), then creates and marks the folder. A refused batch creates nothing; the
/// folder is removed again when the returned [`OutputFolder`] is dropped with no output in it.
///
/// ```
/// use photonlab_app::folder::prepare_batch;
/// let d = tempfile::tempdir()?;
/// let input = d.path().join("a.png");
/// std::fs::write(&input, b"x")?;
/// let (folder, plan) = prepare_batch(&[input], &d.path().join("results"), |_| "tiff".into())?;
/// assert!(folder.path().is_dir());
/// assert!(plan[0].output.ends_with("results/a.tiff"));
/// assert!(prepare_batch(&[], &d.path().join("no/such/dir"), |_| "tiff".into()).is_err());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn prepare_batch(
    inputs: &[PathBuf],
    out: &Path,
    extension: impl Fn(&Path) -> String,
) -> Result<(OutputFolder, Vec<BatchItem>)> {
    // The naming checks first: an `out` that is the input folder is refused as such.
    let plan = plan_batch(inputs, out, extension)?;
    let mut folder = OutputFolder::plan("out", out)?;
    folder.create()?;
    Ok((folder, plan))
}

/// Reads one input image of a batch in its own sample format (what `photonlab nuc --input`
/// reads: PNG/TIFF/PNM, FLIR counts of `.fff` and radiometric `.jpg`, MegaWave `.img`), and
/// refuses non-finite samples (NaN or infinite floats), which no correction defines.
///
/// ```
/// use photonlab_app::folder::read_frame;
/// use photonlab_core::SampleFormat;
/// let t420 = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/infrared/flir_t420.fff");
/// let f = read_frame(t420.as_ref())?;
/// assert_eq!((f.image.width(), f.format), (320, SampleFormat::U16)); // raw counts, depth kept
/// # Ok::<(), photonlab_core::CoreError>(())
/// ```
pub fn read_frame(input: &Path) -> Result<photonlab_io::Loaded> {
    let loaded = photonlab_io::read_image(input)?;
    loaded.image.check_finite()?;
    Ok(loaded)
}

/// One file of a batch: where it is read and where its result goes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BatchItem {
    /// The input file.
    pub input: PathBuf,
    /// The output file: `out_dir/<input stem>.<extension>`.
    pub output: PathBuf,
}

/// The outputs of `inputs` in `out_dir`, each named after its input with the extension
/// `extension(input)` (e.g. the input's own, or `tiff` for formats photonlab reads but does
/// not write). Refused before anything runs: an output that is an input, by path or as a
/// hard link to it (photonlab never overwrites an input), and two inputs whose outputs
/// coincide (`a.png`, `a.tif` → `a.tiff`).
///
/// ```
/// use photonlab_app::folder::plan_batch;
/// use std::path::{Path, PathBuf};
/// let inputs = vec![PathBuf::from("in/a.png"), PathBuf::from("in/b.fff")];
/// let plan = plan_batch(&inputs, Path::new("out"), |p| {
///     if p.extension().is_some_and(|e| e == "png") { "png".into() } else { "tiff".into() }
/// })?;
/// assert_eq!(plan[1].output, PathBuf::from("out/b.tiff"));
/// let clash = vec![PathBuf::from("in/a.png"), PathBuf::from("in/a.tif")];
/// assert!(plan_batch(&clash, Path::new("out"), |_| "tiff".into()).is_err());
/// assert!(plan_batch(&inputs, Path::new("in"), |_| "png".into()).is_err());
/// # Ok::<(), photonlab_core::CoreError>(())
/// ```
pub fn plan_batch(
    inputs: &[PathBuf],
    out_dir: &Path,
    extension: impl Fn(&Path) -> String,
) -> Result<Vec<BatchItem>> {
    let canonical = |p: &Path| -> PathBuf {
        if let Ok(c) = p.canonicalize() {
            return c;
        }
        // Not there yet: resolve the directory and keep the name.
        match (p.parent(), p.file_name()) {
            (Some(d), Some(n)) => {
                let d = if d.as_os_str().is_empty() {
                    Path::new(".")
                } else {
                    d
                };
                d.canonicalize()
                    .map_or_else(|_| p.to_path_buf(), |d| d.join(n))
            }
            _ => p.to_path_buf(),
        }
    };
    let input_set: HashMap<PathBuf, &PathBuf> = inputs.iter().map(|p| (canonical(p), p)).collect();
    // An existing output that is a hard link to an input is that input under another name.
    let input_inodes: HashMap<(u64, u64), &PathBuf> = inputs
        .iter()
        .filter_map(|p| inode(p).map(|i| (i, p)))
        .collect();
    let mut seen: HashMap<PathBuf, &PathBuf> = HashMap::new();
    let mut plan = Vec::with_capacity(inputs.len());
    for input in inputs {
        let stem = input.file_stem().ok_or_else(|| {
            CoreError::input_path(input, "has no file name to name its output after")
        })?;
        let mut name = stem.to_os_string();
        name.push(".");
        name.push(extension(input));
        let output = out_dir.join(name);
        let key = canonical(&output);
        if let Some(i) = input_set.get(&key) {
            return Err(CoreError::param(
                "out",
                format!(
                    "the output {} of {} is the input {}: photonlab never overwrites an input; \
                     choose another output directory",
                    output.display(),
                    input.display(),
                    i.display()
                ),
            ));
        }
        if let Some(i) = inode(&output).and_then(|n| input_inodes.get(&n)) {
            return Err(CoreError::param(
                "out",
                format!(
                    "the output {} of {} is a hard link to the input {}: photonlab never \
                     overwrites an input; remove the link or choose another output directory",
                    output.display(),
                    input.display(),
                    i.display()
                ),
            ));
        }
        if let Some(other) = seen.insert(key, input) {
            return Err(CoreError::param(
                "out",
                format!(
                    "{} and {} would both be written to {}; give the batch another output format \
                     or process them apart",
                    other.display(),
                    input.display(),
                    output.display()
                ),
            ));
        }
        plan.push(BatchItem {
            input: input.clone(),
            output,
        });
    }
    Ok(plan)
}

/// What became of one file.
#[derive(Clone, Debug, PartialEq)]
pub enum Outcome<R, E> {
    /// Processed: the closure's result.
    Done(R),
    /// Left alone: the output already existed and `skip_existing` was set.
    Skipped,
    /// The closure failed; the batch went on.
    Failed(E),
}

/// One file's report.
#[derive(Clone, Debug, PartialEq)]
pub struct FileReport<R, E> {
    /// Position of the file in the plan (input order).
    pub index: usize,
    /// The file.
    pub item: BatchItem,
    /// What became of it.
    pub outcome: Outcome<R, E>,
}

/// The counts of a finished batch.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct BatchSummary {
    /// Files processed.
    pub done: usize,
    /// Files skipped because their output existed.
    pub skipped: usize,
    /// Files that failed.
    pub failed: usize,
}

impl BatchSummary {
    /// The summary of `reports`.
    ///
    /// ```
    /// use photonlab_app::folder::{BatchItem, BatchSummary, FileReport, Outcome};
    /// let item = BatchItem { input: "a".into(), output: "b".into() };
    /// let r: Vec<FileReport<(), String>> = vec![
    ///     FileReport { index: 0, item: item.clone(), outcome: Outcome::Done(()) },
    ///     FileReport { index: 1, item, outcome: Outcome::Failed("bad".into()) },
    /// ];
    /// assert_eq!(BatchSummary::of(&r), BatchSummary { done: 1, skipped: 0, failed: 1 });
    /// ```
    pub fn of<R, E>(reports: &[FileReport<R, E>]) -> Self {
        let mut s = BatchSummary::default();
        for r in reports {
            match r.outcome {
                Outcome::Done(_) => s.done += 1,
                Outcome::Skipped => s.skipped += 1,
                Outcome::Failed(_) => s.failed += 1,
            }
        }
        s
    }
}

/// How a batch runs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct BatchOptions {
    /// Files processed at the same time, at least 1 (`0` means one per available core).
    pub jobs: usize,
    /// Leave files whose output already exists alone (to resume an interrupted batch).
    pub skip_existing: bool,
}

/// Runs `work(input, output)` on every item of `plan`, `options.jobs` files at a time,
/// and returns one report per file in plan order. A failing file does not stop the others.
/// `on_report` sees each report as soon as it and every file before it in the plan are
/// finished, so its calls come in plan order (for one line per file, or a progress count).
///
/// The files run on a pool of their own with `jobs` workers; the work of one file may use
/// rayon too, inside that pool. Files are independent, so each result is the one the
/// closure gives for that file alone, whatever `jobs` is.
///
/// ```
/// use photonlab_app::folder::{run_batch, BatchItem, BatchOptions, Outcome};
/// let plan: Vec<BatchItem> = (0..5)
///     .map(|i| BatchItem { input: format!("{i}").into(), output: format!("{i}.out").into() })
///     .collect();
/// let mut order = Vec::new();
/// let reports = run_batch(&plan, BatchOptions { jobs: 3, ..Default::default() },
///     |input, _| {
///         let n: u32 = input.to_str().unwrap().parse().unwrap();
///         if n == 2 { Err("two is bad") } else { Ok(n * n) }
///     },
///     |r| order.push(r.index))?;
/// assert_eq!(order, vec![0, 1, 2, 3, 4]);
/// assert_eq!(reports[3].outcome, Outcome::Done(9));
/// assert_eq!(reports[2].outcome, Outcome::Failed("two is bad"));
/// # Ok::<(), photonlab_core::CoreError>(())
/// ```
pub fn run_batch<R, E, W, C>(
    plan: &[BatchItem],
    options: BatchOptions,
    work: W,
    mut on_report: C,
) -> Result<Vec<FileReport<R, E>>>
where
    R: Send,
    E: Send,
    W: Fn(&Path, &Path) -> std::result::Result<R, E> + Sync,
    C: FnMut(&FileReport<R, E>) + Send,
{
    let jobs = if options.jobs == 0 {
        std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get)
    } else {
        options.jobs
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|e| CoreError::param("jobs", format!("cannot start {jobs} workers: {e}")))?;
    // Reports finished out of order wait here until every earlier one is out.
    struct Order<R, E, C> {
        next: usize,
        waiting: BTreeMap<usize, FileReport<R, E>>,
        done: Vec<FileReport<R, E>>,
        on_report: C,
    }
    let order = Mutex::new(Order {
        next: 0,
        waiting: BTreeMap::new(),
        done: Vec::with_capacity(plan.len()),
        on_report: &mut on_report,
    });
    pool.install(|| {
        plan.par_iter()
            .enumerate()
            .with_max_len(1)
            .for_each(|(index, item)| {
                let outcome = if options.skip_existing && item.output.exists() {
                    Outcome::Skipped
                } else {
                    match work(&item.input, &item.output) {
                        Ok(r) => Outcome::Done(r),
                        Err(e) => Outcome::Failed(e),
                    }
                };
                let report = FileReport {
                    index,
                    item: item.clone(),
                    outcome,
                };
                let mut o = order.lock().unwrap_or_else(|e| e.into_inner());
                o.waiting.insert(index, report);
                loop {
                    let next = o.next;
                    let Some(r) = o.waiting.remove(&next) else {
                        break;
                    };
                    (o.on_report)(&r);
                    o.done.push(r);
                    o.next += 1;
                }
            });
    });
    let o = order.into_inner().unwrap_or_else(|e| e.into_inner());
    Ok(o.done)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wildcards_match_like_a_shell() {
        let cases = [
            ("*", "", true),
            ("*", "abc", true),
            ("a*c", "abbbc", true),
            ("a*c", "abcb", false),
            ("*.png", ".png", true),
            ("?", "", false),
            ("a?c", "abc", true),
            ("**b", "aab", true),
            ("*a*a*a", "aaaa", true),
            ("*a*a*a", "aab", false),
            ("frame_*.tif", "frame_1.tiff", false),
        ];
        for (p, n, want) in cases {
            assert_eq!(name_matches(p, n), want, "{p} vs {n}");
        }
    }

    #[test]
    fn results_do_not_depend_on_the_number_of_jobs() {
        let plan: Vec<BatchItem> = (0..40)
            .map(|i| BatchItem {
                input: format!("{i}").into(),
                output: format!("{i}.o").into(),
            })
            .collect();
        let work = |p: &Path, _: &Path| -> std::result::Result<u64, String> {
            let n: u64 = p.to_str().unwrap().parse().unwrap();
            // Uneven durations so that files finish out of order.
            std::thread::sleep(std::time::Duration::from_micros((40 - n) * 50));
            if n % 7 == 3 {
                Err(format!("{n} failed"))
            } else {
                Ok((0..=n).map(|k| k * k).sum())
            }
        };
        let mut seen = Vec::new();
        let one = run_batch(
            &plan,
            BatchOptions {
                jobs: 1,
                ..Default::default()
            },
            work,
            |_| {},
        )
        .unwrap();
        let four = run_batch(
            &plan,
            BatchOptions {
                jobs: 4,
                ..Default::default()
            },
            work,
            |r| seen.push(r.index),
        )
        .unwrap();
        assert_eq!(one, four);
        assert_eq!(seen, (0..40).collect::<Vec<_>>());
        let s = BatchSummary::of(&four);
        assert_eq!((s.done, s.failed, s.skipped), (34, 6, 0));
        assert_eq!(four[10].outcome, Outcome::Failed("10 failed".to_string()));
        assert_eq!(four[5].outcome, Outcome::Done(55));
    }

    #[test]
    fn existing_outputs_are_skipped_only_when_asked() {
        let d = tempfile::tempdir().unwrap();
        let out = d.path().join("a.o");
        std::fs::write(&out, b"old").unwrap();
        let plan = vec![BatchItem {
            input: "a".into(),
            output: out,
        }];
        let work = |_: &Path, _: &Path| -> std::result::Result<(), ()> { Ok(()) };
        let skip = BatchOptions {
            jobs: 1,
            skip_existing: true,
        };
        let r = run_batch(&plan, skip, work, |_| {}).unwrap();
        assert_eq!(r[0].outcome, Outcome::Skipped);
        let r = run_batch(&plan, BatchOptions::default(), work, |_| {}).unwrap();
        assert_eq!(r[0].outcome, Outcome::Done(()));
    }

    #[test]
    fn bad_inputs_are_named() {
        let d = tempfile::tempdir().unwrap();
        let e = collect_inputs(&d.path().join("none"), &["png"]).unwrap_err();
        assert!(e.to_string().contains("does not exist"), "{e}");
        assert!(e.is_input_error());
        let e = collect_inputs(&d.path().join("none").join("*.png"), &["png"]).unwrap_err();
        assert!(e.to_string().contains("does not exist"), "{e}");
        std::fs::write(d.path().join("a.txt"), b"x").unwrap();
        let e = collect_inputs(&d.path().join("a.txt").join("*.png"), &["png"]).unwrap_err();
        assert!(e.is_input_error(), "{e}");
        #[cfg(unix)]
        {
            std::os::unix::fs::symlink("looped", d.path().join("looped")).unwrap();
            let e = collect_inputs(&d.path().join("looped"), &["png"]).unwrap_err();
            assert!(e.is_input_error(), "{e}");
        }
        let e = collect_inputs(d.path(), &["png"]).unwrap_err();
        assert!(e.to_string().contains("no input file"), "{e}");
        let e = collect_inputs(&d.path().join("*").join("a.png"), &["png"]).unwrap_err();
        assert!(e.to_string().contains("only the file name"), "{e}");
    }
}
