//! The one error type of every subcommand, carrying its exit code (RULES.md §7).
//!
//! Subcommands return `Result<(), CliError>`; `main` prints the reason as one line on stderr and
//! exits with [`CliError::exit_code`]. Keeping the mapping in one place is what makes every
//! subcommand agree on 0 / 1 / 2.

use std::fmt;
use std::process::ExitCode;

/// Why a subcommand did not succeed.
#[derive(Debug)]
pub enum CliError {
    /// The answer is negative (plan invalid, not solved within limits): exit 1.
    Negative(String),
    /// The input or the usage is bad (missing or malformed file, bad option): exit 2.
    BadInput(anyhow::Error),
    /// Stopped by Ctrl-C (SIGINT) before the work was done: exit 130, the shell's code for it.
    Interrupted(String),
}

impl CliError {
    pub fn exit_code(&self) -> ExitCode {
        match self {
            CliError::Negative(_) => ExitCode::from(1),
            CliError::BadInput(_) => ExitCode::from(2),
            CliError::Interrupted(_) => ExitCode::from(130),
        }
    }
}

impl fmt::Display for CliError {
    /// One line, whatever the underlying error holds: parser messages (RON, JSON) may contain
    /// line breaks, and RULES.md §7 promises a one-line reason.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let text = match self {
            CliError::Negative(reason) | CliError::Interrupted(reason) => reason.clone(),
            // `{:#}` prints the whole context chain, `outer: inner`.
            CliError::BadInput(e) => format!("{e:#}"),
        };
        f.write_str(&one_line(&text))
    }
}

/// Anything that converts into an `anyhow::Error` is bad input; negative answers are always
/// built explicitly, so `?` can never turn a failure into a false "negative".
impl<E: Into<anyhow::Error>> From<E> for CliError {
    fn from(e: E) -> Self {
        CliError::BadInput(e.into())
    }
}

/// Collapses whitespace runs containing line breaks into single spaces.
pub fn one_line(text: &str) -> String {
    text.split_whitespace().collect::<Vec<_>>().join(" ")
}
