//! The generated tables and figures of docs/results.md and
//! docs/parameter-study.md are what the report makes of the committed
//! records under results/published/: regenerate them with
//! `cargo xtask report --docs docs/results.md` (and the same for
//! docs/parameter-study.md) after a new experiment.

use std::path::Path;

use dynoflux_report::docs::{BEGIN, regenerate_with_figures};

/// Fails, naming the first differing line, when `doc` (relative to the
/// repository root) or one of its figures differs from its records.
fn check(doc: &str) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let text = std::fs::read_to_string(root.join(doc)).unwrap();
    let blocks = text.lines().filter(|l| l.trim().starts_with(BEGIN)).count();
    assert!(blocks >= 1, "{doc} has no generated table");
    let (fresh, figures) = regenerate_with_figures(&text, &root, doc).unwrap_or_else(|e| panic!("{e}"));
    if fresh != text {
        let first = text.lines().zip(fresh.lines()).position(|(a, b)| a != b).unwrap_or(0);
        panic!(
            "{doc} differs from its records from line {} on: run `cargo xtask report --docs {doc}`\n\
             committed: {}\nfrom the records: {}",
            first + 1,
            text.lines().nth(first).unwrap_or(""),
            fresh.lines().nth(first).unwrap_or("")
        );
    }
    for figure in figures {
        let committed = std::fs::read_to_string(root.join(&figure.path))
            .unwrap_or_else(|e| panic!("{}: {e}: run `cargo xtask report --docs {doc}`", figure.path.display()));
        assert!(
            committed == figure.svg,
            "{} differs from its records: run `cargo xtask report --docs {doc}`",
            figure.path.display()
        );
        let svg = roxmltree::Document::parse(&committed)
            .unwrap_or_else(|e| panic!("{}: not XML: {e}", figure.path.display()));
        assert_eq!(svg.root_element().tag_name().name(), "svg", "{}", figure.path.display());
    }
}

#[test]
fn the_committed_result_tables_match_the_committed_records() {
    check("docs/results.md");
}

#[test]
fn the_parameter_study_matches_its_committed_records() {
    check("docs/parameter-study.md");
}
