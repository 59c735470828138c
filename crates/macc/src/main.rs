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
    /// Plan a structure: high level, ADG, low level, independent validation (exit 1 if unsolved).
    Solve(commands::solve::SolveArgs),
    /// Solve many structures in parallel: JSON lines, CSV and a Table 1 summary.
    Batch(commands::batch::BatchArgs),
    /// Merge the JSON lines of batch runs (e.g. shards): summary, CSV, HTML plots, comparisons.
    Report(commands::report::ReportArgs),
    /// Write random test structures like the paper's.
    Generate(commands::generate::GenerateArgs),
    /// Plain MAPF with CBS on MovingAI files (exit 1 if infeasible or out of limits).
    Mapf(commands::mapf::MapfArgs),
    /// The tree-based planner on a heightmap.
    Tree(commands::tree::TreeArgs),
    /// Run the high level and print the action dependency graph (summary or DOT).
    Adg(commands::adg::AdgArgs),
    /// Write a validated plan as a self-contained 3D HTML page.
    View(commands::view::ViewArgs),
}

impl Command {
    /// Where to write a Chrome trace, for the subcommands that have `--trace`.
    fn trace(&self) -> Option<&std::path::Path> {
        match self {
            Command::Solve(a) => a.trace.as_deref(),
            Command::Batch(a) => a.trace.as_deref(),
            _ => None,
        }
    }
}

fn dispatch(command: Command) -> Result<(), CliError> {
    match command {
        Command::Validate(args) => commands::validate::run(args),
        Command::Show(args) => commands::show::run(args),
        Command::Solve(args) => commands::solve::run(args),
        Command::Batch(args) => commands::batch::run(args),
        Command::Report(args) => commands::report::run(args),
        Command::Generate(args) => commands::generate::run(args),
        Command::Mapf(args) => commands::mapf::run(args),
        Command::Tree(args) => commands::tree::run(args),
        Command::Adg(args) => commands::adg::run(args),
        Command::View(args) => commands::view::run(args),
    }
}

fn main() -> ExitCode {
    install_panic_hook();
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => return usage_error(e),
    };
    let _trace_guard = match init_tracing(cli.command.trace()) {
        Ok(guard) => guard,
        Err(e) => {
            eprintln!("macc: {e}");
            return e.exit_code();
        }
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

/// Logs go to stderr, filtered by `RUST_LOG` (default: warnings only); with `--trace FILE` every
/// span at level info or finer (stages, rounds) also goes to a Chrome trace, written when the
/// returned guard is dropped.
fn init_tracing(
    trace: Option<&std::path::Path>,
) -> Result<Option<tracing_chrome::FlushGuard>, CliError> {
    use tracing_subscriber::prelude::*;
    use tracing_subscriber::{EnvFilter, filter::LevelFilter};
    let env = EnvFilter::builder()
        .with_default_directive(LevelFilter::WARN.into())
        .from_env_lossy();
    let fmt = tracing_subscriber::fmt::layer()
        .with_writer(std::io::stderr)
        .with_ansi(std::io::IsTerminal::is_terminal(&std::io::stderr()))
        .with_filter(env);
    let (chrome, guard) = match trace {
        Some(path) => {
            // Fail early with a clear reason rather than when the guard is dropped.
            std::fs::File::create(path)
                .map_err(|e| CliError::BadInput(anyhow::anyhow!("{}: {e}", path.display())))?;
            let (layer, guard) = tracing_chrome::ChromeLayerBuilder::new()
                .file(path)
                .include_args(true)
                .build();
            (Some(layer.with_filter(LevelFilter::INFO)), Some(guard))
        }
        None => (None, None),
    };
    // Only fails if a subscriber is already set, which main never does twice.
    let _ = tracing_subscriber::registry()
        .with(fmt)
        .with(chrome)
        .try_init();
    Ok(guard)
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
