//! The terminal summary of run records, in plain Rust (the polars report
//! crate does the full reports; this is what `cargo xtask bench` prints).
//!
//! Per (scenario, configuration): the number of runs `n` (errors included:
//! a crash is a failure), the successes `k`, the success rate `sr = k / n`
//! with its 95 % Wilson score interval, and over the *successful runs only*
//! the time to the first solution t_1 and the final best cost c: mean,
//! median and inter-quartile range. Failed runs add nothing to t_1 and c
//! (never a zero). Medians of an even count are the mean of the two middle
//! values; quartiles interpolate linearly between order statistics (the
//! "type 7" definition that numpy and R use by default; the statistics are
//! `dynoflux_records::stats`, the same as the report's).
//!
//! If a run id occurs more than once (records of a retried run), the last
//! record counts. When runs stopped at their first solution
//! (`stop_at_first_solution`), a footnote says that their c is a
//! first-solution cost.

use std::collections::HashMap;
use std::fmt::Write as _;

use crate::record::RunRecord;

pub use dynoflux_records::stats::{Spread, Z_95};

/// The Wilson score interval of `k` successes in `n` trials at `z`
/// (`(0, 1)` for `n = 0`): `dynoflux_records::stats::wilson_interval`.
fn wilson(k: usize, n: usize, z: f64) -> (f64, f64) {
    dynoflux_records::stats::wilson_interval(k as u64, n as u64, z).unwrap_or((0.0, 1.0))
}

/// The aggregate of one (scenario, configuration) cell.
#[derive(Clone, Debug, PartialEq)]
pub struct Cell {
    /// Runs (all outcomes).
    pub runs: usize,
    /// Runs with a checked solution.
    pub successes: usize,
    /// Runs with outcome `error`.
    pub errors: usize,
    /// 95 % Wilson interval of the success rate.
    pub sr_interval: (f64, f64),
    /// t_1 [s] over successful runs.
    pub t_first: Option<Spread>,
    /// Final best cost c [s] over successful runs.
    pub cost: Option<Spread>,
}

impl Cell {
    /// Success rate `successes / runs` (0 for no runs).
    pub fn sr(&self) -> f64 {
        if self.runs == 0 { 0.0 } else { self.successes as f64 / self.runs as f64 }
    }
}

/// Which cells of a row hold the best value of each metric.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Best {
    /// Highest success rate (none when every rate is 0).
    pub sr: Vec<usize>,
    /// Lowest mean t_1.
    pub t_first: Vec<usize>,
    /// Lowest mean c.
    pub cost: Vec<usize>,
}

/// Records aggregated into a table: one row per scenario, one column per
/// configuration, both in order of their first matrix index.
#[derive(Clone, Debug, PartialEq)]
pub struct Summary {
    /// Scenario names (rows).
    pub scenarios: Vec<String>,
    /// Configuration labels (columns).
    pub configs: Vec<String>,
    /// `cells[row][column]`; `None` where the matrix had no such runs.
    pub cells: Vec<Vec<Option<Cell>>>,
    /// How many of the summarised runs stopped at their first solution
    /// (`stop_at_first_solution`): their c is a first-solution cost.
    pub first_solution_runs: usize,
}

/// Aggregates records (of one experiment, or merged shards of it).
pub fn summarize(records: &[RunRecord]) -> Summary {
    // The last record of each run id wins.
    let mut latest: HashMap<(&str, &str), usize> = HashMap::new();
    for (i, r) in records.iter().enumerate() {
        latest.insert((&r.spec.experiment, &r.spec.run_id), i);
    }
    let mut kept: Vec<&RunRecord> = latest.values().map(|&i| &records[i]).collect();
    kept.sort_by_key(|r| r.spec.index);
    let mut scenarios: Vec<String> = Vec::new();
    let mut configs: Vec<String> = Vec::new();
    for r in kept.iter().map(|r| &r.spec) {
        if !scenarios.contains(&r.scenario) {
            scenarios.push(r.scenario.clone());
        }
        if !configs.contains(&r.config) {
            configs.push(r.config.clone());
        }
    }
    let mut groups: HashMap<(&str, &str), Vec<&RunRecord>> = HashMap::new();
    for r in &kept {
        groups.entry((&r.spec.scenario, &r.spec.config)).or_default().push(r);
    }
    let cells = scenarios
        .iter()
        .map(|s| configs.iter().map(|c| groups.get(&(s.as_str(), c.as_str())).map(|g| cell(g))).collect())
        .collect();
    let first_solution_runs = kept.iter().filter(|r| r.spec.stop_at_first_solution).count();
    Summary { scenarios, configs, cells, first_solution_runs }
}

fn cell(group: &[&RunRecord]) -> Cell {
    let solved: Vec<&&RunRecord> = group.iter().filter(|r| r.solved()).collect();
    let t: Vec<f64> = solved.iter().filter_map(|r| r.result.t_first).collect();
    let c: Vec<f64> = solved.iter().filter_map(|r| r.result.cost_best).collect();
    let errors = group.iter().filter(|r| r.result.outcome == crate::record::RunOutcome::Error).count();
    Cell {
        runs: group.len(),
        successes: solved.len(),
        errors,
        sr_interval: wilson(solved.len(), group.len(), Z_95),
        t_first: Spread::of(&t),
        cost: Spread::of(&c),
    }
}

/// Relative tolerance under which two values tie for best.
const TIE: f64 = 1e-9;

fn argbest(values: &[Option<f64>], higher_is_better: bool) -> Vec<usize> {
    let key = |v: f64| if higher_is_better { -v } else { v };
    let Some(best) = values.iter().flatten().map(|&v| key(v)).min_by(f64::total_cmp) else {
        return Vec::new();
    };
    values
        .iter()
        .enumerate()
        .filter(|(_, v)| v.is_some_and(|v| key(v) <= best + TIE * best.abs().max(1.0)))
        .map(|(i, _)| i)
        .collect()
}

impl Summary {
    /// The best cells of row `row`: highest sr (only if some run succeeded),
    /// lowest mean t_1, lowest mean c; ties are all best.
    pub fn best(&self, row: usize) -> Best {
        let cells = &self.cells[row];
        let sr: Vec<Option<f64>> = cells.iter().map(|c| c.as_ref().filter(|c| c.successes > 0).map(Cell::sr)).collect();
        let t: Vec<Option<f64>> = cells.iter().map(|c| c.as_ref().and_then(|c| c.t_first).map(|s| s.mean)).collect();
        let cost: Vec<Option<f64>> = cells.iter().map(|c| c.as_ref().and_then(|c| c.cost).map(|s| s.mean)).collect();
        Best { sr: argbest(&sr, true), t_first: argbest(&t, false), cost: argbest(&cost, false) }
    }

    /// The Table II-style Markdown table: one row per scenario; per
    /// configuration the columns sr (`k/n [lo, hi]`), t_1 and c (`mean
    /// (median)` in seconds); the best value of each metric in a row in bold.
    pub fn markdown(&self) -> String {
        let mut header = vec!["instance".to_owned()];
        for c in &self.configs {
            header.extend([format!("{c} sr"), format!("{c} t_1 [s]"), format!("{c} c [s]")]);
        }
        let mut rows = vec![header];
        for (i, name) in self.scenarios.iter().enumerate() {
            let best = self.best(i);
            let mut row = vec![name.clone()];
            for (j, cell) in self.cells[i].iter().enumerate() {
                match cell {
                    None => row.extend(["".into(), "".into(), "".into()]),
                    Some(c) => {
                        let sr = bold(&format!("{}/{}", c.successes, c.runs), best.sr.contains(&j));
                        row.push(format!("{sr} [{:.2}, {:.2}]", c.sr_interval.0, c.sr_interval.1));
                        row.push(mean_median(c.t_first, best.t_first.contains(&j)));
                        row.push(mean_median(c.cost, best.cost.contains(&j)));
                    }
                }
            }
            rows.push(row);
        }
        let mut out = markdown_table(&rows);
        out.push_str(
            "\nsr: successes/runs [95 % Wilson interval]; t_1, c: mean (median) over the successful runs; \
             bold: best in the row.\n",
        );
        if let Some(note) = self.first_solution_note() {
            out.push_str(&note);
        }
        out
    }

    /// The footnote for runs that stopped at their first solution (`None`
    /// when none did): their c is the first solution's cost.
    pub fn first_solution_note(&self) -> Option<String> {
        let runs: usize = self.cells.iter().flatten().flatten().map(|c| c.runs).sum();
        let who = match self.first_solution_runs {
            0 => return None,
            k if k == runs => "all runs".to_owned(),
            k => format!("{k} of {runs} runs"),
        };
        Some(format!(
            "stop at first solution: {who} stopped at their first solution, so c is the first solution's cost, \
             not an anytime cost.\n"
        ))
    }

    /// One row per (scenario, configuration) with every statistic: runs,
    /// successes, errors, sr with its interval, and t_1 and c as mean,
    /// median and IQR. Suits sweeps, whose many configurations make the
    /// wide table unreadable.
    pub fn long_markdown(&self) -> String {
        let header = [
            "instance",
            "config",
            "runs",
            "ok",
            "errors",
            "sr",
            "sr 95 %",
            "t_1 mean",
            "t_1 median",
            "t_1 IQR",
            "c mean",
            "c median",
            "c IQR",
        ];
        let mut rows = vec![header.iter().map(|s| (*s).to_owned()).collect::<Vec<_>>()];
        for (i, name) in self.scenarios.iter().enumerate() {
            let best = self.best(i);
            for (j, cell) in self.cells[i].iter().enumerate() {
                let Some(c) = cell else { continue };
                let stat = |s: Option<Spread>, f: fn(&Spread) -> f64, b: bool| {
                    s.map(|s| bold(&num(f(&s)), b)).unwrap_or_else(|| "-".into())
                };
                rows.push(vec![
                    name.clone(),
                    self.configs[j].clone(),
                    c.runs.to_string(),
                    c.successes.to_string(),
                    c.errors.to_string(),
                    bold(&format!("{:.2}", c.sr()), best.sr.contains(&j)),
                    format!("[{:.2}, {:.2}]", c.sr_interval.0, c.sr_interval.1),
                    stat(c.t_first, |s| s.mean, best.t_first.contains(&j)),
                    stat(c.t_first, |s| s.median, false),
                    stat(c.t_first, Spread::iqr, false),
                    stat(c.cost, |s| s.mean, best.cost.contains(&j)),
                    stat(c.cost, |s| s.median, false),
                    stat(c.cost, Spread::iqr, false),
                ]);
            }
        }
        let mut out = markdown_table(&rows);
        if let Some(note) = self.first_solution_note() {
            out.push('\n');
            out.push_str(&note);
        }
        out
    }
}

fn mean_median(s: Option<Spread>, is_best: bool) -> String {
    match s {
        None => "-".into(),
        Some(s) => format!("{} ({})", bold(&num(s.mean), is_best), num(s.median)),
    }
}

fn bold(s: &str, on: bool) -> String {
    if on { format!("**{s}**") } else { s.to_owned() }
}

/// A number with three significant digits (scientific below 0.001).
pub fn num(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    if x.abs() < 1e-3 {
        return format!("{x:.2e}");
    }
    let digits = (2 - x.abs().log10().floor() as i32).clamp(0, 4) as usize;
    format!("{x:.digits$}")
}

/// A Markdown table with aligned columns (first row = header).
fn markdown_table(rows: &[Vec<String>]) -> String {
    let cols = rows.iter().map(Vec::len).max().unwrap_or(0);
    let width: Vec<usize> =
        (0..cols).map(|j| rows.iter().map(|r| r.get(j).map_or(0, |s| s.chars().count())).max().unwrap_or(0)).collect();
    let mut out = String::new();
    for (i, r) in rows.iter().enumerate() {
        out.push('|');
        for (j, w) in width.iter().enumerate() {
            let s = r.get(j).map_or("", String::as_str);
            let _ = write!(out, " {s}{} |", " ".repeat(w - s.chars().count()));
        }
        out.push('\n');
        if i == 0 {
            out.push('|');
            for w in &width {
                let _ = write!(out, "{}|", "-".repeat(w + 2));
            }
            out.push('\n');
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_keep_three_significant_digits() {
        assert_eq!(num(14.44), "14.4");
        assert_eq!(num(0.0123), "0.0123");
        assert_eq!(num(123.4), "123");
        assert_eq!(num(2.0), "2.00");
        assert_eq!(num(0.000035), "3.50e-5");
    }
}
