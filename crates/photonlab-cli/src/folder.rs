//! Folders of files: the flags of a batch (`--jobs`, `--skip-existing`, `--format`), and the
//! driver that runs the library's [`photonlab_app::folder::run_batch`] with one progress bar
//! and one line (or JSON line) per file. The per-file work is the command's own closure.

use crate::error::{CliError, CliResult};
use photonlab_app::folder::{collect_inputs, has_wildcard, prepare_batch, run_batch, BatchOptions};
use photonlab_app::folder::{BatchSummary, Outcome};
use photonlab_app::output::{Kind, Outputs};
use photonlab_core::{Image, SampleFormat};
use serde_json::{json, Value};
use std::path::Path;

/// The image inputs a batch reads (the library's list).
pub use photonlab_app::folder::IMAGE_INPUTS;

/// Flags of a command that accepts a folder as `--input`.
#[derive(Debug, Clone, clap::Args)]
pub struct BatchArgs {
    /// With a folder --input: files processed at the same time, 1 to 4 per core [default: one
    /// per core]. Results do not depend on it.
    #[arg(long, value_name = "N", value_parser = crate::common::parse_threads)]
    pub jobs: Option<usize>,
    /// With a folder --input: leave the files whose output already exists (to resume).
    #[arg(long)]
    pub skip_existing: bool,
    /// With a folder --input: the file type of the outputs, png, tiff, pgm or raw [default:
    /// the input's own, TIFF for inputs photonlab does not write, such as .fff and .jpg].
    #[arg(long, value_name = "EXT", value_parser = parse_format)]
    pub format: Option<String>,
}

fn parse_format(s: &str) -> Result<String, String> {
    let e = s.trim().trim_start_matches('.').to_ascii_lowercase();
    match e.as_str() {
        "png" | "tif" | "tiff" | "pgm" | "ppm" | "pnm" | "raw" => Ok(e),
        _ => Err("expected png, tiff, pgm, ppm or raw".into()),
    }
}

/// True when `--input` names a folder: a directory, a file-name pattern with `*` or `?`, or a
/// path written with a trailing `/` (a folder even when it is missing, so that the error
/// says so instead of asking for a file extension).
pub fn is_batch(input: &Path) -> bool {
    let text = input.to_string_lossy();
    input.is_dir() || has_wildcard(&text) || text.ends_with(std::path::MAIN_SEPARATOR)
}

impl BatchArgs {
    /// Refuses batch flags on a single-file run.
    pub fn refuse_single(&self) -> CliResult {
        let used = [
            ("--jobs", self.jobs.is_some()),
            ("--skip-existing", self.skip_existing),
            ("--format", self.format.is_some()),
        ];
        for (flag, set) in used {
            if set {
                return Err(CliError::usage(format!(
                    "{flag} applies to a folder --input (a directory or a pattern such as \
                     'frames/*.fff'); with one file, --out names the output"
                )));
            }
        }
        Ok(())
    }

    /// The output extension of `input`: `--format`, else `fixed` if given, else the input's
    /// own when photonlab writes it, else TIFF.
    fn extension(&self, input: &Path, fixed: Option<&str>) -> String {
        photonlab_app::folder::output_extension(input, self.format.as_deref(), fixed)
    }
}

/// Writes one batch output through the all-or-none plan (staged, checked against the input,
/// renamed into place).
pub fn write_one(input: &Path, output: &Path, image: &Image, format: SampleFormat) -> CliResult {
    let mut outputs = Outputs::new();
    outputs.input("input", input);
    let f = outputs.file("out", output, Kind::Image)?;
    crate::common::check_holds("--out", output, image.channels(), format)?;
    outputs.write_image(f, image, format)?;
    Ok(outputs.commit()?)
}

/// What one batch run needs besides the per-file work.
pub struct Batch<'a> {
    /// The folder `--input`.
    pub input: &'a Path,
    /// The `--out` directory.
    pub out: &'a Path,
    /// Extensions of the inputs to collect.
    pub inputs: &'a [&'a str],
    /// An output extension that replaces the input's own (e.g. `tiff` for temperatures).
    pub fixed_format: Option<&'a str>,
    /// The batch flags.
    pub args: &'a BatchArgs,
    /// One JSON line per file instead of text.
    pub json: bool,
    /// The progress bar's message.
    pub label: &'static str,
}

impl Batch<'_> {
    /// Runs `work(input, output)` on every file (it writes `output` and returns its report),
    /// prints one line per file in input order, and fails with the summary if any file failed.
    pub fn run<W>(self, work: W) -> CliResult
    where
        W: Fn(&Path, &Path) -> CliResult<Value> + Sync,
    {
        let files = collect_inputs(self.input, self.inputs)
            .map_err(|e| CliError::from(e).context("--input"))?;
        // Checked and planned before anything is created; the folder stays registered (for
        // Ctrl-C's report) until the batch ends, and goes away if nothing was written in it.
        let (_folder, plan) = prepare_batch(&files, self.out, |p| {
            self.args.extension(p, self.fixed_format)
        })
        .map_err(CliError::from)?;
        let options = BatchOptions {
            jobs: self.args.jobs.unwrap_or(0),
            skip_existing: self.args.skip_existing,
        };
        let bar = crate::progress::bar(plan.len() as u64, self.label);
        let json = self.json;
        let reports = run_batch(
            &plan,
            options,
            |i, o| work(i, o).map_err(|e| e.to_string()),
            |r| {
                let (status, result, error) = match &r.outcome {
                    Outcome::Done(v) => ("done", v.clone(), Value::Null),
                    Outcome::Skipped => ("skipped", Value::Null, Value::Null),
                    Outcome::Failed(e) => ("failed", Value::Null, json!(e)),
                };
                let line = if json {
                    json!({
                        "input": r.item.input,
                        "output": r.item.output,
                        "status": status,
                        "result": result,
                        "error": error,
                    })
                    .to_string()
                } else {
                    match &r.outcome {
                        Outcome::Failed(e) => format!("failed {}: {e}", r.item.input.display()),
                        _ => format!(
                            "{status} {} -> {}",
                            r.item.input.display(),
                            r.item.output.display()
                        ),
                    }
                };
                bar.suspend(|| println!("{line}"));
                bar.inc(1);
            },
        )
        .map_err(CliError::from)?;
        bar.finish_and_clear();
        let s = BatchSummary::of(&reports);
        let mut summary = format!("{} done, {} failed", s.done, s.failed);
        if s.skipped > 0 {
            summary.push_str(&format!(", {} skipped (output exists)", s.skipped));
        }
        if s.failed == 0 {
            if !json {
                println!("{summary}; outputs in {}", self.out.display());
            }
            return Ok(());
        }
        let failures: Vec<String> = reports
            .iter()
            .filter_map(|r| match &r.outcome {
                Outcome::Failed(e) => Some(format!("{} ({e})", r.item.input.display())),
                _ => None,
            })
            .collect();
        Err(CliError::Failed(format!(
            "{summary}: {}",
            failures.join("; ")
        )))
    }
}
