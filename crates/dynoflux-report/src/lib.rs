//! The report step of the benchmark: run records (`dynoflux-run/1` JSON
//! Lines) in, tables, plots, trajectory pictures and one offline HTML page out.
//!
//! What goes in: one or more record files (shards and experiments are
//! merged; duplicate run ids keep the last record), optionally a baseline
//! experiment to compare against. What comes out (in the output folder):
//! - `table2.md`, `table2.tex`, `summary.csv`: Table II (per scenario and
//!   config: mean c, mean t_1 over the successful runs, sr with successes /
//!   runs; best values bold) and the detail numbers (median, IQR, Wilson 95 %
//!   interval of sr).
//! - `vs_paper.md`, `vs_paper.csv`: our cells beside the paper's Table II
//!   (compiled in from `data/paper_table2.csv`), with the ratios of the means.
//! - `contender.md` (when the contender config ran, by default `ist-db-rrt`):
//!   per instance its c against the lowest other mean c and the certified
//!   bound `T_lb`, its median t_1 against ST-Db-RRT's, and its three goals.
//! - `report.md`: every table (Table II, vs paper, details, sweeps, comparison) in Markdown.
//! - `plots/<scenario>.cost.svg`, `plots/<scenario>.success.svg`: median best
//!   cost over all runs (unsolved ones as +inf) over time with its IQR band,
//!   and the fraction of solved runs over time.
//! - `sweeps/<robot>.<tag>.<metric>.svg`: sr, t_1 and c against a swept parameter.
//! - `pictures/<scenario>.<config>.svg`: the best solution drawn at four times.
//! - `report.html`: all of the above in one page that opens offline.
//! - on request ([`ompl::write_ompl_db`]), the runs as an SQLite database in
//!   the schema of OMPL's benchmark databases, for Planner Arena.
//!
//! Module map (one per view, plus the readers and renderers they share):
//! - [`records`]: reading and merging record files (the shared
//!   `dynoflux_records::RunRecord` as a [`Run`], [`RecordSet`], [`Warning`]).
//! - [`summary`]: the polars lazy aggregation of Table II ([`Summary`], [`CellSummary`], [`Metric`]);
//!   the Wilson interval and quantiles are `dynoflux_records::stats`.
//! - [`table`]: best marks and the Markdown / LaTeX / CSV forms of Table II.
//! - [`paper`]: the paper's Table II as data and the "vs paper" view.
//! - [`contender`]: one config (the fifth planner) against the best of the others and `T_lb`.
//! - [`ompl`]: the OMPL benchmark database (SQLite) for Planner Arena.
//! - [`curves`], [`plot`]: cost and success over time, SVG charts.
//! - [`sweep`]: the parameter-sweep views; [`study`]: a parameter study pooled over its instances (docs);
//!   [`compare`]: two experiments side by side; [`repeat`]: whether a later experiment repeated an
//!   earlier one's searches (docs).
//! - [`picture`]: trajectory pictures via the scenario crate; [`html`]: the page; [`grid`]: text tables.
//!
//! Units: times and costs in seconds (costs are trajectory durations).

pub mod compare;
pub mod contender;
pub mod curves;
pub mod docs;
pub mod error;
pub mod grid;
pub mod html;
pub mod ompl;
pub mod paper;
pub mod picture;
pub mod plot;
pub mod records;
pub mod repeat;
pub mod study;
pub mod summary;
pub mod sweep;
pub mod table;

use std::collections::HashSet;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

pub use compare::{ComparisonRow, compare};
pub use contender::{ContenderRow, ContenderSpec, Goals, contender_rows};
pub use curves::{InstanceCurves, instance_curves};
pub use error::ReportError;
pub use paper::{PaperCell, PaperComparison, compare_with_paper, paper_table2};
pub use records::{RecordSet, Run, RunOutcome, RunRecord, TagValue, Warning, load_records, parse_records};
pub use summary::{CellSummary, Metric, Summary, order_configs, summarize};
pub use sweep::{SweepView, sweep_views};
pub use table::{BestMarks, TableStyle, best_marks};

use crate::html::Section;
use crate::plot::{Chart, Series, Shape, XAxis};

/// What to build and how to show it.
#[derive(Clone, Debug, PartialEq)]
pub struct ReportOptions {
    /// Number formatting of the tables.
    pub style: TableStyle,
    /// Configs to show first, in this order (the rest follow in the paper's
    /// planner order, then by planner name: [`order_configs`]).
    pub config_order: Vec<String>,
    /// Whether to draw the trajectory pictures (needs the trajectory and scenario files).
    pub pictures: bool,
    /// The page title.
    pub title: String,
    /// The contender view's configs and goals.
    pub contender: ContenderSpec,
}

impl Default for ReportOptions {
    fn default() -> Self {
        Self {
            style: TableStyle::default(),
            config_order: Vec::new(),
            pictures: true,
            title: "DynoFluxBench report".to_owned(),
            contender: ContenderSpec::default(),
        }
    }
}

/// The baseline of a comparison and its result.
#[derive(Clone, Debug, PartialEq)]
pub struct Baseline {
    /// The baseline's Table II numbers.
    pub summary: Summary,
    /// The comparison rows (new against this baseline).
    pub rows: Vec<ComparisonRow>,
}

/// Everything the report shows, computed and not yet written.
#[derive(Clone, Debug)]
pub struct Report {
    /// The merged records.
    pub records: Vec<Run>,
    /// Table II numbers.
    pub summary: Summary,
    /// Our cells beside the paper's Table II.
    pub vs_paper: Vec<PaperComparison>,
    /// The contender view (empty when the contender config did not run).
    pub contender: Vec<ContenderRow>,
    /// Cost and success over time per instance.
    pub curves: Vec<InstanceCurves>,
    /// The parameter-sweep views (empty without tags).
    pub sweeps: Vec<SweepView>,
    /// The comparison, if a baseline was given.
    pub baseline: Option<Baseline>,
    /// The trajectory pictures (empty if disabled).
    pub pictures: Vec<picture::Picture>,
    /// Everything skipped or replaced while reading and drawing.
    pub warnings: Vec<Warning>,
    /// The options it was built with.
    pub options: ReportOptions,
}

/// Computes every view from the records (and the optional baseline).
pub fn build_report(
    records: RecordSet,
    baseline: Option<RecordSet>,
    options: &ReportOptions,
) -> Result<Report, ReportError> {
    let mut warnings = records.warnings;
    let records = records.records;
    let summary = summarize(&records, &options.config_order)?;
    let paper = paper_table2()?;
    let vs_paper = compare_with_paper(&summary, &paper);
    let contender = contender_rows(&summary, &records, &paper, &options.contender);
    let curves = instance_curves(&records, &summary.configs);
    let sweeps = sweep_views(&records, &options.config_order)?;
    let baseline = match baseline {
        Some(set) => {
            warnings.extend(set.warnings.into_iter().map(|w| Warning::Note(format!("baseline: {w}"))));
            let old = summarize(&set.records, &options.config_order)?;
            let rows = compare(&summary, &old);
            Some(Baseline { summary: old, rows })
        }
        None => None,
    };
    let pictures = if options.pictures {
        let (pictures, picture_warnings) = picture::pictures(&records, &summary.scenarios, &summary.configs);
        warnings.extend(picture_warnings);
        pictures
    } else {
        Vec::new()
    };
    Ok(Report {
        records,
        summary,
        vs_paper,
        contender,
        curves,
        sweeps,
        baseline,
        pictures,
        warnings,
        options: options.clone(),
    })
}

impl Report {
    /// Table II in Markdown (what the terminal shows), with a line on how to read it.
    pub fn table2_markdown(&self) -> String {
        let mut out = table::table2_grid(&self.summary, self.options.style).to_markdown();
        out.push_str(
            "\nc, t_1: means over the successful runs (– when none); sr: successes / runs in parentheses. \
             Bold: best per row and metric.\n",
        );
        out
    }

    /// The "vs paper" table in Markdown, with a line on how to read it.
    pub fn vs_paper_markdown(&self) -> String {
        if self.vs_paper.is_empty() {
            return paper::NO_PAPER_CELL.to_owned();
        }
        format!("{}\n{}\n", paper::paper_grid(&self.vs_paper, self.options.style).to_markdown(), paper::PAPER_NOTE)
    }

    /// The "vs paper" view in words, per configuration
    /// ([`paper::paper_verdicts_markdown`]).
    pub fn vs_paper_verdicts_markdown(&self) -> String {
        paper::paper_verdicts_markdown(&self.vs_paper, &self.summary.configs)
    }

    /// The contender view in Markdown with its tally of the goals.
    pub fn contender_markdown(&self) -> String {
        contender::contender_markdown(&self.contender, &self.options.contender, self.options.style)
    }

    /// The comparison table in Markdown, if a baseline was given.
    pub fn comparison_markdown(&self) -> Option<String> {
        self.baseline.as_ref().map(|b| compare::comparison_grid(&b.rows, self.options.style).to_markdown())
    }

    /// Every table in one Markdown document.
    pub fn markdown(&self) -> String {
        let style = self.options.style;
        let mut out = format!("# {}\n\n", self.options.title);
        let _ = writeln!(
            out,
            "{} runs, {} scenarios, {} configs.\n",
            self.records.len(),
            self.summary.scenarios.len(),
            self.summary.configs.len()
        );
        out.push_str("## Table II\n\n");
        out.push_str(&self.table2_markdown());
        out.push_str("\n## Against the paper's Table II\n\n");
        out.push_str(&self.vs_paper_markdown());
        if !self.contender.is_empty() {
            let _ = writeln!(out, "\n## {} against the others\n", self.options.contender.contender);
            out.push_str(&self.contender_markdown());
        }
        out.push_str("\n## Details\n\n");
        out.push_str(DETAILS_NOTE);
        out.push_str("\n\n");
        out.push_str(&table::details_grid(&self.summary, style).to_markdown());
        for view in &self.sweeps {
            let _ = writeln!(out, "\n## Sweep: {} on {}\n", view.tag, view.robot);
            out.push_str(&view.grid(style).to_markdown());
        }
        if let Some(comparison) = self.comparison_markdown() {
            out.push_str("\n## Comparison (new = this report, old = baseline)\n\n");
            out.push_str(COMPARE_NOTE);
            out.push_str("\n\n");
            out.push_str(&comparison);
        }
        if !self.warnings.is_empty() {
            out.push_str("\n## Warnings\n\n");
            for warning in &self.warnings {
                let _ = writeln!(out, "- {warning}");
            }
        }
        out
    }

    /// The cost-over-time and success-over-time charts of one instance.
    ///
    /// The cost chart draws each config's median best cost over all its
    /// runs (unsolved ones count as +inf) where it is finite, with the IQR
    /// band where both quartiles are: a line starts once more than half the
    /// runs are solved and never rises.
    pub fn instance_charts(&self, curves: &InstanceCurves) -> (Chart, Chart) {
        let color_of = |config: &str| self.summary.configs.iter().position(|c| c == config).unwrap_or(0);
        let until = curves.time_limit;
        let first = curves
            .configs
            .iter()
            .flat_map(|c| c.success.iter().map(|p| p.0))
            .filter(|t| *t > 0.0)
            .fold(until, f64::min);
        let min = 10f64.powf(first.max(1e-6).log10().floor());
        let finite = |x: f64| x.is_finite().then_some(x);
        let mut cost_series = Vec::new();
        let mut success_series = Vec::new();
        for config in &curves.configs {
            cost_series.push(Series {
                name: config.config.clone(),
                color: color_of(&config.config),
                points: config.cost.iter().map(|p| (p.t, finite(p.median))).collect(),
                band: config
                    .cost
                    .iter()
                    .filter(|p| p.q1.is_finite() && p.q3.is_finite())
                    .map(|p| (p.t, p.q1, p.q3))
                    .collect(),
                shape: Shape::Steps { until },
            });
            let mut points = vec![(min, Some(0.0))];
            points.extend(config.success.iter().map(|&(t, f)| (t, Some(f))));
            success_series.push(Series {
                name: config.config.clone(),
                color: color_of(&config.config),
                points,
                band: Vec::new(),
                shape: Shape::Steps { until },
            });
        }
        let cost = Chart {
            title: format!("{}: best cost over time", curves.scenario),
            note: "median over all runs, unsolved = +inf: drawn once more than half are solved; band: IQR".to_owned(),
            x_label: "time since start [s] (log)".to_owned(),
            y_label: "median best cost, all runs [s]".to_owned(),
            x_axis: XAxis::Log10 { min },
            y_range: None,
            series: cost_series,
            empty_note: "no config solved more than half its runs".to_owned(),
        };
        let success = Chart {
            title: format!("{}: success over time", curves.scenario),
            note: String::new(),
            x_label: "time since start [s] (log)".to_owned(),
            y_label: "fraction of runs solved".to_owned(),
            x_axis: XAxis::Log10 { min },
            y_range: Some((0.0, 1.0)),
            series: success_series,
            empty_note: "no run solved".to_owned(),
        };
        (cost, success)
    }

    /// Writes every output into `out_dir` (created if missing); returns the files written.
    pub fn write(&self, out_dir: &Path) -> Result<Vec<PathBuf>, ReportError> {
        let style = self.options.style;
        let mut written = Vec::new();
        let mut write = |relative: &str, text: &str| -> Result<(), ReportError> {
            let path = out_dir.join(relative);
            if let Some(folder) = path.parent() {
                std::fs::create_dir_all(folder).map_err(|e| ReportError::io(folder, e))?;
            }
            write_atomic(&path, text.as_bytes())?;
            written.push(path);
            Ok(())
        };
        let mut slugs = Slugs::default();
        let mut sections = Vec::new();

        write("report.md", &self.markdown())?;
        write("table2.md", &self.table2_markdown())?;
        write("table2.tex", &table::table2_latex(&self.summary, style))?;
        write("summary.csv", &table::summary_csv(&self.summary, style))?;
        write("vs_paper.md", &self.vs_paper_markdown())?;
        write("vs_paper.csv", &paper::paper_csv(&self.vs_paper))?;
        if !self.contender.is_empty() {
            write("contender.md", &self.contender_markdown())?;
        }

        let table2_html = table::table2_grid(&self.summary, style).to_html();
        sections.push(Section {
            title: "Table II".to_owned(),
            anchor: "table2".to_owned(),
            body: format!(
                "<p class=\"note\">{} runs, {} scenarios, {} configs. c, t_1: means over the successful runs \
                 (– when none); sr: successes / runs in parentheses. Bold: best per row and metric.</p>\n{table2_html}\
                 <p>Also as <a href=\"table2.md\">Markdown</a>, <a href=\"table2.tex\">LaTeX</a>, \
                 <a href=\"summary.csv\">CSV</a>.</p>\n",
                self.records.len(),
                self.summary.scenarios.len(),
                self.summary.configs.len()
            ),
        });
        let vs_paper_body = if self.vs_paper.is_empty() {
            "<p class=\"note\">No cell of these records is in the paper's Table II.</p>\n".to_owned()
        } else {
            format!(
                "<p class=\"note\">{}</p>\n{}<p>Also as <a href=\"vs_paper.md\">Markdown</a>, \
                 <a href=\"vs_paper.csv\">CSV</a>.</p>\n",
                grid::html_escape(paper::PAPER_NOTE),
                paper::paper_grid(&self.vs_paper, style).to_html()
            )
        };
        sections.push(Section {
            title: "Against the paper".to_owned(),
            anchor: "paper".to_owned(),
            body: vs_paper_body,
        });
        if !self.contender.is_empty() {
            let spec = &self.options.contender;
            let tally = contender::contender_tally(&self.contender, spec);
            sections.push(Section {
                title: format!("{} against the others", spec.contender),
                anchor: "contender".to_owned(),
                body: format!(
                    "<p class=\"note\">{}</p>\n{}<p>Also as <a href=\"contender.md\">Markdown</a>.</p>\n",
                    grid::html_escape(&tally),
                    contender::contender_grid(&self.contender, spec, style).to_html()
                ),
            });
        }
        sections.push(Section {
            title: "Details".to_owned(),
            anchor: "details".to_owned(),
            body: format!(
                "<p class=\"note\">{}</p>\n{}",
                grid::html_escape(DETAILS_NOTE),
                table::details_grid(&self.summary, style).to_html()
            ),
        });
        if let Some(baseline) = &self.baseline {
            sections.push(Section {
                title: "Comparison".to_owned(),
                anchor: "comparison".to_owned(),
                body: format!(
                    "<p class=\"note\">{}</p>\n{}",
                    grid::html_escape(COMPARE_NOTE),
                    compare::comparison_grid(&baseline.rows, style).to_html()
                ),
            });
        }

        let mut body = String::new();
        for curves in &self.curves {
            let slug = slugs.unique(&curves.scenario);
            let (cost, success) = self.instance_charts(curves);
            let (cost, success) = (cost.to_svg(), success.to_svg());
            write(&format!("plots/{slug}.cost.svg"), &cost)?;
            write(&format!("plots/{slug}.success.svg"), &success)?;
            let _ = writeln!(body, "<h3 id=\"plot-{slug}\">{}</h3>", grid::html_escape(&curves.scenario));
            let _ = writeln!(
                body,
                "<div class=\"charts\">\n{}{}</div>\n<p class=\"files\">Files: <a href=\"plots/{slug}.cost.svg\">cost</a>, \
                 <a href=\"plots/{slug}.success.svg\">success</a></p>",
                html::inline_svg(&cost),
                html::inline_svg(&success)
            );
            for picture in self.pictures.iter().filter(|p| p.scenario == curves.scenario) {
                let stem = slugs.unique(&format!("{slug}.{}", picture.config));
                write(&format!("pictures/{stem}.svg"), &picture.svg)?;
                let caption = format!(
                    "{}: best solution of {} (run {}, cost {} s)",
                    picture.scenario,
                    picture.config,
                    picture.run_id,
                    style.number(picture.cost)
                );
                let _ = writeln!(
                    body,
                    "<figure>{}<figcaption>{} (<a href=\"pictures/{stem}.svg\">file</a>)</figcaption></figure>",
                    html::embedded_svg(&picture.svg, &caption),
                    grid::html_escape(&caption)
                );
            }
        }
        sections.push(Section { title: "Instances".to_owned(), anchor: "instances".to_owned(), body });

        if !self.sweeps.is_empty() {
            let mut body = String::new();
            let planners: Vec<&str> = self.sweeps.iter().flat_map(|v| v.planners.iter().map(String::as_str)).collect();
            let planners = summary::order_configs(planners.iter().map(|p| (*p, *p)), &self.options.config_order);
            let color_of = |planner: &str| planners.iter().position(|p| p == planner).unwrap_or(0);
            for view in &self.sweeps {
                let slug = slugs.unique(&format!("{}.{}", view.robot, view.tag));
                let _ =
                    writeln!(body, "<h3>{} on {}</h3>", grid::html_escape(&view.tag), grid::html_escape(&view.robot));
                body.push_str(&view.grid(style).to_html());
                body.push_str("<div class=\"charts\">\n");
                for (metric, chart) in view.charts(&color_of) {
                    let svg = chart.to_svg();
                    write(&format!("sweeps/{slug}.{metric}.svg"), &svg)?;
                    body.push_str(html::inline_svg(&svg));
                }
                body.push_str("</div>\n");
            }
            sections.push(Section { title: "Parameter sweeps".to_owned(), anchor: "sweeps".to_owned(), body });
        }
        if !self.warnings.is_empty() {
            let items: String =
                self.warnings.iter().map(|w| format!("<li>{}</li>\n", grid::html_escape(&w.to_string()))).collect();
            sections.push(Section {
                title: "Warnings".to_owned(),
                anchor: "warnings".to_owned(),
                body: format!("<ul>\n{items}</ul>\n"),
            });
        }

        let page = html::page(&self.options.title, &sections);
        let path = out_dir.join("report.html");
        write_atomic(&path, page.as_bytes())?;
        written.push(path);
        Ok(written)
    }
}

/// Writes `bytes` to `path` through a sibling temporary file and a rename
/// (`dynoflux_records::write_atomic`), so that an interrupted report never
/// leaves a half-written file behind.
pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), ReportError> {
    dynoflux_records::write_atomic(path, bytes).map_err(|e| ReportError::io(path, e))
}

const DETAILS_NOTE: &str = "Per scenario and config: solved runs of all runs, sr with its Wilson 95 % interval, and \
    mean, median and IQR (q3 - q1) of c and t_1 over the successful runs; quantiles by linear interpolation \
    between order statistics (type 7). Empty (–) when no run succeeded.";

const COMPARE_NOTE: &str = "new/old: ratio of the means over the successful runs (below 1: the new experiment is \
    faster or cheaper); sr new-old: difference of the success rates; n/a: the pair did not run on that side.";

/// File-name stems from ids: characters other than ASCII letters, digits,
/// `-` and `.` become `_`; a stem seen before gets a numeric suffix.
#[derive(Default)]
struct Slugs {
    seen: HashSet<String>,
}

impl Slugs {
    fn unique(&mut self, id: &str) -> String {
        let base: String =
            id.chars().map(|c| if c.is_ascii_alphanumeric() || c == '-' || c == '.' { c } else { '_' }).collect();
        let mut slug = base.clone();
        let mut n = 2;
        while !self.seen.insert(slug.clone()) {
            slug = format!("{base}-{n}");
            n += 1;
        }
        slug
    }
}
