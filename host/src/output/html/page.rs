//! The pieces of the report's HTML: escaping, numbers that carry where they come from, tables,
//! sections, and the style sheet (screen and A4 print).

use std::fmt::Write as _;

/// Where a number in the report comes from: a JSON file of the run and a JSON pointer
/// (RFC 6901) into it. The test of the report reads each marked number back from the file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Source {
    /// `summary.json` of the Monte Carlo.
    Summary,
    /// The machine file, as JSON (`machine.toml` of the run).
    Machine,
    /// `calibration.json` of `hexcal calibrate`.
    Calibration,
    /// `verification.json` of `hexcal verify`.
    Verification,
    /// `simultaneous/calibration.json` of `hexcal calibrate --method both`.
    Simultaneous,
    /// `methods.csv` of `hexcal calibrate --method both`, read as an array of rows, each an
    /// object of its columns (the pointer `/k/difference` is row k's difference).
    Methods,
}

impl Source {
    fn name(self) -> &'static str {
        match self {
            Self::Summary => "summary",
            Self::Machine => "machine",
            Self::Calibration => "calibration",
            Self::Verification => "verification",
            Self::Simultaneous => "simultaneous",
            Self::Methods => "methods",
        }
    }
}

/// `&`, `<`, `>` and `"` escaped for text and attribute values.
#[must_use]
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            _ => out.push(c),
        }
    }
    out
}

/// One table cell of a number: `value × scale` with `digits` decimals, marked with its source
/// and pointer (and the scale and digits, so the test can format it the same way). NaN or
/// infinite values show as "—".
#[must_use]
pub fn number(source: Source, pointer: &str, value: f64, scale: f64, digits: usize) -> String {
    let shown = if value.is_finite() { format!("{:.*}", digits, value * scale) } else { "—".into() };
    format!(
        "<td class=\"n\" data-src=\"{}\" data-key=\"{}\" data-scale=\"{scale:e}\" data-digits=\"{digits}\">{shown}</td>",
        source.name(),
        escape(pointer)
    )
}

/// One table cell of a number rounded as GUM 7.2.6 asks: `value × scale` to `decimals`
/// decimals, negative for tens, hundreds … ([`crate::output::rounding::fixed`]), marked as
/// [`number`] marks its cells (the digits attribute may then be negative).
#[must_use]
pub fn rounded(source: Source, pointer: &str, value: f64, scale: f64, decimals: i32) -> String {
    let shown = if value.is_finite() { crate::output::rounding::fixed(value * scale, decimals) } else { "—".into() };
    format!(
        "<td class=\"n\" data-src=\"{}\" data-key=\"{}\" data-scale=\"{scale:e}\" data-digits=\"{decimals}\">{shown}</td>",
        source.name(),
        escape(pointer)
    )
}

/// A plain text cell.
#[must_use]
pub fn text(s: &str) -> String {
    format!("<td>{}</td>", escape(s))
}

/// A table: caption, header cells, and rows of ready cells (from [`number`] and [`text`]).
#[must_use]
pub fn table(caption: &str, head: &[&str], rows: &[Vec<String>]) -> String {
    let mut out = format!("<table>\n<caption>{}</caption>\n<thead><tr>", escape(caption));
    for h in head {
        let _ = write!(out, "<th>{}</th>", escape(h));
    }
    out.push_str("</tr></thead>\n<tbody>\n");
    for row in rows {
        out.push_str("<tr>");
        for cell in row {
            out.push_str(cell);
        }
        out.push_str("</tr>\n");
    }
    out.push_str("</tbody>\n</table>\n");
    out
}

/// A section with its id and heading around `body` (HTML).
#[must_use]
pub fn section(id: &str, title: &str, body: &str) -> String {
    format!("<section id=\"{id}\">\n<h2>{}</h2>\n{body}</section>\n", escape(title))
}

/// A paragraph of plain text.
#[must_use]
pub fn para(s: &str) -> String {
    format!("<p>{}</p>\n", escape(s))
}

/// A figure: an inline SVG document with its caption.
#[must_use]
pub fn figure(name: &str, svg: &str, caption: &str) -> String {
    // The SVG's own XML declaration, if any, has no place inside HTML.
    let body = svg.trim_start().strip_prefix("<?xml").map_or(svg, |rest| rest.split_once("?>").map_or(svg, |(_, b)| b));
    format!(
        "<figure data-plot=\"{}\">\n{}\n<figcaption>{}</figcaption>\n</figure>\n",
        escape(name),
        body.trim(),
        escape(caption)
    )
}

/// The style sheet: a readable screen page, and A4 print with page breaks between sections,
/// headers repeated on every page and rows that do not split.
pub const STYLE: &str = r"
section#certificate { break-after: page; }
.missing { color: #a00; font-weight: bold; }
.from { color: #555; font-size: 0.9em; }
table.signature { width: 100%; margin-top: 2em; }
table.interval { margin: 0; border: none; }
table.interval td { border: none; padding: 0 0.3em; }
table.signature td { border: none; vertical-align: top; width: 33%; }
body { font-family: 'DejaVu Sans', Arial, sans-serif; font-size: 10.5pt; color: #111; max-width: 1100px; margin: 2em auto; padding: 0 1em; }
h1 { font-size: 18pt; margin-bottom: 0.2em; }
h2 { font-size: 14pt; border-bottom: 1px solid #888; padding-bottom: 0.2em; margin-top: 1.6em; }
h3 { font-size: 11.5pt; margin-top: 1.2em; }
table { border-collapse: collapse; margin: 0.8em 0; font-size: 9pt; }
caption { text-align: left; font-weight: bold; padding-bottom: 0.3em; }
th, td { border: 1px solid #bbb; padding: 2px 6px; }
th { background: #eee; }
td.n { text-align: right; font-variant-numeric: tabular-nums; }
figure { margin: 1em 0; }
figure svg { max-width: 100%; height: auto; }
figcaption { font-size: 9pt; color: #333; }
pre { font-size: 8pt; background: #f6f6f6; padding: 0.6em; white-space: pre-wrap; }
.meta td { border: none; padding: 1px 8px 1px 0; }
@media print {
  @page { size: A4; margin: 14mm 12mm; }
  body { max-width: none; margin: 0; padding: 0; font-size: 9.5pt; }
  section { break-before: page; }
  section#summary { break-before: auto; }
  h2, h3 { break-after: avoid; }
  tr, figure { break-inside: avoid; }
  thead { display: table-header-group; }
  figure svg { max-height: 235mm; }
}
";
