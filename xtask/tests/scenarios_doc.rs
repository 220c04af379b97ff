//! docs/scenarios.md's generated part and the instance pictures are what
//! `cargo xtask scenarios-doc` makes of the committed scenario files and
//! witnesses: nobody edits them by hand.

#[path = "../src/scenarios_doc.rs"]
#[allow(dead_code)]
mod scenarios_doc;

#[test]
fn the_scenario_page_and_pictures_are_generated_from_the_committed_files() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap();
    let generated = scenarios_doc::generate(root).unwrap();
    // 25 pictures and the page.
    assert_eq!(generated.len(), 26);
    let stale = scenarios_doc::stale(root).unwrap();
    assert!(stale.is_empty(), "out of date, run `cargo xtask scenarios-doc`: {stale:?}");
}
