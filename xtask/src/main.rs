//! `cargo xtask`: the one place for repository automation (primitive
//! generation, benchmarks, sweeps, reports). Each subcommand lives in its own
//! module; this file only parses the command line and dispatches.

use clap::{Parser, Subcommand};

/// Repository automation for DynoFluxBench.
#[derive(Parser)]
#[command(name = "cargo xtask", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {}

fn main() -> anyhow::Result<()> {
    let cli = Cli::parse();
    match cli.command {}
}
