//! `cargo xtask`: the one place for repository automation (primitive
//! generation, benchmarks, sweeps, reports and their check in a browser).
//! Each subcommand lives in its own module; this file only parses the
//! command line and dispatches.

mod bench;
mod gen_primitives;
mod report;
mod report_check;
mod sweep;

use clap::{Parser, Subcommand};

/// Repository automation for DynoFluxBench.
#[derive(Parser)]
#[command(name = "cargo xtask", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Generate the motion-primitive sets (or print their statistics with --stats).
    GenPrimitives(gen_primitives::GenPrimitivesArgs),
    /// Run a benchmark profile (quick, paper or a file) with the release harness and print the table.
    Bench(bench::BenchArgs),
    /// Run a parameter sweep file with the release harness; records are tagged with the swept values.
    Sweep(sweep::SweepArgs),
    /// Aggregate run records into Table II (Markdown, LaTeX, CSV), plots, pictures and one HTML page (polars).
    Report(report::ReportArgs),
    /// Open a report's report.html in headless Chromium: fail on console errors or images that do not
    /// show, and save a screenshot (PNG).
    ReportCheck(report_check::ReportCheckArgs),
}

fn main() -> anyhow::Result<()> {
    let cli = Cli::parse();
    match cli.command {
        Command::GenPrimitives(args) => gen_primitives::run(args),
        Command::Bench(args) => bench::run(&args),
        Command::Sweep(args) => sweep::run(&args),
        Command::Report(args) => report::run(&args),
        Command::ReportCheck(args) => report_check::run(&args),
    }
}
