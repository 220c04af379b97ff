//! The parameter-study view of docs/parameter-study.md: one study is one
//! swept parameter, run from one sweep file twice, once in first-solution
//! mode (sr and t_1) and once anytime (c). Each (value, planner) is pooled
//! over the study's instances into one figure of three charts (sr, t_1 and
//! c against the value, one line per planner, intervals as bands) and two
//! tables (pooled, and per instance).
//!
//! Pooling, so that instances of different scale can share one line:
//! - sr: solved over all first-solution runs, with the Wilson 95 % interval.
//! - t_1: each first-solution run's t_1, an unsolved run counted at its time
//!   limit (a censored value), over the planner's median of the same on the
//!   same instance across the whole study; median and quartiles of that
//!   ratio. 1 is the planner's typical t_1 on the instance; 0.5 twice as fast.
//! - c: each solved anytime run's best cost over the planner's median best
//!   cost on the same instance across the whole study; median and quartiles.
//!   Without this, the instance mix sets the level (c / T_lb is 1.3 on the
//!   rotor's ceiling and 3.5 in the parking lot) and hides the parameter.
//!   The table gives c / T_lb too (`T_lb` the instance's certified
//!   arrival-time bound, so at least 1), and the per-instance table c in
//!   seconds.
//!
//! A run that ended in an error counts as unsolved.
//!
//! Invariant: every record carries exactly one tag, and the same one (the
//! swept parameter); records of another parameter are an error, never mixed
//! in. Boundary: reads records, and the scenario files for `T_lb`; returns
//! text and SVG strings, and the caller writes the files.

use std::collections::BTreeMap;

use dynoflux_records::{Spread, Z_95, wilson_interval};

use crate::contender::bound_of;
use crate::error::ReportError;
use crate::grid::{Cell, Grid};
use crate::paper::PAPER_PLANNERS;
use crate::plot::{Chart, Series, Shape, XAxis};
use crate::records::{Run, TagValue};
use crate::summary::order_configs;
use crate::table::{EMPTY, TableStyle};

/// One planner at one value of the swept parameter, pooled over the instances.
#[derive(Clone, Debug, PartialEq)]
pub struct StudyPoint {
    /// The value as text (`500`, `0.25`, `time-optimal`).
    pub value: String,
    /// The planner.
    pub planner: String,
    /// First-solution runs.
    pub runs: u64,
    /// Solved first-solution runs.
    pub successes: u64,
    /// The Wilson 95 % interval of sr (`None` without runs).
    pub sr_interval: Option<(f64, f64)>,
    /// t_1 over the first-solution runs, unsolved runs at their time limit,
    /// relative to the planner's median on each instance across the study.
    pub t_first: Option<Spread>,
    /// Anytime runs.
    pub anytime_runs: u64,
    /// Solved anytime runs.
    pub anytime_successes: u64,
    /// Best cost of the solved anytime runs relative to the planner's median
    /// on each instance across the study.
    pub cost: Option<Spread>,
    /// Best cost over the instance's `T_lb` (at least 1) of the solved anytime runs.
    pub cost_over_bound: Option<Spread>,
}

impl StudyPoint {
    /// The success rate of the first-solution runs (`None` without runs).
    pub fn sr(&self) -> Option<f64> {
        (self.runs > 0).then(|| self.successes as f64 / self.runs as f64)
    }
}

/// One instance, planner and value: the numbers behind a pooled point.
#[derive(Clone, Debug, PartialEq)]
pub struct StudyCell {
    /// The scenario (`unicycle1/bugtrap`).
    pub scenario: String,
    /// The value as text.
    pub value: String,
    /// The planner.
    pub planner: String,
    /// First-solution runs and how many were solved.
    pub runs: u64,
    /// Solved first-solution runs.
    pub successes: u64,
    /// Median t_1 over the solved first-solution runs [s].
    pub t_first_median: Option<f64>,
    /// Anytime runs.
    pub anytime_runs: u64,
    /// Solved anytime runs.
    pub anytime_successes: u64,
    /// Best cost over the solved anytime runs [s]: mean, median, quartiles.
    pub cost: Option<Spread>,
}

/// What the runs of one mode were: how many seeds, which time limit.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ModeRuns {
    /// Distinct seeds.
    pub seeds: usize,
    /// The smallest and largest time limit [s] (equal when all runs share one).
    pub time_limit: Option<(f64, f64)>,
}

/// A study: one swept parameter, pooled per (value, planner).
#[derive(Clone, Debug, PartialEq)]
pub struct Study {
    /// The swept parameter (the records' tag).
    pub tag: String,
    /// The values in axis order (numeric ascending, else by name).
    pub values: Vec<String>,
    /// The values as numbers, when every value is one.
    pub numbers: Option<Vec<f64>>,
    /// The planners in legend order (the paper's order first).
    pub planners: Vec<String>,
    /// The instances and their certified bound `T_lb` [s].
    pub bounds: BTreeMap<String, f64>,
    /// The first-solution runs.
    pub first_solution: ModeRuns,
    /// The anytime runs.
    pub anytime: ModeRuns,
    /// One point per (value, planner) with runs, values outer.
    pub points: Vec<StudyPoint>,
    /// One cell per (instance, value, planner) with runs.
    pub cells: Vec<StudyCell>,
}

/// The study of `records` (first-solution and anytime runs of one sweep, in
/// any order). An error when there are no records, when a record carries no
/// tag or several, when two records sweep different parameters, or when an
/// instance's scenario file cannot be found for `T_lb`.
pub fn study(records: &[Run]) -> Result<Study, ReportError> {
    let mut tag: Option<&str> = None;
    let mut valued: Vec<(&Run, &TagValue)> = Vec::with_capacity(records.len());
    for run in records {
        let tags = &run.spec().tags;
        let Some((name, value)) = tags.iter().next().filter(|_| tags.len() == 1) else {
            return Err(ReportError::Docs(format!(
                "{}: a study's runs carry exactly one tag (the swept parameter); this one carries {}",
                run.origin,
                tags.len()
            )));
        };
        match tag {
            Some(t) if t != name => {
                return Err(ReportError::Docs(format!(
                    "{}: this run sweeps `{name}`, the study's earlier runs `{t}`: one study is one parameter",
                    run.origin
                )));
            }
            _ => tag = Some(name),
        }
        valued.push((run, value));
    }
    let Some(tag) = tag else { return Err(ReportError::Docs("a study needs run records; none were given".into())) };

    // Values in axis order.
    let mut values: Vec<(String, Option<f64>)> = Vec::new();
    for (_, value) in &valued {
        let text = value.to_string();
        if !values.iter().any(|(v, _)| *v == text) {
            let number = match value {
                TagValue::Number(x) => Some(*x),
                TagValue::Text(_) => None,
            };
            values.push((text, number));
        }
    }
    let numeric = values.iter().all(|(_, n)| n.is_some());
    if numeric {
        values.sort_by(|a, b| a.1.unwrap_or(0.0).total_cmp(&b.1.unwrap_or(0.0)));
    } else {
        values.sort_by(|a, b| a.0.cmp(&b.0));
    }
    let planners = order_configs(records.iter().map(|r| (r.spec().planner.as_str(), r.spec().planner.as_str())), &[]);

    let mut bounds = BTreeMap::new();
    for run in records {
        let scenario = &run.spec().scenario;
        if !bounds.contains_key(scenario) {
            let Some(t_lb) = bound_of(records, scenario).filter(|t| *t > 0.0) else {
                return Err(ReportError::Docs(format!(
                    "{}: no T_lb for {scenario}: its scenario file `{}` was not found or does not load",
                    run.origin,
                    run.spec().scenario_file
                )));
            };
            bounds.insert(scenario.clone(), t_lb);
        }
    }

    let of = |value: Option<&str>, planner: &str, scenario: Option<&str>, first: bool| -> Vec<&Run> {
        valued
            .iter()
            .filter(|(run, v)| {
                value.is_none_or(|value| v.to_string() == value)
                    && run.spec().planner == planner
                    && run.spec().stop_at_first_solution == first
                    && scenario.is_none_or(|s| run.spec().scenario == s)
            })
            .map(|(run, _)| *run)
            .collect()
    };
    // t_1 of a first-solution run, censored at its time limit.
    let censored =
        |r: &Run| if r.solved() { r.result().t_first.unwrap_or(r.spec().time_limit) } else { r.spec().time_limit };
    // Per (instance, planner): the medians across the whole study that the pooled metrics divide by.
    let mut t_ref: BTreeMap<(&str, &str), f64> = BTreeMap::new();
    let mut c_ref: BTreeMap<(&str, &str), f64> = BTreeMap::new();
    for scenario in bounds.keys() {
        for planner in &planners {
            let t: Vec<f64> = of(None, planner, Some(scenario), true).into_iter().map(censored).collect();
            if let Some(m) = Spread::of(&t).map(|s| s.median).filter(|m| *m > 0.0) {
                t_ref.insert((scenario, planner), m);
            }
            let c: Vec<f64> = of(None, planner, Some(scenario), false)
                .into_iter()
                .filter(|r| r.solved())
                .filter_map(|r| r.result().cost_best)
                .collect();
            if let Some(m) = Spread::of(&c).map(|s| s.median).filter(|m| *m > 0.0) {
                c_ref.insert((scenario, planner), m);
            }
        }
    }
    fn key(r: &Run) -> (&str, &str) {
        (r.spec().scenario.as_str(), r.spec().planner.as_str())
    }
    let mut points = Vec::new();
    let mut cells = Vec::new();
    for (value, _) in &values {
        for planner in &planners {
            let first = of(Some(value), planner, None, true);
            let anytime = of(Some(value), planner, None, false);
            if first.is_empty() && anytime.is_empty() {
                continue;
            }
            let successes = first.iter().filter(|r| r.solved()).count() as u64;
            let t_relative: Vec<f64> = first.iter().filter_map(|r| Some(censored(r) / t_ref.get(&key(r))?)).collect();
            let solved: Vec<&Run> = anytime.iter().copied().filter(|r| r.solved()).collect();
            let c_relative: Vec<f64> =
                solved.iter().filter_map(|r| Some(r.result().cost_best? / c_ref.get(&key(r))?)).collect();
            let c_over_bound: Vec<f64> =
                solved.iter().filter_map(|r| Some(r.result().cost_best? / bounds.get(&r.spec().scenario)?)).collect();
            points.push(StudyPoint {
                value: value.clone(),
                planner: planner.clone(),
                runs: first.len() as u64,
                successes,
                sr_interval: wilson_interval(successes, first.len() as u64, Z_95),
                t_first: Spread::of(&t_relative),
                anytime_runs: anytime.len() as u64,
                anytime_successes: solved.len() as u64,
                cost: Spread::of(&c_relative),
                cost_over_bound: Spread::of(&c_over_bound),
            });
        }
    }
    for scenario in bounds.keys() {
        for (value, _) in &values {
            for planner in &planners {
                let first = of(Some(value), planner, Some(scenario), true);
                let anytime = of(Some(value), planner, Some(scenario), false);
                if first.is_empty() && anytime.is_empty() {
                    continue;
                }
                let t_first: Vec<f64> =
                    first.iter().filter(|r| r.solved()).filter_map(|r| r.result().t_first).collect();
                let costs: Vec<f64> =
                    anytime.iter().filter(|r| r.solved()).filter_map(|r| r.result().cost_best).collect();
                cells.push(StudyCell {
                    scenario: scenario.clone(),
                    value: value.clone(),
                    planner: planner.clone(),
                    runs: first.len() as u64,
                    successes: first.iter().filter(|r| r.solved()).count() as u64,
                    t_first_median: Spread::of(&t_first).map(|s| s.median),
                    anytime_runs: anytime.len() as u64,
                    anytime_successes: anytime.iter().filter(|r| r.solved()).count() as u64,
                    cost: Spread::of(&costs),
                });
            }
        }
    }
    let mode = |first: bool| {
        let runs: Vec<&Run> = records.iter().filter(|r| r.spec().stop_at_first_solution == first).collect();
        let mut seeds: Vec<u64> = runs.iter().map(|r| r.spec().seed).collect();
        seeds.sort_unstable();
        seeds.dedup();
        let limits = runs.iter().map(|r| r.spec().time_limit);
        let time_limit =
            runs.first().map(|_| (limits.clone().fold(f64::INFINITY, f64::min), limits.fold(0.0, f64::max)));
        ModeRuns { seeds: seeds.len(), time_limit }
    };
    Ok(Study {
        tag: tag.to_owned(),
        numbers: numeric.then(|| values.iter().filter_map(|(_, n)| *n).collect()),
        values: values.into_iter().map(|(v, _)| v).collect(),
        planners,
        bounds,
        first_solution: mode(true),
        anytime: mode(false),
        points,
        cells,
    })
}

/// The three metrics of a study's figure: file key, axis label, and how to
/// read (line, band) off a point.
type Metric = (&'static str, &'static str, fn(&StudyPoint) -> Option<(f64, f64, f64)>);

const METRICS: [Metric; 3] = [
    ("sr", "sr (Wilson 95 %)", |p| {
        let (lo, hi) = p.sr_interval?;
        Some((p.sr()?, lo, hi))
    }),
    ("t1", "relative t_1, median and quartiles", |p| p.t_first.map(|s| (s.median, s.q1, s.q3))),
    ("c", "relative c, median and quartiles", |p| p.cost.map(|s| (s.median, s.q1, s.q3))),
];

impl Study {
    /// Whether the study has anytime runs. A study of sr and t_1 alone (its
    /// records all in first-solution mode) has neither the c chart nor the
    /// c columns.
    pub fn has_anytime(&self) -> bool {
        self.points.iter().any(|p| p.anytime_runs > 0)
    }

    /// "1 instance", "4 instances".
    fn instance_count(&self) -> String {
        match self.bounds.len() {
            1 => "1 instance".to_owned(),
            n => format!("{n} instances"),
        }
    }

    /// The three charts (sr, t_1, c against the value) as `(metric key,
    /// chart)`; without anytime runs ([`Self::has_anytime`]) only sr and t_1.
    pub fn charts(&self) -> Vec<(&'static str, Chart)> {
        let x_of = |index: usize| match &self.numbers {
            Some(numbers) => numbers[index],
            None => index as f64,
        };
        let x_axis = match &self.numbers {
            // A parameter spread over a decade and more (b) reads best on a log axis.
            Some(n) if n.iter().all(|x| *x > 0.0) && n.last().unwrap_or(&1.0) / n[0] >= 10.0 => {
                XAxis::Log10 { min: n[0] / 1.5 }
            }
            Some(_) => XAxis::Linear,
            None => XAxis::Categories(self.values.clone()),
        };
        let color_of =
            |planner: &str| PAPER_PLANNERS.iter().position(|p| *p == planner).unwrap_or(PAPER_PLANNERS.len());
        let notes = [
            format!("pooled over {}; first-solution runs", self.instance_count()),
            format!(
                "pooled over {}; t_1 over the planner's median on the instance, unsolved at the limit",
                self.instance_count()
            ),
            format!("pooled over {}; c over the planner's median on the instance", self.instance_count()),
        ];
        METRICS
            .iter()
            .zip(notes)
            .filter(|((key, _, _), _)| self.has_anytime() || *key != "c")
            .map(|((key, label, read), note)| {
                let series = self
                    .planners
                    .iter()
                    .map(|planner| {
                        let read_at = |index: usize| {
                            let value = &self.values[index];
                            let point = self.points.iter().find(|p| &p.planner == planner && &p.value == value)?;
                            read(point).map(|r| (x_of(index), r))
                        };
                        let measured: Vec<(f64, (f64, f64, f64))> =
                            (0..self.values.len()).filter_map(read_at).collect();
                        Series {
                            name: planner.clone(),
                            color: color_of(planner),
                            points: measured.iter().map(|&(x, (y, _, _))| (x, Some(y))).collect(),
                            band: measured.iter().map(|&(x, (_, lo, hi))| (x, lo, hi)).collect(),
                            shape: Shape::Markers,
                        }
                    })
                    .collect();
                let chart = Chart {
                    title: format!("{label} against {}", self.tag),
                    note,
                    x_label: self.tag.clone(),
                    y_label: (*label).to_owned(),
                    x_axis: x_axis.clone(),
                    y_range: (*key == "sr").then_some((0.0, 1.0)),
                    series,
                    empty_note: "no run solved".to_owned(),
                };
                (*key, chart)
            })
            .collect()
    }

    /// The pooled table: one row per (value, planner).
    pub fn pooled_grid(&self, style: TableStyle) -> Grid {
        let anytime = self.has_anytime();
        let mut header =
            vec![self.tag.as_str(), "Planner", "solved/runs", "sr [Wilson 95 %]", "relative t_1 median [q1, q3]"];
        if anytime {
            header.extend(["anytime solved/runs", "relative c median [q1, q3]", "c / T_lb mean", "c / T_lb median"]);
        }
        let mut grid = Grid::new(header.iter().map(|h| (*h).to_owned()).collect(), 2);
        let ratio = |x: f64| format!("{x:.3}");
        let quartiles = |s: Option<Spread>| {
            s.map_or_else(|| EMPTY.to_owned(), |s| format!("{} [{}, {}]", ratio(s.median), ratio(s.q1), ratio(s.q3)))
        };
        for p in &self.points {
            let sr = match (p.sr(), p.sr_interval) {
                (Some(sr), Some((lo, hi))) => {
                    format!("{} [{}, {}]", style.number(sr), style.number(lo), style.number(hi))
                }
                _ => EMPTY.to_owned(),
            };
            let mut row = vec![
                Cell::plain(p.value.clone()),
                Cell::plain(p.planner.clone()),
                Cell::plain(format!("{}/{}", p.successes, p.runs)),
                Cell::plain(sr),
                Cell::plain(quartiles(p.t_first)),
            ];
            if anytime {
                row.extend([
                    Cell::plain(format!("{}/{}", p.anytime_successes, p.anytime_runs)),
                    Cell::plain(quartiles(p.cost)),
                    Cell::plain(p.cost_over_bound.map_or_else(|| EMPTY.to_owned(), |s| ratio(s.mean))),
                    Cell::plain(p.cost_over_bound.map_or_else(|| EMPTY.to_owned(), |s| ratio(s.median))),
                ]);
            }
            grid.rows.push(row);
        }
        grid
    }

    /// The per-instance table: one row per (instance, value, planner).
    pub fn cells_grid(&self, style: TableStyle) -> Grid {
        let anytime = self.has_anytime();
        let mut header = vec!["Scenario", self.tag.as_str(), "Planner", "solved/runs", "t_1 median [s]"];
        if anytime {
            header.extend(["anytime solved/runs", "c mean [s]", "c median [s]"]);
        }
        let mut grid = Grid::new(header.iter().map(|h| (*h).to_owned()).collect(), 3);
        for c in &self.cells {
            let mut row = vec![
                Cell::plain(c.scenario.clone()),
                Cell::plain(c.value.clone()),
                Cell::plain(c.planner.clone()),
                Cell::plain(format!("{}/{}", c.successes, c.runs)),
                Cell::plain(style.optional(c.t_first_median, EMPTY)),
            ];
            if anytime {
                row.extend([
                    Cell::plain(format!("{}/{}", c.anytime_successes, c.anytime_runs)),
                    Cell::plain(style.optional(c.cost.map(|s| s.mean), EMPTY)),
                    Cell::plain(style.optional(c.cost.map(|s| s.median), EMPTY)),
                ]);
            }
            grid.rows.push(row);
        }
        grid
    }

    /// The docs block: the figure (three images under `figure_stem`, e.g.
    /// `figures/study-delta`, as `<stem>.<metric>.svg`), what was pooled, and
    /// both tables.
    pub fn markdown(&self, figure_stem: &str, style: TableStyle) -> String {
        let anytime = self.has_anytime();
        let mut out = String::new();
        for (key, label, _) in METRICS.iter().filter(|(key, _, _)| anytime || *key != "c") {
            out.push_str(&format!("![{label} against {}]({figure_stem}.{key}.svg)\n", self.tag));
        }
        let limit = |m: &ModeRuns| match m.time_limit {
            Some((lo, hi)) if lo == hi => format!("{lo} s"),
            Some((lo, hi)) => format!("{lo} to {hi} s"),
            None => "none".to_owned(),
        };
        let instances: Vec<String> =
            self.bounds.iter().map(|(s, t)| format!("{s} (T_lb {})", style.number(*t))).collect();
        let anytime_runs = if anytime {
            format!("Anytime runs: {} seeds, {} per run (c).", self.anytime.seeds, limit(&self.anytime))
        } else {
            "No anytime runs: this study measures sr and t_1 only.".to_owned()
        };
        out.push_str(&format!(
            "\n{}: {}. First-solution runs: {} seeds, {} per run (sr, t_1). {anytime_runs}\n\n",
            self.instance_count(),
            instances.join(", "),
            self.first_solution.seeds,
            limit(&self.first_solution),
        ));
        out.push_str(&self.pooled_grid(style).to_markdown());
        out.push_str(
            "\nPooled over the instances. Relative t_1: each first-solution run's t_1 (an unsolved run at the time \
             limit) over the planner's median of the same on that instance across the study.",
        );
        if anytime {
            out.push_str(
                " Relative c: each solved anytime run's best cost over the planner's median on that instance across \
                 the study. c / T_lb: the best cost over the instance's certified arrival-time bound.",
            );
        }
        out.push_str(if anytime {
            "\n\nPer instance (t_1 over the solved runs, c in seconds):\n\n"
        } else {
            "\n\nPer instance (t_1 over the solved runs):\n\n"
        });
        out.push_str(&self.cells_grid(style).to_markdown());
        out
    }
}
