//! `photonlab`: the command-line front end. Thin by design: it parses flags into one
//! validated configuration per subcommand, calls the libraries and prints their typed
//! results as tables for people or JSON (`--json`) for programs.
//!
//! Exit codes: 0 success, 2 usage or input error (bad flag, bad file, a request the theory
//! says is undefined), 1 any other failure (I/O).

mod args;
mod commands;
mod error;
mod output;
mod plot;
mod progress;

use clap::Parser;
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

fn main() -> ExitCode {
    quiet_on_broken_pipe();
    let cli = args::Cli::parse();
    if let Some(n) = cli.threads {
        // A global pool size; results never depend on it (seeds are per chunk, not per thread).
        if let Err(e) = rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
        {
            eprintln!("photonlab: error: cannot set {n} threads: {e}");
            return ExitCode::from(2);
        }
    }
    match commands::run(cli.command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("photonlab: error: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}
