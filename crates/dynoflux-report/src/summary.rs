//! The Table II aggregation: per (scenario, planner config) the success
//! rate with its Wilson interval and the mean, median and quartiles of t_1
//! and c over the successful runs, computed with polars lazy group-by.
//!
//! A failed run (any outcome but solved) counts in the number of runs and
//! contributes nothing to t_1 and c: a cell without a successful run has
//! empty metrics, never zeros. Quantiles use linear interpolation
//! (`dynoflux_records::stats::quantile`, polars' `QuantileMethod::Linear`).
//! The Wilson interval is `dynoflux_records::stats::wilson_interval`, the
//! one the harness's terminal summary shows.

use polars::prelude::*;

use crate::error::ReportError;
use dynoflux_records::stats::{Z_95, wilson_interval};

use crate::paper::PAPER_PLANNERS;
use crate::records::Run;

/// Location statistics of one metric over the successful runs of a cell [s].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Metric {
    /// The mean (the paper's number).
    pub mean: Option<f64>,
    /// The median.
    pub median: Option<f64>,
    /// The first quartile (0.25-quantile).
    pub q1: Option<f64>,
    /// The third quartile (0.75-quantile).
    pub q3: Option<f64>,
}

impl Metric {
    /// The inter-quartile range `q3 - q1` [s].
    pub fn iqr(&self) -> Option<f64> {
        Some(self.q3? - self.q1?)
    }
}

/// The numbers of one (scenario, planner config) cell of Table II.
#[derive(Clone, Debug, PartialEq)]
pub struct CellSummary {
    /// The scenario id (the row).
    pub scenario: String,
    /// The robot model of the scenario.
    pub robot: String,
    /// The planner configuration label (the column group).
    pub config: String,
    /// The planner of the configuration.
    pub planner: String,
    /// The number of runs (after removing duplicates).
    pub runs: u32,
    /// The number of solved runs.
    pub successes: u32,
    /// The success rate `successes / runs`.
    pub sr: f64,
    /// The Wilson 95 % interval `(low, high)` of the success rate.
    pub sr_interval: (f64, f64),
    /// Time to the first solution t_1 [s] over the solved runs.
    pub t_first: Metric,
    /// Best cost at the end of the run c [s] over the solved runs.
    pub cost: Metric,
}

/// All cells, with the row and column order of the table.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Summary {
    /// The cells, sorted by scenario and then config.
    pub cells: Vec<CellSummary>,
    /// The scenario ids in table order (sorted, so that robots group together).
    pub scenarios: Vec<String>,
    /// The config labels in column order.
    pub configs: Vec<String>,
}

impl Summary {
    /// The cell of `scenario` and `config`, if any run exists for it.
    pub fn cell(&self, scenario: &str, config: &str) -> Option<&CellSummary> {
        self.cells.iter().find(|c| c.scenario == scenario && c.config == config)
    }

    /// The robot of `scenario` (empty if unknown).
    pub fn robot_of(&self, scenario: &str) -> &str {
        self.cells.iter().find(|c| c.scenario == scenario).map_or("", |c| c.robot.as_str())
    }
}

/// Aggregates the runs; `config_order` lists configs to show first, in that
/// order (the others follow in the paper's planner order, see [`order_configs`]).
pub fn summarize(records: &[Run], config_order: &[String]) -> Result<Summary, ReportError> {
    let frame = runs_frame(records)?;
    let solved = col("solved");
    let mut aggregations = vec![
        len().cast(DataType::UInt32).alias("runs"),
        solved.clone().cast(DataType::UInt32).sum().alias("successes"),
        col("robot").first().alias("robot"),
        col("planner").first().alias("planner"),
    ];
    for (column, prefix) in [("t_first", "t1"), ("cost_best", "c")] {
        let values = col(column).filter(solved.clone());
        aggregations.extend([
            values.clone().median().alias(format!("{prefix}_median")),
            values.clone().quantile(lit(0.25), QuantileMethod::Linear).alias(format!("{prefix}_q1")),
            values.quantile(lit(0.75), QuantileMethod::Linear).alias(format!("{prefix}_q3")),
        ]);
    }
    let table = frame
        .lazy()
        .group_by([col("scenario"), col("config")])
        .agg(aggregations)
        .sort(["scenario", "config"], SortMultipleOptions::default())
        .collect()?;

    let scenario = str_column(&table, "scenario")?;
    let config = str_column(&table, "config")?;
    let robot = str_column(&table, "robot")?;
    let planner = str_column(&table, "planner")?;
    let runs = u32_column(&table, "runs")?;
    let successes = u32_column(&table, "successes")?;
    let metric = |prefix: &str| -> Result<Vec<Metric>, ReportError> {
        let median = f64_column(&table, &format!("{prefix}_median"))?;
        let q1 = f64_column(&table, &format!("{prefix}_q1"))?;
        let q3 = f64_column(&table, &format!("{prefix}_q3"))?;
        Ok((0..median.len()).map(|i| Metric { mean: None, median: median[i], q1: q1[i], q3: q3[i] }).collect())
    };
    let t_first = metric("t1")?;
    let cost = metric("c")?;

    let mut cells = Vec::with_capacity(table.height());
    for i in 0..table.height() {
        let (runs, successes) = (runs[i], successes[i]);
        cells.push(CellSummary {
            scenario: scenario[i].clone(),
            robot: robot[i].clone(),
            config: config[i].clone(),
            planner: planner[i].clone(),
            runs,
            successes,
            sr: f64::from(successes) / f64::from(runs),
            sr_interval: wilson_interval(successes.into(), runs.into(), Z_95).unwrap_or((0.0, 1.0)),
            t_first: t_first[i],
            cost: cost[i],
        });
    }
    for cell in &mut cells {
        let of_cell = |r: &&Run| r.spec().scenario == cell.scenario && r.spec().config == cell.config;
        cell.t_first.mean = solved_mean(records.iter().filter(of_cell), |r| r.result().t_first);
        cell.cost.mean = solved_mean(records.iter().filter(of_cell), |r| r.result().cost_best);
    }
    let mut scenarios: Vec<String> = cells.iter().map(|c| c.scenario.clone()).collect();
    scenarios.dedup();
    let configs = order_configs(cells.iter().map(|c| (c.config.as_str(), c.planner.as_str())), config_order);
    Ok(Summary { cells, scenarios, configs })
}

/// The mean of `metric` over the solved runs among `runs` (`None` when
/// none is solved), as [`dynoflux_records::Spread`] computes it: summed in
/// sorted order, so the same for any order of the runs. Means are not left
/// to polars: its parallel aggregation may add in another order from one run
/// to the next, and a difference in the last bit can flip a rounded digit of
/// a generated table (docs/results.md is compared with its records byte for
/// byte).
pub(crate) fn solved_mean<'a>(runs: impl Iterator<Item = &'a Run>, metric: fn(&Run) -> Option<f64>) -> Option<f64> {
    let values: Vec<f64> = runs.filter(|r| r.solved()).filter_map(metric).collect();
    dynoflux_records::Spread::of(&values).map(|s| s.mean)
}

/// The distinct configs of `(config, planner)` pairs in column order: those
/// named in `preferred` first (in that order), then the configs of the
/// paper's planners in the paper's order (Naive Db-RRT, ST-Db-RRT, KIST,
/// ST-GBRRT, [`PAPER_PLANNERS`]), then those of any other planner by planner
/// name; the configs of one planner sorted by label.
pub fn order_configs<'a>(configs: impl Iterator<Item = (&'a str, &'a str)>, preferred: &[String]) -> Vec<String> {
    let mut rest: Vec<(&str, &str)> = configs.collect();
    let paper_rank = |planner: &str| PAPER_PLANNERS.iter().position(|p| *p == planner).unwrap_or(PAPER_PLANNERS.len());
    rest.sort_by_key(|&(config, planner)| (paper_rank(planner), planner, config));
    let mut ordered: Vec<String> = Vec::new();
    for p in preferred {
        if rest.iter().any(|(c, _)| c == p) && !ordered.contains(p) {
            ordered.push(p.clone());
        }
    }
    for (config, _) in rest {
        if !ordered.iter().any(|c| c == config) {
            ordered.push(config.to_owned());
        }
    }
    ordered
}

/// One row per run: the columns the aggregations read.
pub(crate) fn runs_frame(records: &[Run]) -> Result<DataFrame, ReportError> {
    let text =
        |name: &str, get: fn(&Run) -> &str| Column::new(name.into(), records.iter().map(get).collect::<Vec<&str>>());
    let frame = DataFrame::new_infer_height(vec![
        text("scenario", |r| &r.spec().scenario),
        text("robot", |r| &r.spec().robot),
        text("planner", |r| &r.spec().planner),
        text("config", |r| &r.spec().config),
        Column::new("solved".into(), records.iter().map(Run::solved).collect::<Vec<bool>>()),
        Column::new("t_first".into(), records.iter().map(|r| r.result().t_first).collect::<Vec<Option<f64>>>()),
        Column::new("cost_best".into(), records.iter().map(|r| r.result().cost_best).collect::<Vec<Option<f64>>>()),
    ])?;
    Ok(frame)
}

pub(crate) fn str_column(frame: &DataFrame, name: &str) -> Result<Vec<String>, ReportError> {
    let column = frame.column(name)?.cast(&DataType::String)?;
    Ok(column.str()?.iter().map(|v| v.unwrap_or_default().to_owned()).collect())
}

pub(crate) fn u32_column(frame: &DataFrame, name: &str) -> Result<Vec<u32>, ReportError> {
    let column = frame.column(name)?.cast(&DataType::UInt32)?;
    Ok(column.u32()?.iter().map(Option::unwrap_or_default).collect())
}

pub(crate) fn f64_column(frame: &DataFrame, name: &str) -> Result<Vec<Option<f64>>, ReportError> {
    let column = frame.column(name)?.cast(&DataType::Float64)?;
    Ok(column.f64()?.iter().collect())
}
