//! Table II and its detail table: best-value marks and the Markdown, HTML,
//! LaTeX (booktabs) and CSV forms.
//!
//! Best marks, per row (scenario) and metric, among the configs with a
//! value: the lowest c, the lowest t_1, the highest sr. Values are compared
//! as displayed (rounded to the table's decimals), so that equal-looking
//! numbers are all bold. An empty metric is never bold, and sr is bold only
//! if some config of the row solved at least one run (a row of zeros has no
//! best).

use std::collections::BTreeMap;

use crate::grid::{Cell, Grid};
use crate::summary::{CellSummary, Summary};

/// How numbers are shown.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TableStyle {
    /// Digits after the decimal point for seconds and rates (default 2).
    pub decimals: usize,
}

impl Default for TableStyle {
    fn default() -> Self {
        Self { decimals: 2 }
    }
}

impl TableStyle {
    /// `x` with the table's decimals.
    pub fn number(&self, x: f64) -> String {
        format!("{x:.*}", self.decimals)
    }

    /// `x` with the table's decimals, or the empty mark for `None`.
    pub fn optional(&self, x: Option<f64>, empty: &str) -> String {
        x.map_or_else(|| empty.to_owned(), |x| self.number(x))
    }
}

/// The text of an empty metric in Markdown and HTML (no successful run).
pub const EMPTY: &str = "–";
/// The text of a cell whose config has no run on the scenario.
pub const NOT_RUN: &str = "n/a";

/// Which metrics of a cell are the best of its row.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct BestMarks {
    /// The lowest mean cost c.
    pub cost: bool,
    /// The lowest mean time to first solution t_1.
    pub t_first: bool,
    /// The highest success rate sr.
    pub sr: bool,
}

/// The best marks of every cell, keyed by (scenario, config).
pub fn best_marks(summary: &Summary, style: TableStyle) -> BTreeMap<(String, String), BestMarks> {
    let mut marks = BTreeMap::new();
    for scenario in &summary.scenarios {
        let row: Vec<&CellSummary> = summary.cells.iter().filter(|c| &c.scenario == scenario).collect();
        let cost = best_of(&row, style, |c| c.cost.mean, Goal::Lowest);
        let t_first = best_of(&row, style, |c| c.t_first.mean, Goal::Lowest);
        let any_success = row.iter().any(|c| c.successes > 0);
        let sr = if any_success { best_of(&row, style, |c| Some(c.sr), Goal::Highest) } else { None };
        for cell in &row {
            let shown = |x: Option<f64>, best: &Option<String>| match (x, best) {
                (Some(x), Some(best)) => &style.number(x) == best,
                _ => false,
            };
            marks.insert(
                (scenario.clone(), cell.config.clone()),
                BestMarks {
                    cost: shown(cell.cost.mean, &cost),
                    t_first: shown(cell.t_first.mean, &t_first),
                    sr: shown(Some(cell.sr), &sr),
                },
            );
        }
    }
    marks
}

#[derive(Clone, Copy)]
enum Goal {
    Lowest,
    Highest,
}

/// The displayed text of the best value of `metric` in `row`, if any has one.
fn best_of(
    row: &[&CellSummary],
    style: TableStyle,
    metric: fn(&CellSummary) -> Option<f64>,
    goal: Goal,
) -> Option<String> {
    let values = row.iter().filter_map(|c| metric(c));
    let best = match goal {
        Goal::Lowest => values.min_by(f64::total_cmp),
        Goal::Highest => values.max_by(f64::total_cmp),
    }?;
    Some(style.number(best))
}

/// Table II: one row per scenario, per config c, t_1 and sr (with the
/// number of successful runs of the total, `0.10 (2/20)`).
pub fn table2_grid(summary: &Summary, style: TableStyle) -> Grid {
    let marks = best_marks(summary, style);
    let mut header = vec!["#".to_owned(), "Scenario".to_owned(), "Robot".to_owned()];
    for config in &summary.configs {
        header.extend([format!("{config} c mean [s]"), format!("{config} t_1 mean [s]"), format!("{config} sr")]);
    }
    let mut grid = Grid::new(header, 3);
    grid.right[0] = true;
    for (index, scenario) in summary.scenarios.iter().enumerate() {
        let mut row = vec![
            Cell::plain(format!("{:02}", index + 1)),
            Cell::plain(scenario.clone()),
            Cell::plain(summary.robot_of(scenario)),
        ];
        for config in &summary.configs {
            match summary.cell(scenario, config) {
                Some(cell) => {
                    let mark = marks.get(&(scenario.clone(), config.clone())).copied().unwrap_or_default();
                    row.push(Cell::marked(style.optional(cell.cost.mean, EMPTY), mark.cost));
                    row.push(Cell::marked(style.optional(cell.t_first.mean, EMPTY), mark.t_first));
                    let sr = format!("{} ({}/{})", style.number(cell.sr), cell.successes, cell.runs);
                    row.push(Cell::marked(sr, mark.sr));
                }
                None => row.extend([Cell::plain(NOT_RUN), Cell::plain(NOT_RUN), Cell::plain(NOT_RUN)]),
            }
        }
        grid.rows.push(row);
    }
    grid
}

/// The detail table: one row per (scenario, config) with the number of
/// successful runs, sr and its Wilson 95 % interval, and mean, median and
/// IQR (q3 - q1) of c and t_1.
pub fn details_grid(summary: &Summary, style: TableStyle) -> Grid {
    let header = [
        "Scenario",
        "Config",
        "solved/runs",
        "sr",
        "sr 95% (Wilson)",
        "c mean [s]",
        "c median [s]",
        "c IQR [s]",
        "t_1 mean [s]",
        "t_1 median [s]",
        "t_1 IQR [s]",
    ];
    let mut grid = Grid::new(header.iter().map(|h| (*h).to_owned()).collect(), 2);
    for cell in &summary.cells {
        let mut row = vec![
            Cell::plain(cell.scenario.clone()),
            Cell::plain(cell.config.clone()),
            Cell::plain(format!("{}/{}", cell.successes, cell.runs)),
            Cell::plain(style.number(cell.sr)),
            Cell::plain(format!("[{}, {}]", style.number(cell.sr_interval.0), style.number(cell.sr_interval.1))),
        ];
        for metric in [&cell.cost, &cell.t_first] {
            row.push(Cell::plain(style.optional(metric.mean, EMPTY)));
            row.push(Cell::plain(style.optional(metric.median, EMPTY)));
            row.push(Cell::plain(style.optional(metric.iqr(), EMPTY)));
        }
        grid.rows.push(row);
    }
    grid
}

/// Table II as a LaTeX `table*` with booktabs rules, `\textbf` for the best
/// values and `--` for empty metrics (needs `\usepackage{booktabs}`).
pub fn table2_latex(summary: &Summary, style: TableStyle) -> String {
    let marks = best_marks(summary, style);
    let n = summary.configs.len();
    let mut out = String::new();
    out.push_str("% Generated by dynoflux-report. Needs \\usepackage{booktabs}.\n");
    out.push_str("% c and t_1: means over the successful runs; sr: successes / runs. Bold: best per metric and row.\n");
    out.push_str("\\begin{table*}[t]\n\\centering\n");
    out.push_str(
        "\\caption{Planner comparison: mean cost $c$ and time to first solution $t_1$ over the successful runs, ",
    );
    out.push_str("and success rate $sr$. Bold: best value per metric (lowest $c$ and $t_1$, highest $sr$). ");
    out.push_str("Dashes: no solution found.}\n");
    out.push_str(&format!("\\begin{{tabular}}{{@{{}}rll{}@{{}}}}\n\\toprule\n", "rrr".repeat(n)));
    out.push_str(" & &");
    for config in &summary.configs {
        out.push_str(&format!(" & \\multicolumn{{3}}{{c}}{{{}}}", latex_escape(config)));
    }
    out.push_str(" \\\\\n");
    for i in 0..n {
        out.push_str(&format!("\\cmidrule(lr){{{}-{}}}", 4 + 3 * i, 6 + 3 * i));
    }
    out.push('\n');
    out.push_str("\\# & Scenario & Robot");
    for _ in 0..n {
        out.push_str(" & $c$ [s] & $t_1$ [s] & $sr$");
    }
    out.push_str(" \\\\\n\\midrule\n");
    for (index, scenario) in summary.scenarios.iter().enumerate() {
        out.push_str(&format!(
            "{:02} & {} & {}",
            index + 1,
            latex_escape(scenario),
            latex_escape(summary.robot_of(scenario))
        ));
        for config in &summary.configs {
            match summary.cell(scenario, config) {
                Some(cell) => {
                    let mark = marks.get(&(scenario.clone(), config.clone())).copied().unwrap_or_default();
                    let value = |x: Option<f64>, bold: bool| match x {
                        Some(x) if bold => format!("\\textbf{{{}}}", style.number(x)),
                        Some(x) => style.number(x),
                        None => "--".to_owned(),
                    };
                    out.push_str(&format!(
                        " & {} & {} & {}",
                        value(cell.cost.mean, mark.cost),
                        value(cell.t_first.mean, mark.t_first),
                        value(Some(cell.sr), mark.sr)
                    ));
                }
                None => out.push_str(" & n/a & n/a & n/a"),
            }
        }
        out.push_str(" \\\\\n");
    }
    out.push_str("\\bottomrule\n\\end{tabular}\n\\end{table*}\n");
    out
}

/// Escapes the LaTeX special characters of a name.
pub fn latex_escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for ch in text.chars() {
        match ch {
            '\\' => out.push_str("\\textbackslash{}"),
            '&' | '%' | '$' | '#' | '_' | '{' | '}' => {
                out.push('\\');
                out.push(ch);
            }
            '~' => out.push_str("\\textasciitilde{}"),
            '^' => out.push_str("\\textasciicircum{}"),
            _ => out.push(ch),
        }
    }
    out
}

/// The CSV form (`summary.csv`): one row per (scenario, config) with every
/// number at full precision (shortest round-trip form; empty fields for
/// empty metrics) and the best marks as `true` / `false`.
pub fn summary_csv(summary: &Summary, style: TableStyle) -> String {
    let marks = best_marks(summary, style);
    let mut out = String::from(
        "scenario,robot,config,planner,runs,successes,sr,sr_wilson_low,sr_wilson_high,\
         c_mean,c_median,c_q1,c_q3,c_iqr,t1_mean,t1_median,t1_q1,t1_q3,t1_iqr,best_c,best_t1,best_sr\n",
    );
    let number = |x: Option<f64>| x.map_or_else(String::new, |x| x.to_string());
    for cell in &summary.cells {
        let mark = marks.get(&(cell.scenario.clone(), cell.config.clone())).copied().unwrap_or_default();
        let mut fields = vec![
            csv_field(&cell.scenario),
            csv_field(&cell.robot),
            csv_field(&cell.config),
            csv_field(&cell.planner),
            cell.runs.to_string(),
            cell.successes.to_string(),
            cell.sr.to_string(),
            cell.sr_interval.0.to_string(),
            cell.sr_interval.1.to_string(),
        ];
        for metric in [&cell.cost, &cell.t_first] {
            fields.extend([metric.mean, metric.median, metric.q1, metric.q3, metric.iqr()].map(number));
        }
        fields.extend([mark.cost, mark.t_first, mark.sr].map(|b| b.to_string()));
        out.push_str(&fields.join(","));
        out.push('\n');
    }
    out
}

/// A CSV field (RFC 4180): quoted when it holds a comma, a quote or a line
/// break, with quotes doubled.
pub fn csv_field(text: &str) -> String {
    if text.contains([',', '"', '\n', '\r']) { format!("\"{}\"", text.replace('"', "\"\"")) } else { text.to_owned() }
}
