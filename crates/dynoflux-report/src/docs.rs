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
//! `contender`: the fifth planner against the others and `T_lb`;
//! `vs-paper-combined`: the same as the paper's Table II has it, sr and
//! t_1 from a first-solution records file and c from an anytime one, and
//! `vs-paper-combined-verdicts` in words;
//! `study=<name>`: a parameter study, [`crate::study`], whose three charts
//! are figures beside the document, `figures/study-<name>.<metric>.svg`);
//! `repeat`: how many runs of the second records file repeat a search of
//! the first with the same outcome and iterations, and their t_1 ratio
//! ([`crate::repeat`]); the rest are records files relative to the repository root (merged like
//! the report's inputs). [`regenerate_with_figures`] rewrites every block
//! from its records and returns the figures; `cargo xtask report --docs
//! docs/results.md` runs it and writes them, and a test fails when a
//! committed file or figure differs from what it makes, so no table or
//! figure is typed. Invariant: text outside the blocks is never touched.

use std::path::{Path, PathBuf};

use crate::error::ReportError;
use crate::records::load_records;
use crate::repeat::repeat;
use crate::study::study;
use crate::table::TableStyle;
use crate::{ReportOptions, build_report, paper, summarize};

/// The opening line's prefix of a generated block.
pub const BEGIN: &str = "<!-- generated: ";
/// The closing line of a generated block.
pub const END: &str = "<!-- end generated -->";

/// A figure of a generated block: where it belongs and its content.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Figure {
    /// The file, relative to the repository root (beside the document,
    /// `<document's folder>/figures/...svg`).
    pub path: PathBuf,
    /// The SVG document.
    pub svg: String,
}

/// The text of `doc` with every generated block rewritten from its records
/// (paths relative to `root`). `origin` names the document in errors and,
/// as a path relative to `root`, places its figures (which this drops; see
/// [`regenerate_with_figures`]).
pub fn regenerate(doc: &str, root: &Path, origin: &str) -> Result<String, ReportError> {
    regenerate_with_figures(doc, root, origin).map(|(text, _)| text)
}

/// [`regenerate`], and the figures its blocks name, in block order.
pub fn regenerate_with_figures(doc: &str, root: &Path, origin: &str) -> Result<(String, Vec<Figure>), ReportError> {
    let figure_dir = Path::new(origin).parent().unwrap_or(Path::new("")).join("figures");
    let mut figures = Vec::new();
    let mut out = String::with_capacity(doc.len());
    let mut lines = doc.split_inclusive('\n');
    let mut line_no = 0;
    while let Some(line) = lines.next() {
        line_no += 1;
        out.push_str(line);
        let Some(spec) = line.trim().strip_prefix(BEGIN).and_then(|s| s.strip_suffix("-->")) else { continue };
        let block_line = line_no;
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
        let table = if let Some(name) = view.strip_prefix("study=") {
            let valid = !name.is_empty() && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_');
            if !valid {
                return Err(ReportError::Docs(format!(
                    "{origin}:{block_line}: `{view}`: a study's name is letters, digits, `-` and `_`"
                )));
            }
            // Each file on its own: the first-solution and the anytime runs of
            // one sweep share their run ids, and merging would drop one as a
            // duplicate of the other.
            let mut records = Vec::new();
            for file in &files {
                records.extend(load_records(std::slice::from_ref(file))?.records);
            }
            let the_study = study(&records).map_err(|e| ReportError::Docs(format!("{origin}:{block_line}: {e}")))?;
            let stem = format!("study-{name}");
            for (metric, chart) in the_study.charts() {
                figures.push(Figure { path: figure_dir.join(format!("{stem}.{metric}.svg")), svg: chart.to_svg() });
            }
            the_study.markdown(&format!("figures/{stem}"), TableStyle::default())
        } else if view == "repeat" {
            let [first, second] = files.as_slice() else {
                return Err(ReportError::Docs(format!(
                    "{origin}:{block_line}: `repeat` names two records files (the first runs, then their repeats), not {}",
                    files.len()
                )));
            };
            // Each file on its own: both may hold the same run ids.
            let first = load_records(std::slice::from_ref(first))?.records;
            let second = load_records(std::slice::from_ref(second))?.records;
            repeat(&first, &second)
                .map_err(|e| ReportError::Docs(format!("{origin}:{block_line}: {e}")))?
                .markdown(TableStyle::default())
        } else if let Some(kind) = view.strip_prefix("vs-paper-combined") {
            let verdicts = match kind {
                "" => false,
                "-verdicts" => true,
                _ => return Err(ReportError::Docs(format!("{origin}:{block_line}: unknown view `{view}`"))),
            };
            combined(&files, verdicts).map_err(|e| ReportError::Docs(format!("{origin}:{block_line}: {e}")))?
        } else {
            let options = ReportOptions { pictures: false, ..ReportOptions::default() };
            let report = build_report(load_records(&files)?, None, &options)?;
            match view {
                "table2" => report.table2_markdown(),
                "vs-paper" => report.vs_paper_markdown(),
                "vs-paper-verdicts" => report.vs_paper_verdicts_markdown(),
                "contender" => report.contender_markdown(),
                other => {
                    return Err(ReportError::Docs(format!(
                        "{origin}:{line_no}: unknown view `{other}` (known: table2, vs-paper, vs-paper-verdicts, contender, \
                     vs-paper-combined, vs-paper-combined-verdicts, study=<name>, repeat)"
                    )));
                }
            }
        };
        out.push('\n');
        out.push_str(&table);
        out.push('\n');
        out.push_str(END);
        out.push('\n');
    }
    Ok((out, figures))
}

/// The `vs-paper-combined` views: `files` are a first-solution records file
/// and an anytime one, in that order, each read on its own (they share run
/// ids); the table (or, with `verdicts`, the same in words) of
/// [`paper::combine_first_and_anytime`] beside the paper's Table II.
fn combined(files: &[PathBuf], verdicts: bool) -> Result<String, ReportError> {
    let [first, anytime] = files else {
        return Err(ReportError::Docs(format!(
            "vs-paper-combined names two records files (first solution, then anytime), not {}",
            files.len()
        )));
    };
    let mut summaries = Vec::new();
    for (file, stops) in [(first, true), (anytime, false)] {
        let records = load_records(std::slice::from_ref(file))?.records;
        if let Some(wrong) = records.iter().find(|r| r.spec().stop_at_first_solution != stops) {
            let mode = if stops { "first-solution" } else { "anytime" };
            return Err(ReportError::Docs(format!("{}: vs-paper-combined expects {mode} runs here", wrong.origin)));
        }
        summaries.push(summarize(&records, &[])?);
    }
    let merged = paper::combine_first_and_anytime(&summaries[0], &summaries[1]);
    let rows = paper::compare_with_paper(&merged, &paper::paper_table2()?);
    if rows.is_empty() {
        return Ok(paper::NO_PAPER_CELL.to_owned());
    }
    Ok(if verdicts {
        paper::paper_verdicts_markdown(&rows, &merged.configs)
    } else {
        format!(
            "{}\n{} {}\n",
            paper::paper_grid(&rows, TableStyle::default()).to_markdown(),
            paper::PAPER_NOTE,
            paper::COMBINED_NOTE
        )
    })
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
