//! The studies of a span study's layouts as study files of their own: every grid point, every
//! case and every root of the design chart, each named after its parameters, so `tolerance`,
//! `montecarlo`, `asbuilt` and `check` run on a chosen layout as it was evaluated.

use super::{Case, Row, SpanStudy, layout_study};
use crate::model::ModelError;
use crate::study::Study;
use crate::study::spans::SpansSettings;

/// One layout as a study file: its file name and the study.
#[derive(Debug, Clone, PartialEq)]
pub struct LayoutFile {
    /// File name, e.g. `span-8m-130kmh.toml` or `span-8m-vmax-133.5kmh-sigma-10mm.toml`.
    pub file: String,
    /// The generated study (the layout rule applied, `[spans]` removed).
    pub study: Study,
    /// What it is, in words (the file's first comment).
    pub what: String,
}

/// A number for a file name: at most three decimals, trailing zeros dropped.
fn num(v: f64) -> String {
    crate::units::trimmed(v, 3)
}

/// A study key for a file name: letters, digits and `.`, everything else `_`.
fn key(k: &str) -> String {
    k.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '.' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// The case's span and further keys for a file name, each value exactly as given (`0.0002`,
/// not rounded: two values of a key must never share a name).
fn stem(c: &Case) -> String {
    let mut s = format!("span-{}m", c.span_m);
    for (k, v) in &c.set {
        s.push_str(&format!("-{}-{v}", key(k)));
    }
    s
}

/// The study of one row, named `file` and described by `what`.
fn file_of(
    base: &Study,
    spans: &SpansSettings,
    r: &Row,
    file: String,
    what: String,
) -> Result<LayoutFile, ModelError> {
    let (mut study, _) = layout_study(base, spans, &r.case)?;
    // a study name holds letters, digits, `-` and `_` only
    let name = format!("{}-{}", base.name, file.trim_end_matches(".toml")).replace('.', "_");
    study.name = name.chars().take(crate::study::MAX_NAME_LEN).collect();
    study.description = what.clone();
    Ok(LayoutFile { file, study, what })
}

/// Every layout of `r` as a study file: the table's layouts (each distinct file once) and the
/// design chart's roots. The refinement's layouts (counts held fixed) are left out.
pub fn layout_files(
    base: &Study,
    spans: &SpansSettings,
    r: &SpanStudy,
) -> Result<Vec<LayoutFile>, ModelError> {
    let mut out: Vec<LayoutFile> = Vec::new();
    for row in r.layouts.iter().filter(|r| r.case.fixed_counts.is_none()) {
        let c = &row.case;
        let file = format!("{}-{}kmh.toml", stem(c), c.speed_kmh);
        if out.iter().any(|f| f.file == file) {
            continue; // the same layout again (a case equal to a grid point)
        }
        // the case without its origin (`(spans.span_m)` would credit every value to the span)
        let words = c.describe();
        let words = words.rsplit_once(" (").map_or(words.as_str(), |w| w.0);
        let what = format!(
            "Layout of span study {}: {words} (the layout rule of `ocrtol spans`)",
            base.name
        );
        out.push(file_of(base, spans, row, file, what)?);
    }
    for e in r.chart.iter().flat_map(|c| &c.entries) {
        let (Some(row), Some(v)) = (&e.root, e.v_max_kmh) else {
            continue;
        };
        let sigma = num(e.achievable_sigma_m * 1e3);
        let file = format!(
            "{}-vmax-{}kmh-sigma-{sigma}mm.toml",
            stem(&row.case),
            num(v)
        );
        let what = format!(
            "Design-chart root of span study {}: the highest speed {} km/h at which σ* ≥ \
             {sigma} mm with spans of {} m",
            base.name,
            num(v),
            num(row.case.span_m)
        );
        out.push(file_of(base, spans, row, file, what)?);
    }
    debug_assert!(
        out.iter()
            .enumerate()
            .all(|(i, f)| out[..i].iter().all(|g| g.file != f.file)),
        "two layouts share a file name"
    );
    Ok(out)
}
