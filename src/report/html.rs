//! The small pieces of the report page (`page.rs`, which uses them): HTML escaping,
//! numbers as text, an SVG chart made fit to inline, and the first rows of a CSV file.

use crate::error::{Error, Result};
use std::path::Path;

/// `s` with the five HTML special characters escaped (`&`, `<`, `>`, `"`, `'`): safe as
/// element text and as a quoted attribute value.
///
/// ```
/// assert_eq!(jkrdem::report::html::escape("a<b & \"c\""), "a&lt;b &amp; &quot;c&quot;");
/// ```
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            _ => out.push(c),
        }
    }
    out
}

/// A number with four significant digits: plain between 1e-3 and 1e5, else in
/// exponent form; "n/a" for a value that is not finite.
///
/// ```
/// use jkrdem::report::html::num;
/// assert_eq!(num(0.20029), "0.2003");
/// assert_eq!(num(6.6748e-5), "6.675e-5");
/// assert_eq!(num(4.0), "4");
/// ```
pub fn num(x: f64) -> String {
    if !x.is_finite() {
        return "n/a".into();
    }
    let a = x.abs();
    if a == 0.0 {
        return "0".into();
    }
    if (1e-3..1e5).contains(&a) {
        let decimals = (3 - a.log10().floor() as i32).max(0) as usize;
        let s = format!("{x:.decimals$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        let s = format!("{x:.3e}");
        match s.split_once('e') {
            Some((m, e)) if m.contains('.') => format!("{}e{e}", m.trim_end_matches('0').trim_end_matches('.')),
            _ => s,
        }
    }
}

/// The SVG document `text` (a chart this crate wrote) as an element to inline in HTML:
/// from its `<svg` tag on (the provenance comment before it dropped), without the
/// namespace attributes (HTML needs none, and they are the only URLs in it), scaled to
/// the page width. `None` when it holds no `<svg` element or holds a script.
pub fn inline_svg(text: &str, label: &str) -> Option<String> {
    let start = text.find("<svg")?;
    let body = text[start..].trim_end();
    if body.to_ascii_lowercase().contains("<script") || !body.ends_with("</svg>") {
        return None;
    }
    let body = body.replacen(" xmlns=\"http://www.w3.org/2000/svg\"", "", 1).replacen(
        " xmlns:xlink=\"http://www.w3.org/1999/xlink\"",
        "",
        1,
    );
    Some(format!("<svg role=\"img\" aria-label=\"{}\"{}", escape(label), &body[4..]))
}

/// The first rows of a CSV file: its header, up to `rows` data rows, and the number of
/// data rows in all (`#` lines are comments: the provenance).
pub struct CsvHead {
    /// Column names.
    pub header: Vec<String>,
    /// The first data rows.
    pub rows: Vec<Vec<String>>,
    /// Data rows in the file.
    pub total: usize,
}

/// Read the header and the first `rows` data rows of the CSV file at `path`.
pub fn csv_head(path: &Path, rows: usize) -> Result<CsvHead> {
    let err = |e: csv::Error| Error::Report(format!("cannot read {}: {e}", path.display()));
    let mut r = csv::ReaderBuilder::new().comment(Some(b'#')).flexible(true).from_path(path).map_err(err)?;
    let header = r.headers().map_err(err)?.iter().map(String::from).collect();
    let (mut first, mut total) = (Vec::new(), 0);
    for rec in r.records() {
        let rec = rec.map_err(err)?;
        if first.len() < rows {
            first.push(rec.iter().map(String::from).collect());
        }
        total += 1;
    }
    Ok(CsvHead { header, rows: first, total })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_read_as_numbers() {
        assert_eq!(num(0.05196762861759518), "0.05197");
        assert_eq!(num(1234.5678), "1235");
        assert_eq!(num(-2.5e7), "-2.5e7");
        assert_eq!(num(f64::NAN), "n/a");
        assert_eq!(num(0.0), "0");
    }

    #[test]
    fn svg_is_inlined_without_urls_or_comment() {
        let svg = "<!-- provenance: {} -->\n<svg width=\"10\" xmlns=\"http://www.w3.org/2000/svg\">\n<text>a</text>\n</svg>\n";
        let s = inline_svg(svg, "a \"chart\"").unwrap();
        assert!(s.starts_with("<svg role=\"img\" aria-label=\"a &quot;chart&quot;\" width=\"10\">"), "{s}");
        assert!(!s.contains("http") && !s.contains("provenance"), "{s}");
        assert!(inline_svg("<svg><script>x</script></svg>", "x").is_none());
        assert!(inline_svg("no chart", "x").is_none());
    }
}
