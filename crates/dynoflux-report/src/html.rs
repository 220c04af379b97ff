//! The offline HTML page `report.html`: all tables as HTML, the charts
//! inlined as SVG, the trajectory pictures embedded as `data:` images (their
//! SVG ids would clash if inlined side by side). No scripts, no external
//! assets; the page is well-formed XML (void elements self-closed).

use std::fmt::Write as _;

use crate::grid::html_escape;

/// One section of the page.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Section {
    /// The heading.
    pub title: String,
    /// Its anchor (`id`), unique in the page.
    pub anchor: String,
    /// The body, already HTML.
    pub body: String,
}

/// The whole page: a title, a table of contents and the sections.
pub fn page(title: &str, sections: &[Section]) -> String {
    let mut out = String::new();
    out.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\"/>\n");
    let _ = writeln!(out, "<title>{}</title>", html_escape(title));
    out.push_str(STYLE);
    out.push_str("</head>\n<body>\n");
    let _ = writeln!(out, "<h1>{}</h1>", html_escape(title));
    out.push_str("<nav><ul>\n");
    for section in sections {
        let _ = writeln!(out, "<li><a href=\"#{}\">{}</a></li>", section.anchor, html_escape(&section.title));
    }
    out.push_str("</ul></nav>\n");
    for section in sections {
        let _ = writeln!(out, "<section id=\"{}\">\n<h2>{}</h2>", section.anchor, html_escape(&section.title));
        out.push_str(&section.body);
        out.push_str("</section>\n");
    }
    out.push_str("</body>\n</html>\n");
    out
}

/// An SVG document ready to inline: without an XML declaration or doctype.
pub fn inline_svg(svg: &str) -> &str {
    svg.find("<svg").map_or(svg, |start| &svg[start..])
}

/// An `<img>` that carries the SVG in a base64 `data:` URI.
pub fn embedded_svg(svg: &str, alt: &str) -> String {
    format!(
        "<img class=\"picture\" alt=\"{}\" src=\"data:image/svg+xml;base64,{}\"/>",
        html_escape(alt),
        base64(svg.as_bytes())
    )
}

/// Standard base64 with padding (RFC 4648).
pub fn base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [chunk[0], *chunk.get(1).unwrap_or(&0), *chunk.get(2).unwrap_or(&0)];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for (i, shift) in [18, 12, 6, 0].into_iter().enumerate() {
            if i <= chunk.len() {
                out.push(char::from(ALPHABET[((n >> shift) & 63) as usize]));
            } else {
                out.push('=');
            }
        }
    }
    out
}

const STYLE: &str = "<style>
body { font-family: sans-serif; margin: 1.5em; color: #222; }
table { border-collapse: collapse; margin: 0.5em 0 1.5em 0; font-size: 0.9em; }
th, td { padding: 0.2em 0.6em; border-bottom: 1px solid #ddd; }
th { border-bottom: 2px solid #444; }
td.num, th.num { text-align: right; }
td.name, th.name { text-align: left; }
.charts { display: flex; flex-wrap: wrap; gap: 0.5em; }
img.picture { max-width: 100%; border: 1px solid #ddd; }
.note { color: #555; font-size: 0.9em; }
.files { font-size: 0.8em; margin: 0 0 1em 0; }
pre { background: #f6f6f6; padding: 0.5em; overflow-x: auto; }
</style>
";

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_rfc4648_examples() {
        assert_eq!(base64(b""), "");
        assert_eq!(base64(b"f"), "Zg==");
        assert_eq!(base64(b"fo"), "Zm8=");
        assert_eq!(base64(b"foo"), "Zm9v");
        assert_eq!(base64(b"foobar"), "Zm9vYmFy");
    }

    #[test]
    fn inline_svg_drops_the_declaration() {
        assert_eq!(inline_svg("<?xml version=\"1.0\"?>\n<svg></svg>"), "<svg></svg>");
    }
}
