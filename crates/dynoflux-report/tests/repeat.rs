//! The repeat view: runs of two record sets pair when they are the same
//! search, whatever their experiment and config are called, and the view
//! counts what agrees.

mod common;

use common::{record, runs, solved};
use dynoflux_records::{RunOutcome, RunRecord};
use dynoflux_report::TableStyle;
use dynoflux_report::docs::regenerate;
use dynoflux_report::repeat::{Difference, MIN_T_FIRST, repeat};

/// The same search under another experiment and config name, its t_1 and
/// costs scaled by `slower`.
fn renamed(r: &RunRecord, slower: f64) -> RunRecord {
    let mut r = r.clone();
    r.spec.experiment = "a-later-study".into();
    r.spec.config = format!("{}[delta=0.3]", r.spec.planner);
    r.spec.run_id = dynoflux_records::run_id(&r.spec.scenario, &r.spec.config, r.spec.seed);
    r.spec.tags.insert("delta".into(), dynoflux_records::TagValue::Number(0.3));
    r.result.t_first = r.result.t_first.map(|t| t * slower);
    for point in &mut r.result.trace {
        point.0 *= slower;
    }
    r
}

/// Four earlier runs (seeds 1 to 4, t_1 1, 2, 3 and 4 s) and their repeats:
/// seed 1 to 3 twice as slow, seed 4 unsolved this time, seed 2 with other
/// iterations, plus a run with another delta that repeats nothing.
fn sets() -> (Vec<RunRecord>, Vec<RunRecord>) {
    let first: Vec<RunRecord> =
        (1..=4).map(|s| record("unicycle1/wait", "kist", s, solved(&[(s as f64, 20.0), (9.0, 15.0)]))).collect();
    let mut second: Vec<RunRecord> = first[..3].iter().map(|r| renamed(r, 2.0)).collect();
    second[1].result.stats.as_mut().unwrap().iterations += 7;
    second.push(renamed(&record("unicycle1/wait", "kist", 4, None), 1.0));
    let mut other = renamed(&first[0], 1.0);
    other.spec.params.insert("delta".into(), 0.4);
    other.spec.tags.insert("delta".into(), dynoflux_records::TagValue::Number(0.4));
    other.spec.config = "kist[delta=0.4]".into();
    other.spec.run_id = dynoflux_records::run_id("unicycle1/wait", &other.spec.config, 1);
    second.push(other);
    (first, second)
}

#[test]
fn runs_pair_by_their_search_and_the_view_counts_outcomes_iterations_and_the_t1_ratio() {
    let (first, second) = sets();
    let r = repeat(&runs(&first), &runs(&second)).unwrap();
    assert_eq!((r.first_runs, r.second_runs, r.pairs), (4, 5, 4), "the delta = 0.4 run repeats nothing");
    assert_eq!((r.same_outcome, r.same_iterations), (3, 3));
    assert_eq!(
        r.differences,
        [Difference {
            run_id: second[3].spec.run_id.clone(),
            first: RunOutcome::Solved,
            second: RunOutcome::NoSolution
        }]
    );
    let ratio = r.t_first_ratio.unwrap();
    assert_eq!(ratio.count, 3, "only pairs solved in both");
    assert!((ratio.median - 2.0).abs() < 1e-12 && (ratio.q1 - 2.0).abs() < 1e-12, "{ratio:?}");

    let md = r.markdown(TableStyle::default());
    assert!(md.contains("| 4 | 5 | 4 | 3 | 3 | 2.00 [2.00, 2.00] | 3 |"), "{md}");
    assert!(md.contains(&format!("- `{}`: solved in the first, no_solution in the second", second[3].spec.run_id)));
}

#[test]
fn a_fast_first_solution_stays_out_of_the_ratio() {
    let quick = record("unicycle1/empty", "st-db-rrt", 1, solved(&[(MIN_T_FIRST / 2.0, 20.0)]));
    let slow = record("unicycle1/empty", "st-db-rrt", 2, solved(&[(1.0, 20.0)]));
    let first = vec![quick.clone(), slow.clone()];
    let second = vec![renamed(&quick, 10.0), renamed(&slow, 1.5)];
    let r = repeat(&runs(&first), &runs(&second)).unwrap();
    assert_eq!(r.pairs, 2);
    let ratio = r.t_first_ratio.unwrap();
    assert_eq!((ratio.count, ratio.median), (1, 1.5));
}

#[test]
fn two_runs_of_one_set_that_are_the_same_search_are_refused_by_name() {
    let a = record("unicycle1/wait", "kist", 1, None);
    let b = renamed(&a, 1.0);
    let e = repeat(&runs(&[a.clone(), b.clone()]), &runs(&[a])).unwrap_err();
    assert!(e.contains(&b.spec.run_id) && e.contains("made-in-test.jsonl:1") && e.contains("same search"), "{e}");
}

#[test]
fn a_repeat_block_is_generated_from_its_two_files() {
    let (first, second) = sets();
    let dir = common::records_dir("repeat-docs-test", &[("first.jsonl", &first), ("second.jsonl", &second)]);
    let doc = "Check.\n\n<!-- generated: repeat first.jsonl second.jsonl -->\nold\n<!-- end generated -->\n";
    let text = regenerate(doc, &dir, "docs/x.md").unwrap();
    let expected = repeat(&runs(&first), &runs(&second)).unwrap().markdown(TableStyle::default());
    assert!(text.contains(&expected) && !text.contains("\nold\n"), "{text}");
    assert_eq!(regenerate(&text, &dir, "docs/x.md").unwrap(), text, "regenerating is idempotent");

    let one = doc.replace(" second.jsonl", "");
    let e = regenerate(&one, &dir, "docs/x.md").unwrap_err().to_string();
    assert!(e.contains("docs/x.md:3: `repeat` names two records files"), "{e}");
}
