//! What the subcommands share: numeric flag parsers with documented ranges, the value enums
//! derived from the libraries' own enums, and input loading; the flags of a single-frame
//! correction ([`frame`]) and of thermal inputs ([`thermal`]), shared by several commands.

pub mod frame;
pub mod thermal;

use crate::error::{CliError, CliResult};
use crate::print::as_written;
use clap::builder::TypedValueParser;
use clap::error::ErrorKind;
use photonlab_app::output::Outputs;
use photonlab_core::{CoreError, Image, SampleFormat};
use photonlab_flutter::deconvolve::Boundary;
use photonlab_flutter::Direction;
use photonlab_io::{check_encodable, read_image, read_image_page, read_raw, RawSpec};
use std::ffi::OsStr;
use std::path::Path;

/// A finite `f64` flag restricted to an interval (optionally excluding zero). The message of a
/// refused value names the flag, the value and the range; `--help` states the same range.
#[derive(Clone, Copy, Debug)]
pub struct Num {
    lo: f64,
    hi: f64,
    lo_open: bool,
    nonzero: bool,
}

/// Values in `[lo, hi]`.
pub const fn closed(lo: f64, hi: f64) -> Num {
    Num {
        lo,
        hi,
        lo_open: false,
        nonzero: false,
    }
}

/// Values in `(lo, hi]`.
pub const fn open_closed(lo: f64, hi: f64) -> Num {
    Num {
        lo,
        hi,
        lo_open: true,
        nonzero: false,
    }
}

/// Values in `[lo, hi]` other than 0.
pub const fn nonzero(lo: f64, hi: f64) -> Num {
    Num {
        lo,
        hi,
        lo_open: false,
        nonzero: true,
    }
}

impl Num {
    fn describe(&self) -> String {
        let l = if self.lo_open { "(" } else { "[" };
        let z = if self.nonzero { " other than 0" } else { "" };
        format!(
            "a number in {l}{}, {}]{z}",
            as_written(self.lo),
            as_written(self.hi)
        )
    }

    /// Checks `v` against the range; the error text is the range.
    pub fn check(&self, v: f64) -> Result<f64, String> {
        let above = if self.lo_open {
            v > self.lo
        } else {
            v >= self.lo
        };
        if v.is_finite() && above && v <= self.hi && !(self.nonzero && v == 0.0) {
            Ok(v)
        } else {
            Err(format!("expected {}", self.describe()))
        }
    }
}

impl TypedValueParser for Num {
    type Value = f64;

    fn parse_ref(
        &self,
        cmd: &clap::Command,
        arg: Option<&clap::Arg>,
        value: &OsStr,
    ) -> Result<f64, clap::Error> {
        let flag = arg
            .and_then(clap::Arg::get_long)
            .map_or_else(|| "value".to_string(), |l| format!("--{l}"));
        let text = value.to_string_lossy();
        let parsed: Result<f64, String> = text
            .trim()
            .parse::<f64>()
            .map_err(|_| format!("expected {}", self.describe()))
            .and_then(|v| self.check(v));
        parsed.map_err(|why| {
            let mut e = clap::Error::raw(
                ErrorKind::ValueValidation,
                format!("invalid {flag} {text}: {why}\n"),
            );
            e = e.with_cmd(cmd);
            e
        })
    }
}

/// Largest speed (pixels per time unit) and slot length accepted anywhere: far beyond any
/// camera, and well inside the range where the spectra and quadratures stay accurate.
pub const MAX_SPEED: f64 = 1e6;

/// A velocity flag: finite, non-zero, |v| ≤ 1e6 pixels per time unit.
pub const VELOCITY: Num = nonzero(-MAX_SPEED, MAX_SPEED);
/// A slot length or exposure: (0, 1e6] time units.
pub const DURATION: Num = open_closed(0.0, MAX_SPEED);
/// A speed scale (density parameters): [1e-6, 1e6] pixels per time unit.
pub const SPEED: Num = closed(1e-6, MAX_SPEED);
/// A relative TV-line margin: [0, 0.99].
pub const MARGIN: Num = closed(0.0, 0.99);
/// A least line coherence (MIRE's stripe test): [0, 0.99], 0 turning the test off.
pub const COHERENCE: Num = closed(0.0, 0.99);

/// The default thread cap: four workers per available core (rayon gains nothing beyond the
/// core count; far larger pools only cost memory and scheduling).
pub fn max_threads() -> usize {
    4 * std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get)
}

/// `--threads N`: 1 ≤ N ≤ 4 × the available cores.
pub fn parse_threads(s: &str) -> Result<usize, String> {
    let cap = max_threads();
    match s.trim().parse::<usize>() {
        Ok(n) if (1..=cap).contains(&n) => Ok(n),
        _ => Err(format!(
            "expected a whole number of threads in 1..={cap} (4 per available core)"
        )),
    }
}

/// Reads an input image (by extension, or raw with `--raw`) and refuses NaN/Inf samples.
/// Errors name the flag.
pub fn load_image(
    flag: &'static str,
    input: &Path,
    raw: Option<RawSpec>,
) -> CliResult<(Image, SampleFormat)> {
    load_image_page(flag, input, raw, None)
}

/// [`load_image`] with the page of a multi-page TIFF (`--page`, counted from 0).
pub fn load_image_page(
    flag: &'static str,
    input: &Path,
    raw: Option<RawSpec>,
    page: Option<usize>,
) -> CliResult<(Image, SampleFormat)> {
    let loaded = match (raw, page) {
        (Some(spec), _) => read_raw(input, spec),
        (None, Some(p)) => read_image_page(input, p),
        (None, None) => read_image(input),
    }
    .map_err(|e| match e {
        CoreError::MultiPage { pages, .. } => CliError::usage(format!(
            "{flag} {} is a multi-page TIFF ({pages} pages): correct one page with --page N \
             (0 to {}), or the whole sequence with `photonlab nuc video`",
            input.display(),
            pages - 1
        )),
        other => CliError::from(other).context(flag),
    })?;
    loaded
        .image
        .check_finite()
        .map_err(|e| CliError::from(e).context(flag))?;
    Ok((loaded.image, loaded.format))
}

/// Refuses, before any work, an output whose file type cannot hold an image of `channels`
/// planes as `format` (PNG and PGM hold integers only, PGM grey, PPM colour).
pub fn check_holds(flag: &str, path: &Path, channels: usize, format: SampleFormat) -> CliResult {
    check_encodable(path, channels, format).map_err(|e| CliError::from(e).context(flag))
}

/// Checks that a file input names a readable regular file, then declares it to the output
/// plan: a missing, looping or special input is blamed on its own flag before any output is
/// planned (`-`, standard input, is left to the reader).
pub fn input_file(outputs: &mut Outputs, name: &'static str, path: &Path) -> CliResult {
    if path != Path::new("-") {
        photonlab_io::check_input_file(path)
            .map_err(|e| CliError::from(e).context(&crate::error::flag_of(name)))?;
    }
    outputs.input(name, path);
    Ok(())
}

/// Declares a `--code` value that names a file as an input (built-in names and inline lists
/// are not files).
pub fn code_input(outputs: &mut Outputs, spec: &str) {
    let p = Path::new(spec);
    if p.is_file() {
        outputs.input("code", p);
    }
}

/// The values of a flag that is one of a library enum: its names and one-line descriptions
/// (the `--help` list), parsed back with the enum's own `FromStr`.
pub fn library_enum<T>(
    values: impl IntoIterator<Item = (&'static str, &'static str)>,
) -> impl clap::builder::TypedValueParser<Value = T>
where
    T: std::str::FromStr + Clone + Send + Sync + 'static,
    T::Err: std::error::Error + Send + Sync + 'static,
{
    use clap::builder::{PossibleValue, PossibleValuesParser};
    PossibleValuesParser::new(
        values
            .into_iter()
            .map(|(name, help)| PossibleValue::new(name).help(help)),
    )
    .try_map(|s| s.parse::<T>())
}

/// The blur direction flag: the library's [`Direction`] (`rows`, `columns`).
pub fn direction_parser() -> impl clap::builder::TypedValueParser<Value = Direction> {
    library_enum(Direction::ALL.map(|d| (d.name(), d.description())))
}

/// The deconvolution boundary flag: the library's [`Boundary`] (`mirror`, `lsq`).
pub fn boundary_parser() -> impl clap::builder::TypedValueParser<Value = Boundary> {
    library_enum(Boundary::ALL.map(|b| (b.name(), b.description())))
}

/// `--range VMIN:VMAX` of the velocity search: `0 < VMIN < VMAX <= 1e6`.
pub fn parse_range(s: &str) -> Result<(f64, f64), String> {
    let bad = || "expected VMIN:VMAX with 0 < VMIN < VMAX <= 1e6, e.g. 0.1:3".to_string();
    let (a, b) = s.split_once(':').ok_or_else(bad)?;
    let (a, b): (f64, f64) = (
        a.trim().parse().map_err(|_| bad())?,
        b.trim().parse().map_err(|_| bad())?,
    );
    if a > 0.0 && b > a && b <= MAX_SPEED {
        Ok((a, b))
    } else {
        Err(bad())
    }
}

/// The message of a library error for a flag's value, without the library's own
/// `invalid <parameter>: ` prefix (clap names the flag itself).
pub fn library_message(e: &dyn std::fmt::Display) -> String {
    let text = e.to_string();
    match text
        .strip_prefix("invalid ")
        .and_then(|r| r.split_once(": "))
    {
        Some((name, rest)) if !name.contains(' ') => rest.to_string(),
        _ => text,
    }
}

/// A flag whose value is a choice the library parses (its `FromStr`): the library owns the
/// accepted strings, the CLI only names the flag.
pub fn library<T>(s: &str) -> Result<T, String>
where
    T: std::str::FromStr,
    T::Err: std::fmt::Display,
{
    s.parse::<T>().map_err(|e| library_message(&e))
}

/// [`library`] for a choice among names the library lists (`T::ALL`), so that `--help`
/// shows them as possible values.
pub fn choice<T>(
    names: impl IntoIterator<Item = &'static str>,
) -> impl clap::builder::TypedValueParser<Value = T>
where
    T: std::str::FromStr + Clone + Send + Sync + 'static,
    T::Err: std::fmt::Display,
{
    use clap::builder::TypedValueParser;
    clap::builder::PossibleValuesParser::new(names).try_map(|s| library::<T>(&s))
}
