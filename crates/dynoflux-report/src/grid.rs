//! A table of text cells (some bold) rendered as Markdown or HTML: the
//! common form of the Table II, detail, sweep and comparison views.

/// One cell: its text and whether it is marked best.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Cell {
    /// The text as shown (numbers already formatted).
    pub text: String,
    /// Whether the value is bold (the best of its row and metric).
    pub bold: bool,
}

impl Cell {
    /// A plain cell.
    pub fn plain(text: impl Into<String>) -> Cell {
        Cell { text: text.into(), bold: false }
    }

    /// A cell that is bold when `bold` holds.
    pub fn marked(text: impl Into<String>, bold: bool) -> Cell {
        Cell { text: text.into(), bold }
    }
}

/// A rectangular table with a header row; numeric columns align right.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Grid {
    /// The column titles.
    pub header: Vec<String>,
    /// Per column: align right (numbers) or left (names).
    pub right: Vec<bool>,
    /// The rows, each as long as `header`.
    pub rows: Vec<Vec<Cell>>,
}

impl Grid {
    /// An empty grid with the given titles; `left_columns` first columns align left.
    pub fn new(header: Vec<String>, left_columns: usize) -> Grid {
        let right = (0..header.len()).map(|i| i >= left_columns).collect();
        Grid { header, right, rows: Vec::new() }
    }

    /// GitHub-flavoured Markdown; bold as `**x**`.
    pub fn to_markdown(&self) -> String {
        let escape = |s: &str| s.replace('|', "\\|");
        let mut out = String::new();
        out.push_str(&format!("| {} |\n", self.header.iter().map(|h| escape(h)).collect::<Vec<_>>().join(" | ")));
        let rule: Vec<&str> = self.right.iter().map(|&r| if r { "---:" } else { ":---" }).collect();
        out.push_str(&format!("|{}|\n", rule.join("|")));
        for row in &self.rows {
            let cells: Vec<String> = row
                .iter()
                .map(
                    |c| if c.bold && !c.text.is_empty() { format!("**{}**", escape(&c.text)) } else { escape(&c.text) },
                )
                .collect();
            out.push_str(&format!("| {} |\n", cells.join(" | ")));
        }
        out
    }

    /// An HTML `<table>` (well-formed XML); bold as `<strong>`.
    pub fn to_html(&self) -> String {
        let mut out = String::from("<table>\n<thead><tr>");
        for (title, &right) in self.header.iter().zip(&self.right) {
            out.push_str(&format!("<th class=\"{}\">{}</th>", align(right), html_escape(title)));
        }
        out.push_str("</tr></thead>\n<tbody>\n");
        for row in &self.rows {
            out.push_str("<tr>");
            for (cell, &right) in row.iter().zip(&self.right) {
                let text = html_escape(&cell.text);
                let text = if cell.bold { format!("<strong>{text}</strong>") } else { text };
                out.push_str(&format!("<td class=\"{}\">{text}</td>", align(right)));
            }
            out.push_str("</tr>\n");
        }
        out.push_str("</tbody>\n</table>\n");
        out
    }
}

fn align(right: bool) -> &'static str {
    if right { "num" } else { "name" }
}

/// Escapes `& < > "` for HTML and SVG text and attributes.
pub fn html_escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for ch in text.chars() {
        match ch {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            _ => out.push(ch),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn markdown_and_html_mark_bold_cells() {
        let mut grid = Grid::new(vec!["name".into(), "x".into()], 1);
        grid.rows.push(vec![Cell::plain("a|b"), Cell::marked("1.0", true)]);
        let md = grid.to_markdown();
        assert!(md.contains("| a\\|b | **1.0** |"), "{md}");
        assert!(md.contains("|:---|---:|"), "{md}");
        let html = grid.to_html();
        assert!(html.contains("<strong>1.0</strong>"), "{html}");
    }
}
