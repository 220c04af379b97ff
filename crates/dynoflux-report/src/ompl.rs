//! The runs as an SQLite database in the schema of OMPL's benchmark
//! databases (the one `ompl_benchmark_statistics.py` builds from benchmark
//! logs), so that Planner Arena and OMPL's scripts can read our experiments.
//!
//! Mapping (docs/report.md has the reasons):
//! - `experiments`: one row per (record experiment, scenario), since an OMPL
//!   experiment is one planning problem with many planners and runs. The
//!   OMPL columns (`name` = the scenario, `timelimit`, `runcount` = runs per
//!   config, `totaltime` = the sum of the runs' solve times, `version` =
//!   `DynoFluxBench <git rev>`, `cpuinfo`, `date` of the first run (UTC),
//!   `seed` = the first run's seed index, `setup` = what ran) and three of
//!   ours (`benchmark`, `robot`, `scenario_file`).
//! - `plannerConfigs`: one row per config label, `name` = `control_<config>`
//!   (OMPL's prefix for kinodynamic planners, which its tools strip for
//!   display), `settings` = the parameter values, `name = value;` each.
//! - `runs`: one row per run. OMPL's own properties: `time` (wall time of
//!   `solve` [s]), `solved`, `approximate_solution` (always 0),
//!   `correct_solution` (1 for a solved run, whose solutions passed the
//!   checker; null otherwise), `solution_length` and `best_cost` (both the
//!   best cost c [s], a trajectory duration, which is what OMPL's control
//!   paths report as length), `status` (an enum, described in `enums`),
//!   `graph_states` (forward + reverse tree nodes). Ours: `time_first_solution`
//!   (t_1 [s]), `cost_first_solution` [s], `seed`, the planner counters,
//!   `setup_time` [s], and as text `run_id`, `error`, `trajectory`.
//! - `progress`: OMPL's anytime samples, `best_cost` [s] of each run at
//!   [`PROGRESS_SAMPLES`] evenly spaced times `k * timelimit / N` (null before
//!   the run's first solution), the same times for every run of an
//!   experiment, as OMPL samples every run on one clock.
//! - `dynoflux_trace`: the exact anytime trace `(time, best_cost)` of each
//!   run, one row per improvement (a table of ours; OMPL's tools ignore it).
//! - two views as OMPL's script makes them: `bestPlannerConfigsPerExperiment`
//!   and `bestPlannerConfigs` (mean solved and mean time per config).
//!
//! The file is written as a whole: into a temporary file beside it, then
//! renamed over it.

use std::collections::BTreeMap;
use std::path::Path;

use rusqlite::{Connection, params};

use crate::error::ReportError;
use crate::records::{Run, RunOutcome};

/// How many `progress` rows each run gets (evenly spaced over its time limit).
pub const PROGRESS_SAMPLES: usize = 100;

/// OMPL's planner status names, in the order of its `PlannerStatus`; the
/// `status` column holds an index into this list.
pub const STATUS_NAMES: [&str; 10] = [
    "Unknown status",
    "Invalid start",
    "Invalid goal",
    "Unrecognized goal type",
    "Timeout",
    "Approximate solution",
    "Exact solution",
    "Crash",
    "Abort",
    "Infeasible",
];

/// The `status` value of an outcome: solved is an exact solution, no
/// solution a timeout, an error a crash.
pub fn status_of(outcome: RunOutcome) -> i64 {
    match outcome {
        RunOutcome::Solved => 6,
        RunOutcome::NoSolution => 4,
        RunOutcome::InvalidStart => 1,
        RunOutcome::InvalidGoal => 2,
        RunOutcome::Error => 7,
    }
}

/// What [`write_ompl_db`] wrote.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct OmplCounts {
    /// Rows of `experiments`.
    pub experiments: usize,
    /// Rows of `plannerConfigs`.
    pub planner_configs: usize,
    /// Rows of `runs`.
    pub runs: usize,
    /// Rows of `progress`.
    pub progress: usize,
}

const SCHEMA_SQL: &str = "
PRAGMA foreign_keys = ON;
CREATE TABLE experiments (
    id INTEGER PRIMARY KEY AUTOINCREMENT, name VARCHAR(512), totaltime REAL, timelimit REAL,
    memorylimit REAL, runcount INTEGER, version VARCHAR(128), hostname VARCHAR(1024), cpuinfo TEXT,
    date DATETIME, seed VARCHAR(24), setup TEXT,
    benchmark VARCHAR(512), robot VARCHAR(128), scenario_file VARCHAR(1024));
CREATE TABLE plannerConfigs (id INTEGER PRIMARY KEY AUTOINCREMENT, name VARCHAR(512) NOT NULL, settings TEXT);
CREATE TABLE enums (name VARCHAR(512), value INTEGER, description TEXT, PRIMARY KEY (name, value));
CREATE TABLE runs (
    id INTEGER PRIMARY KEY AUTOINCREMENT, experimentid INTEGER, plannerid INTEGER,
    time REAL, solved BOOLEAN, approximate_solution BOOLEAN, correct_solution BOOLEAN,
    solution_length REAL, best_cost REAL, status ENUM, graph_states INTEGER,
    time_first_solution REAL, cost_first_solution REAL, seed INTEGER,
    iterations INTEGER, forward_nodes INTEGER, reverse_nodes INTEGER, collision_checks INTEGER,
    primitive_applications INTEGER, rollouts INTEGER, ddp_calls INTEGER, ddp_iterations INTEGER,
    checker_rejections INTEGER, search_time REAL, optimization_time REAL, setup_time REAL,
    run_id VARCHAR(512), error TEXT, trajectory VARCHAR(1024),
    FOREIGN KEY (experimentid) REFERENCES experiments(id) ON DELETE CASCADE,
    FOREIGN KEY (plannerid) REFERENCES plannerConfigs(id) ON DELETE CASCADE);
CREATE TABLE progress (
    runid INTEGER, time REAL, best_cost REAL, PRIMARY KEY (runid, time),
    FOREIGN KEY (runid) REFERENCES runs(id) ON DELETE CASCADE);
CREATE TABLE dynoflux_trace (
    runid INTEGER, time REAL, best_cost REAL,
    FOREIGN KEY (runid) REFERENCES runs(id) ON DELETE CASCADE);
CREATE VIEW bestPlannerConfigsPerExperiment AS
    SELECT plannerid, experimentid, AVG(solved) AS avg_solved, AVG(time) AS avg_total_time
    FROM runs GROUP BY plannerid, experimentid ORDER BY avg_solved DESC, avg_total_time ASC;
CREATE VIEW bestPlannerConfigs AS
    SELECT plannerid, AVG(solved) AS avg_solved, AVG(time) AS avg_total_time
    FROM runs GROUP BY plannerid ORDER BY avg_solved DESC, avg_total_time ASC;
";

/// Writes `runs` as an OMPL benchmark database at `path` (replacing it).
pub fn write_ompl_db(runs: &[Run], path: &Path) -> Result<OmplCounts, ReportError> {
    let name = path.file_name().ok_or_else(|| {
        ReportError::io(path, std::io::Error::new(std::io::ErrorKind::InvalidInput, "not a file path"))
    })?;
    let tmp = path.with_file_name(format!(".{}.tmp{}", name.to_string_lossy(), std::process::id()));
    let _ = std::fs::remove_file(&tmp);
    let result = fill(runs, &tmp).and_then(|counts| {
        std::fs::rename(&tmp, path).map_err(|e| ReportError::io(path, e))?;
        Ok(counts)
    });
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

fn fill(runs: &[Run], file: &Path) -> Result<OmplCounts, ReportError> {
    let sql = |e: rusqlite::Error| ReportError::Sqlite { path: file.to_path_buf(), source: e };
    let mut db = Connection::open(file).map_err(sql)?;
    db.execute_batch(SCHEMA_SQL).map_err(sql)?;
    let tx = db.transaction().map_err(sql)?;
    let mut counts = OmplCounts::default();
    {
        let mut enum_row = tx.prepare("INSERT INTO enums VALUES ('status', ?1, ?2)").map_err(sql)?;
        for (value, description) in STATUS_NAMES.iter().enumerate() {
            enum_row.execute(params![value as i64, description]).map_err(sql)?;
        }

        // Planner configs: one per label, its settings from the first run.
        let mut config_ids: BTreeMap<&str, i64> = BTreeMap::new();
        let mut config_row = tx.prepare("INSERT INTO plannerConfigs (name, settings) VALUES (?1, ?2)").map_err(sql)?;
        for run in runs {
            let spec = run.spec();
            if config_ids.contains_key(spec.config.as_str()) {
                continue;
            }
            let settings: String = spec.params.iter().map(|(k, v)| format!("{k} = {v};")).collect();
            let settings = format!("planner = {};{settings}", spec.planner);
            config_row.execute(params![format!("control_{}", spec.config), settings]).map_err(sql)?;
            config_ids.insert(&spec.config, tx.last_insert_rowid());
        }
        counts.planner_configs = config_ids.len();

        // Experiments: one per (record experiment, scenario), sorted.
        let mut groups: BTreeMap<(&str, &str), Vec<&Run>> = BTreeMap::new();
        for run in runs {
            groups.entry((&run.spec().scenario, &run.spec().experiment)).or_default().push(run);
        }
        let scenarios_of_experiment = |scenario: &str| groups.keys().filter(|(s, _)| *s == scenario).count();
        let mut experiment_row = tx
            .prepare(
                "INSERT INTO experiments (name, totaltime, timelimit, memorylimit, runcount, version, hostname, \
                 cpuinfo, date, seed, setup, benchmark, robot, scenario_file) \
                 VALUES (?1, ?2, ?3, 0, ?4, ?5, 'unknown', ?6, ?7, ?8, ?9, ?10, ?11, ?12)",
            )
            .map_err(sql)?;
        let mut run_row = tx
            .prepare(
                "INSERT INTO runs (experimentid, plannerid, time, solved, approximate_solution, correct_solution, \
                 solution_length, best_cost, status, graph_states, time_first_solution, cost_first_solution, seed, \
                 iterations, forward_nodes, reverse_nodes, collision_checks, primitive_applications, rollouts, \
                 ddp_calls, ddp_iterations, checker_rejections, search_time, optimization_time, setup_time, \
                 run_id, error, trajectory) VALUES (?1, ?2, ?3, ?4, 0, ?5, ?6, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, \
                 ?14, ?15, ?16, ?17, ?18, ?19, ?20, ?21, ?22, ?23, ?24, ?25, ?26)",
            )
            .map_err(sql)?;
        let mut progress_row = tx.prepare("INSERT INTO progress VALUES (?1, ?2, ?3)").map_err(sql)?;
        let mut trace_row = tx.prepare("INSERT INTO dynoflux_trace VALUES (?1, ?2, ?3)").map_err(sql)?;
        for ((scenario, experiment), members) in &groups {
            let first = members[0];
            let spec = first.spec();
            let time_limit = members.iter().map(|r| r.spec().time_limit).fold(0.0, f64::max);
            let total_time: f64 = members.iter().map(|r| r.result().wall_time).sum();
            let mut per_config: BTreeMap<&str, i64> = BTreeMap::new();
            for run in members {
                *per_config.entry(&run.spec().config).or_default() += 1;
            }
            let run_count = per_config.values().copied().max().unwrap_or(0);
            let started = members.iter().map(|r| r.record.provenance.started_unix).min().unwrap_or(0);
            let name = if scenarios_of_experiment(scenario) > 1 {
                format!("{scenario} ({experiment})")
            } else {
                (*scenario).to_owned()
            };
            let setup = format!(
                "DynoFluxBench experiment {experiment}: scenario {scenario} ({}, source hash {}), robot {}, \
                 primitives {} (first {}), time limit {} s{}",
                spec.scenario_file,
                spec.scenario_hash,
                spec.robot,
                spec.primitives,
                spec.primitive_count,
                spec.time_limit,
                spec.iteration_limit.map_or_else(String::new, |n| format!(", iteration limit {n}")),
            );
            experiment_row
                .execute(params![
                    name,
                    total_time,
                    time_limit,
                    run_count,
                    format!(
                        "DynoFluxBench {}",
                        most_common(members.iter().map(|r| r.record.provenance.git_rev.as_str()))
                    ),
                    most_common(members.iter().map(|r| r.record.provenance.machine.cpu.as_str())),
                    utc_date_time(started),
                    spec.seed.to_string(),
                    setup,
                    experiment,
                    spec.robot,
                    spec.scenario_file,
                ])
                .map_err(sql)?;
            let experiment_id = tx.last_insert_rowid();
            counts.experiments += 1;
            let sample_times: Vec<f64> =
                (1..=PROGRESS_SAMPLES).map(|k| k as f64 * time_limit / PROGRESS_SAMPLES as f64).collect();
            for run in members {
                let (spec, result) = (run.spec(), run.result());
                let stats = result.stats.clone().unwrap_or_default();
                let count =
                    |n: u64| -> Option<i64> { result.stats.as_ref().map(|_| i64::try_from(n).unwrap_or(i64::MAX)) };
                let timing = |x: f64| -> Option<f64> { result.stats.as_ref().map(|_| x) };
                let solved = run.solved();
                run_row
                    .execute(params![
                        experiment_id,
                        config_ids[spec.config.as_str()],
                        result.wall_time,
                        solved,
                        solved.then_some(true),
                        result.cost_best,
                        status_of(result.outcome),
                        count(stats.forward_nodes + stats.reverse_nodes),
                        result.t_first,
                        result.cost_first,
                        i64::try_from(spec.seed).unwrap_or(i64::MAX),
                        count(stats.iterations),
                        count(stats.forward_nodes),
                        count(stats.reverse_nodes),
                        count(stats.collision_checks),
                        count(stats.primitive_applications),
                        count(stats.rollouts),
                        count(stats.ddp_calls),
                        count(stats.ddp_iterations),
                        count(stats.checker_rejections),
                        timing(stats.search_time),
                        timing(stats.optimization_time),
                        result.setup_time,
                        spec.run_id,
                        result.error,
                        run.record.trajectory,
                    ])
                    .map_err(sql)?;
                let run_id = tx.last_insert_rowid();
                counts.runs += 1;
                let steps = best_cost_steps(run);
                for &t in &sample_times {
                    let best = steps.iter().take_while(|(time, _)| *time <= t).last().map(|&(_, c)| c);
                    progress_row.execute(params![run_id, t, best]).map_err(sql)?;
                    counts.progress += 1;
                }
                for (t, c) in steps {
                    trace_row.execute(params![run_id, t, c]).map_err(sql)?;
                }
            }
        }
    }
    tx.commit().map_err(sql)?;
    db.close().map_err(|(_, e)| sql(e))?;
    Ok(counts)
}

/// A run's best cost so far at each improvement `(t [s], cost [s])`: the
/// first solution, then the trace's improvements, as a running minimum.
fn best_cost_steps(run: &Run) -> Vec<(f64, f64)> {
    let result = run.result();
    let (Some(t_first), Some(first)) = (result.t_first, result.cost_first.or(result.cost_best)) else {
        return Vec::new();
    };
    let mut events = vec![(t_first, first)];
    events.extend(result.trace.iter().map(|&(t, c)| (t.max(t_first), c)));
    events.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut steps: Vec<(f64, f64)> = Vec::new();
    for (t, c) in events {
        match steps.last_mut() {
            Some(last) if c >= last.1 => {}
            Some(last) if last.0 == t => last.1 = c,
            _ => steps.push((t, c)),
        }
    }
    steps
}

/// The most frequent text (ties: the smallest); empty for none.
fn most_common<'a>(texts: impl Iterator<Item = &'a str>) -> String {
    let mut counts: BTreeMap<&str, usize> = BTreeMap::new();
    for text in texts {
        *counts.entry(text).or_default() += 1;
    }
    let best = counts.iter().max_by(|a, b| a.1.cmp(b.1).then_with(|| b.0.cmp(a.0)));
    best.map(|(text, _)| (*text).to_owned()).unwrap_or_default()
}

/// `YYYY-MM-DD HH:MM:SS` (UTC) of a Unix time [s].
pub fn utc_date_time(unix: u64) -> String {
    let days = (unix / 86_400) as i64;
    let seconds = unix % 86_400;
    // Days to a civil date (proleptic Gregorian), counting eras of 400 years from 0000-03-01.
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let day_of_era = z.rem_euclid(146_097);
    let year_of_era = (day_of_era - day_of_era / 1460 + day_of_era / 36_524 - day_of_era / 146_096) / 365;
    let day_of_year = day_of_era - (365 * year_of_era + year_of_era / 4 - year_of_era / 100);
    let month_index = (5 * day_of_year + 2) / 153;
    let day = day_of_year - (153 * month_index + 2) / 5 + 1;
    let month = if month_index < 10 { month_index + 3 } else { month_index - 9 };
    let year = year_of_era + era * 400 + i64::from(month <= 2);
    format!("{year:04}-{month:02}-{day:02} {:02}:{:02}:{:02}", seconds / 3600, seconds % 3600 / 60, seconds % 60)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unix_times_become_utc_dates() {
        assert_eq!(utc_date_time(0), "1970-01-01 00:00:00");
        // 2000-02-29 12:34:56 UTC (a leap day) and 2023-11-14 22:13:20 UTC.
        assert_eq!(utc_date_time(951_827_696), "2000-02-29 12:34:56");
        assert_eq!(utc_date_time(1_700_000_000), "2023-11-14 22:13:20");
    }

    #[test]
    fn every_outcome_has_a_named_status() {
        for outcome in RunOutcome::ALL {
            let status = status_of(outcome) as usize;
            assert!(status < STATUS_NAMES.len(), "{outcome}");
        }
        assert_eq!(STATUS_NAMES[status_of(RunOutcome::Solved) as usize], "Exact solution");
        assert_eq!(STATUS_NAMES[status_of(RunOutcome::NoSolution) as usize], "Timeout");
    }
}
