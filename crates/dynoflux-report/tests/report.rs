//! The report's numbers against hand computations on the fixed record files
//! in tests/data, the reader's handling of cut-off and malformed lines, the
//! written files (HTML page, SVGs, CSV) and the comparison of two experiments.

use std::path::{Path, PathBuf};

use dynoflux_report::table::{details_grid, table2_grid};
use dynoflux_report::{
    ReportError, ReportOptions, TableStyle, Warning, best_marks, build_report, compare, instance_curves, load_records,
    parse_records, summarize, sweep_views,
};

/// The run id that tests/data/table.jsonl holds twice (lines 12 and 17).
const W_A_2: &str = "unicycle1/wait|alpha|2";

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data").join(name)
}

fn close(actual: Option<f64>, expected: f64) -> bool {
    actual.is_some_and(|a| (a - expected).abs() < 1e-9)
}

#[track_caller]
fn assert_close(actual: Option<f64>, expected: f64) {
    assert!(close(actual, expected), "expected {expected}, got {actual:?}");
}

/// The hand computation for tests/data/table.jsonl (17 lines, one duplicate):
///
/// unicycle1/empty, alpha: 4 of 4 solved, t_1 = 1, 2, 3, 6 (mean 3, median 2.5,
/// q1 = 1 + 0.75 * 1 = 1.75, q3 = 3 + 0.25 * 3 = 3.75), c = 10, 12, 14, 20 (mean 14,
/// median 13, q1 = 10 + 0.75 * 2 = 11.5, q3 = 14 + 0.25 * 6 = 15.5), Wilson(4, 4) = [0.510109, 1].
/// unicycle1/empty, beta: 2 of 4, t_1 = 0.5, 1.5 (mean = median 1, q1 0.75, q3 1.25),
/// c = 11, 13 (mean = median 12, q1 11.5, q3 12.5), Wilson(2, 4) = [0.150039, 0.849961].
/// unicycle1/empty, gamma: 0 of 2 (no_solution, error): empty metrics, Wilson(0, 2) = [0, 0.65762].
/// unicycle1/wait, alpha: seed 2 (w-a-2) appears twice, the last (no_solution) wins: 1 of 3, t_1 4, c 30.
/// unicycle1/wait, beta: 1 of 3 (no_solution, solved, invalid_goal): t_1 5, c 30.
/// Wilson(1, 3) = [0.061492, 0.79234]. gamma did not run unicycle1/wait.
#[test]
fn table_numbers_match_a_hand_computation() {
    let set = load_records(&[data("table.jsonl")]).unwrap();
    assert_eq!(set.records.len(), 16);
    let duplicates: Vec<&Warning> =
        set.warnings.iter().filter(|w| matches!(w, Warning::Duplicate { run_id, .. } if run_id == W_A_2)).collect();
    assert_eq!(duplicates.len(), 1, "{:?}", set.warnings);
    assert_eq!(set.warnings.len(), 1);
    let Warning::Duplicate { replaced, kept, .. } = duplicates[0] else { unreachable!() };
    assert!(replaced.ends_with("table.jsonl:12") && kept.ends_with("table.jsonl:17"), "{replaced} / {kept}");

    let summary = summarize(&set.records, &[]).unwrap();
    assert_eq!(summary.scenarios, ["unicycle1/empty", "unicycle1/wait"]);
    assert_eq!(summary.configs, ["alpha", "beta", "gamma"]);
    assert_eq!(summary.cells.len(), 5);

    let alpha = summary.cell("unicycle1/empty", "alpha").unwrap();
    assert_eq!((alpha.runs, alpha.successes, alpha.sr), (4, 4, 1.0));
    assert_eq!(alpha.robot, "unicycle1");
    assert_close(alpha.t_first.mean, 3.0);
    assert_close(alpha.t_first.median, 2.5);
    assert_close(alpha.t_first.q1, 1.75);
    assert_close(alpha.t_first.q3, 3.75);
    assert_close(alpha.t_first.iqr(), 2.0);
    assert_close(alpha.cost.mean, 14.0);
    assert_close(alpha.cost.median, 13.0);
    assert_close(alpha.cost.q1, 11.5);
    assert_close(alpha.cost.q3, 15.5);
    assert!((alpha.sr_interval.0 - 0.510109).abs() < 1e-6 && (alpha.sr_interval.1 - 1.0).abs() < 1e-9);

    let beta = summary.cell("unicycle1/empty", "beta").unwrap();
    assert_eq!((beta.runs, beta.successes, beta.sr), (4, 2, 0.5));
    assert_close(beta.t_first.mean, 1.0);
    assert_close(beta.t_first.median, 1.0);
    assert_close(beta.t_first.q1, 0.75);
    assert_close(beta.t_first.q3, 1.25);
    assert_close(beta.cost.mean, 12.0);
    assert_close(beta.cost.q1, 11.5);
    assert_close(beta.cost.q3, 12.5);
    assert!((beta.sr_interval.0 - 0.150039).abs() < 1e-6 && (beta.sr_interval.1 - 0.849961).abs() < 1e-6);

    let gamma = summary.cell("unicycle1/empty", "gamma").unwrap();
    assert_eq!((gamma.runs, gamma.successes, gamma.sr), (2, 0, 0.0));
    assert_eq!(gamma.t_first, Default::default(), "a failed run contributes no t_1");
    assert_eq!(gamma.cost, Default::default(), "a failed run contributes no c");
    assert!(gamma.sr_interval.0.abs() < 1e-9 && (gamma.sr_interval.1 - 0.65762).abs() < 1e-5);

    let wait_alpha = summary.cell("unicycle1/wait", "alpha").unwrap();
    assert_eq!((wait_alpha.runs, wait_alpha.successes), (3, 1), "the duplicate counts once, as its last record");
    assert_close(wait_alpha.t_first.mean, 4.0);
    assert_close(wait_alpha.cost.mean, 30.0);
    assert!((wait_alpha.sr_interval.0 - 0.061492).abs() < 1e-6 && (wait_alpha.sr_interval.1 - 0.79234).abs() < 1e-5);
    let wait_beta = summary.cell("unicycle1/wait", "beta").unwrap();
    assert_eq!((wait_beta.runs, wait_beta.successes), (3, 1));
    assert_close(wait_beta.t_first.mean, 5.0);
    assert_close(wait_beta.cost.mean, 30.0);
    assert!(summary.cell("unicycle1/wait", "gamma").is_none());

    // Bold: lowest c, lowest t_1, highest sr per row; ties all bold; nothing for empty metrics.
    let style = TableStyle::default();
    let marks = best_marks(&summary, style);
    let mark = |s: &str, c: &str| marks[&(s.to_owned(), c.to_owned())];
    assert_eq!((mark("unicycle1/empty", "alpha").cost, mark("unicycle1/empty", "beta").cost), (false, true));
    assert_eq!((mark("unicycle1/empty", "alpha").t_first, mark("unicycle1/empty", "beta").t_first), (false, true));
    assert_eq!((mark("unicycle1/empty", "alpha").sr, mark("unicycle1/empty", "beta").sr), (true, false));
    assert_eq!(mark("unicycle1/empty", "gamma"), Default::default());
    assert!(mark("unicycle1/wait", "alpha").cost && mark("unicycle1/wait", "beta").cost, "tie on c = 30");
    assert!(mark("unicycle1/wait", "alpha").t_first && !mark("unicycle1/wait", "beta").t_first);
    assert!(mark("unicycle1/wait", "alpha").sr && mark("unicycle1/wait", "beta").sr, "tie on sr = 1/3");

    let grid = table2_grid(&summary, style);
    assert_eq!(grid.header.len(), 3 + 3 * 3);
    let texts: Vec<Vec<(&str, bool)>> =
        grid.rows.iter().map(|r| r.iter().map(|c| (c.text.as_str(), c.bold)).collect()).collect();
    assert_eq!(
        texts[0],
        [
            ("01", false),
            ("unicycle1/empty", false),
            ("unicycle1", false),
            ("14.00", false),
            ("3.00", false),
            ("1.00 (4/4)", true),
            ("12.00", true),
            ("1.00", true),
            ("0.50 (2/4)", false),
            ("–", false),
            ("–", false),
            ("0.00 (0/2)", false),
        ]
    );
    assert_eq!(
        texts[1][3..],
        [
            ("30.00", true),
            ("4.00", true),
            ("0.33 (1/3)", true),
            ("30.00", true),
            ("5.00", false),
            ("0.33 (1/3)", true),
            ("n/a", false),
            ("n/a", false),
            ("n/a", false),
        ]
    );
    let markdown = grid.to_markdown();
    assert!(
        markdown
            .contains("| 01 | unicycle1/empty | unicycle1 | 14.00 | 3.00 | **1.00 (4/4)** | **12.00** | **1.00** |"),
        "{markdown}"
    );

    let details = details_grid(&summary, style);
    let alpha_row: Vec<&str> = details.rows[0].iter().map(|c| c.text.as_str()).collect();
    assert_eq!(
        alpha_row,
        ["unicycle1/empty", "alpha", "4/4", "1.00", "[0.51, 1.00]", "14.00", "13.00", "4.00", "3.00", "2.50", "2.00"]
    );
    let gamma_row: Vec<&str> = details.rows[2].iter().map(|c| c.text.as_str()).collect();
    assert_eq!(gamma_row, ["unicycle1/empty", "gamma", "0/2", "0.00", "[0.00, 0.66]", "–", "–", "–", "–", "–", "–"]);

    let latex = dynoflux_report::table::table2_latex(&summary, style);
    assert!(latex.contains("\\toprule") && latex.contains("\\midrule") && latex.contains("\\bottomrule"));
    assert!(latex.contains("01 & unicycle1/empty & unicycle1 & 14.00 & 3.00 & \\textbf{1.00} & \\textbf{12.00} & \\textbf{1.00} & 0.50 & -- & -- & 0.00 \\\\"), "{latex}");
}

/// Cost and success over time for unicycle1/empty, alpha. Runs: seed 1 solved at
/// 1 with cost 16, improved to 10 at 4; seed 2 at 2 (12); seed 3 at 3 (14); seed 4 at 6 (20).
/// Best costs of all four runs (unsolved = inf), sorted: t=1 [16, inf, inf, inf],
/// t=2 [12, 16, inf, inf], t=3 [12, 14, 16, inf], t=4 [10, 12, 14, inf], t=6 [10, 12, 14, 20].
/// Type 7 with h = 3p: q1 at h = 0.75, median at 1.5, q3 at 2.25; towards an infinite
/// neighbour the quantile is infinite. So q1 = inf, 12 + 0.75 * 4 = 15, 13.5, 11.5, 11.5;
/// median = inf, inf, 15, 13, 13; q3 = inf until t=6, then 14 + 0.25 * 6 = 15.5.
#[test]
fn curves_match_a_hand_computation() {
    let set = load_records(&[data("table.jsonl")]).unwrap();
    let summary = summarize(&set.records, &[]).unwrap();
    let curves = instance_curves(&set.records, &summary.configs);
    assert_eq!(curves.len(), 2);
    let empty = &curves[0];
    assert_eq!(empty.scenario, "unicycle1/empty");
    assert_eq!(empty.time_limit, 10.0);
    let alpha = &empty.configs[0];
    assert_eq!(alpha.config, "alpha");
    assert_eq!(alpha.success, [(1.0, 0.25), (2.0, 0.5), (3.0, 0.75), (6.0, 1.0)]);
    let cost: Vec<(f64, f64, f64, f64, u32)> =
        alpha.cost.iter().map(|p| (p.t, p.median, p.q1, p.q3, p.solved)).collect();
    let inf = f64::INFINITY;
    assert_eq!(
        cost,
        [
            (1.0, inf, inf, inf, 1),
            (2.0, inf, 15.0, inf, 2),
            (3.0, 15.0, 13.5, inf, 3),
            (4.0, 13.0, 11.5, inf, 3),
            (6.0, 13.0, 11.5, 15.5, 4),
        ]
    );
    let gamma = &empty.configs[2];
    assert!(gamma.success.is_empty() && gamma.cost.is_empty() && gamma.runs == 2);
}

#[test]
fn a_cut_off_last_line_is_skipped_with_a_warning() {
    let path = data("truncated.jsonl");
    let set = load_records(std::slice::from_ref(&path)).unwrap();
    let ids: Vec<&str> = set.records.iter().map(|r| r.spec().run_id.as_str()).collect();
    assert_eq!(ids, ["unicycle1/empty|alpha|0", "unicycle1/empty|alpha|1"]);
    assert_eq!(set.warnings, [Warning::TruncatedLastLine { file: path.clone(), line: 3 }]);
    assert!(set.warnings[0].to_string().contains("truncated.jsonl:3"), "{}", set.warnings[0]);
}

#[test]
fn a_malformed_middle_line_is_an_error_naming_file_and_line() {
    let error = load_records(&[data("malformed.jsonl")]).unwrap_err();
    let ReportError::Record { file, line, .. } = &error else { panic!("{error:?}") };
    assert_eq!((file.as_path(), *line), (data("malformed.jsonl").as_path(), 2));
    assert!(error.to_string().contains("malformed.jsonl:2: not a valid run record"), "{error}");
}

#[test]
fn inconsistent_records_are_errors_naming_the_key() {
    let line = std::fs::read_to_string(data("truncated.jsonl")).unwrap().lines().next().unwrap().to_owned();
    let cases = [
        (line.replace("\"cost_best\": 10.0", "\"cost_best\": null"), "cost_best"),
        (line.replace("\"outcome\": \"solved\"", "\"outcome\": \"timeout\""), "outcome"),
        (line.replace("dynoflux-run/1", "dynoflux-run/9"), "schema"),
        (line.replace("\"outcome\": \"solved\"", "\"outcome\": \"no_solution\""), "t_first"),
        (line.replace("\"tags\": {}", "\"tags\": {\"delta\": [1]}"), "tags.delta"),
    ];
    for (text, key) in cases {
        assert_ne!(text, line, "the replacement for {key} must apply");
        let error = parse_records(&format!("{text}\n"), Path::new("x.jsonl"), Path::new("")).unwrap_err();
        match &error {
            ReportError::Record { line: 1, key: k, .. } => assert_eq!(k, key, "{error}"),
            other => panic!("{other:?}"),
        }
        assert!(error.to_string().starts_with(&format!("x.jsonl:1: {key}: ")), "{error}");
    }
    // A broken last line that ends with a newline was written whole: an error, not a cut-off.
    let bad = format!("{line}\n{{\"schema\": oops}}\n");
    assert!(parse_records(&bad, Path::new("x.jsonl"), Path::new("")).is_err());
    let missing = parse_records("\n", Path::new("x.jsonl"), Path::new("")).unwrap();
    assert!(missing.0.is_empty());
}

#[test]
fn records_read_with_the_shared_schema_old_and_new() {
    // Records from before `stop_at_first_solution` read as anytime runs; a
    // field the schema does not know is an error naming it, as in the harness.
    let line = std::fs::read_to_string(data("truncated.jsonl")).unwrap().lines().next().unwrap().to_owned();
    assert!(!line.contains("stop_at_first_solution"));
    let newer =
        line.replace("\"iteration_limit\": null,", "\"iteration_limit\": null, \"stop_at_first_solution\": true,");
    assert_ne!(newer, line);
    let (old, _) = parse_records(&format!("{line}\n"), Path::new("x.jsonl"), Path::new("")).unwrap();
    let (new, warnings) = parse_records(&format!("{newer}\n"), Path::new("x.jsonl"), Path::new("")).unwrap();
    assert!(warnings.is_empty(), "{warnings:?}");
    assert!(!old[0].spec().stop_at_first_solution && new[0].spec().stop_at_first_solution);
    assert_eq!(new[0].result(), old[0].result());
    let unknown = line.replace("\"iteration_limit\": null,", "\"iteration_limit\": null, \"colour\": 1,");
    let error = parse_records(&format!("{unknown}\n"), Path::new("x.jsonl"), Path::new("")).unwrap_err();
    assert!(error.to_string().starts_with("x.jsonl:1: colour: "), "{error}");
}

#[test]
fn comparison_ratios_on_two_fixed_files() {
    // old: empty/alpha t_1 1.5, 2.5 (mean 2), c 18, 22 (mean 20), sr 2/2; wait/alpha 0/1.
    // new: empty/alpha t_1 1, c 15, sr 1/2; wait/alpha t_1 8, c 40, sr 1/1; empty/beta only in new.
    let old = summarize(&load_records(&[data("compare_old.jsonl")]).unwrap().records, &[]).unwrap();
    let new = summarize(&load_records(&[data("compare_new.jsonl")]).unwrap().records, &[]).unwrap();
    let rows = compare(&new, &old);
    let keys: Vec<(&str, &str)> = rows.iter().map(|r| (r.scenario.as_str(), r.config.as_str())).collect();
    assert_eq!(keys, [("unicycle1/empty", "alpha"), ("unicycle1/empty", "beta"), ("unicycle1/wait", "alpha")]);
    assert_close(rows[0].t_first_ratio, 0.5);
    assert_close(rows[0].cost_ratio, 0.75);
    assert_close(rows[0].sr_difference, -0.5);
    assert!(rows[1].old.is_none() && rows[1].t_first_ratio.is_none() && rows[1].sr_difference.is_none());
    assert_eq!(rows[2].t_first_ratio, None, "the baseline has no successful run");
    assert_eq!(rows[2].cost_ratio, None);
    assert_close(rows[2].sr_difference, 1.0);
    let markdown = dynoflux_report::compare::comparison_grid(&rows, TableStyle::default()).to_markdown();
    assert!(
        markdown.contains(
            "| unicycle1/empty | alpha | 1.00 | 0.50 | -0.50 | 2.00 | 1.00 | 0.500 | 20.00 | 15.00 | 0.750 |"
        ),
        "{markdown}"
    );
    assert!(
        markdown.contains("| unicycle1/empty | beta | n/a | 1.00 | – | n/a | 0.50 | – | n/a | 12.00 | – |"),
        "{markdown}"
    );
}

/// (runs, successes, sr, mean t_1, mean c) of one sweep point.
type SweepRow = (u32, u32, f64, Option<f64>, Option<f64>);

/// tests/data/sweep.jsonl: alpha on unicycle1 with delta 0.3 (1 of 2 solved, t_1 2, c 12) and
/// delta 0.5 (2 of 2, t_1 1 and 3, c 10 and 14); kind random (2 of 2: t_1 2, 1; c 12, 10)
/// and time-optimal (1 of 2: t_1 3, c 14).
#[test]
fn sweep_views_group_by_each_tag() {
    let set = load_records(&[data("sweep.jsonl")]).unwrap();
    let views = sweep_views(&set.records, &[]).unwrap();
    assert_eq!(views.len(), 2);
    let delta = &views[0];
    assert_eq!((delta.robot.as_str(), delta.tag.as_str(), delta.numeric), ("unicycle1", "delta", true));
    assert_eq!(delta.values, ["0.3", "0.5"]);
    assert_eq!(delta.planners, ["alpha"]);
    let got: Vec<SweepRow> = delta.points.iter().map(|p| (p.runs, p.successes, p.sr, p.t_first, p.cost)).collect();
    assert_eq!(got, [(2, 1, 0.5, Some(2.0), Some(12.0)), (2, 2, 1.0, Some(2.0), Some(12.0))]);
    let kind = &views[1];
    assert_eq!((kind.tag.as_str(), kind.numeric), ("kind", false));
    assert_eq!(kind.values, ["random", "time-optimal"]);
    let got: Vec<(u32, f64, Option<f64>, Option<f64>)> =
        kind.points.iter().map(|p| (p.successes, p.sr, p.t_first, p.cost)).collect();
    assert_eq!(got, [(2, 1.0, Some(1.5), Some(11.0)), (1, 0.5, Some(3.0), Some(14.0))]);
    let charts = delta.charts(&|_| 0);
    assert_eq!(charts.iter().map(|c| c.0).collect::<Vec<_>>(), ["sr", "t1", "c"]);
    assert_well_formed(&charts[0].1.to_svg(), "sweep chart");
}

#[test]
fn the_html_page_and_the_svgs_are_written_and_well_formed() {
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("report-html-test");
    let _ = std::fs::remove_dir_all(&out);
    let records = load_records(&[data("table.jsonl"), data("sweep.jsonl")]).unwrap();
    let baseline = load_records(&[data("compare_old.jsonl")]).unwrap();
    let report = build_report(records, Some(baseline), &ReportOptions::default()).unwrap();
    let written = report.write(&out).unwrap();

    for name in ["report.html", "report.md", "table2.md", "table2.tex", "summary.csv"] {
        assert!(written.contains(&out.join(name)), "{name} missing from {written:?}");
    }
    let svgs: Vec<&PathBuf> = written.iter().filter(|p| p.extension().is_some_and(|e| e == "svg")).collect();
    for stem in ["plots/unicycle1_empty.cost.svg", "plots/unicycle1_wait.success.svg", "sweeps/unicycle1.delta.sr.svg"]
    {
        assert!(svgs.contains(&&out.join(stem)), "{stem} missing from {svgs:?}");
    }
    for svg in &svgs {
        let text = std::fs::read_to_string(svg).unwrap();
        assert!(text.contains("<svg") && text.trim_end().ends_with("</svg>"), "{}", svg.display());
        assert_well_formed(&text, &svg.display().to_string());
    }

    // The best solution of unicycle1/empty by beta (seed 1, cost 11) has a trajectory file;
    // alpha's best (seed 1) names a file that was not saved, which is a warning, not an error.
    let picture = out.join("pictures/unicycle1_empty.beta.svg");
    assert!(picture.is_file(), "{:?}", report.warnings);
    let e_a_1 = "unicycle1/empty|alpha|1";
    assert!(report.warnings.iter().any(|w| w.to_string().contains(e_a_1) && w.to_string().contains("no trajectory")));

    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>"));
    assert!(html.contains("<svg") && html.contains("</svg>"));
    assert!(html.contains("data:image/svg+xml;base64,"), "the trajectory picture is embedded");
    assert!(!html.contains("src=\"http") && !html.contains("href=\"http"), "no external assets");
    assert!(html.contains("<strong>12.00</strong>"));
    assert!(html.contains("id=\"comparison\"") && html.contains("id=\"sweeps\""));
    assert_well_formed(&html, "report.html");

    let csv = std::fs::read_to_string(out.join("summary.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let column = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let gamma: Vec<&str> = lines.find(|l| l.contains(",gamma,")).unwrap().split(',').collect();
    assert_eq!(gamma[column("successes")], "0");
    assert_eq!(gamma[column("c_mean")], "", "empty, never zero");
    assert_eq!(gamma[column("t1_median")], "");
    assert_eq!(gamma[column("best_sr")], "false");
}

/// A minimal XML check: every element is closed in order (comments,
/// declarations and self-closed elements skipped).
#[track_caller]
fn assert_well_formed(text: &str, what: &str) {
    let mut stack: Vec<&str> = Vec::new();
    let mut rest = text;
    while let Some(start) = rest.find('<') {
        rest = &rest[start..];
        if let Some(after) = rest.strip_prefix("<!--") {
            let end = after.find("-->").unwrap_or_else(|| panic!("{what}: unclosed comment"));
            rest = &after[end + 3..];
            continue;
        }
        let end = rest.find('>').unwrap_or_else(|| panic!("{what}: unclosed tag"));
        let tag = &rest[1..end];
        rest = &rest[end + 1..];
        if tag.starts_with('?') || tag.starts_with('!') || tag.ends_with('/') {
            continue;
        }
        if let Some(name) = tag.strip_prefix('/') {
            assert_eq!(stack.pop(), Some(name.trim()), "{what}: mismatched </{name}>");
        } else {
            stack.push(tag.split_whitespace().next().unwrap_or(""));
        }
    }
    assert!(stack.is_empty(), "{what}: unclosed elements {stack:?}");
}
