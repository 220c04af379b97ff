//! Whether a later experiment repeated an earlier one's searches: the
//! `repeat` view of the docs.
//!
//! Two experiments often hold the same search: a parameter study's runs at
//! the default value are the published evaluation's runs again, on another
//! day. Same code, seed and parameters give the same search, so the outcome
//! and the number of iterations must agree; only the wall-clock times may
//! differ, with the machine. This view pairs the runs of two record sets
//! that are the same search and counts what agrees, so that a sentence of
//! the docs such as "all 250 outcomes are the same, t_1 is 1.45 times
//! slower" is generated from the records, not typed.
//!
//! Invariant: two runs pair exactly when their [`SearchKey`]s are equal (the
//! experiment, config name, index and run id do not enter it, so renamed
//! configs still pair); a key seen twice in one set is an error, never a
//! silent choice. Boundary: this reads records only; it does not know which
//! code made them (the docs say so beside the block).

use std::collections::BTreeMap;
use std::fmt::Write as _;

use dynoflux_records::{RunOutcome, Spread};

use crate::grid::{Cell, Grid};
use crate::records::Run;
use crate::table::TableStyle;

/// The earlier run's t_1 [s] below which a pair does not enter the t_1
/// ratio: at a few hundredths of a second the setup and the timer's
/// resolution, not the search, make the ratio.
pub const MIN_T_FIRST: f64 = 0.05;

/// What makes two runs the same search: scenario (name and file hash),
/// planner, seed, every resolved parameter, the primitive set (hash), the
/// limits and the stopping mode. Floats enter by their exact bits.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub struct SearchKey(String);

impl SearchKey {
    /// The key of `run`.
    pub fn of(run: &Run) -> SearchKey {
        let s = run.spec();
        let params: Vec<String> = s.params.iter().map(|(k, v)| format!("{k}={:016x}", v.to_bits())).collect();
        SearchKey(format!(
            "{}#{}|{}|{}|{}|{:016x}|{:?}|{}|{}",
            s.scenario,
            s.scenario_hash,
            s.planner,
            s.seed,
            s.primitives_hash,
            s.time_limit.to_bits(),
            s.iteration_limit,
            s.stop_at_first_solution,
            params.join(",")
        ))
    }
}

/// One pair of runs whose outcomes differ.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Difference {
    /// The second set's run id.
    pub run_id: String,
    /// The outcome in the first set.
    pub first: RunOutcome,
    /// The outcome in the second set.
    pub second: RunOutcome,
}

/// The agreement of the runs two record sets have in common.
#[derive(Clone, Debug, PartialEq)]
pub struct Repeat {
    /// Runs in the first set.
    pub first_runs: usize,
    /// Runs in the second set.
    pub second_runs: usize,
    /// Runs of the second set that are a search of the first.
    pub pairs: usize,
    /// Pairs with the same outcome.
    pub same_outcome: usize,
    /// Pairs whose searches made the same number of iterations (both have
    /// statistics and they agree).
    pub same_iterations: usize,
    /// The second run's t_1 divided by the first's, over the pairs solved in
    /// both whose first t_1 is at least [`MIN_T_FIRST`] (dimensionless).
    pub t_first_ratio: Option<Spread>,
    /// The pairs whose outcomes differ, in the second set's order.
    pub differences: Vec<Difference>,
}

/// Pairs the runs of `second` with those of `first` by [`SearchKey`]. An
/// error names two runs of one set that are the same search.
pub fn repeat(first: &[Run], second: &[Run]) -> Result<Repeat, String> {
    let index = |runs: &[Run]| -> Result<BTreeMap<SearchKey, usize>, String> {
        let mut map = BTreeMap::new();
        for (i, run) in runs.iter().enumerate() {
            if let Some(j) = map.insert(SearchKey::of(run), i) {
                return Err(format!(
                    "{} and {}: `{}` and `{}` are the same search, so the repeat view cannot pair them",
                    runs[j].origin,
                    run.origin,
                    runs[j].spec().run_id,
                    run.spec().run_id
                ));
            }
        }
        Ok(map)
    };
    let earlier = index(first)?;
    index(second)?;
    let mut out = Repeat {
        first_runs: first.len(),
        second_runs: second.len(),
        pairs: 0,
        same_outcome: 0,
        same_iterations: 0,
        t_first_ratio: None,
        differences: Vec::new(),
    };
    let mut ratios = Vec::new();
    for b in second {
        let Some(&i) = earlier.get(&SearchKey::of(b)) else { continue };
        let a = &first[i];
        out.pairs += 1;
        let (ra, rb) = (a.result(), b.result());
        if ra.outcome == rb.outcome {
            out.same_outcome += 1;
        } else {
            out.differences.push(Difference { run_id: b.spec().run_id.clone(), first: ra.outcome, second: rb.outcome });
        }
        if let (Some(sa), Some(sb)) = (&ra.stats, &rb.stats) {
            out.same_iterations += usize::from(sa.iterations == sb.iterations);
        }
        if let (Some(ta), Some(tb)) = (ra.t_first, rb.t_first)
            && ta >= MIN_T_FIRST
        {
            ratios.push(tb / ta);
        }
    }
    out.t_first_ratio = Spread::of(&ratios);
    Ok(out)
}

impl Repeat {
    /// A one-row Markdown table, a note saying what pairs, and one line per
    /// differing outcome.
    pub fn markdown(&self, style: TableStyle) -> String {
        let header = [
            "runs (first)",
            "runs (second)",
            "the same search",
            "same outcome",
            "same iterations",
            "t_1 second / first, median [q1, q3]",
            "pairs in the ratio",
        ];
        let mut grid = Grid::new(header.iter().map(|h| h.to_string()).collect(), 0);
        let ratio = self.t_first_ratio.map_or_else(
            || "-".to_owned(),
            |s| format!("{} [{}, {}]", style.number(s.median), style.number(s.q1), style.number(s.q3)),
        );
        let count = self.t_first_ratio.map_or(0, |s| s.count);
        grid.rows.push(
            [
                self.first_runs.to_string(),
                self.second_runs.to_string(),
                self.pairs.to_string(),
                self.same_outcome.to_string(),
                self.same_iterations.to_string(),
                ratio,
                count.to_string(),
            ]
            .into_iter()
            .map(Cell::plain)
            .collect(),
        );
        let mut out = grid.to_markdown();
        let _ = write!(
            out,
            "\nThe same search: the same scenario (and file hash), planner, seed, parameters, primitive set (hash), \
             limits and stopping mode. The t_1 ratio is over the pairs solved in both whose first t_1 is at least \
             {MIN_T_FIRST} s.\n"
        );
        for d in &self.differences {
            let _ =
                write!(out, "\n- `{}`: {} in the first, {} in the second", d.run_id, d.first.name(), d.second.name());
        }
        if !self.differences.is_empty() {
            out.push('\n');
        }
        out
    }
}
