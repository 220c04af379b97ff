//! `cargo xtask bench`: builds the release `dynoflux-bench` binary
//! (crates/dynoflux-bench) and runs `dynoflux-bench run` with the options,
//! from the caller's folder (relative paths keep their meaning) and with
//! `--root` set to this repository. The harness prints the summary table at
//! the end. xtask itself does not link the harness, so that it stays light.

use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use anyhow::{Context as _, bail};

/// Options of `cargo xtask bench` (docs/benchmark.md); unset options take
/// the profile's values.
#[derive(clap::Args)]
pub struct BenchArgs {
    /// `quick` (a few instances, all planners, 2 runs of 15 s: about 6 min on
    /// 2 cores), `paper` (25 instances, 20 runs of 180 s) or a profile file.
    #[arg(long, default_value = "quick")]
    profile: String,
    /// Planner names or configuration labels, comma-separated.
    #[arg(long)]
    planners: Option<String>,
    /// Scenario globs or names (`unicycle1/wait`), comma-separated.
    #[arg(long)]
    scenarios: Option<String>,
    /// Runs per (scenario, planner): seeds 0..N.
    #[arg(long)]
    runs: Option<u64>,
    /// Wall-clock limit per run [s].
    #[arg(long)]
    time_limit: Option<f64>,
    /// Parallel runs (0 = all cores).
    #[arg(long)]
    jobs: Option<usize>,
    /// Run only shard k of N (`--shard 2/8`), e.g. one Slurm array task.
    #[arg(long)]
    shard: Option<String>,
    /// Experiment name (default: the profile's); results go to results/<experiment>/.
    #[arg(long)]
    experiment: Option<String>,
    /// Output folder (default: results/<experiment> in the repository).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Further `dynoflux-bench run` options after `--`, e.g. `-- --retry-errors --dry-run`.
    #[arg(last = true, value_name = "RUN_OPTIONS")]
    extra: Vec<String>,
}

/// Builds the harness and runs `dynoflux-bench run` with `args`.
pub fn run(args: &BenchArgs) -> anyhow::Result<()> {
    let mut argv: Vec<OsString> = vec!["run".into(), "--profile".into(), args.profile.clone().into()];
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
    run_harness(argv)
}

/// Builds `dynoflux-bench` in release mode and runs it with `argv` plus
/// `--root <repository>`; fails with the harness's exit status.
pub fn run_harness(mut argv: Vec<OsString>) -> anyhow::Result<()> {
    let root = repo_root();
    let exe = build_harness(&root)?;
    argv.push("--root".into());
    argv.push(root.into());
    let status = Command::new(&exe).args(&argv).status().with_context(|| format!("cannot start {}", exe.display()))?;
    if !status.success() {
        bail!("dynoflux-bench failed ({status})");
    }
    Ok(())
}

/// `cargo build --release -p dynoflux-bench` (quiet); returns the binary's
/// path as cargo reports it (so CARGO_TARGET_DIR is respected).
fn build_harness(root: &Path) -> anyhow::Result<PathBuf> {
    eprintln!("cargo xtask: building dynoflux-bench (release)");
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| OsString::from("cargo"));
    let output = Command::new(cargo)
        .args(["build", "--release", "--quiet", "-p", "dynoflux-bench", "--bin", "dynoflux-bench"])
        .args(["--message-format", "json-render-diagnostics", "--manifest-path"])
        .arg(root.join("Cargo.toml"))
        .stderr(Stdio::inherit())
        .output()
        .context("cannot run cargo to build dynoflux-bench")?;
    if !output.status.success() {
        bail!("building dynoflux-bench failed ({})", output.status);
    }
    let stdout = String::from_utf8_lossy(&output.stdout);
    for line in stdout.lines() {
        let Ok(msg) = serde_json::from_str::<serde_json::Value>(line) else { continue };
        if msg["reason"] == "compiler-artifact"
            && msg["target"]["name"] == "dynoflux-bench"
            && let Some(exe) = msg["executable"].as_str()
        {
            return Ok(PathBuf::from(exe));
        }
    }
    bail!("cargo built dynoflux-bench but reported no executable")
}

/// The repository root (the folder above `xtask/`).
fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().map(Path::to_path_buf).unwrap_or_else(|| PathBuf::from("."))
}
