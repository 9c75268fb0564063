//! `photonlab`: the command-line front end. Thin by design: it parses flags into one
//! validated configuration per subcommand, calls the libraries and prints their typed
//! results as tables for people or JSON (`--json`) for programs.
//!
//! Exit codes: 0 success, 2 usage or input error (bad flag, bad file, a request the theory
//! says is undefined), 1 any other failure (I/O), 130 interrupted. Every error is one line on
//! standard error.

mod cli;
mod commands;
mod common;
mod demo;
mod error;
mod figures;
mod folder;
mod nuc_group;
mod print;
mod progress;

use clap::FromArgMatches;
use std::process::ExitCode;

/// `photonlab … | head` closes the pipe early: stop quietly, as Unix tools do, instead of
/// reporting the panic that `println!` raises on a broken pipe.
fn quiet_on_broken_pipe() {
    let default = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let msg = info
            .payload()
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| info.payload().downcast_ref::<&str>().copied())
            .unwrap_or("");
        if msg.contains("Broken pipe") {
            std::process::exit(0);
        }
        default(info);
    }));
}

/// Prints one error line and returns the exit code.
fn fail(message: &str, code: u8) -> ExitCode {
    // One line, always: a library message never spans lines on the terminal.
    let line: Vec<&str> = message.split_whitespace().collect();
    eprintln!("photonlab: error: {}", line.join(" "));
    ExitCode::from(code)
}

fn main() -> ExitCode {
    quiet_on_broken_pipe();
    let argv = cli::numbers_as_values(std::env::args_os().collect());
    let args: Vec<String> = argv
        .iter()
        .map(|a| a.to_string_lossy().into_owned())
        .collect();
    let matches = match cli::command().try_get_matches_from(argv) {
        Ok(m) => m,
        Err(e) => return parse_failure(&e, &args),
    };
    let cli = match cli::Cli::from_arg_matches(&matches) {
        Ok(c) => c,
        Err(e) => return parse_failure(&e, &args),
    };
    if let Some(n) = cli.threads {
        // A global pool size; results never depend on it (seeds are per chunk, not per thread).
        if let Err(e) = rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
        {
            return fail(&format!("cannot start --threads {n}: {e}"), 1);
        }
    }
    photonlab_app::output::install_signal_handler(
        "photonlab",
        "run the same command with --skip-existing to resume",
    );
    match cli::run(cli.command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => fail(&e.to_string(), e.exit_code()),
    }
}

/// Help and version go to standard output (exit 0); a usage error becomes one line naming
/// what is wrong and where the help is (exit 2).
fn parse_failure(e: &clap::Error, args: &[String]) -> ExitCode {
    use clap::error::ErrorKind;
    match e.kind() {
        ErrorKind::DisplayHelp | ErrorKind::DisplayVersion => {
            let _ = e.print();
            ExitCode::SUCCESS
        }
        _ => fail(&cli::one_line(e, args), 2),
    }
}
