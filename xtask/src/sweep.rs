//! `cargo xtask sweep <file>`: runs a sweep file (a profile with a `[grid]`,
//! e.g. crates/dynoflux-bench/sweeps/delta.toml) through the release
//! `dynoflux-bench sweep`; every record is tagged with its grid point, and
//! the long summary is printed at the end.

use std::ffi::OsString;
use std::path::PathBuf;

/// Options of `cargo xtask sweep`.
#[derive(clap::Args)]
pub struct SweepArgs {
    /// The sweep file (TOML); the shipped ones are in crates/dynoflux-bench/sweeps/.
    file: PathBuf,
    /// Planner names, comma-separated (default: the file's).
    #[arg(long)]
    planners: Option<String>,
    /// Scenario globs or names (`unicycle1/wait`), comma-separated (default: the file's).
    #[arg(long)]
    scenarios: Option<String>,
    /// Runs per (scenario, configuration): seeds 0..N (default: the file's).
    #[arg(long)]
    runs: Option<u64>,
    /// Wall-clock limit per run [s] (default: the file's).
    #[arg(long)]
    time_limit: Option<f64>,
    /// Parallel runs (0 = all cores).
    #[arg(long)]
    jobs: Option<usize>,
    /// Run only shard k of N (`--shard 2/8`).
    #[arg(long)]
    shard: Option<String>,
    /// Experiment name (default: the file's `name`).
    #[arg(long)]
    experiment: Option<String>,
    /// Output folder (default: results/<experiment> in the repository).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Further `dynoflux-bench sweep` options after `--`, e.g. `-- --dry-run`.
    #[arg(last = true, value_name = "SWEEP_OPTIONS")]
    extra: Vec<String>,
}

/// Builds the harness and runs `dynoflux-bench sweep <file>`.
pub fn run(args: &SweepArgs) -> anyhow::Result<()> {
    let mut argv: Vec<OsString> = vec!["sweep".into(), args.file.clone().into()];
    let mut opt = |name: &str, value: Option<String>| {
        if let Some(v) = value {
            argv.push(format!("--{name}").into());
            argv.push(v.into());
        }
    };
    opt("planners", args.planners.clone());
    opt("scenarios", args.scenarios.clone());
    opt("runs", args.runs.map(|v| v.to_string()));
    opt("time-limit", args.time_limit.map(|v| v.to_string()));
    opt("jobs", args.jobs.map(|v| v.to_string()));
    opt("shard", args.shard.clone());
    opt("experiment", args.experiment.clone());
    if let Some(out) = &args.out {
        argv.push("--out".into());
        argv.push(out.clone().into());
    }
    argv.extend(args.extra.iter().map(OsString::from));
    crate::bench::run_harness(argv)
}
