//! `report.html`: one self-contained page (SVGs and CSS inline; no script, font or image from
//! anywhere else) that prints on A4 without splitting a figure. Every number in its tables
//! carries the file and JSON pointer it comes from (`data-src`, `data-key`), so a test can check
//! each against the result files at the printed precision.

use std::fmt::Write as _;

/// Escapes text for HTML.
pub fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A table cell holding the number at `key` of `src`, printed with `decimals` decimals
/// (`None`: in scientific notation with 3 significant digits).
pub fn num_cell(src: &str, key: &str, v: f64, decimals: Option<usize>) -> String {
    let text = match decimals {
        _ if !v.is_finite() => "∞".to_string(),
        Some(d) => format!("{v:.d$}"),
        None => format!("{v:.2e}"),
    };
    format!(
        "<td class=\"num\" data-src=\"{}\" data-key=\"{}\">{}</td>",
        esc(src),
        esc(key),
        text
    )
}

/// A table cell holding the number at `key` of `src` at full precision (the shortest decimal
/// that reads back to the same value), for inputs such as σ, span and speed.
pub fn exact_cell(src: &str, key: &str, v: f64) -> String {
    format!(
        "<td class=\"num\" data-src=\"{}\" data-key=\"{}\">{v}</td>",
        esc(src),
        esc(key)
    )
}

/// A number inside a sentence or a cell, with its source, printed with `decimals` decimals.
pub(crate) fn num_span(src: &str, key: &str, v: f64, decimals: usize) -> String {
    format!(
        "<span data-src=\"{}\" data-key=\"{}\">{v:.decimals$}</span>",
        esc(src),
        esc(key)
    )
}

/// A number inside a sentence, with its source, in scientific notation with 3 significant
/// digits.
pub(crate) fn sci_span(src: &str, key: &str, v: f64) -> String {
    format!(
        "<span data-src=\"{}\" data-key=\"{}\">{v:.2e}</span>",
        esc(src),
        esc(key)
    )
}

/// One figure with its caption.
pub struct Figure {
    /// File name of the SVG in the folder.
    pub file: String,
    /// The SVG text.
    pub svg: String,
    /// One sentence on how to read it.
    pub caption: String,
}

/// The page's parts, each already rendered as HTML.
pub struct Page {
    /// Study name.
    pub study: String,
    /// Tool version, seed, date and folder in one line.
    pub provenance: String,
    /// Sections of HTML (headings, tables, paragraphs), in order.
    pub sections: Vec<String>,
    /// The figures.
    pub figures: Vec<Figure>,
    /// The resolved study file.
    pub study_toml: Option<String>,
}

const CSS: &str = "
body { font-family: sans-serif; max-width: 1040px; margin: 1.5em auto; padding: 0 1em; color: #111; line-height: 1.4; }
h1 { font-size: 1.6em; margin-bottom: 0.2em; }
h2 { font-size: 1.25em; margin-top: 1.6em; border-bottom: 1px solid #ccc; }
.prov { color: #555; font-size: 0.9em; }
table { border-collapse: collapse; margin: 0.6em 0; font-size: 0.9em; break-inside: avoid; page-break-inside: avoid; }
th, td { border: 1px solid #ccc; padding: 0.2em 0.5em; }
th { background: #f2f2f2; text-align: left; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
.answer { font-size: 1.15em; background: #eef4ff; border: 1px solid #b8cdf0; padding: 0.6em 1em; }
section.study { border: 1px solid #b8cdf0; background: #f7faff; padding: 0 1em 0.4em; margin-top: 1em; }
section.study h2 { margin-top: 0.5em; }
section.study h3 { font-size: 1.05em; margin: 0.8em 0 0.2em; }
section.study table { width: 100%; }
section.study th { width: 9em; }
section.study table.limits th { width: auto; }
table.limits col.key { width: 14em; }
table.limits col.value { width: 5em; }
ul.limitations { font-size: 0.95em; padding-left: 1.4em; }
ul.limitations li { margin: 0.25em 0; }
figure { margin: 1.2em 0; break-inside: avoid; page-break-inside: avoid; }
figure svg { width: 100%; height: auto; display: block; }
figcaption { font-size: 0.9em; color: #333; margin-top: 0.3em; }
pre { background: #f7f7f7; padding: 0.6em; font-size: 0.8em; overflow-x: auto; white-space: pre-wrap; }
@page { size: A4; margin: 15mm; }
@media print { body { max-width: none; margin: 0; } h2 { break-after: avoid; } }
";

impl Page {
    /// The whole page.
    pub fn render(&self) -> String {
        let mut h = String::new();
        let _ = write!(
            h,
            "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
             <title>ocrtol report: {0}</title>\n<style>{CSS}</style>\n</head>\n<body>\n\
             <h1>ocrtol report: {0}</h1>\n<p class=\"prov\">{1}</p>\n",
            esc(&self.study),
            self.provenance
        );
        for s in &self.sections {
            h.push_str(s);
            h.push('\n');
        }
        if !self.figures.is_empty() {
            h.push_str("<h2>Figures</h2>\n");
        }
        for f in &self.figures {
            let _ = write!(
                h,
                "<figure id=\"{}\">\n{}\n<figcaption>{}</figcaption>\n</figure>\n",
                esc(f.file.trim_end_matches(".svg")),
                strip_xml_decl(&f.svg),
                esc(&f.caption)
            );
        }
        if let Some(t) = &self.study_toml {
            let _ = write!(
                h,
                "<h2>Study parameters (study.resolved.toml)</h2>\n<p>Every key with the value used, \
                 defaults written out, SI-style units in the key names.</p>\n<pre>{}</pre>\n",
                esc(t)
            );
        }
        h.push_str("</body>\n</html>\n");
        h
    }
}

fn strip_xml_decl(svg: &str) -> &str {
    match svg.find("<svg") {
        Some(i) => &svg[i..],
        None => svg,
    }
}

/// Today's date (UTC) as YYYY-MM-DD, from the system clock.
pub fn today() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs())
        .unwrap_or(0);
    let days = (secs / 86_400) as i64;
    // civil-from-days (H. Hinnant's algorithm)
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!("{y:04}-{m:02}-{d:02}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells_carry_their_source_and_precision() {
        let c = num_cell("tolerance.json", "/sigma_star_mm", 11.565949, Some(3));
        assert_eq!(
            c,
            "<td class=\"num\" data-src=\"tolerance.json\" data-key=\"/sigma_star_mm\">11.566</td>"
        );
        assert!(num_cell("a", "/b", 0.0046, None).contains(">4.60e-3<"));
        assert!(esc("<a & b>") == "&lt;a &amp; b&gt;");
    }

    #[test]
    fn date_is_well_formed() {
        let d = today();
        assert_eq!(d.len(), 10);
        assert!(d.starts_with("20") && &d[4..5] == "-" && &d[7..8] == "-");
    }
}
