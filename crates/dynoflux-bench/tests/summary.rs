//! The summary's numbers against a hand computation on a fixed records file
//! (tests/data/summary_records.jsonl: 2 instances x 2 planners, written in
//! a shuffled order as parallel workers would).
//!
//! By hand, u/a with p: 3 of 4 runs solved, t_1 = {1, 2, 4}: mean 7/3,
//! median 2, quartiles (type 7) 1.5 and 3; c = {10, 12, 11}: mean 11,
//! median 11, quartiles 10.5 and 11.5. u/a with q: 3 of 4 (one error),
//! t_1 = {0.5, 3.5, 1}: mean 5/3, median 1; c = {13, 9, 14}: mean 12,
//! median 13. Wilson 95 % for 3/4: centre (p + z^2/2n) / (1 + z^2/n) =
//! 0.627527..., half width 0.326886..., so [0.300642, 0.954413]; for 1/2:
//! [0.094531, 0.905469]; for 0/2: [0, z^2 / (2 + z^2)] = [0, 0.657620].

use std::path::Path;

use dynoflux_bench::store::{ReadMode, read_records};
use dynoflux_bench::summary::{Best, Z_95, summarize};
use dynoflux_bench::{RunOutcome, RunRecord};

fn records() -> Vec<RunRecord> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/summary_records.jsonl");
    let loaded = read_records(&path, ReadMode::Tolerant).unwrap();
    assert!(loaded.notes.is_empty());
    loaded.records
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-6
}

#[test]
fn summary_numbers_match_the_hand_computation() {
    let s = summarize(&records());
    assert_eq!(s.scenarios, vec!["u/a", "u/b"], "rows in matrix order");
    assert_eq!(s.configs, vec!["p", "q"], "columns in matrix order");

    let ap = s.cells[0][0].as_ref().unwrap();
    assert_eq!((ap.runs, ap.successes, ap.errors), (4, 3, 0));
    let t = ap.t_first.unwrap();
    assert!(close(t.mean, 7.0 / 3.0) && close(t.median, 2.0) && close(t.q1, 1.5) && close(t.q3, 3.0), "{t:?}");
    let c = ap.cost.unwrap();
    assert!(close(c.mean, 11.0) && close(c.median, 11.0) && close(c.q1, 10.5) && close(c.q3, 11.5), "{c:?}");
    assert!(close(ap.sr_interval.0, 0.300642) && close(ap.sr_interval.1, 0.954413), "{:?}", ap.sr_interval);

    let aq = s.cells[0][1].as_ref().unwrap();
    assert_eq!((aq.runs, aq.successes, aq.errors), (4, 3, 1), "an error counts as a failed run");
    let t = aq.t_first.unwrap();
    assert!(close(t.mean, 5.0 / 3.0) && close(t.median, 1.0) && close(t.q1, 0.75) && close(t.q3, 2.25), "{t:?}");
    let c = aq.cost.unwrap();
    assert!(close(c.mean, 12.0) && close(c.median, 13.0) && close(c.q1, 11.0) && close(c.q3, 13.5), "{c:?}");

    let bp = s.cells[1][0].as_ref().unwrap();
    assert_eq!((bp.runs, bp.successes), (2, 1));
    assert!(close(bp.sr_interval.0, 0.094531) && close(bp.sr_interval.1, 0.905469));
    let bq = s.cells[1][1].as_ref().unwrap();
    assert_eq!((bq.runs, bq.successes, bq.t_first, bq.cost), (2, 0, None, None), "failures keep empty metrics");
    assert_eq!(bq.sr_interval.0, 0.0);
    assert!(close(bq.sr_interval.1, Z_95 * Z_95 / (2.0 + Z_95 * Z_95)) && close(bq.sr_interval.1, 0.657620));

    // Best per metric: sr ties on u/a; q is faster, p cheaper. On u/b only p solves.
    assert_eq!(s.best(0), Best { sr: vec![0, 1], t_first: vec![1], cost: vec![0] });
    assert_eq!(s.best(1), Best { sr: vec![0], t_first: vec![0], cost: vec![0] });

    let md = s.markdown();
    let row = |name: &str| -> Vec<String> {
        let line = md.lines().find(|l| l.starts_with(&format!("| {name} "))).unwrap();
        line.split('|').map(|c| c.trim().to_owned()).filter(|c| !c.is_empty()).collect()
    };
    assert_eq!(
        row("u/a"),
        vec![
            "u/a",
            "**3/4** [0.30, 0.95]",
            "2.33 (2.00)",
            "**11.0** (11.0)",
            "**3/4** [0.30, 0.95]",
            "**1.67** (1.00)",
            "12.0 (13.0)"
        ]
    );
    assert_eq!(
        row("u/b"),
        vec!["u/b", "**1/2** [0.09, 0.91]", "**5.00** (5.00)", "**20.0** (20.0)", "0/2 [0.00, 0.66]", "-", "-"]
    );
    let long = s.long_markdown();
    let line = long.lines().find(|l| l.starts_with("| u/a ") && l.contains("| q ")).unwrap();
    let cells: Vec<&str> = line.split('|').map(str::trim).filter(|c| !c.is_empty()).collect();
    assert_eq!(
        cells,
        vec!["u/a", "q", "4", "3", "1", "**0.75**", "[0.30, 0.95]", "**1.67**", "1.00", "1.50", "12.0", "13.0", "2.50"]
    );
}

#[test]
fn the_last_record_of_a_run_counts() {
    let mut rs = records();
    let mut retry = rs.iter().find(|r| r.spec.run_id == "u/a|p|3").unwrap().clone();
    assert_eq!(retry.result.outcome, RunOutcome::NoSolution);
    retry.result.outcome = RunOutcome::Solved;
    (retry.result.t_first, retry.result.cost_first, retry.result.cost_best) = (Some(3.0), Some(9.0), Some(9.0));
    retry.trajectory = Some("trajectories/x.json".into());
    retry.validate().unwrap();
    rs.push(retry);
    let s = summarize(&rs);
    let ap = s.cells[0][0].as_ref().unwrap();
    assert_eq!((ap.runs, ap.successes), (4, 4));
    assert!(close(ap.cost.unwrap().mean, 10.5));
}

#[test]
fn runs_stopped_at_their_first_solution_are_noted_under_the_table() {
    // The fixture predates the field: its records load as anytime runs.
    let mut rs = records();
    assert!(rs.iter().all(|r| !r.spec.stop_at_first_solution));
    let s = summarize(&rs);
    assert_eq!((s.first_solution_runs, s.first_solution_note()), (0, None));
    assert!(!s.markdown().contains("first solution") && !s.long_markdown().contains("first solution"));

    for r in rs.iter_mut().filter(|r| r.spec.scenario == "u/b") {
        r.spec.stop_at_first_solution = true;
        r.result.cost_best = r.result.cost_first;
        r.result.trace.truncate(1);
        r.validate().unwrap();
    }
    let s = summarize(&rs);
    let note = "stop at first solution: 4 of 12 runs stopped at their first solution, so c is the first solution's \
                cost, not an anytime cost.";
    assert_eq!(s.first_solution_runs, 4);
    assert!(s.markdown().ends_with(&format!("{note}\n")), "{}", s.markdown());
    assert!(s.long_markdown().ends_with(&format!("\n\n{note}\n")), "{}", s.long_markdown());

    for r in &mut rs {
        r.spec.stop_at_first_solution = true;
    }
    assert!(summarize(&rs).markdown().contains("all runs stopped at their first solution"));
}
