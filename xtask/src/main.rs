//! `cargo xtask`: the one place for repository automation (primitive
//! generation, benchmarks, sweeps, reports and their check in a browser).
//! Each subcommand lives in its own module; this file only parses the
//! command line and dispatches.

mod bench;
mod gen_primitives;
mod report;
mod report_check;
mod scenarios_doc;
mod study;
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
    /// Run one study of docs/parameter-study.md: a sweep file in first-solution mode (sr, t_1) and
    /// anytime (c), into results/published/<name>/, records only.
    Study(study::StudyArgs),
    /// Aggregate run records into Table II (Markdown, LaTeX, CSV), plots, pictures and one HTML page (polars).
    Report(report::ReportArgs),
    /// Regenerate docs/scenarios.md's overview and per-instance sections and the pictures in
    /// docs/img/scenarios/ from the scenario files, witnesses and bounds (--check: only compare).
    ScenariosDoc(ScenariosDocArgs),
    /// Open a report's report.html in headless Chromium: fail on console errors or images that do not
    /// show, and save a screenshot (PNG).
    ReportCheck(report_check::ReportCheckArgs),
}

/// Options of `cargo xtask scenarios-doc`.
#[derive(clap::Args)]
struct ScenariosDocArgs {
    /// Write nothing; fail when a generated file differs from the committed one.
    #[arg(long)]
    check: bool,
}

fn scenarios_doc(args: &ScenariosDocArgs) -> anyhow::Result<()> {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("xtask sits in the repository root");
    if args.check {
        let stale = scenarios_doc::stale(root).map_err(anyhow::Error::msg)?;
        if !stale.is_empty() {
            let list: Vec<String> = stale.iter().map(|p| p.display().to_string()).collect();
            anyhow::bail!("out of date (run `cargo xtask scenarios-doc`): {}", list.join(", "));
        }
        println!("docs/scenarios.md and its pictures are up to date");
        return Ok(());
    }
    for g in scenarios_doc::generate(root).map_err(anyhow::Error::msg)? {
        let path = root.join(&g.path);
        let tmp = path.with_extension("tmp");
        std::fs::write(&tmp, &g.text).map_err(|e| anyhow::anyhow!("{}: {e}", tmp.display()))?;
        std::fs::rename(&tmp, &path).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
        println!("wrote {}", g.path.display());
    }
    Ok(())
}

fn main() -> anyhow::Result<()> {
    let cli = Cli::parse();
    match cli.command {
        Command::GenPrimitives(args) => gen_primitives::run(args),
        Command::Bench(args) => bench::run(&args),
        Command::Sweep(args) => sweep::run(&args),
        Command::Study(args) => study::run(&args),
        Command::Report(args) => report::run(&args),
        Command::ScenariosDoc(args) => scenarios_doc(&args),
        Command::ReportCheck(args) => report_check::run(&args),
    }
}
