//! Witnesses: the best checked solution known for each instance, kept next
//! to its scenario file, and the calibration check against the paper.
//!
//! For every scenario in the given records, the solved runs' trajectories
//! are re-checked with the scenario checker against the *current* scenario
//! file, cheapest first; the cheapest valid one replaces the witness file
//! only if it is strictly cheaper than the existing witness (which is
//! re-checked too: an existing witness that no longer passes is replaced).
//! The witness file is the scenario's `witness` key if it has one, else
//! `scenarios/<robot>/<environment>.witness.json` beside the scenario
//! file. Writes are atomic (the scenario crate's `Trajectory::save`).
//!
//! Calibration: each instance's best known cost against its `paper_cost`;
//! a ratio outside `CALIBRATION_BAND` ([0.8, 1.25]) is flagged.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use dynoflux_scenario::{Scenario, Trajectory, check};

use crate::error::BenchError;
use crate::record::RunRecord;
use crate::store::{ReadMode, parent_dir, read_records};
use crate::summary::num;

/// Allowed range of our best cost over the paper's best c: [0.8, 1.25]
/// (the suite test in the scenario crate enforces the same band).
pub const CALIBRATION_BAND: (f64, f64) = (0.8, 1.25);

/// What happened to one instance's witness.
#[derive(Clone, Debug, PartialEq)]
pub struct WitnessEntry {
    /// Scenario name.
    pub scenario: String,
    /// The witness file.
    pub file: PathBuf,
    /// Cost [s] of the valid existing witness, if any.
    pub previous: Option<f64>,
    /// Cost [s] of the cheapest valid trajectory in the records, if any.
    pub candidate: Option<f64>,
    /// Whether the witness file was written.
    pub written: bool,
    /// The scenario's `paper_cost` [s].
    pub paper_cost: Option<f64>,
}

impl WitnessEntry {
    /// The best known cost [s] after the update.
    pub fn best(&self) -> Option<f64> {
        match (self.previous, self.candidate) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        }
    }

    /// `best / paper_cost`, when both exist.
    pub fn ratio(&self) -> Option<f64> {
        Some(self.best()? / self.paper_cost?)
    }

    /// Whether the ratio is outside the calibration band.
    pub fn flagged(&self) -> bool {
        self.ratio().is_some_and(|r| !(CALIBRATION_BAND.0..=CALIBRATION_BAND.1).contains(&r))
    }
}

/// The result of [`update_witnesses`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct WitnessReport {
    /// One entry per scenario, in order of first appearance in the records.
    pub entries: Vec<WitnessEntry>,
    /// Notes: trajectories that failed the re-check or could not be read.
    pub notes: Vec<String>,
}

impl WitnessReport {
    /// The calibration table (Markdown).
    pub fn markdown(&self) -> String {
        let mut out =
            String::from("| instance | best c [s] | paper c [s] | ratio | witness |\n|---|---|---|---|---|\n");
        for e in &self.entries {
            let opt = |x: Option<f64>| x.map(num).unwrap_or_else(|| "-".into());
            let ratio = match e.ratio() {
                Some(r) if e.flagged() => format!("{r:.2} OUTSIDE +-25 %"),
                Some(r) => format!("{r:.2}"),
                None => "-".into(),
            };
            let status = if e.written {
                "updated"
            } else if e.previous.is_some() {
                "kept"
            } else {
                "none"
            };
            out.push_str(&format!(
                "| {} | {} | {} | {ratio} | {status} |\n",
                e.scenario,
                opt(e.best()),
                opt(e.paper_cost)
            ));
        }
        out
    }
}

/// Updates the witnesses of the scenarios in `records_files` (see the module
/// docs); scenario files are found under `root`.
pub fn update_witnesses(root: &Path, records_files: &[PathBuf]) -> Result<WitnessReport, BenchError> {
    let mut report = WitnessReport::default();
    // scenario file -> candidates (cost, trajectory path, run id)
    let mut by_file: BTreeMap<String, Vec<(f64, PathBuf, String)>> = BTreeMap::new();
    let mut order: Vec<String> = Vec::new();
    for f in records_files {
        if !f.exists() {
            return Err(BenchError::io(f, "cannot read", std::io::ErrorKind::NotFound.into()));
        }
        let loaded = read_records(f, ReadMode::Tolerant)?;
        report.notes.extend(loaded.notes);
        let base = parent_dir(f);
        for r in loaded.records {
            if !order.contains(&r.spec.scenario_file) {
                order.push(r.spec.scenario_file.clone());
            }
            if let Some(c) = candidate(&r, &base) {
                by_file.entry(r.spec.scenario_file.clone()).or_default().push(c);
            }
        }
    }
    for file in order {
        let scenario = Scenario::load(&root.join(&file))?;
        let witness_file = scenario
            .witness_path()
            .map(Path::to_path_buf)
            .unwrap_or_else(|| root.join(file.trim_end_matches(".toml").to_owned() + ".witness.json"));
        let previous = if witness_file.exists() {
            match Trajectory::load(&witness_file) {
                Ok(t) if check(&scenario, &t).is_valid() => Some(t.cost),
                Ok(_) => {
                    report.notes.push(format!("{}: fails the checker; it will be replaced", witness_file.display()));
                    None
                }
                Err(e) => {
                    report.notes.push(format!("{e}; it will be replaced"));
                    None
                }
            }
        } else {
            None
        };
        let mut cands = by_file.remove(&file).unwrap_or_default();
        cands.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut best: Option<Trajectory> = None;
        for (_, path, run) in cands {
            match Trajectory::load(&path) {
                Ok(t) => {
                    let rep = check(&scenario, &t);
                    if rep.is_valid() {
                        best = Some(t);
                        break;
                    }
                    report.notes.push(format!(
                        "{run}: {} fails the re-check: {}",
                        path.display(),
                        rep.failures().join(", ")
                    ));
                }
                Err(e) => report.notes.push(format!("{run}: {e}")),
            }
        }
        let candidate = best.as_ref().map(|t| t.cost);
        let better = match (candidate, previous) {
            (Some(c), Some(p)) => c < p - 1e-9,
            (Some(_), None) => true,
            _ => false,
        };
        if better && let Some(t) = &best {
            t.save(&witness_file)?;
        }
        report.entries.push(WitnessEntry {
            scenario: scenario.name().to_owned(),
            file: witness_file,
            previous,
            candidate,
            written: better,
            paper_cost: scenario.paper_cost(),
        });
    }
    Ok(report)
}

fn candidate(r: &RunRecord, base: &Path) -> Option<(f64, PathBuf, String)> {
    let cost = r.result.cost_best.filter(|_| r.solved())?;
    let t = r.trajectory.as_ref()?;
    Some((cost, base.join(t), r.spec.run_id.clone()))
}
