//! The paper's Table II as data, and our numbers beside it.
//!
//! `data/paper_table2.csv` is a transcription of the paper's Table II (25
//! instances x 4 planners, 180 s per run, 20 runs per cell): one row per
//! cell with the paper's row number, our scenario name, our planner name,
//! the mean cost c [s], the mean time to the first solution t_1 [s] (both
//! over the successful runs, empty where the paper prints a dash) and the
//! success rate sr. It is compiled into the crate, so the report needs no
//! file at run time.
//!
//! The "vs paper" view puts, per (instance, config) that we ran and the
//! paper has (matched by the config's planner), our sr with its Wilson 95 %
//! interval, our mean and median t_1 and c, the paper's sr, t_1 and c, and
//! the ratios of our means to the paper's (below 1: we are faster or
//! cheaper). Protocols may differ (time limit, run count, machine): the
//! view says what ran, it does not adjust for that.

use std::fmt::Write as _;

use crate::error::ReportError;
use crate::grid::{Cell, Grid};
use crate::summary::{CellSummary, Summary};
use crate::table::{EMPTY, TableStyle};

/// The paper's planners in its column order: Naive Db-RRT, ST-Db-RRT, KIST,
/// ST-GBRRT (our registry's names). Tables list these first, in this order.
pub const PAPER_PLANNERS: [&str; 4] = ["naive-db-rrt", "st-db-rrt", "kist", "st-gbrrt"];

/// The transcription, as compiled in.
pub const PAPER_TABLE2_CSV: &str = include_str!("../data/paper_table2.csv");

/// One cell of the paper's Table II.
#[derive(Clone, Debug, PartialEq)]
pub struct PaperCell {
    /// The paper's row number (1 to 25).
    pub row: u32,
    /// Our scenario name (`unicycle1/empty`).
    pub instance: String,
    /// Our planner name (`st-db-rrt`).
    pub planner: String,
    /// Mean cost c [s] over the successful runs; `None` where the paper has a dash.
    pub cost: Option<f64>,
    /// Mean time to the first solution t_1 [s] over the successful runs; `None` for a dash.
    pub t_first: Option<f64>,
    /// Success rate (fraction of the paper's 20 runs, printed with one decimal).
    pub sr: f64,
}

/// The cells of the compiled-in transcription ([`PAPER_TABLE2_CSV`]).
pub fn paper_table2() -> Result<Vec<PaperCell>, ReportError> {
    parse_paper_csv(PAPER_TABLE2_CSV)
}

/// Parses a transcription with the header `row,instance,planner,c,t1,sr`
/// (empty c and t1 for dashes). Errors name the line and column.
pub fn parse_paper_csv(text: &str) -> Result<Vec<PaperCell>, ReportError> {
    let fail = |line: usize, reason: String| ReportError::Paper { line, reason };
    let mut lines = text.lines().enumerate();
    let header = lines.next().map(|(_, h)| h.trim()).unwrap_or_default();
    if header != "row,instance,planner,c,t1,sr" {
        return Err(fail(1, format!("header is {header:?}, expected \"row,instance,planner,c,t1,sr\"")));
    }
    let mut cells = Vec::new();
    for (index, line) in lines {
        let number = index + 1;
        if line.trim().is_empty() {
            continue;
        }
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        let [row, instance, planner, cost, t_first, sr] = fields[..] else {
            return Err(fail(number, format!("{} fields, expected 6", fields.len())));
        };
        let number_or_dash = |name: &str, text: &str| -> Result<Option<f64>, ReportError> {
            if text.is_empty() {
                return Ok(None);
            }
            match text.parse::<f64>() {
                Ok(x) if x.is_finite() && x >= 0.0 => Ok(Some(x)),
                _ => Err(fail(number, format!("{name} is {text:?}, expected a number >= 0 or nothing"))),
            }
        };
        cells.push(PaperCell {
            row: row.parse().map_err(|_| fail(number, format!("row is {row:?}, expected a number")))?,
            instance: instance.to_owned(),
            planner: planner.to_owned(),
            cost: number_or_dash("c", cost)?,
            t_first: number_or_dash("t1", t_first)?,
            sr: number_or_dash("sr", sr)?.ok_or_else(|| fail(number, "sr is empty".to_owned()))?,
        });
    }
    Ok(cells)
}

/// One (instance, config) of ours beside the paper's cell of its planner.
#[derive(Clone, Debug, PartialEq)]
pub struct PaperComparison {
    /// Our numbers.
    pub ours: CellSummary,
    /// The paper's cell of the same instance and planner.
    pub paper: PaperCell,
    /// `mean t_1 (ours) / mean t_1 (paper)`; `None` when either has no successful run.
    pub t_first_ratio: Option<f64>,
    /// `mean c (ours) / mean c (paper)`; `None` when either has no successful run.
    pub cost_ratio: Option<f64>,
}

impl PaperComparison {
    /// Whether the paper's sr lies inside our Wilson 95 % interval (give or
    /// take the paper's rounding to one decimal).
    pub fn paper_sr_inside(&self) -> bool {
        let (low, high) = self.ours.sr_interval;
        self.paper.sr >= low - 0.05 && self.paper.sr <= high + 0.05
    }
}

/// Our cells that the paper has too, in the paper's row order, then in our
/// config order.
pub fn compare_with_paper(summary: &Summary, paper: &[PaperCell]) -> Vec<PaperComparison> {
    let ratio = |a: Option<f64>, b: Option<f64>| match (a, b) {
        (Some(a), Some(b)) if b > 0.0 => Some(a / b),
        _ => None,
    };
    let mut rows: Vec<PaperComparison> = Vec::new();
    for config in &summary.configs {
        for cell in summary.cells.iter().filter(|c| &c.config == config) {
            let Some(p) = paper.iter().find(|p| p.instance == cell.scenario && p.planner == cell.planner) else {
                continue;
            };
            rows.push(PaperComparison {
                t_first_ratio: ratio(cell.t_first.mean, p.t_first),
                cost_ratio: ratio(cell.cost.mean, p.cost),
                ours: cell.clone(),
                paper: p.clone(),
            });
        }
    }
    let config_rank = |c: &str| summary.configs.iter().position(|x| x == c).unwrap_or(usize::MAX);
    rows.sort_by_key(|r| (r.paper.row, config_rank(&r.ours.config)));
    rows
}

/// The cells of a first-solution experiment with the costs of an anytime
/// one, as the paper's Table II has them: sr, its interval, the run counts
/// and t_1 from `first` (each run ends at its first solution), and c, the
/// best cost at the end of each run, from the same cell of `anytime`
/// (empty where `anytime` has no such cell). Rows and columns are
/// `first`'s.
pub fn combine_first_and_anytime(first: &Summary, anytime: &Summary) -> Summary {
    let cells = first
        .cells
        .iter()
        .map(|cell| CellSummary {
            cost: anytime.cell(&cell.scenario, &cell.config).map(|a| a.cost).unwrap_or_default(),
            ..cell.clone()
        })
        .collect();
    Summary { cells, scenarios: first.scenarios.clone(), configs: first.configs.clone() }
}

/// What the combined view's table says under it, besides [`PAPER_NOTE`].
pub const COMBINED_NOTE: &str = "sr, its interval, solved/runs and t_1 are those of the first-solution \
    experiment (each run ends at its first solution); c is the best cost at the end of the anytime \
    experiment's runs of the same cell, over its own successful runs, which are fewer.";

/// The column titles of the view (Markdown, HTML and CSV say the same).
const HEADER: [&str; 14] = [
    "#",
    "Scenario",
    "Config",
    "solved/runs",
    "sr ours [Wilson 95 %]",
    "t_1 mean ours [s]",
    "t_1 median ours [s]",
    "c mean ours [s]",
    "c median ours [s]",
    "sr paper",
    "t_1 mean paper [s]",
    "c mean paper [s]",
    "t_1 mean ours/paper",
    "c mean ours/paper",
];

/// The view as a table (Markdown and HTML).
pub fn paper_grid(rows: &[PaperComparison], style: TableStyle) -> Grid {
    let mut grid = Grid::new(HEADER.iter().map(|h| (*h).to_owned()).collect(), 3);
    grid.right[0] = true;
    let ratio = |r: Option<f64>| r.map_or_else(|| EMPTY.to_owned(), |r| format!("{r:.3}"));
    for row in rows {
        let ours = &row.ours;
        let (low, high) = ours.sr_interval;
        grid.rows.push(vec![
            Cell::plain(format!("{:02}", row.paper.row)),
            Cell::plain(ours.scenario.clone()),
            Cell::plain(ours.config.clone()),
            Cell::plain(format!("{}/{}", ours.successes, ours.runs)),
            Cell::plain(format!("{} [{}, {}]", style.number(ours.sr), style.number(low), style.number(high))),
            Cell::plain(style.optional(ours.t_first.mean, EMPTY)),
            Cell::plain(style.optional(ours.t_first.median, EMPTY)),
            Cell::plain(style.optional(ours.cost.mean, EMPTY)),
            Cell::plain(style.optional(ours.cost.median, EMPTY)),
            Cell::marked(format!("{:.1}", row.paper.sr), !row.paper_sr_inside()),
            Cell::plain(row.paper.t_first.map_or_else(|| EMPTY.to_owned(), |x| format!("{x:.1}"))),
            Cell::plain(row.paper.cost.map_or_else(|| EMPTY.to_owned(), |x| format!("{x:.1}"))),
            Cell::plain(ratio(row.t_first_ratio)),
            Cell::plain(ratio(row.cost_ratio)),
        ]);
    }
    grid
}

/// The view as CSV: the same rows with every number at full precision
/// (empty fields where a side has no successful run).
pub fn paper_csv(rows: &[PaperComparison]) -> String {
    let mut out = String::from(
        "paper_row,scenario,robot,config,planner,runs,successes,sr,sr_wilson_low,sr_wilson_high,\
         t1_mean,t1_median,c_mean,c_median,paper_sr,paper_t1_mean,paper_c_mean,t1_mean_ratio,c_mean_ratio,\
         paper_sr_inside_interval\n",
    );
    let number = |x: Option<f64>| x.map_or_else(String::new, |x| x.to_string());
    for row in rows {
        let ours = &row.ours;
        let fields = [
            row.paper.row.to_string(),
            crate::table::csv_field(&ours.scenario),
            crate::table::csv_field(&ours.robot),
            crate::table::csv_field(&ours.config),
            crate::table::csv_field(&ours.planner),
            ours.runs.to_string(),
            ours.successes.to_string(),
            ours.sr.to_string(),
            ours.sr_interval.0.to_string(),
            ours.sr_interval.1.to_string(),
            number(ours.t_first.mean),
            number(ours.t_first.median),
            number(ours.cost.mean),
            number(ours.cost.median),
            row.paper.sr.to_string(),
            number(row.paper.t_first),
            number(row.paper.cost),
            number(row.t_first_ratio),
            number(row.cost_ratio),
            row.paper_sr_inside().to_string(),
        ];
        let _ = writeln!(out, "{}", fields.join(","));
    }
    out
}

/// What the "vs paper" views say when no cell of the records is in the
/// paper's Table II.
pub const NO_PAPER_CELL: &str = "No cell of these records is in the paper's Table II.\n";

/// A mean ratio (ours / paper) beyond this factor either way counts as
/// above or below the paper in [`paper_verdicts_markdown`]; closer is "near".
pub const VERDICT_MARGIN: f64 = 1.1;

/// The view in words, one item per configuration (in `configs` order): on
/// how many instances the paper's sr lies inside our Wilson interval and
/// where it lies above or below it, and where our mean t_1 and mean c are
/// more than [`VERDICT_MARGIN`] times below or above the paper's (ratios of
/// means over successful runs), with the median of those ratios. Generated
/// from the same rows as the table, so that the per-instance comparison in
/// docs/results.md is never typed.
pub fn paper_verdicts_markdown(rows: &[PaperComparison], configs: &[String]) -> String {
    let instances = |n: usize| if n == 1 { "1 instance".to_owned() } else { format!("{n} instances") };
    let mut out = String::new();
    for config in configs {
        let mine: Vec<&PaperComparison> = rows.iter().filter(|r| &r.ours.config == config).collect();
        if mine.is_empty() {
            continue;
        }
        let names = |pick: &dyn Fn(&PaperComparison) -> bool| {
            let list: Vec<&str> = mine.iter().filter(|r| pick(r)).map(|r| r.ours.scenario.as_str()).collect();
            if list.is_empty() { "none".to_owned() } else { format!("{} ({})", list.len(), list.join(", ")) }
        };
        let ratio_text = |what: &str, ratio: &dyn Fn(&PaperComparison) -> Option<f64>| {
            let mut values: Vec<f64> = mine.iter().filter_map(|r| ratio(r)).collect();
            if values.is_empty() {
                return format!("mean {what}: no instance where both have a successful run");
            }
            values.sort_by(f64::total_cmp);
            let median = dynoflux_records::stats::quantile_sorted(&values, 0.5).unwrap_or(f64::NAN);
            format!(
                "mean {what} on {} with both solved, median ratio ours/paper {median:.2}; more than \
                 {VERDICT_MARGIN} x below the paper's: {}; more than {VERDICT_MARGIN} x above: {}",
                instances(values.len()),
                names(&|r| ratio(r).is_some_and(|x| x * VERDICT_MARGIN < 1.0)),
                names(&|r| ratio(r).is_some_and(|x| x > VERDICT_MARGIN)),
            )
        };
        let inside = mine.iter().filter(|r| r.paper_sr_inside()).count();
        let _ = writeln!(
            out,
            "- **{config}** ({}). sr: the paper's inside our interval on {inside}; ours above the \
             paper's: {}; below: {}. {}. {}.",
            instances(mine.len()),
            names(&|r| !r.paper_sr_inside() && r.paper.sr < r.ours.sr),
            names(&|r| !r.paper_sr_inside() && r.paper.sr > r.ours.sr),
            ratio_text("t_1", &|r| r.t_first_ratio),
            ratio_text("c", &|r| r.cost_ratio),
        );
    }
    if out.is_empty() {
        out.push_str(NO_PAPER_CELL);
    }
    out
}

/// How to read the view (Markdown, HTML).
pub const PAPER_NOTE: &str = "Ours: sr with its Wilson 95 % interval, and mean and median of t_1 and c over our \
    successful runs. Paper: Table II (180 s per run, 20 runs per cell; sr, mean t_1 and mean c over its successful \
    runs). ours/paper: ratio of the means (below 1: we are faster or cheaper; – when a side has no successful run). \
    A bold paper sr lies outside our interval (allowing for its rounding to one decimal). Our time limit, run count \
    and machine may differ from the paper's.";
