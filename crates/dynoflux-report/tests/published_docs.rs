//! docs/results.md's tables are what the report makes of the committed
//! records under results/published/: regenerate them with
//! `cargo xtask report --docs docs/results.md` after a new experiment.

use std::path::Path;

use dynoflux_report::docs::{BEGIN, regenerate};

#[test]
fn the_committed_result_tables_match_the_committed_records() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let doc_path = root.join("docs/results.md");
    let text = std::fs::read_to_string(&doc_path).unwrap();
    let blocks = text.lines().filter(|l| l.trim().starts_with(BEGIN)).count();
    assert!(blocks >= 1, "docs/results.md has no generated table");
    let fresh = regenerate(&text, &root, "docs/results.md").unwrap_or_else(|e| panic!("{e}"));
    if fresh != text {
        let first = text.lines().zip(fresh.lines()).position(|(a, b)| a != b).unwrap_or(0);
        panic!(
            "docs/results.md differs from its records from line {} on: run `cargo xtask report --docs docs/results.md`\n\
             committed: {}\nfrom the records: {}",
            first + 1,
            text.lines().nth(first).unwrap_or(""),
            fresh.lines().nth(first).unwrap_or("")
        );
    }
}
