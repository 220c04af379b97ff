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
    #[command(flatten)]
    overrides: RunOverrides,
    /// Further `dynoflux-bench run` options after `--`, e.g. `-- --retry-errors --dry-run`.
    #[arg(last = true, value_name = "RUN_OPTIONS")]
    extra: Vec<String>,
}

/// The matrix and execution overrides shared by `cargo xtask bench` and
/// `cargo xtask sweep`; unset ones keep the profile's or sweep file's value.
#[derive(clap::Args)]
pub struct RunOverrides {
    /// Planner names or configuration labels, comma-separated.
    #[arg(long)]
    planners: Option<String>,
    /// Scenario globs or names (`unicycle1/wait`), comma-separated.
    #[arg(long)]
    scenarios: Option<String>,
    /// Runs per (scenario, configuration): seeds 0..N.
    #[arg(long)]
    runs: Option<u64>,
    /// Wall-clock limit per run [s].
    #[arg(long)]
    time_limit: Option<f64>,
    /// End each run at its first solution (sr and t_1 studies; costs become first-solution costs).
    #[arg(long)]
    stop_at_first_solution: bool,
    /// Parallel runs (0 = all cores).
    #[arg(long)]
    jobs: Option<usize>,
    /// Run only shard k of N (`--shard 2/8`), e.g. one Slurm array task.
    #[arg(long)]
    shard: Option<String>,
    /// Experiment name (default: the profile's or sweep file's `name`); results go to results/<experiment>/.
    #[arg(long)]
    experiment: Option<String>,
    /// Output folder (default: results/<experiment> in the repository).
    #[arg(long)]
    out: Option<PathBuf>,
}

impl RunOverrides {
    /// Appends the set overrides to `argv` as `dynoflux-bench` options.
    pub fn push_to(&self, argv: &mut Vec<OsString>) {
        let mut opt = |name: &str, value: Option<OsString>| {
            if let Some(v) = value {
                argv.push(format!("--{name}").into());
                argv.push(v);
            }
        };
        opt("planners", self.planners.clone().map(Into::into));
        opt("scenarios", self.scenarios.clone().map(Into::into));
        opt("runs", self.runs.map(|v| v.to_string().into()));
        opt("time-limit", self.time_limit.map(|v| v.to_string().into()));
        opt("jobs", self.jobs.map(|v| v.to_string().into()));
        opt("shard", self.shard.clone().map(Into::into));
        opt("experiment", self.experiment.clone().map(Into::into));
        opt("out", self.out.clone().map(Into::into));
        if self.stop_at_first_solution {
            argv.push("--stop-at-first-solution".into());
        }
    }
}

/// Builds the harness and runs `dynoflux-bench run` with `args`.
pub fn run(args: &BenchArgs) -> anyhow::Result<()> {
    run_harness(harness_argv(args))
}

/// The `dynoflux-bench run` arguments for `args` (without `--root`).
fn harness_argv(args: &BenchArgs) -> Vec<OsString> {
    let mut argv: Vec<OsString> = vec!["run".into(), "--profile".into(), args.profile.clone().into()];
    args.overrides.push_to(&mut argv);
    argv.extend(args.extra.iter().map(OsString::from));
    argv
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

#[cfg(test)]
mod tests {
    use clap::Parser;

    use super::*;

    #[derive(Parser)]
    struct Cli {
        #[command(flatten)]
        bench: BenchArgs,
    }

    fn argv(line: &[&str]) -> Vec<String> {
        let cli = Cli::try_parse_from(std::iter::once("bench").chain(line.iter().copied())).unwrap();
        harness_argv(&cli.bench).into_iter().map(|a| a.to_string_lossy().into_owned()).collect()
    }

    #[test]
    fn only_the_set_overrides_reach_the_harness_in_a_fixed_order() {
        assert_eq!(argv(&[]), ["run", "--profile", "quick"]);
        assert_eq!(
            argv(&["--out", "o", "--runs", "3", "--profile", "paper", "--time-limit", "2.5", "--", "--dry-run"]),
            ["run", "--profile", "paper", "--runs", "3", "--time-limit", "2.5", "--out", "o", "--dry-run"]
        );
        assert_eq!(
            argv(&["--stop-at-first-solution", "--runs", "3", "--", "--dry-run"]),
            ["run", "--profile", "quick", "--runs", "3", "--stop-at-first-solution", "--dry-run"]
        );
        assert_eq!(
            argv(&["--planners", "kist", "--scenarios", "u/*", "--jobs", "1", "--shard", "2/4", "--experiment", "e"]),
            [
                "run",
                "--profile",
                "quick",
                "--planners",
                "kist",
                "--scenarios",
                "u/*",
                "--jobs",
                "1",
                "--shard",
                "2/4",
                "--experiment",
                "e"
            ]
        );
    }
}
