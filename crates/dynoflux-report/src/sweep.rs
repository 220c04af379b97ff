//! The parameter-sweep view: per robot and swept parameter (a record tag),
//! sr, mean t_1 and mean c of each planner against the parameter's value.
//!
//! Runs are grouped by (robot, tag, value, planner) with polars lazy; a run
//! counts under every tag it carries, so with a grid over two parameters each
//! view averages over the other one (and over the robot's scenarios). t_1 and
//! c are means over the successful runs, empty when none succeeded.

use polars::prelude::*;

use crate::error::ReportError;
use crate::grid::{Cell, Grid};
use crate::plot::{Chart, Series, Shape, XAxis};
use crate::records::{Run, TagValue};
use crate::summary::{f64_column, order_configs, solved_mean, str_column, u32_column};
use crate::table::{EMPTY, TableStyle};

/// The numbers of one planner at one value of a swept parameter.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepPoint {
    /// The value as text (numbers in their shortest form, `500`, `0.25`).
    pub value: String,
    /// The value as a number, if it is one.
    pub number: Option<f64>,
    /// The planner.
    pub planner: String,
    /// The number of runs.
    pub runs: u32,
    /// The number of solved runs.
    pub successes: u32,
    /// The success rate.
    pub sr: f64,
    /// Mean time to first solution over the solved runs [s].
    pub t_first: Option<f64>,
    /// Mean best cost over the solved runs [s].
    pub cost: Option<f64>,
}

/// The sweep of one parameter on one robot.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepView {
    /// The robot model.
    pub robot: String,
    /// The swept parameter (tag name).
    pub tag: String,
    /// The values in axis order (numeric ascending, else by name).
    pub values: Vec<String>,
    /// Whether every value is a number (numeric x axis).
    pub numeric: bool,
    /// The planners in legend order.
    pub planners: Vec<String>,
    /// One point per (value, planner) that has runs.
    pub points: Vec<SweepPoint>,
}

/// The sweep views of all (robot, tag) pairs found in the records (empty
/// when no record carries tags).
pub fn sweep_views(records: &[Run], planner_order: &[String]) -> Result<Vec<SweepView>, ReportError> {
    let mut rows: Vec<(&Run, &str, &TagValue)> = Vec::new();
    for record in records {
        for (tag, value) in &record.spec().tags {
            rows.push((record, tag, value));
        }
    }
    if rows.is_empty() {
        return Ok(Vec::new());
    }
    let frame = DataFrame::new_infer_height(vec![
        Column::new("robot".into(), rows.iter().map(|r| r.0.spec().robot.as_str()).collect::<Vec<_>>()),
        Column::new("tag".into(), rows.iter().map(|r| r.1).collect::<Vec<_>>()),
        Column::new("value".into(), rows.iter().map(|r| r.2.to_string()).collect::<Vec<_>>()),
        Column::new(
            "number".into(),
            rows.iter()
                .map(|r| match r.2 {
                    TagValue::Number(x) => Some(*x),
                    TagValue::Text(_) => None,
                })
                .collect::<Vec<_>>(),
        ),
        Column::new("planner".into(), rows.iter().map(|r| r.0.spec().planner.as_str()).collect::<Vec<_>>()),
        Column::new("solved".into(), rows.iter().map(|r| r.0.solved()).collect::<Vec<_>>()),
        Column::new("t_first".into(), rows.iter().map(|r| r.0.result().t_first).collect::<Vec<_>>()),
        Column::new("cost_best".into(), rows.iter().map(|r| r.0.result().cost_best).collect::<Vec<_>>()),
    ])?;
    let table = frame
        .lazy()
        .group_by([col("robot"), col("tag"), col("value"), col("planner")])
        .agg([
            len().cast(DataType::UInt32).alias("runs"),
            col("solved").cast(DataType::UInt32).sum().alias("successes"),
            col("number").first().alias("number"),
        ])
        .sort(["robot", "tag", "number", "value", "planner"], SortMultipleOptions::default().with_nulls_last(true))
        .collect()?;

    let robot = str_column(&table, "robot")?;
    let tag = str_column(&table, "tag")?;
    let value = str_column(&table, "value")?;
    let number = f64_column(&table, "number")?;
    let planner = str_column(&table, "planner")?;
    let runs = u32_column(&table, "runs")?;
    let successes = u32_column(&table, "successes")?;

    let mut views: Vec<SweepView> = Vec::new();
    for i in 0..table.height() {
        let of_point = |r: &&(&Run, &str, &TagValue)| {
            r.0.spec().robot == robot[i]
                && r.1 == tag[i]
                && r.2.to_string() == value[i]
                && r.0.spec().planner == planner[i]
        };
        let point_runs = || rows.iter().filter(of_point).map(|r| r.0);
        let point = SweepPoint {
            value: value[i].clone(),
            number: number[i],
            planner: planner[i].clone(),
            runs: runs[i],
            successes: successes[i],
            sr: f64::from(successes[i]) / f64::from(runs[i]),
            t_first: solved_mean(point_runs(), |r| r.result().t_first),
            cost: solved_mean(point_runs(), |r| r.result().cost_best),
        };
        match views.last_mut() {
            Some(view) if view.robot == robot[i] && view.tag == tag[i] => view.points.push(point),
            _ => views.push(SweepView {
                robot: robot[i].clone(),
                tag: tag[i].clone(),
                values: Vec::new(),
                numeric: true,
                planners: Vec::new(),
                points: vec![point],
            }),
        }
    }
    for view in &mut views {
        for point in &view.points {
            if !view.values.contains(&point.value) {
                view.values.push(point.value.clone());
            }
        }
        view.numeric = view.points.iter().all(|p| p.number.is_some());
        view.planners =
            order_configs(view.points.iter().map(|p| (p.planner.as_str(), p.planner.as_str())), planner_order);
    }
    Ok(views)
}

/// Reads one metric of a sweep point.
type MetricOf = fn(&SweepPoint) -> Option<f64>;

impl SweepView {
    /// The table: one row per (value, planner).
    pub fn grid(&self, style: TableStyle) -> Grid {
        let header = [self.tag.as_str(), "Planner", "solved/runs", "sr", "t_1 mean [s]", "c mean [s]"];
        let mut grid = Grid::new(header.iter().map(|h| (*h).to_owned()).collect(), 2);
        for point in &self.points {
            grid.rows.push(vec![
                Cell::plain(point.value.clone()),
                Cell::plain(point.planner.clone()),
                Cell::plain(format!("{}/{}", point.successes, point.runs)),
                Cell::plain(style.number(point.sr)),
                Cell::plain(style.optional(point.t_first, EMPTY)),
                Cell::plain(style.optional(point.cost, EMPTY)),
            ]);
        }
        grid
    }

    /// The charts of sr, mean t_1 and mean c against the parameter, as
    /// `(metric key, chart)`; `color_of` gives each planner's colour index.
    pub fn charts(&self, color_of: &dyn Fn(&str) -> usize) -> Vec<(&'static str, Chart)> {
        let metrics: [(&str, &str, MetricOf); 3] = [
            ("sr", "success rate sr", |p| Some(p.sr)),
            ("t1", "mean t_1 [s]", |p| p.t_first),
            ("c", "mean cost c [s]", |p| p.cost),
        ];
        metrics
            .into_iter()
            .map(|(key, label, get)| {
                let series = self
                    .planners
                    .iter()
                    .map(|planner| {
                        let points = self
                            .values
                            .iter()
                            .enumerate()
                            .filter_map(|(index, value)| {
                                let point = self.points.iter().find(|p| &p.planner == planner && &p.value == value)?;
                                let x = if self.numeric { point.number.unwrap_or(index as f64) } else { index as f64 };
                                Some((x, get(point)))
                            })
                            .collect();
                        Series {
                            name: planner.clone(),
                            color: color_of(planner),
                            points,
                            band: Vec::new(),
                            shape: Shape::Markers,
                        }
                    })
                    .collect();
                let chart = Chart {
                    title: format!("{}: {label} against {}", self.robot, self.tag),
                    note: String::new(),
                    x_label: self.tag.clone(),
                    y_label: label.to_owned(),
                    x_axis: if self.numeric { XAxis::Linear } else { XAxis::Categories(self.values.clone()) },
                    y_range: (key == "sr").then_some((0.0, 1.0)),
                    series,
                    empty_note: "no run solved".to_owned(),
                };
                (key, chart)
            })
            .collect()
    }
}
