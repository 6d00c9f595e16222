//! The report page of a results folder: its sections and figures, from the typed results
//! alone (no physics, no files). One module per kind of result.

mod design_chart;
mod error_structure;
mod limitations;
mod montecarlo;
mod multifidelity;
mod section;
mod spans;
mod study_box;
mod tolerance;

use std::path::Path;

use super::html::{Figure, Page, esc, today};
use super::inputs::{InputError, Results};
use crate::results::ResultHeader;

/// Why the page could not be made.
#[derive(Debug, thiserror::Error)]
pub(crate) enum ReportError {
    /// A file of the folder cannot be used.
    #[error(transparent)]
    Input(#[from] InputError),
    /// A figure could not be drawn.
    #[error("figure {file}: {why}")]
    Figure {
        /// The SVG file.
        file: String,
        /// What went wrong.
        why: String,
    },
}

fn fig_err(file: &str) -> impl Fn(String) -> ReportError + '_ {
    move |why| ReportError::Figure {
        file: file.into(),
        why,
    }
}

/// The page of `r`, the results of the folder `dir` (named on the page): the study box and the
/// assumptions, the tolerance, Monte Carlo and span sections, then the figures.
pub(crate) fn page(r: &Results, dir: &Path) -> Result<Page, ReportError> {
    let mut sections = vec![study_box::section(r), limitations::section()];
    if let Some(t) = &r.tol {
        sections.push(tolerance::section(&t.file));
    }
    if let Some(m) = &r.mc {
        sections.push(montecarlo::section(&m.summary));
    }
    if let Some(s) = &r.spans {
        sections.push(spans::section(s));
    }
    Ok(Page {
        study: study(r).to_string(),
        provenance: format!(
            "ocrtol {} · {} · report written {} · folder {}",
            esc(tool_version(r)),
            seed(r),
            today(),
            esc(&dir.display().to_string())
        ),
        sections,
        figures: figures(r)?,
        study_toml: r.study_toml.clone(),
    })
}

/// Every figure, in the page's order.
fn figures(r: &Results) -> Result<Vec<Figure>, ReportError> {
    let mut figs = Vec::new();
    let mut window_m = None;
    if let Some(nf) = &r.nominal_force {
        let (fig, window) = section::nominal_force(nf, study(r))?;
        figs.push(fig);
        window_m = Some(window);
    }
    if let Some((prof, ex)) = &r.profiles {
        figs.push(section::profiles(prof, ex, window_m)?);
    }
    if let Some(m) = &r.mc {
        montecarlo::figures(m, r.study.as_ref().map(|s| &s.limits), &mut figs)?;
    }
    if let Some(t) = &r.tol
        && let Some(curves) = &t.curves
    {
        tolerance::figures(&t.file.design, curves, t.thresholds.as_ref(), &mut figs)?;
    }
    if let Some(t) = &r.tol
        && let Some(fig) = error_structure::figure(&t.file, study(r))?
    {
        figs.push(fig);
    }
    if let Some(t) = &r.tol
        && let Some(m) = &t.file.multifidelity
        && let Some(fig) = multifidelity::figure(m, study(r))?
    {
        figs.push(fig);
    }
    if let Some(s) = &r.spans {
        spans::figures(s, &mut figs)?;
    }
    if let Some(sens) = &r.sensitivity {
        figs.push(section::sensitivity(sens)?);
    }
    Ok(figs)
}

/// The header that names the results: of the Monte Carlo, else the tolerance, else the span
/// study.
fn header(r: &Results) -> Option<&ResultHeader> {
    let mc = r.mc.as_ref().map(|m| &m.summary.header);
    let tol = r.tol.as_ref().map(|t| &t.file.header);
    mc.or(tol).or(r.spans.as_ref().map(|s| &s.header))
}

fn study(r: &Results) -> &str {
    header(r).map_or("", |h| h.study.as_str())
}

fn tool_version(r: &Results) -> &str {
    header(r).map_or("", |h| h.tool_version.as_str())
}

/// The master seed: of the tolerance, else the Monte Carlo, else the span study.
fn seed(r: &Results) -> String {
    let tol = r.tol.as_ref().map(|t| t.file.design.seed);
    let mc = r.mc.as_ref().map(|m| m.summary.seed);
    let spans = r.spans.as_ref().map(|s| s.seed);
    tol.or(mc)
        .or(spans)
        .map_or(String::new(), |s| format!("seed {s}"))
}
