//! One module per subcommand. Each has an `Args` struct (clap derive) and a
//! `run(args) -> Result<(), CliError>`; `main.rs` lists them in its `Command` enum.

pub mod show;
pub mod validate;
