//! The contender view: one planner configuration (our fifth planner,
//! `ist-db-rrt`) against the best of all the others, per instance, with the
//! instance's certified arrival-time bound `T_lb` as its physical limit.
//!
//! Per instance the row gives the contender's sr, mean and median c, the
//! lowest mean c of any other config (and which), the ratio of the two, the
//! contender's `c / T_lb`, its median t_1 beside the reference config's
//! (ST-Db-RRT, whose search it extends) and their ratio, and whether the
//! three goals of the fifth planner hold: sr = 1, mean c at most the
//! lowest other mean c (a tie within [`Goals::cost_tie`] counts), median t_1
//! at most [`Goals::speed_factor`] x the reference's. A closing line counts
//! the instances that meet each goal. Means and medians are over the
//! successful runs, as in Table II.
//!
//! `T_lb` is `dynoflux_scenario::bound::arrival_lower_bound` with its
//! default options (the `dynoflux scenario bound` command's number), of the
//! scenario file a record names; when no record's file is found the cell
//! stays empty. Invariant: the view only reads the summary and the scenario
//! files; it never changes a number of Table II.

use std::fmt::Write as _;

use dynoflux_scenario::Scenario;
use dynoflux_scenario::bound::{BoundOptions, arrival_lower_bound};

use crate::grid::{Cell, Grid};
use crate::paper::PaperCell;
use crate::picture::scenario_path;
use crate::records::Run;
use crate::summary::{CellSummary, Summary};
use crate::table::{EMPTY, TableStyle};

/// The contender's goals (issue 18's), as thresholds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Goals {
    /// A mean c up to `(1 + cost_tie)` x the lowest other mean c still counts as at or below it.
    pub cost_tie: f64,
    /// The contender's median t_1 may be at most this factor times the reference's.
    pub speed_factor: f64,
}

impl Default for Goals {
    fn default() -> Self {
        Self { cost_tie: 0.02, speed_factor: 1.5 }
    }
}

/// Which configs the view compares.
#[derive(Clone, Debug, PartialEq)]
pub struct ContenderSpec {
    /// The config label of the contender (`ist-db-rrt`).
    pub contender: String,
    /// The config whose median t_1 bounds the contender's (`st-db-rrt`).
    pub reference: String,
    /// The thresholds.
    pub goals: Goals,
}

impl Default for ContenderSpec {
    fn default() -> Self {
        Self { contender: "ist-db-rrt".to_owned(), reference: "st-db-rrt".to_owned(), goals: Goals::default() }
    }
}

/// One instance of the contender view. Times and costs in seconds.
#[derive(Clone, Debug, PartialEq)]
pub struct ContenderRow {
    /// The scenario id.
    pub scenario: String,
    /// The paper's row number, if the paper has the instance.
    pub paper_row: Option<u32>,
    /// The certified arrival-time bound `T_lb` [s], if the scenario file was found.
    pub t_lb: Option<f64>,
    /// The contender's cell.
    pub cell: CellSummary,
    /// The other config with the lowest mean c, and that mean [s] (`None` when no other solved).
    pub best_other: Option<(String, f64)>,
    /// The paper's lowest mean c of the instance [s], if it has one.
    pub paper_best: Option<f64>,
    /// The reference config's median t_1 [s], if it solved.
    pub reference_t1: Option<f64>,
}

impl ContenderRow {
    /// The contender's mean c over the lowest other mean c.
    pub fn cost_ratio(&self) -> Option<f64> {
        Some(self.cell.cost.mean? / self.best_other.as_ref()?.1)
    }

    /// The contender's mean c over `T_lb` (at least 1 for every checked solution).
    pub fn cost_over_bound(&self) -> Option<f64> {
        Some(self.cell.cost.mean? / self.t_lb.filter(|t| *t > 0.0)?)
    }

    /// The contender's median t_1 over the reference's.
    pub fn speed_ratio(&self) -> Option<f64> {
        Some(self.cell.t_first.median? / self.reference_t1.filter(|t| *t > 0.0)?)
    }

    /// sr = 1.
    pub fn sr_goal(&self) -> bool {
        self.cell.runs > 0 && self.cell.successes == self.cell.runs
    }

    /// Mean c at or below the lowest other mean c (within the tie); true
    /// when no other config solved and the contender did.
    pub fn cost_goal(&self, goals: &Goals) -> bool {
        match (self.cell.cost.mean, &self.best_other) {
            (Some(c), Some((_, other))) => c <= other * (1.0 + goals.cost_tie),
            (Some(_), None) => true,
            (None, _) => false,
        }
    }

    /// Median t_1 at most `speed_factor` x the reference's; true when the
    /// reference never solved and the contender did.
    pub fn speed_goal(&self, goals: &Goals) -> bool {
        match (self.cell.t_first.median, self.reference_t1) {
            (Some(t), Some(reference)) => t <= goals.speed_factor * reference,
            (Some(_), None) => true,
            (None, _) => false,
        }
    }
}

/// The rows for every scenario on which the contender ran (in table order).
pub fn contender_rows(
    summary: &Summary,
    records: &[Run],
    paper: &[PaperCell],
    spec: &ContenderSpec,
) -> Vec<ContenderRow> {
    let mut rows = Vec::new();
    for scenario in &summary.scenarios {
        let Some(cell) = summary.cell(scenario, &spec.contender) else { continue };
        let best_other = summary
            .cells
            .iter()
            .filter(|c| &c.scenario == scenario && c.config != spec.contender)
            .filter_map(|c| Some((c.config.clone(), c.cost.mean?)))
            .min_by(|a, b| a.1.total_cmp(&b.1).then_with(|| a.0.cmp(&b.0)));
        let reference_t1 = summary.cell(scenario, &spec.reference).and_then(|c| c.t_first.median);
        let of_paper = || paper.iter().filter(|p| &p.instance == scenario);
        let paper_best = of_paper().filter_map(|p| p.cost).min_by(f64::total_cmp);
        rows.push(ContenderRow {
            scenario: scenario.clone(),
            paper_row: of_paper().map(|p| p.row).next(),
            t_lb: bound_of(records, scenario),
            cell: cell.clone(),
            best_other,
            paper_best,
            reference_t1,
        });
    }
    rows
}

/// `T_lb` [s] of the first record of `scenario` whose scenario file loads.
pub(crate) fn bound_of(records: &[Run], scenario: &str) -> Option<f64> {
    records.iter().filter(|r| r.spec().scenario == scenario).find_map(|r| {
        let scenario = Scenario::load(&scenario_path(r)?).ok()?;
        Some(arrival_lower_bound(&scenario, &BoundOptions::default()).t_lb)
    })
}

/// The rows as a table; the goal columns say `yes` or `no`.
pub fn contender_grid(rows: &[ContenderRow], spec: &ContenderSpec, style: TableStyle) -> Grid {
    let reference = &spec.reference;
    let mut grid = Grid::new(
        vec![
            "#".into(),
            "Scenario".into(),
            "T_lb [s]".into(),
            "solved/runs".into(),
            "c mean [s]".into(),
            "c median [s]".into(),
            "lowest other c mean [s]".into(),
            "c / lowest other".into(),
            "c / T_lb".into(),
            "paper best c [s]".into(),
            "t_1 median [s]".into(),
            format!("{reference} t_1 median [s]"),
            format!("t_1 / {reference}"),
            "sr = 1".into(),
            "c goal".into(),
            "t_1 goal".into(),
        ],
        2,
    );
    grid.right[0] = true;
    let num = |x: Option<f64>| Cell::plain(style.optional(x, EMPTY));
    let ratio = |x: Option<f64>| Cell::plain(x.map_or_else(|| EMPTY.to_owned(), |r| format!("{r:.3}")));
    let verdict = |ok: bool| Cell::marked(if ok { "yes" } else { "no" }, ok);
    for row in rows {
        let other = match &row.best_other {
            Some((config, mean)) => format!("{} ({config})", style.number(*mean)),
            None => EMPTY.to_owned(),
        };
        grid.rows.push(vec![
            Cell::plain(row.paper_row.map_or_else(String::new, |r| format!("{r:02}"))),
            Cell::plain(row.scenario.clone()),
            num(row.t_lb),
            Cell::plain(format!("{}/{}", row.cell.successes, row.cell.runs)),
            num(row.cell.cost.mean),
            num(row.cell.cost.median),
            Cell::plain(other),
            ratio(row.cost_ratio()),
            ratio(row.cost_over_bound()),
            num(row.paper_best),
            num(row.cell.t_first.median),
            num(row.reference_t1),
            ratio(row.speed_ratio()),
            verdict(row.sr_goal()),
            verdict(row.cost_goal(&spec.goals)),
            verdict(row.speed_goal(&spec.goals)),
        ]);
    }
    grid
}

/// One line counting the instances that meet each goal.
pub fn contender_tally(rows: &[ContenderRow], spec: &ContenderSpec) -> String {
    let goals = &spec.goals;
    let count = |ok: &dyn Fn(&ContenderRow) -> bool| rows.iter().filter(|r| ok(r)).count();
    format!(
        "{contender} on {n} instances: sr = 1 on {sr}; mean c at or below the lowest mean c of every other config \
         (a tie within {tie} % counts) on {cost}; median t_1 at most {factor} x {reference}'s on {speed}.",
        contender = spec.contender,
        reference = spec.reference,
        n = rows.len(),
        sr = count(&|r| r.sr_goal()),
        cost = count(&|r| r.cost_goal(goals)),
        speed = count(&|r| r.speed_goal(goals)),
        tie = goals.cost_tie * 100.0,
        factor = goals.speed_factor,
    )
}

/// The table in Markdown with the tally of each goal and how to read it.
pub fn contender_markdown(rows: &[ContenderRow], spec: &ContenderSpec, style: TableStyle) -> String {
    if rows.is_empty() {
        return format!("No run of `{}` in these records.\n", spec.contender);
    }
    let mut out = contender_grid(rows, spec, style).to_markdown();
    let _ = write!(
        out,
        "\n{}\n\n\
         c: the best cost at the end of each run; means and medians over the successful runs. T_lb: the certified \
         arrival-time bound of the scenario file (`dynoflux scenario bound`), a lower bound on every solution's c, so \
         c / T_lb >= 1 and its distance from 1 is what any planner could still gain. Bold yes: the goal holds.\n",
        contender_tally(rows, spec)
    );
    out
}
