//! The comparison of two experiments: the reported one ("new") against a
//! baseline ("old", given with `--compare`), per instance and config.
//!
//! Ratios are of the means over the successful runs: `t_1(new) / t_1(old)`
//! and `c(new) / c(old)` (below 1 means the new experiment is faster or
//! cheaper); they are empty when either side has no successful run (or a
//! zero mean). The sr difference is `sr(new) - sr(old)`. A cell present on
//! one side only is listed with the other side empty.

use std::collections::BTreeSet;

use crate::grid::{Cell, Grid};
use crate::summary::{CellSummary, Summary};
use crate::table::{EMPTY, NOT_RUN, TableStyle};

/// One (scenario, config) of the comparison.
#[derive(Clone, Debug, PartialEq)]
pub struct ComparisonRow {
    /// The scenario id.
    pub scenario: String,
    /// The config label.
    pub config: String,
    /// The baseline's cell, if it ran this pair.
    pub old: Option<CellSummary>,
    /// The reported experiment's cell, if it ran this pair.
    pub new: Option<CellSummary>,
    /// `t_1(new) / t_1(old)` of the means.
    pub t_first_ratio: Option<f64>,
    /// `c(new) / c(old)` of the means.
    pub cost_ratio: Option<f64>,
    /// `sr(new) - sr(old)`.
    pub sr_difference: Option<f64>,
}

/// Compares `new` against the baseline `old`; rows sorted by scenario, then
/// in the new summary's config order (baseline-only configs after).
pub fn compare(new: &Summary, old: &Summary) -> Vec<ComparisonRow> {
    let scenarios: BTreeSet<&str> = new.scenarios.iter().chain(&old.scenarios).map(String::as_str).collect();
    let mut configs: Vec<&str> = new.configs.iter().map(String::as_str).collect();
    for config in &old.configs {
        if !configs.contains(&config.as_str()) {
            configs.push(config);
        }
    }
    let ratio = |a: Option<f64>, b: Option<f64>| match (a, b) {
        (Some(a), Some(b)) if b > 0.0 => Some(a / b),
        _ => None,
    };
    let mut rows = Vec::new();
    for scenario in scenarios {
        for &config in &configs {
            let new_cell = new.cell(scenario, config).cloned();
            let old_cell = old.cell(scenario, config).cloned();
            if new_cell.is_none() && old_cell.is_none() {
                continue;
            }
            let (n, o) = (new_cell.as_ref(), old_cell.as_ref());
            rows.push(ComparisonRow {
                scenario: scenario.to_owned(),
                config: config.to_owned(),
                t_first_ratio: ratio(n.and_then(|c| c.t_first.mean), o.and_then(|c| c.t_first.mean)),
                cost_ratio: ratio(n.and_then(|c| c.cost.mean), o.and_then(|c| c.cost.mean)),
                sr_difference: match (n, o) {
                    (Some(n), Some(o)) => Some(n.sr - o.sr),
                    _ => None,
                },
                old: old_cell,
                new: new_cell,
            });
        }
    }
    rows
}

/// The comparison table: sr, t_1 and c of both sides with the ratios and the sr difference.
pub fn comparison_grid(rows: &[ComparisonRow], style: TableStyle) -> Grid {
    let header = [
        "Scenario",
        "Config",
        "sr old",
        "sr new",
        "sr new-old",
        "t_1 old [s]",
        "t_1 new [s]",
        "t_1 new/old",
        "c old [s]",
        "c new [s]",
        "c new/old",
    ];
    let mut grid = Grid::new(header.iter().map(|h| (*h).to_owned()).collect(), 2);
    let side = |cell: &Option<CellSummary>, get: fn(&CellSummary) -> Option<f64>| match cell {
        Some(cell) => style.optional(get(cell), EMPTY),
        None => NOT_RUN.to_owned(),
    };
    for row in rows {
        let sr = |c: &CellSummary| Some(c.sr);
        let t1 = |c: &CellSummary| c.t_first.mean;
        let cost = |c: &CellSummary| c.cost.mean;
        let signed = row.sr_difference.map_or_else(|| EMPTY.to_owned(), |d| format!("{d:+.*}", style.decimals));
        grid.rows.push(vec![
            Cell::plain(row.scenario.clone()),
            Cell::plain(row.config.clone()),
            Cell::plain(side(&row.old, sr)),
            Cell::plain(side(&row.new, sr)),
            Cell::plain(signed),
            Cell::plain(side(&row.old, t1)),
            Cell::plain(side(&row.new, t1)),
            Cell::plain(row.t_first_ratio.map_or_else(|| EMPTY.to_owned(), |r| format!("{r:.3}"))),
            Cell::plain(side(&row.old, cost)),
            Cell::plain(side(&row.new, cost)),
            Cell::plain(row.cost_ratio.map_or_else(|| EMPTY.to_owned(), |r| format!("{r:.3}"))),
        ]);
    }
    grid
}
