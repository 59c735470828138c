//! `macc`: the command-line front end of the macc workspace (RULES.md §7).
//!
//! The binary is deliberately thin: argument parsing here, one module per subcommand under
//! [`commands`], shared loading helpers in [`load`], and one error type ([`error::CliError`])
//! that fixes the exit codes: 0 success, 1 negative answer, 2 bad input or usage, always with a
//! one-line reason on stderr.
//!
//! To add a subcommand `foo`: write `commands/foo.rs` with `FooArgs` (`#[derive(clap::Args)]`)
//! and `pub fn run(args: FooArgs) -> Result<(), CliError>`, declare it in `commands/mod.rs`, and
//! add a `Foo(commands::foo::FooArgs)` variant to [`Command`] with its arm in [`dispatch`].

mod commands;
mod error;
mod load;

use clap::{Parser, Subcommand};
use error::{CliError, one_line};
use std::process::ExitCode;

/// Plans how a team of small robots builds 3D structures out of cuboid blocks.
#[derive(Parser, Debug)]
#[command(name = "macc", version, propagate_version = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Check a plan against the rules and a scenario's goal (exit 1 when invalid).
    Validate(commands::validate::ValidateArgs),
    /// Print a scenario's goal structure layer by layer.
    Show(commands::show::ShowArgs),
}

fn dispatch(command: Command) -> Result<(), CliError> {
    match command {
        Command::Validate(args) => commands::validate::run(args),
        Command::Show(args) => commands::show::run(args),
    }
}

fn main() -> ExitCode {
    install_panic_hook();
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => return usage_error(e),
    };
    // The code is written not to panic on any input; this is the last line of defence so that
    // a bug still gives exit 2 and one line on stderr rather than a backtrace and exit 101.
    match std::panic::catch_unwind(|| dispatch(cli.command)) {
        Ok(Ok(())) => ExitCode::SUCCESS,
        Ok(Err(e)) => {
            eprintln!("macc: {e}");
            e.exit_code()
        }
        Err(_) => ExitCode::from(2),
    }
}

/// `--help` and `--version` print to stdout and exit 0; every other clap error is a usage error:
/// its first line (clap's own reason) on stderr, exit 2.
fn usage_error(e: clap::Error) -> ExitCode {
    use clap::error::ErrorKind;
    match e.kind() {
        ErrorKind::DisplayHelp | ErrorKind::DisplayVersion => {
            // Printing can only fail on a closed stdout, where there is nobody left to tell.
            let _ = e.print();
            ExitCode::SUCCESS
        }
        ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand | ErrorKind::MissingSubcommand => {
            eprintln!("macc: error: a subcommand is required (try `macc --help`)");
            ExitCode::from(2)
        }
        _ => {
            // clap's reason is the first paragraph (it may list missing arguments on further
            // lines); the usage and hint paragraphs after it are left out.
            let rendered = e.render().to_string();
            let reason = rendered.trim_start().split("\n\n").next().unwrap_or("");
            eprintln!("macc: {} (try `macc --help`)", one_line(reason));
            ExitCode::from(2)
        }
    }
}

/// Replaces the default multi-line panic report by one line naming the bug's location.
fn install_panic_hook() {
    std::panic::set_hook(Box::new(|info| {
        let payload = info
            .payload()
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| info.payload().downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown panic".to_string());
        let at = info
            .location()
            .map(|l| format!(" at {}:{}", l.file(), l.line()))
            .unwrap_or_default();
        eprintln!("macc: internal error{at}: {}", one_line(&payload));
    }));
}
