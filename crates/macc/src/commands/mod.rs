//! One module per subcommand. Each has an `Args` struct (clap derive) and a
//! `run(args) -> Result<(), CliError>`; `main.rs` lists them in its `Command` enum.

pub mod adg;
pub mod batch;
pub mod generate;
pub mod mapf;
pub mod report;
pub mod show;
pub mod solve;
pub mod tree;
pub mod validate;
pub mod view;
