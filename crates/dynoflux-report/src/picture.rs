//! Trajectory pictures: the best solution per instance and config (lowest
//! `cost_best`, ties to the smallest `run_id`) drawn by the scenario
//! crate's renderer at four times (start, 1/3, 2/3 and end of the solution).
//!
//! A picture that cannot be drawn (no trajectory file in the record, a file
//! missing or invalid, a scenario file not found) is skipped with a warning:
//! pictures illustrate the report, they never stop it.

use std::path::{Path, PathBuf};

use dynoflux_scenario::{Scenario, Trajectory, default_times, render_svg};

use crate::records::{Run, Warning};

/// The best solved run of one (scenario, config) and its picture.
#[derive(Clone, Debug, PartialEq)]
pub struct Picture {
    /// The scenario id.
    pub scenario: String,
    /// The config label.
    pub config: String,
    /// The run drawn.
    pub run_id: String,
    /// Its best cost [s].
    pub cost: f64,
    /// The SVG document.
    pub svg: String,
}

/// The best run of every (scenario, config) with a solution: lowest
/// `cost_best`, ties to the smallest `run_id`. In scenario, then `configs` order.
pub fn best_runs<'a>(records: &'a [Run], scenarios: &[String], configs: &[String]) -> Vec<&'a Run> {
    let mut best = Vec::new();
    for scenario in scenarios {
        for config in configs {
            let winner = records
                .iter()
                .filter(|r| &r.spec().scenario == scenario && &r.spec().config == config && r.solved())
                .min_by(|a, b| {
                    let cost = |r: &Run| r.result().cost_best.unwrap_or(f64::INFINITY);
                    cost(a).total_cmp(&cost(b)).then_with(|| a.spec().run_id.cmp(&b.spec().run_id))
                });
            best.extend(winner);
        }
    }
    best
}

/// Draws the best run of every (scenario, config); failures become warnings.
pub fn pictures(records: &[Run], scenarios: &[String], configs: &[String]) -> (Vec<Picture>, Vec<Warning>) {
    let mut drawn = Vec::new();
    let mut warnings = Vec::new();
    for run in best_runs(records, scenarios, configs) {
        match picture(run) {
            Ok(svg) => drawn.push(Picture {
                scenario: run.spec().scenario.clone(),
                config: run.spec().config.clone(),
                run_id: run.spec().run_id.clone(),
                cost: run.result().cost_best.unwrap_or_default(),
                svg,
            }),
            Err(reason) => warnings.push(Warning::Note(format!(
                "{}: no trajectory picture for {} / {} (run {}): {reason}",
                run.origin,
                run.spec().scenario,
                run.spec().config,
                run.spec().run_id
            ))),
        }
    }
    (drawn, warnings)
}

fn picture(run: &Run) -> Result<String, String> {
    let trajectory_path = run.trajectory.as_ref().ok_or("the record names no trajectory file")?;
    let trajectory = Trajectory::load(trajectory_path).map_err(|e| e.to_string())?;
    let scenario_path = scenario_path(run).ok_or_else(|| {
        if run.spec().scenario_file.is_empty() {
            "the record names no scenario file".to_owned()
        } else {
            format!(
                "scenario file {} not found (tried beside the records and from the current folder)",
                run.spec().scenario_file
            )
        }
    })?;
    let scenario = Scenario::load(&scenario_path).map_err(|e| e.to_string())?;
    Ok(render_svg(&scenario, Some(&trajectory), &default_times(Some(&trajectory))))
}

/// The scenario file: as written if absolute, else beside the record file,
/// then (as the harness writes paths from the repository root) from the
/// current folder and its ancestors.
pub(crate) fn scenario_path(run: &Run) -> Option<PathBuf> {
    if run.spec().scenario_file.is_empty() {
        return None;
    }
    let file = Path::new(&run.spec().scenario_file);
    let mut candidates = Vec::new();
    if let Some(folder) = run.origin.file.parent() {
        candidates.push(folder.join(file));
    }
    if let Ok(current) = std::env::current_dir() {
        candidates.extend(current.ancestors().map(|a| a.join(file)));
    }
    candidates.into_iter().find(|c| c.is_file())
}
