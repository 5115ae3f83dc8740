//! How a subcommand fails: its reason on stderr as `error: …` and an exit code. The codes are each
//! subcommand's own; by convention 2 is bad input or a refusal, 3 a failure of the work itself (a blow-up, a
//! node that did not stop cleanly), 4 a `replay --drive` that found a difference.

use std::fmt::Display;
use std::process::ExitCode;

/// Print `error: {e}` to stderr and return exit code `code`.
pub fn fail(e: impl Display, code: u8) -> ExitCode {
    eprintln!("error: {e}");
    ExitCode::from(code)
}
