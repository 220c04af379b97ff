//! Tables in the documentation, generated from committed run records.
//!
//! A Markdown file (docs/results.md) marks each generated table with a
//! pair of comment lines:
//!
//! ```text
//! <!-- generated: vs-paper results/published/fidelity/records.jsonl -->
//! ...the table, written by this module...
//! <!-- end generated -->
//! ```
//!
//! The first word after `generated:` names the view (`table2`: Table II of
//! the records; `vs-paper`: our cells beside the paper's Table II;
//! `vs-paper-verdicts`: the same in words, per configuration;
//! `contender`: the fifth planner against the others and `T_lb`), the rest
//! are records files relative to the repository root (merged like the
//! report's inputs). [`regenerate`] rewrites every block from its records;
//! `cargo xtask report --docs docs/results.md` runs it, and a test fails when
//! the committed file differs from what it makes, so no table is typed.
//! Invariant: text outside the blocks is never touched.

use std::path::{Path, PathBuf};

use crate::error::ReportError;
use crate::records::load_records;
use crate::{ReportOptions, build_report};

/// The opening line's prefix of a generated block.
pub const BEGIN: &str = "<!-- generated: ";
/// The closing line of a generated block.
pub const END: &str = "<!-- end generated -->";

/// The text of `doc` with every generated block rewritten from its records
/// (paths relative to `root`). `origin` names the document in errors.
pub fn regenerate(doc: &str, root: &Path, origin: &str) -> Result<String, ReportError> {
    let mut out = String::with_capacity(doc.len());
    let mut lines = doc.split_inclusive('\n');
    let mut line_no = 0;
    while let Some(line) = lines.next() {
        line_no += 1;
        out.push_str(line);
        let Some(spec) = line.trim().strip_prefix(BEGIN).and_then(|s| s.strip_suffix("-->")) else { continue };
        let mut words = spec.split_whitespace();
        let view = words.next().unwrap_or("");
        let files: Vec<PathBuf> = words.map(|w| root.join(w)).collect();
        if files.is_empty() {
            return Err(ReportError::Docs(format!("{origin}:{line_no}: a generated block names no records file")));
        }
        // Skip the old content up to the closing line.
        let mut closed = false;
        for old in lines.by_ref() {
            line_no += 1;
            if old.trim() == END {
                closed = true;
                break;
            }
        }
        if !closed {
            return Err(ReportError::Docs(format!("{origin}:{line_no}: the generated block has no `{END}` line")));
        }
        let options = ReportOptions { pictures: false, ..ReportOptions::default() };
        let report = build_report(load_records(&files)?, None, &options)?;
        let table = match view {
            "table2" => report.table2_markdown(),
            "vs-paper" => report.vs_paper_markdown(),
            "vs-paper-verdicts" => report.vs_paper_verdicts_markdown(),
            "contender" => report.contender_markdown(),
            other => {
                return Err(ReportError::Docs(format!(
                    "{origin}:{line_no}: unknown view `{other}` (known: table2, vs-paper, vs-paper-verdicts, contender)"
                )));
            }
        };
        out.push('\n');
        out.push_str(&table);
        out.push('\n');
        out.push_str(END);
        out.push('\n');
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    const RECORDS: &str = "crates/dynoflux-report/tests/data/quick/records.jsonl";

    fn root() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
    }

    #[test]
    fn a_block_is_rewritten_from_its_records_and_the_text_around_it_is_kept() {
        let doc = format!("# Title\n\nBefore.\n\n{BEGIN}table2 {RECORDS} -->\nstale table\n{END}\n\nAfter.\n");
        let out = regenerate(&doc, &root(), "t.md").unwrap();
        assert!(out.starts_with(&format!("# Title\n\nBefore.\n\n{BEGIN}table2 {RECORDS} -->\n")), "{out}");
        assert!(out.ends_with(&format!("{END}\n\nAfter.\n")), "{out}");
        assert!(!out.contains("stale table"));
        assert!(out.contains("unicycle1/revolving_door"), "the table of the records: {out}");
        assert_eq!(regenerate(&out, &root(), "t.md").unwrap(), out, "regenerating is idempotent");
    }

    #[test]
    fn malformed_blocks_are_errors_naming_the_file_and_line() {
        let unclosed = format!("x\n{BEGIN}table2 {RECORDS} -->\nold\n");
        let e = regenerate(&unclosed, &root(), "t.md").unwrap_err().to_string();
        assert!(e.starts_with("t.md:3:") && e.contains("no `<!-- end generated -->`"), "{e}");
        let unknown = format!("{BEGIN}tables {RECORDS} -->\n{END}\n");
        let e = regenerate(&unknown, &root(), "t.md").unwrap_err().to_string();
        assert!(e.contains("t.md:2: unknown view `tables`"), "{e}");
        let no_file = format!("{BEGIN}table2 -->\n{END}\n");
        let e = regenerate(&no_file, &root(), "t.md").unwrap_err().to_string();
        assert!(e.contains("t.md:1: a generated block names no records file"), "{e}");
        let missing = format!("{BEGIN}table2 results/none/records.jsonl -->\n{END}\n");
        assert!(regenerate(&missing, &root(), "t.md").is_err(), "a missing records file is an error");
    }
}
