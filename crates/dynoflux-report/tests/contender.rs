//! The contender view against hand computations on records made in code:
//! the lowest other mean c, the ratios, the three goals and their edges (a
//! tie within 2 %, 1.5 x the reference's median t_1, no other solution),
//! and `T_lb` read from the repository's scenario file.

mod common;

use common::{record, runs, solved};
use dynoflux_report::contender::{ContenderSpec, Goals, contender_markdown, contender_rows};
use dynoflux_report::{paper_table2, summarize};
use dynoflux_scenario::Scenario;
use dynoflux_scenario::bound::{BoundOptions, arrival_lower_bound};

const EMPTY: &str = "unicycle1/empty";
const WAIT: &str = "unicycle1/wait";

fn close(actual: Option<f64>, expected: f64) -> bool {
    actual.is_some_and(|a| (a - expected).abs() < 1e-9)
}

/// unicycle1/empty: ist 2/2 with c = 14, 15 (mean 14.5), t_1 = 1, 3 (median 2); kist c = 14.3 (within 2 %:
/// 14.5 <= 14.586), st-db-rrt c = 20, t_1 = 1 (median 1, so 2 > 1.5 x 1 fails).
/// unicycle1/wait: ist 1/2 (c 40, t_1 3), st-db-rrt c 30 (t_1 2.5: 3 <= 3.75), nobody else.
fn made() -> Vec<dynoflux_report::Run> {
    runs(&[
        record(EMPTY, "ist-db-rrt", 1000, solved(&[(1.0, 16.0), (5.0, 14.0)])),
        record(EMPTY, "ist-db-rrt", 1001, solved(&[(3.0, 15.0)])),
        record(EMPTY, "kist", 1000, solved(&[(0.5, 14.3)])),
        record(EMPTY, "st-db-rrt", 1000, solved(&[(1.0, 20.0)])),
        record(EMPTY, "naive-db-rrt", 1000, None),
        record(WAIT, "ist-db-rrt", 1000, solved(&[(3.0, 40.0)])),
        record(WAIT, "ist-db-rrt", 1001, None),
        record(WAIT, "st-db-rrt", 1000, solved(&[(2.5, 30.0)])),
    ])
}

#[test]
fn rows_hold_the_lowest_other_cost_the_ratios_and_the_goals() {
    let records = made();
    let summary = summarize(&records, &[]).unwrap();
    let spec = ContenderSpec::default();
    let rows = contender_rows(&summary, &records, &paper_table2().unwrap(), &spec);
    assert_eq!(rows.len(), 2);
    let (empty, wait) = (&rows[0], &rows[1]);
    assert_eq!(empty.scenario, EMPTY);
    assert_eq!(empty.best_other.as_ref().map(|b| b.0.as_str()), Some("kist"));
    assert!(close(empty.cost_ratio(), 14.5 / 14.3));
    assert!(close(empty.speed_ratio(), 2.0));
    assert!(empty.sr_goal() && empty.cost_goal(&spec.goals) && !empty.speed_goal(&spec.goals));
    // Outside the tie the cost goal fails.
    assert!(!empty.cost_goal(&Goals { cost_tie: 0.01, ..Goals::default() }));
    assert_eq!(empty.paper_row, Some(1));
    assert!(empty.paper_best.is_some());

    assert_eq!(wait.best_other.as_ref().map(|b| (b.0.as_str(), b.1)), Some(("st-db-rrt", 30.0)));
    assert!(!wait.sr_goal() && !wait.cost_goal(&spec.goals) && wait.speed_goal(&spec.goals));
    assert!(close(wait.speed_ratio(), 3.0 / 2.5));
}

#[test]
fn the_bound_is_the_scenario_files_and_the_tally_counts_each_goal() {
    let records = made();
    let summary = summarize(&records, &[]).unwrap();
    let spec = ContenderSpec::default();
    let rows = contender_rows(&summary, &records, &paper_table2().unwrap(), &spec);
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    for row in &rows {
        let scenario = Scenario::load(&root.join(format!("scenarios/{}.toml", row.scenario))).unwrap();
        let expected = arrival_lower_bound(&scenario, &BoundOptions::default()).t_lb;
        assert!(close(row.t_lb, expected), "{}: {:?} against {expected}", row.scenario, row.t_lb);
        assert!(close(row.cost_over_bound(), row.cell.cost.mean.unwrap() / expected));
    }
    let text = contender_markdown(&rows, &spec, Default::default());
    assert!(
        text.contains(
            "ist-db-rrt on 2 instances: sr = 1 on 1; mean c at or below the lowest mean c of every other \
                       config (a tie within 2 % counts) on 1; median t_1 at most 1.5 x st-db-rrt's on 1."
        ),
        "{text}"
    );
    assert_eq!(text.lines().filter(|l| l.starts_with("| 0")).count(), 2, "{text}");
}

#[test]
fn without_the_contender_there_are_no_rows_and_no_other_solution_counts_as_a_win() {
    let records = runs(&[record(EMPTY, "kist", 1000, solved(&[(0.5, 14.3)]))]);
    let summary = summarize(&records, &[]).unwrap();
    let rows = contender_rows(&summary, &records, &[], &ContenderSpec::default());
    assert!(rows.is_empty());
    assert!(contender_markdown(&rows, &ContenderSpec::default(), Default::default()).starts_with("No run of"));

    let alone = runs(&[record(EMPTY, "ist-db-rrt", 1000, solved(&[(1.0, 16.0)])), record(EMPTY, "kist", 1000, None)]);
    let summary = summarize(&alone, &[]).unwrap();
    let spec = ContenderSpec::default();
    let rows = contender_rows(&summary, &alone, &[], &spec);
    assert_eq!(rows[0].best_other, None);
    assert!(rows[0].cost_goal(&spec.goals) && rows[0].speed_goal(&spec.goals));
    assert_eq!(rows[0].paper_row, None);
}
