//! What report.html shows, checked without a browser: the page is
//! well-formed XML, and every plot and picture it names (img src, object
//! data, links to files) exists and is a valid SVG document (parsed as XML,
//! root element `svg`). `cargo xtask report-check` opens the page in
//! headless Chromium on top of this.

use std::path::{Path, PathBuf};

use dynoflux_report::{ReportOptions, build_report, load_records};

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data").join(name)
}

/// Decodes standard base64 (with padding), as the page's `data:` images use it.
fn base64_decode(text: &str) -> Vec<u8> {
    let value = |c: u8| match c {
        b'A'..=b'Z' => c - b'A',
        b'a'..=b'z' => c - b'a' + 26,
        b'0'..=b'9' => c - b'0' + 52,
        b'+' => 62,
        b'/' => 63,
        _ => panic!("not base64: {}", c as char),
    };
    let mut out = Vec::new();
    for chunk in text.trim_end_matches('=').as_bytes().chunks(4) {
        let bits = chunk.iter().enumerate().fold(0u32, |acc, (i, &c)| acc | u32::from(value(c)) << (18 - 6 * i));
        out.extend_from_slice(&bits.to_be_bytes()[1..chunk.len()]);
    }
    out
}

/// Parses `text` as an SVG document; panics naming `what` otherwise.
#[track_caller]
fn assert_svg(text: &str, what: &str) {
    let doc = roxmltree::Document::parse(text).unwrap_or_else(|e| panic!("{what}: not XML: {e}"));
    assert_eq!(doc.root_element().tag_name().name(), "svg", "{what}");
    assert_eq!(doc.root_element().tag_name().namespace(), Some("http://www.w3.org/2000/svg"), "{what}");
}

/// Every image and file the page names, checked; returns (images, linked files) counted.
fn check_page(out: &Path) -> (usize, usize) {
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    let doc = roxmltree::Document::parse_with_options(
        &html,
        roxmltree::ParsingOptions { allow_dtd: true, ..Default::default() },
    )
    .unwrap_or_else(|e| panic!("report.html is not well-formed XML: {e}"));
    let (mut images, mut files) = (0, 0);
    for node in doc.descendants().filter(|n| n.is_element()) {
        let target = match node.tag_name().name() {
            "img" => node.attribute("src"),
            "object" => node.attribute("data"),
            "a" => node.attribute("href"),
            "svg" => {
                // An inline chart: a complete SVG in the page.
                let text = &html[node.range()];
                assert_svg(text, "an inline chart");
                images += 1;
                continue;
            }
            _ => None,
        };
        let Some(target) = target else { continue };
        if let Some(anchor) = target.strip_prefix('#') {
            assert!(doc.descendants().any(|n| n.attribute("id") == Some(anchor)), "no element with id {anchor}");
            continue;
        }
        assert!(!target.contains("://"), "the page names an external resource: {target}");
        if let Some(data) = target.strip_prefix("data:image/svg+xml;base64,") {
            let svg = String::from_utf8(base64_decode(data)).unwrap();
            assert_svg(&svg, "an embedded picture");
            images += 1;
            continue;
        }
        assert!(!target.starts_with("data:"), "an embedded file of another kind: {}", &target[..30.min(target.len())]);
        let file = out.join(target);
        assert!(file.is_file(), "report.html names {target}, which was not written");
        if target.ends_with(".svg") {
            assert_svg(&std::fs::read_to_string(&file).unwrap(), target);
        }
        files += 1;
    }
    (images, files)
}

#[test]
fn every_plot_and_picture_the_page_names_exists_and_is_svg() {
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("report-page-test");
    let _ = std::fs::remove_dir_all(&out);
    let records = load_records(&[data("table.jsonl"), data("sweep.jsonl")]).unwrap();
    let baseline = load_records(&[data("compare_old.jsonl")]).unwrap();
    let report = build_report(records, Some(baseline), &ReportOptions::default()).unwrap();
    report.write(&out).unwrap();
    let (images, files) = check_page(&out);
    // 2 instances x 2 charts, 3 sweep charts per (robot, tag) view x 2 views, 1 picture.
    assert_eq!(images, 2 * 2 + 3 * 2 + 1);
    // Per instance 2 plot files, 1 picture file, and Table II's other forms (md, tex, csv);
    // no paper planner ran, so there is no view against the paper to link.
    assert_eq!(files, 2 * 2 + 1 + 3);
}

#[test]
fn the_committed_quick_records_make_a_complete_page() {
    // The records .ci/run shows in a browser: every run's trajectory file is there.
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("report-page-quick");
    let _ = std::fs::remove_dir_all(&out);
    let records = load_records(&[data("quick/records.jsonl")]).unwrap();
    let solved = records.records.iter().filter(|r| r.solved()).count();
    let report = build_report(records, None, &ReportOptions::default()).unwrap();
    assert!(report.warnings.is_empty(), "{:?}", report.warnings);
    assert_eq!(report.pictures.len(), report.summary.cells.iter().filter(|c| c.successes > 0).count());
    assert!(solved > 0);
    report.write(&out).unwrap();
    let (images, _) = check_page(&out);
    assert_eq!(images, 2 * report.curves.len() + report.pictures.len());
}
