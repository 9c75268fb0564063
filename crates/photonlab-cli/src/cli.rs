//! The top level of the command line: the global flags, the list of subcommands (each
//! defines its own flags in `commands/<name>.rs`), and how clap is configured.

use crate::commands;
use crate::error::CliResult;
use clap::{CommandFactory, Parser, Subcommand};
use std::ffi::OsString;

/// photonlab: photon-limited imaging. Flutter-shutter (coded exposure) SNR theory, code
/// design, camera simulation and velocity estimation; infrared non-uniformity correction.
#[derive(Debug, Parser)]
#[command(name = "photonlab", version, about, long_about = None, propagate_version = true)]
pub struct Cli {
    /// Number of worker threads, 1 to 4 per available core (results are identical whatever
    /// the number) [default: one per core].
    #[arg(long, global = true, value_name = "N", value_parser = crate::common::parse_threads)]
    pub threads: Option<usize>,

    /// The subcommand to run.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Flutter-shutter codes: list the built-in ones, or show one with its spectrum.
    Code(commands::code::CodeArgs),
    /// SNR of a flutter-shutter code after deconvolution, relative to the best snapshot.
    Snr(commands::snr::SnrArgs),
    /// The best snapshot (Thm V.1.2): optimal exposure, SNR constant, ideal flutter gain.
    Snapshot(commands::snapshot::SnapshotArgs),
    /// A motion-invariant (accelerating) camera, analysed as an analog flutter shutter.
    MipCamera(commands::mip_camera::MipCameraArgs),
    /// Infrared non-uniformity correction from one frame: MIRE, ADMIRE, baselines, simulator.
    Nuc(crate::nuc_group::NucArgs),
    /// Thermal cameras: a FLIR file's calibration, and its counts as temperatures.
    Ir(commands::ir::IrArgs),
    /// Image denoising: sliding-patch DCT thresholding.
    Denoise(commands::denoise::DenoiseArgs),
    /// Simulate a flutter-shutter camera (exact Poisson photons), deconvolve, measure the error.
    Simulate(commands::simulate::SimulateArgs),
    /// RMSE, PSNR and contrast-invariant RMSE^CI / PSNR^CI between two images.
    Metrics(commands::metrics::MetricsArgs),
    /// Estimate the velocity from a coded image (thesis VIII §4).
    EstimateVelocity(commands::estimate::EstimateArgs),
    /// Deblur a coded image, estimating the velocity if asked.
    Deblur(commands::deblur::DeblurArgs),
    /// The optimal code for a velocity density (numerical, analog or binary), its gain and risk.
    Design(commands::design::DesignArgs),
    /// Reverse engineering: the velocity density a code is optimal for (Algorithm 1).
    Reverse(commands::reverse::ReverseArgs),
    /// The tour: everything above on the bundled data, as an offline HTML report with figures.
    Demo(crate::demo::DemoArgs),
}

/// Runs one subcommand.
pub fn run(command: Command) -> CliResult {
    match command {
        Command::Code(a) => commands::code::run(a),
        Command::Snr(a) => commands::snr::run(a),
        Command::Snapshot(a) => commands::snapshot::run(a),
        Command::MipCamera(a) => commands::mip_camera::run(a),
        Command::Nuc(a) => crate::nuc_group::run(a),
        Command::Ir(a) => commands::ir::run(a),
        Command::Denoise(a) => commands::denoise::run(a),
        Command::Simulate(a) => commands::simulate::run(a),
        Command::Metrics(a) => commands::metrics::run(a),
        Command::EstimateVelocity(a) => commands::estimate::run(a),
        Command::Deblur(a) => commands::deblur::run(a),
        Command::Design(a) => commands::design::run(a),
        Command::Reverse(a) => commands::reverse::run(a),
        Command::Demo(a) => crate::demo::run(a),
    }
}

/// The clap command as photonlab runs it: help printed with its source line breaks (never
/// re-wrapped, so a pasted example stays one command).
pub fn command() -> clap::Command {
    Cli::command().term_width(0)
}

/// Makes a negative number after a space the value of the flag before it: `--reflected -.5`
/// becomes `--reflected=-.5` when `--reflected` takes a value and Rust reads the token as a
/// number (`-.5`, `-inf`, `-nan`, `-1e-3`, `-0`), so that a bad value is refused by its range
/// check, never misread as an unknown flag. clap's own test for negative numbers accepts only
/// digits (`-1.5`, `-1e3`); this is the one place for every flag of every subcommand. Any
/// other token, and everything after `--`, is left to clap (`--out --json` still lacks a value).
pub fn numbers_as_values(args: Vec<OsString>) -> Vec<OsString> {
    let root = command();
    let mut path: Vec<&clap::Command> = vec![&root];
    let mut out = Vec::with_capacity(args.len());
    let mut rest = args.into_iter().peekable();
    out.extend(rest.next()); // the program's name
    while let Some(arg) = rest.next() {
        let text = arg.to_str().unwrap_or_default();
        if text == "--" {
            out.push(arg);
            out.extend(rest);
            break;
        }
        if let Some(name) = text.strip_prefix("--").filter(|n| !n.contains('=')) {
            if takes_value(&path, name) {
                let next = rest.peek().and_then(|n| n.to_str());
                if next.is_some_and(is_negative_number) {
                    let value = rest.next().unwrap_or_default();
                    let mut joined = arg;
                    joined.push("=");
                    joined.push(value);
                    out.push(joined);
                } else {
                    out.push(arg);
                    // A plain value is the flag's, never a subcommand's name.
                    if next.is_some_and(|n| !n.starts_with('-')) {
                        out.extend(rest.next());
                    }
                }
                continue;
            }
        } else if !text.starts_with('-') {
            let current = path.last().copied().unwrap_or(&root);
            if let Some(sub) = current.find_subcommand(text) {
                path.push(sub);
            }
        }
        out.push(arg);
    }
    out
}

/// True when Rust's `f64` parser reads `token` as a negative number (or `-nan`).
fn is_negative_number(token: &str) -> bool {
    token.len() > 1 && token.starts_with('-') && token.parse::<f64>().is_ok()
}

/// True when `--name` takes a value in the innermost subcommand of `path` (or is a global flag
/// of one of its parents).
fn takes_value(path: &[&clap::Command], name: &str) -> bool {
    let innermost = path.len().saturating_sub(1);
    path.iter().enumerate().any(|(i, cmd)| {
        cmd.get_arguments().any(|a| {
            (i == innermost || a.is_global_set())
                && a.get_action().takes_values()
                && (a.get_long() == Some(name)
                    || a.get_all_aliases().is_some_and(|n| n.contains(&name)))
        })
    })
}

/// The subcommand path the arguments name (`photonlab nuc mire`), for the help pointer.
fn command_path(args: &[String]) -> (String, clap::Command) {
    let mut cmd = command();
    let mut path = vec!["photonlab".to_string()];
    for a in args.iter().skip(1) {
        let next = cmd.find_subcommand(a).cloned();
        match next {
            Some(sub) => {
                path.push(a.clone());
                cmd = sub;
            }
            None if a.starts_with('-') => continue,
            None => {}
        }
    }
    (path.join(" "), cmd)
}

/// A clap error as one line: what is wrong, clap's tip if any, and which `--help` to read.
pub fn one_line(e: &clap::Error, args: &[String]) -> String {
    let (path, cmd) = command_path(args);
    if e.kind() == clap::error::ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
        let names: Vec<&str> = cmd
            .get_subcommands()
            .map(clap::Command::get_name)
            .filter(|n| *n != "help")
            .collect();
        return format!(
            "`{path}` needs a subcommand: {} (see `{path} --help`)",
            names.join(", ")
        );
    }
    let rendered = e.render().to_string();
    let mut parts = Vec::new();
    for line in rendered.lines() {
        let line = line.trim();
        if line.starts_with("Usage:") {
            break;
        }
        if line.is_empty() || line.starts_with("For more information") {
            continue;
        }
        parts.push(line.strip_prefix("error: ").unwrap_or(line).to_string());
    }
    let mut text = parts.join(" ");
    if text.ends_with(':') {
        text.pop();
    }
    format!("{text} (see `{path} --help`)")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn os(args: &[&str]) -> Vec<OsString> {
        args.iter().map(OsString::from).collect()
    }

    fn joined(args: &[&str]) -> Vec<String> {
        numbers_as_values(os(args))
            .into_iter()
            .map(|a| a.to_string_lossy().into_owned())
            .collect()
    }

    /// Every value-taking flag of every subcommand, with the path of subcommands to it.
    fn value_flags(
        cmd: &clap::Command,
        path: &mut Vec<String>,
        found: &mut Vec<(Vec<String>, String)>,
    ) {
        for a in cmd.get_arguments() {
            if let Some(long) = a.get_long() {
                if a.get_action().takes_values() {
                    found.push((path.clone(), long.to_string()));
                }
            }
        }
        for sub in cmd.get_subcommands() {
            path.push(sub.get_name().to_string());
            value_flags(sub, path, found);
            path.pop();
        }
    }

    #[test]
    fn only_numbers_after_value_flags_are_joined() {
        assert_eq!(
            joined(&[
                "photonlab",
                "ir",
                "temperature",
                "--reflected",
                "-.5",
                "--json"
            ]),
            [
                "photonlab",
                "ir",
                "temperature",
                "--reflected=-.5",
                "--json"
            ]
        );
        assert_eq!(
            joined(&[
                "photonlab",
                "--threads",
                "-inf",
                "snr",
                "--velocity",
                "-1e-3"
            ]),
            ["photonlab", "--threads=-inf", "snr", "--velocity=-1e-3"]
        );
        // A flag without a value, a flag as a value, text and `--` are left to clap.
        for args in [
            &["photonlab", "snr", "--json", "-1"][..],
            &["photonlab", "nuc", "mire", "--out", "--json"],
            &["photonlab", "nuc", "mire", "--out", "-x"],
            &["photonlab", "snr", "--velocity", "-"],
            &["photonlab", "snr", "--velocity", "--5"],
            &["photonlab", "snr", "--velocity=-.5"],
            &["photonlab", "code", "show", "--", "-.5"],
        ] {
            assert_eq!(joined(args), args, "{args:?}");
        }
        // A value that is a subcommand's name stays a value.
        assert_eq!(
            joined(&["photonlab", "snr", "--code", "nuc", "--velocity", "-.5"]),
            ["photonlab", "snr", "--code", "nuc", "--velocity=-.5"]
        );
    }

    #[test]
    fn every_value_flag_takes_a_negative_number_after_a_space() {
        let mut found = Vec::new();
        value_flags(&command(), &mut Vec::new(), &mut found);
        assert!(found.len() > 100, "{} flags", found.len());
        for (path, flag) in &found {
            for value in ["-.5", "-inf", "-nan", "-1e3", "-1e-3", "-0"] {
                let mut args = vec!["photonlab".to_string()];
                args.extend(path.iter().cloned());
                args.push(format!("--{flag}"));
                args.push(value.to_string());
                let argv: Vec<OsString> = args.iter().map(OsString::from).collect();
                let Err(e) = command().try_get_matches_from(numbers_as_values(argv)) else {
                    continue;
                };
                use clap::error::ErrorKind;
                let line = one_line(&e, &args);
                assert!(
                    !matches!(e.kind(), ErrorKind::UnknownArgument),
                    "{args:?}: {line}"
                );
                if matches!(
                    e.kind(),
                    ErrorKind::ValueValidation | ErrorKind::InvalidValue
                ) {
                    assert!(line.contains(&format!("--{flag}")), "{args:?}: {line}");
                }
            }
        }
    }

    #[test]
    fn positional_arguments_that_take_numbers_accept_hyphens() {
        // The joining covers flags; a positional value starting with `-` needs
        // `allow_hyphen_values` of its own.
        fn walk(cmd: &clap::Command, bad: &mut Vec<String>) {
            for a in cmd.get_positionals() {
                if !a.is_allow_hyphen_values_set() && a.get_action().takes_values() {
                    bad.push(format!("{} {}", cmd.get_name(), a.get_id()));
                }
            }
            cmd.get_subcommands().for_each(|s| walk(s, bad));
        }
        let mut bad = Vec::new();
        walk(&command(), &mut bad);
        assert!(bad.is_empty(), "{bad:?}");
    }
}
