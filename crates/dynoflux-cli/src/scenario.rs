//! `dynoflux scenario check`, `dynoflux scenario bound` and
//! `dynoflux scenario import-dynobench`.

use std::path::{Path, PathBuf};

use anyhow::Context as _;
use clap::Subcommand;
use dynoflux_scenario::bound::{BoundOptions, arrival_lower_bound};
use dynoflux_scenario::{DEFAULT_IMPORT_GOAL_TOLERANCE, Scenario, check, import_dynobench};

use crate::trajectory_file;

/// The `scenario` subcommands.
#[derive(Subcommand)]
pub(crate) enum Command {
    /// Validate scenario files: the file itself, the witness it names (must
    /// pass the checker), its static witness (must pass without the moving
    /// obstacles and fail with them) and its `earliest_arrival` claim (must
    /// not exceed the certified arrival-time bound). One line per file; exits
    /// 0 only if all are valid.
    Check {
        /// Scenario files (TOML).
        #[arg(required = true)]
        files: Vec<PathBuf>,
    },
    /// Print the certified lower bound on the arrival time (and cost) of each
    /// instance, with and without its moving obstacles, in seconds.
    Bound {
        /// Scenario files (TOML).
        #[arg(required = true)]
        files: Vec<PathBuf>,
        /// One JSON object per line: `file`, `name`, `t_lb`, `t_lb_static`,
        /// `reached`, `t_free`, `slab`, `cell`, `millis`.
        #[arg(long)]
        json: bool,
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
        Command::Bound { files, json } => Ok(bound_files(files, *json)),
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
                if let Err(why) = check_static_witness(&s) {
                    all_ok = false;
                    line = format!("FAIL {}: {why}", path.display());
                } else if s.static_witness_path().is_some() {
                    line.push_str(", static witness ok");
                }
                if let Some(claim) = s.earliest_arrival() {
                    let b = arrival_lower_bound(&s, &BoundOptions::default());
                    if b.t_lb + 1e-9 < claim {
                        all_ok = false;
                        line = format!(
                            "FAIL {}: earliest_arrival = {claim} s is not certified: the bound is {} s",
                            path.display(),
                            b.t_lb
                        );
                    } else {
                        line.push_str(&format!(", earliest arrival {claim} s certified (bound {} s)", b.t_lb));
                    }
                }
                println!("{line}");
            }
        }
    }
    all_ok
}

/// The static witness must pass the checker on the instance without its
/// moving obstacles and fail it on the real instance.
fn check_static_witness(s: &Scenario) -> Result<(), String> {
    let Some(w) = s.static_witness_path() else { return Ok(()) };
    let traj = trajectory_file::load(w, s.robot()).map_err(|e| format!("static witness: {e:#}"))?;
    let without = s.without_moving_obstacles();
    let report = check(&without, &traj);
    if !report.is_valid() {
        return Err(format!(
            "static witness {} fails without the moving obstacles: {}",
            w.display(),
            report.failures().join(", ")
        ));
    }
    if check(s, &traj).is_valid() {
        return Err(format!(
            "static witness {} passes with the moving obstacles: they do not matter to it",
            w.display()
        ));
    }
    Ok(())
}

fn bound_files(files: &[PathBuf], json: bool) -> bool {
    let mut all_ok = true;
    for path in files {
        let s = match Scenario::load(path) {
            Ok(s) => s,
            Err(e) => {
                all_ok = false;
                eprintln!("FAIL {e}");
                continue;
            }
        };
        let clock = std::time::Instant::now();
        let b = arrival_lower_bound(&s, &BoundOptions::default());
        let st = arrival_lower_bound(&s, &BoundOptions { static_only: true, ..BoundOptions::default() });
        let millis = clock.elapsed().as_secs_f64() * 1e3;
        if json {
            let obj = serde_json::json!({
                "file": path.display().to_string(),
                "name": s.name(),
                "t_lb": b.t_lb,
                "t_lb_static": st.t_lb,
                "reached": b.reached,
                "t_free": b.t_free,
                "slab": b.slab,
                "cell": b.cell,
                "millis": millis,
            });
            println!("{obj}");
        } else {
            let not = if b.reached { "" } else { " (goal not reached before the horizon)" };
            println!(
                "{}: T_lb = {:.2} s{not}, static {:.2} s, free space {:.2} s (slab {:.2} s, cell {:.4} m, {:.0} ms)",
                s.name(),
                b.t_lb,
                st.t_lb,
                b.t_free,
                b.slab,
                b.cell,
                millis
            );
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
