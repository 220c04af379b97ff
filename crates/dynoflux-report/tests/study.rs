//! The parameter-study view on records made in code: pooling over
//! instances (sr with its Wilson interval, t_1 censored at the limit, c over
//! the instance's bound), axis order, the figure and its docs block, and the
//! errors for records that are not one study.

mod common;

use common::{record, runs, solved};
use dynoflux_records::{RunRecord, TagValue, Z_95, run_id, wilson_interval};
use dynoflux_report::Run;
use dynoflux_report::docs::regenerate_with_figures;
use dynoflux_report::study::study;

/// One run of `planner` at `tag = value` on `scenario`, in first-solution
/// mode or anytime; `None` is an unsolved run. The config label is the
/// harness's (`planner[tag=value]`), so every run id is distinct.
fn tagged(
    scenario: &str,
    planner: &str,
    tag: &str,
    value: TagValue,
    seed: u64,
    first: bool,
    t_cost: Option<(f64, f64)>,
) -> RunRecord {
    let mut r = record(scenario, planner, seed, t_cost.and_then(|(t, c)| solved(&[(t, c)])));
    r.spec.config = format!("{planner}[{tag}={value}]");
    r.spec.run_id = run_id(scenario, &r.spec.config, seed);
    r.spec.tags.insert(tag.to_owned(), value);
    r.spec.stop_at_first_solution = first;
    r
}

fn delta(x: f64) -> TagValue {
    TagValue::Number(x)
}

/// KIST and ST-Db-RRT at delta 0.5 and 0.1 (given in that order) on two
/// instances: the first-solution runs and the anytime runs, two sets with
/// the same run ids, as the two experiments of one study are. Time limit 10 s.
fn record_sets() -> (Vec<RunRecord>, Vec<RunRecord>) {
    let mut first = Vec::new();
    let mut anytime = Vec::new();
    // KIST, delta 0.1, first solution: unicycle1/empty solves at 1, 2, 3; unicycle1/wait not at all (seed 3).
    for (seed, t) in [(0, 1.0), (1, 2.0), (2, 3.0)] {
        first.push(tagged("unicycle1/empty", "kist", "delta", delta(0.1), seed, true, Some((t, 20.0))));
    }
    first.push(tagged("unicycle1/wait", "kist", "delta", delta(0.1), 3, true, None));
    // KIST, delta 0.1, anytime: costs 16 and 20 on the empty world, one unsolved run in the wait room.
    anytime.push(tagged("unicycle1/empty", "kist", "delta", delta(0.1), 0, false, Some((1.0, 16.0))));
    anytime.push(tagged("unicycle1/empty", "kist", "delta", delta(0.1), 1, false, Some((1.0, 20.0))));
    anytime.push(tagged("unicycle1/wait", "kist", "delta", delta(0.1), 0, false, None));
    // delta 0.5 (first in the records), both planners, one solved run each.
    first.insert(0, tagged("unicycle1/empty", "kist", "delta", delta(0.5), 0, true, Some((0.5, 30.0))));
    first.insert(0, tagged("unicycle1/wait", "st-db-rrt", "delta", delta(0.5), 0, true, Some((4.0, 60.0))));
    anytime.insert(0, tagged("unicycle1/wait", "st-db-rrt", "delta", delta(0.5), 0, false, Some((4.0, 50.0))));
    (first, anytime)
}

/// Both sets as the report reads them, each file on its own.
fn records() -> Vec<Run> {
    let (first, anytime) = record_sets();
    let mut all = runs(&anytime);
    all.extend(runs(&first)); // the order of the records does not matter
    all
}

#[test]
fn points_pool_the_instances_with_sr_intervals_censored_t1_and_cost_over_the_bound() {
    let s = study(&records()).unwrap();
    assert_eq!(s.tag, "delta");
    assert_eq!(s.values, ["0.1", "0.5"], "numeric values in ascending order");
    assert_eq!(s.numbers.as_deref(), Some(&[0.1, 0.5][..]));
    assert_eq!(s.planners, ["st-db-rrt", "kist"], "the paper's planner order");
    assert_eq!(s.bounds.keys().collect::<Vec<_>>(), ["unicycle1/empty", "unicycle1/wait"]);

    let kist = s.points.iter().find(|p| p.value == "0.1" && p.planner == "kist").unwrap();
    assert_eq!((kist.runs, kist.successes), (4, 3));
    assert_eq!(kist.sr(), Some(0.75));
    assert_eq!(kist.sr_interval, wilson_interval(3, 4, Z_95));
    // t_1 1, 2, 3 on the empty world over KIST's median there across the study (1, 2, 3 and 0.5: 1.5), and
    // the unsolved wait-room run at the 10 s limit over its median there (the same 10 s).
    let t = kist.t_first.unwrap();
    let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
    assert_eq!(t.count, 4);
    assert!(close(t.median, (1.0 + 2.0 / 1.5) / 2.0) && close(t.q1, 1.0 / 1.5 + 0.75 * (1.0 - 1.0 / 1.5)), "{t:?}");
    // c: 16 and 20 on the empty world over their median 18 (the unsolved wait run has no cost).
    assert_eq!((kist.anytime_runs, kist.anytime_successes), (3, 2));
    let c = kist.cost.unwrap();
    assert!(close(c.mean, 1.0) && close(c.q1, 17.0 / 18.0), "{c:?}");
    let t_lb = s.bounds["unicycle1/empty"];
    assert!(t_lb > 0.0 && t_lb <= 16.0, "T_lb {t_lb} is a lower bound of every solution");
    let over = kist.cost_over_bound.unwrap();
    assert!(close(over.mean, 18.0 / t_lb) && close(over.q1, 17.0 / t_lb), "{over:?}");

    // A point with first-solution runs and no anytime run, and one of another planner.
    let kist_05 = s.points.iter().find(|p| p.value == "0.5" && p.planner == "kist").unwrap();
    assert_eq!((kist_05.runs, kist_05.anytime_runs, kist_05.cost), (1, 0, None));
    assert!(close(kist_05.t_first.unwrap().median, 0.5 / 1.5));
    assert!(!s.points.iter().any(|p| p.value == "0.1" && p.planner == "st-db-rrt"), "no runs, no point");

    // Per instance, c in seconds and t_1 over the solved runs only.
    let cell = s.cells.iter().find(|c| c.scenario == "unicycle1/empty" && c.value == "0.1").unwrap();
    assert_eq!((cell.successes, cell.runs, cell.t_first_median), (3, 3, Some(2.0)));
    assert_eq!(cell.cost.map(|c| (c.mean, c.median)), Some((18.0, 18.0)));
    let wait = s.cells.iter().find(|c| c.scenario == "unicycle1/wait" && c.value == "0.1").unwrap();
    assert_eq!((wait.successes, wait.runs, wait.t_first_median, wait.cost), (0, 1, None, None));

    assert_eq!((s.first_solution.seeds, s.first_solution.time_limit), (4, Some((10.0, 10.0))));
    assert_eq!((s.anytime.seeds, s.anytime.time_limit), (2, Some((10.0, 10.0))));
    assert!(s.points.iter().all(|p| p.runs + p.anytime_runs > 0));
}

#[test]
fn the_figure_has_a_line_and_a_band_per_planner_and_the_block_names_its_images() {
    let s = study(&records()).unwrap();
    let charts = s.charts();
    assert_eq!(charts.iter().map(|(k, _)| *k).collect::<Vec<_>>(), ["sr", "t1", "c"]);
    let (_, sr) = &charts[0];
    assert_eq!(sr.y_range, Some((0.0, 1.0)));
    let kist = sr.series.iter().find(|l| l.name == "kist").unwrap();
    assert_eq!(kist.points, [(0.1, Some(0.75)), (0.5, Some(1.0))]);
    let (lo, hi) = wilson_interval(3, 4, Z_95).unwrap();
    assert_eq!(kist.band[0], (0.1, lo, hi));
    let (_, c) = &charts[2];
    let st = c.series.iter().find(|l| l.name == "st-db-rrt").unwrap();
    assert_eq!(st.points.len(), 1, "st-db-rrt has anytime runs at one value only");
    for (key, chart) in &charts {
        let svg = chart.to_svg();
        let doc = roxmltree::Document::parse(&svg).unwrap_or_else(|e| panic!("{key}: {e}"));
        assert_eq!(doc.root_element().tag_name().name(), "svg");
    }
    let md = s.markdown("figures/study-delta", dynoflux_report::TableStyle::default());
    for key in ["sr", "t1", "c"] {
        assert!(md.contains(&format!("(figures/study-delta.{key}.svg)")), "{md}");
    }
    assert!(md.contains("| 0.1 | kist | 3/4 | 0.75 ["), "{md}");
    assert!(md.contains("| unicycle1/wait | 0.1 | kist | 0/1 | – | 0/1 | – | – |"), "{md}");
}

#[test]
fn a_study_block_writes_its_table_and_returns_its_figures_beside_the_document() {
    let (first, anytime) = record_sets();
    let dir = common::records_dir("study-docs-test", &[("first.jsonl", &first), ("anytime.jsonl", &anytime)]);
    let doc =
        "# Study\n\n<!-- generated: study=delta first.jsonl anytime.jsonl -->\nold\n<!-- end generated -->\n\nAfter.\n";
    let (text, figures) = regenerate_with_figures(doc, &dir, "docs/study.md").unwrap();
    assert!(!text.contains("\nold\n") && text.ends_with("<!-- end generated -->\n\nAfter.\n"), "{text}");
    assert!(text.contains("![sr (Wilson 95 %) against delta](figures/study-delta.sr.svg)"), "{text}");
    let paths: Vec<String> = figures.iter().map(|f| f.path.display().to_string()).collect();
    assert_eq!(
        paths,
        ["docs/figures/study-delta.sr.svg", "docs/figures/study-delta.t1.svg", "docs/figures/study-delta.c.svg"]
    );
    let (again, _) = regenerate_with_figures(&text, &dir, "docs/study.md").unwrap();
    assert_eq!(again, text, "regenerating is idempotent");
    // The two files share run ids; each is read on its own, so no run is lost as a duplicate.
    let in_memory = dynoflux_report::study::study(&records()).unwrap();
    assert!(text.contains(&in_memory.markdown("figures/study-delta", dynoflux_report::TableStyle::default())));

    let bad = doc.replace("study=delta", "study=../x");
    let e = regenerate_with_figures(&bad, &dir, "docs/study.md").unwrap_err().to_string();
    assert!(e.contains("docs/study.md:3: `study=../x`"), "{e}");
}

#[test]
fn a_study_of_first_solution_runs_only_has_no_cost_chart_or_columns() {
    let (first, _) = record_sets();
    let only_first = study(&runs(&first)).unwrap();
    assert!(!only_first.has_anytime());
    assert_eq!(only_first.charts().iter().map(|(k, _)| *k).collect::<Vec<_>>(), ["sr", "t1"]);
    let md = only_first.markdown("figures/study-delta", dynoflux_report::TableStyle::default());
    assert!(md.contains("(figures/study-delta.t1.svg)") && !md.contains("study-delta.c.svg"), "{md}");
    assert!(md.contains("No anytime runs: this study measures sr and t_1 only."), "{md}");
    assert!(!md.contains("anytime solved/runs") && !md.contains("c / T_lb"), "{md}");
    assert!(md.contains("| 0.1 | kist | 3/4 | 0.75 ["), "{md}");
    assert!(md.contains("| unicycle1/wait | 0.1 | kist | 0/1 | – |\n"), "{md}");
    // The sr and t_1 points are those of the full study: the anytime runs do not touch them.
    let full = study(&records()).unwrap();
    assert!(full.has_anytime());
    for p in &only_first.points {
        let q = full.points.iter().find(|q| q.value == p.value && q.planner == p.planner).unwrap();
        assert_eq!((p.runs, p.successes, p.sr_interval, p.t_first), (q.runs, q.successes, q.sr_interval, q.t_first));
    }
}

#[test]
fn records_that_are_not_one_study_are_refused_with_the_reason() {
    let untagged = runs(&[record("unicycle1/empty", "kist", 0, None)]);
    let e = study(&untagged).unwrap_err().to_string();
    assert!(e.contains("exactly one tag") && e.contains("carries 0"), "{e}");

    let mut mixed = vec![tagged("unicycle1/empty", "kist", "delta", delta(0.1), 0, true, None)];
    mixed.push(tagged("unicycle1/empty", "kist", "lambda", delta(0.2), 1, true, None));
    let e = study(&runs(&mixed)).unwrap_err().to_string();
    assert!(e.contains("sweeps `lambda`") && e.contains("`delta`"), "{e}");

    let mut lost = tagged("unicycle1/empty", "kist", "delta", delta(0.1), 0, true, None);
    lost.spec.scenario = "unicycle1/nowhere".into();
    lost.spec.scenario_file = "scenarios/unicycle1/nowhere.toml".into();
    lost.spec.run_id = run_id(&lost.spec.scenario, &lost.spec.config, 0);
    let e = study(&runs(&[lost])).unwrap_err().to_string();
    assert!(e.contains("no T_lb for unicycle1/nowhere"), "{e}");

    assert!(study(&[]).is_err(), "no records, no study");
}
