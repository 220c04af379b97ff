//! `dynoflux scenario check` and `dynoflux scenario import-dynobench`.

use std::path::{Path, PathBuf};

use anyhow::Context as _;
use clap::Subcommand;
use dynoflux_scenario::{DEFAULT_IMPORT_GOAL_TOLERANCE, Scenario, check, import_dynobench};

use crate::trajectory_file;

/// The `scenario` subcommands.
#[derive(Subcommand)]
pub(crate) enum Command {
    /// Validate scenario files (and the witness each names); one line per file.
    /// Exits 0 only if all are valid.
    Check {
        /// Scenario files (TOML).
        #[arg(required = true)]
        files: Vec<PathBuf>,
    },
    /// Convert a Dynobench problem YAML into a scenario file (TOML).
    ImportDynobench {
        /// The Dynobench problem file.
        problem: PathBuf,
        /// Where to write the scenario.
        #[arg(short, long)]
        output: PathBuf,
        /// Goal tolerance (model distance) of the new scenario.
        #[arg(long, default_value_t = DEFAULT_IMPORT_GOAL_TOLERANCE, value_parser = positive)]
        goal_tolerance: f64,
        /// Scenario name (default: <robot>/<problem name>).
        #[arg(long)]
        name: Option<String>,
    },
}

pub(crate) fn run(cmd: &Command) -> anyhow::Result<bool> {
    match cmd {
        Command::Check { files } => Ok(check_files(files)),
        Command::ImportDynobench { problem, output, goal_tolerance, name } => {
            import(problem, output, *goal_tolerance, name.as_deref())
        }
    }
}

fn check_files(files: &[PathBuf]) -> bool {
    let mut all_ok = true;
    for path in files {
        match Scenario::load(path) {
            Err(e) => {
                all_ok = false;
                println!("FAIL {e}");
            }
            Ok(s) => {
                let mut line = format!(
                    "ok   {}: {} ({}, {} obstacles, hash {})",
                    path.display(),
                    s.name(),
                    s.robot(),
                    s.world().obstacles().len(),
                    s.source_hash()
                );
                if let Some(w) = s.witness_path() {
                    match trajectory_file::load(w, s.robot()) {
                        Err(e) => {
                            all_ok = false;
                            line = format!("FAIL {}: witness: {e:#}", path.display());
                        }
                        Ok(traj) => {
                            let report = check(&s, &traj);
                            if report.is_valid() {
                                line.push_str(&format!(", witness ok (cost {} s)", traj.cost));
                            } else {
                                all_ok = false;
                                line = format!(
                                    "FAIL {}: witness {} fails: {}",
                                    path.display(),
                                    w.display(),
                                    report.failures().join(", ")
                                );
                                if let Some(p) = &report.problem {
                                    line.push_str(p);
                                }
                            }
                        }
                    }
                }
                println!("{line}");
            }
        }
    }
    all_ok
}

fn import(problem: &Path, output: &Path, goal_tolerance: f64, name: Option<&str>) -> anyhow::Result<bool> {
    let origin = problem.display().to_string();
    let text = std::fs::read_to_string(problem).with_context(|| format!("{origin}: cannot read"))?;
    let mut spec = import_dynobench(&text, &origin, goal_tolerance)?;
    if let Some(n) = name {
        spec.name = n.to_owned();
    }
    // Refuse to write a scenario that would not load.
    Scenario::from_spec(spec.clone(), &output.display().to_string())?;
    spec.save_toml(output)?;
    println!("wrote {} ({}, {} obstacles)", output.display(), spec.name, spec.obstacles.len());
    Ok(true)
}

/// A positive, finite number (clap value parser).
pub(crate) fn positive(s: &str) -> Result<f64, String> {
    let x: f64 = s.parse().map_err(|e| format!("not a number: {e}"))?;
    if x.is_finite() && x > 0.0 { Ok(x) } else { Err(format!("must be positive and finite, got {x}")) }
}
