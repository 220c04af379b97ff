//! `dynoflux`: the command-line front end of DynoFluxBench.
//!
//! One module per subcommand (`scenario`, `render`, `verify`, `plan`); each exposes
//! an `Args` struct for clap and a `run` function returning whether the
//! command succeeded. Exit codes: 0 success, 1 invalid input (a file that
//! does not load, an invalid trajectory, an I/O error), 2 usage error
//! (clap's own code for a bad command line). Nothing panics on bad input.

mod plan;
mod render;
mod scenario;
mod trajectory_file;
mod verify;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Kinodynamic planning benchmark in known dynamic 2-D environments.
#[derive(Parser)]
#[command(name = "dynoflux", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Check or import scenario files.
    #[command(subcommand)]
    Scenario(scenario::Command),
    /// Draw a scenario (and a trajectory) at a few times as SVG.
    Render(render::Args),
    /// Check a trajectory against a scenario with the independent checker.
    Verify(verify::Args),
    /// Plan one scenario with one planner; print t_1, cost and counters; write the best trajectory.
    Plan(plan::Args),
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        // clap prints the message; it exits 2 for usage errors and 0 for --help / --version.
        Err(e) => e.exit(),
    };
    let result = match &cli.command {
        Command::Scenario(cmd) => scenario::run(cmd),
        Command::Render(args) => render::run(args),
        Command::Verify(args) => verify::run(args),
        Command::Plan(args) => plan::run(args),
    };
    match result {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::from(1),
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(1)
        }
    }
}
