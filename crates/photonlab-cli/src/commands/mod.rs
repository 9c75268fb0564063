//! One module per subcommand: validate the flags, call the library, print or write.

use crate::args::Command;
use crate::error::CliResult;

/// Runs one subcommand.
pub fn run(command: Command) -> CliResult {
    match command {
    }
}
