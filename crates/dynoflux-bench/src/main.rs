//! `dynoflux-bench`: run benchmark experiments and sweeps, merge and
//! summarise their records, and keep the instances' witnesses.
//! docs/benchmark.md is the user's guide.

use std::io::{BufRead as _, Read as _, Write as _};
use std::path::PathBuf;

use anyhow::{Context as _, bail};
use clap::{Args, Parser, Subcommand};

use dynoflux_bench::matrix::Shard;
use dynoflux_bench::profile::ExperimentFile;
use dynoflux_bench::runner::Grace;
use dynoflux_bench::store::{ReadMode, read_records};
use dynoflux_bench::{Overrides, ResolveOptions, RunnerOptions, WorkerRequest, resolve, run_experiment, summarize};

/// Exit status of a worker whose parent went away (its stdin closed).
const EXIT_ORPHANED: i32 = 3;

/// Benchmark harness of DynoFluxBench: experiments of scenarios x planner
/// configurations x seeds, one worker process per run, resumable JSON Lines
/// records (docs/records.md), sharding and sweeps.
#[derive(Parser)]
#[command(name = "dynoflux-bench", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run an experiment (a profile): skips runs that already have a record,
    /// then prints the summary table.
    Run {
        /// `quick` (default: a few instances, all planners, ~6 min on 2 cores),
        /// `paper` (the full protocol: 25 instances, 20 runs on the exam seeds 1000-1019, 180 s) or a profile file.
        #[arg(long, default_value = "quick")]
        profile: String,
        #[command(flatten)]
        common: CommonArgs,
    },
    /// Run a sweep file (a profile with a `[grid]`): records are tagged with
    /// the swept values; prints the long summary.
    Sweep {
        /// The sweep file (TOML), e.g. crates/dynoflux-bench/sweeps/delta.toml.
        file: PathBuf,
        #[command(flatten)]
        common: CommonArgs,
    },
    /// Merge records files (e.g. the shards of an experiment) into one;
    /// duplicates are dropped, a success replaces an error of the same run.
    Merge {
        /// Input records files.
        #[arg(required = true)]
        inputs: Vec<PathBuf>,
        /// Output file (written atomically; may be one of the inputs).
        #[arg(short, long)]
        output: PathBuf,
    },
    /// Keep only the best trajectory per (instance, configuration) of a
    /// records file and delete the other trajectory files it names (for the
    /// committed folders under results/published/; the records stay as they are).
    PruneTrajectories {
        /// The records file (its trajectories/ folder beside it).
        records: PathBuf,
    },
    /// Print the summary table of records files.
    Summary {
        /// Records files.
        #[arg(required = true)]
        inputs: Vec<PathBuf>,
        /// One row per (instance, configuration) with every statistic.
        #[arg(long)]
        long: bool,
    },
    /// Keep per instance the best checked solution of the records as
    /// scenarios/<robot>/<environment>.witness.json (re-checked; replaced only
    /// if cheaper) and print the calibration against the paper's costs.
    Witnesses {
        /// Records files.
        #[arg(required = true)]
        inputs: Vec<PathBuf>,
        /// Repository root (where scenarios/ is).
        #[arg(long, default_value = ".")]
        root: PathBuf,
    },
    /// Make one run (internal: the parent sends the request on stdin).
    #[command(hide = true)]
    Worker {
        /// Exit when stdin closes (the parent died).
        #[arg(long)]
        watch_stdin: bool,
    },
}

/// Options shared by `run` and `sweep`.
#[derive(Args)]
struct CommonArgs {
    /// Planner names or configuration labels, comma-separated (default: the profile's).
    #[arg(long, value_delimiter = ',')]
    planners: Option<Vec<String>>,
    /// Scenario globs or names (`unicycle1/wait`), comma-separated (default: the profile's).
    #[arg(long, value_delimiter = ',')]
    scenarios: Option<Vec<String>>,
    /// Runs per (scenario, configuration): the first N of the profile's `seeds`
    /// (continued upwards if it lists fewer), or seeds 0..N if it gives `runs`
    /// (default: the profile's).
    #[arg(long)]
    runs: Option<u64>,
    /// Wall-clock limit per run in seconds (default: the profile's).
    #[arg(long)]
    time_limit: Option<f64>,
    /// Iteration limit per run (default: the profile's, usually none).
    #[arg(long)]
    iteration_limit: Option<u64>,
    /// End each run at its first solution, for sr and t_1 studies; costs are
    /// then first-solution costs (default: the profile's, usually off).
    #[arg(long)]
    stop_at_first_solution: bool,
    /// Parallel runs (default: the profile's, 0 = all cores).
    #[arg(long)]
    jobs: Option<usize>,
    /// Run only shard k of N (1 <= k <= N): the runs with matrix index i % N == k - 1.
    #[arg(long)]
    shard: Option<Shard>,
    /// Experiment name (default: the profile's `name`).
    #[arg(long)]
    experiment: Option<String>,
    /// Output folder (default: <root>/results/<experiment>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Records file (default: <out>/records.jsonl, or <out>/records-shard<k>of<N>.jsonl with --shard).
    #[arg(long)]
    records: Option<PathBuf>,
    /// Repository root: scenario globs and primitive paths start here.
    #[arg(long, default_value = ".")]
    root: PathBuf,
    /// Seconds added to 1.5 x the time limit before a run that does not end is killed.
    #[arg(long, default_value_t = 10.0)]
    grace: f64,
    /// Remove the error records first and make those runs again.
    #[arg(long)]
    retry_errors: bool,
    /// Show the plan (runs, worst-case time) and exit without running.
    #[arg(long)]
    dry_run: bool,
    /// Print one line per run instead of a progress bar.
    #[arg(long)]
    no_progress_bar: bool,
    /// Print nothing but the summary.
    #[arg(long)]
    quiet: bool,
    /// Do not print the summary at the end.
    #[arg(long)]
    no_summary: bool,
    /// Print the long summary (one row per instance and configuration).
    #[arg(long)]
    long: bool,
    /// Offer the built-in test planners (test-forward, test-none, test-panic, test-hang) for testing the harness.
    #[arg(long, hide = true)]
    test_planners: bool,
}

fn main() -> std::process::ExitCode {
    match dispatch(Cli::parse()) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}

fn dispatch(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Run { profile, common } => {
            let (file, origin) = ExperimentFile::load(&profile)?;
            run(file, &origin, &common, false)
        }
        Command::Sweep { file, common } => {
            let origin = file.display().to_string();
            let (f, _) = ExperimentFile::load(&origin)?;
            if !f.is_sweep() {
                bail!("{origin}: grid: a sweep file needs a non-empty [grid] (use `run --profile` for a profile)");
            }
            run(f, &origin, &common, true)
        }
        Command::Merge { inputs, output } => {
            let report = dynoflux_bench::merge(&inputs, &output)?;
            for n in &report.notes {
                eprintln!("note: {n}");
            }
            println!("{}: {} records ({} duplicates left out)", output.display(), report.written, report.duplicates);
            Ok(())
        }
        Command::PruneTrajectories { records } => {
            let report = dynoflux_bench::prune_trajectories(&records)?;
            println!(
                "{}: kept {} trajectories (the best per cell), deleted {}",
                records.display(),
                report.kept.len(),
                report.removed.len()
            );
            Ok(())
        }
        Command::Summary { inputs, long } => {
            let mut records = Vec::new();
            for f in &inputs {
                if !f.exists() {
                    bail!("{}: no such records file", f.display());
                }
                let loaded = read_records(f, ReadMode::Tolerant)?;
                for n in &loaded.notes {
                    eprintln!("note: {n}");
                }
                records.extend(loaded.records);
            }
            let s = summarize(&records);
            print!("{}", if long { s.long_markdown() } else { s.markdown() });
            Ok(())
        }
        Command::Witnesses { inputs, root } => {
            let report = dynoflux_bench::update_witnesses(&root, &inputs)?;
            for n in &report.notes {
                eprintln!("note: {n}");
            }
            for e in report.entries.iter().filter(|e| e.written) {
                println!("wrote {} (cost {:.2} s)", e.file.display(), e.candidate.unwrap_or_default());
            }
            print!("{}", report.markdown());
            Ok(())
        }
        Command::Worker { watch_stdin } => worker(watch_stdin),
    }
}

fn run(mut file: ExperimentFile, origin: &str, a: &CommonArgs, sweep: bool) -> anyhow::Result<()> {
    let overrides = Overrides {
        experiment: a.experiment.clone(),
        scenarios: a.scenarios.clone(),
        planners: a.planners.clone(),
        runs: a.runs,
        time_limit: a.time_limit,
        iteration_limit: a.iteration_limit,
        stop_at_first_solution: a.stop_at_first_solution.then_some(true),
        jobs: a.jobs,
    };
    file.apply(&overrides, origin)?;
    let experiment = resolve(&file, origin, ResolveOptions { root: &a.root, test_planners: a.test_planners })?;
    let out = a.out.clone().unwrap_or_else(|| a.root.join("results").join(&experiment.name));
    let records = a.records.clone().unwrap_or_else(|| match a.shard {
        Some(s) => out.join(format!("records-shard{}of{}.jsonl", s.k, s.n)),
        None => out.join("records.jsonl"),
    });
    if !(a.grace.is_finite() && a.grace >= 0.0) {
        bail!("--grace must be a non-negative number of seconds, got {}", a.grace);
    }
    if a.dry_run {
        let runs = experiment.plans().into_iter().filter(|p| a.shard.is_none_or(|s| s.contains(p.index))).count();
        println!(
            "experiment {} ({origin}): {} scenarios x {} configurations x {} seeds = {} runs{}, time limit {} s{}",
            experiment.name,
            experiment.scenarios.len(),
            experiment.configs.len(),
            experiment.seeds.len(),
            experiment.len(),
            a.shard.map(|s| format!(" ({runs} in shard {s})")).unwrap_or_default(),
            experiment.time_limit,
            if experiment.stop_at_first_solution { ", stopping at the first solution" } else { "" }
        );
        for c in &experiment.configs {
            let p: Vec<String> = c.params.iter().map(|(n, v)| format!("{n}={v}")).collect();
            println!("  {}: {} {}", c.label, c.planner, p.join(" "));
        }
        println!("records: {}", records.display());
        return Ok(());
    }
    let opts = RunnerOptions {
        worker_exe: std::env::current_exe().context("cannot find the dynoflux-bench executable")?,
        root: a.root.clone(),
        out_dir: out.clone(),
        records: records.clone(),
        jobs: a.jobs,
        shard: a.shard,
        grace: Grace { extra: a.grace, ..Grace::default() },
        retry_errors: a.retry_errors,
        test_planners: a.test_planners,
        progress_bar: if a.no_progress_bar { Some(false) } else { None },
        quiet: a.quiet,
    };
    let report = run_experiment(&experiment, &opts)?;
    if !a.quiet {
        eprintln!(
            "{} runs made ({} solved, {} errors), {} skipped as already recorded; records: {}",
            report.ran,
            report.solved,
            report.errors,
            report.skipped,
            records.display()
        );
    }
    if !a.no_summary {
        let loaded = read_records(&records, ReadMode::Tolerant)?;
        let s = summarize(&loaded.records);
        print!("{}", if a.long || sweep { s.long_markdown() } else { s.markdown() });
    }
    Ok(())
}

fn worker(watch_stdin: bool) -> anyhow::Result<()> {
    let mut line = String::new();
    std::io::stdin().lock().read_line(&mut line).context("cannot read the worker request from stdin")?;
    let request: WorkerRequest = serde_json::from_str(&line).context("stdin: not a worker request")?;
    if watch_stdin {
        std::thread::spawn(|| {
            let mut sink = [0u8; 64];
            let mut stdin = std::io::stdin();
            while stdin.read(&mut sink).is_ok_and(|n| n > 0) {}
            std::process::exit(EXIT_ORPHANED);
        });
    }
    let result = dynoflux_bench::execute(&request);
    let mut out = std::io::stdout().lock();
    writeln!(out, "{}", serde_json::to_string(&result)?)?;
    out.flush()?;
    Ok(())
}
