//! The parts of the tolerance section that belong to a structured error model (issue 22): what to
//! specify (±T_abs, ±T_adj, per class), the frontier over the long-wave ratios (frontier.svg and
//! its table) and the allocation between support classes.

use std::fmt::Write as _;

use super::{ReportError, fig_err};
use crate::errors::Specification;
use crate::report::frontier_figure;
use crate::report::html::{Figure, esc, num_span};
use crate::results::tolerance::ToleranceFile;
use crate::tolerance::allocation::Allocation;
use crate::tolerance::expected::ExpectedFailures;
use crate::tolerance::frontier::Frontier;

const SRC: &str = "tolerance.json";

/// The error model and its specification, the frontier table and the allocation (empty for
/// independent errors without them).
pub(super) fn section(f: &ToleranceFile) -> String {
    let d = &f.design;
    let mut h = String::new();
    if let Some(s) = d
        .specification
        .as_ref()
        .filter(|_| crate::errors::is_structured(&d.error_model))
    {
        specification(&d.error_model, s, &mut h);
    }
    if let Some(fr) = &f.frontier {
        frontier_table(fr, &mut h);
    }
    if let Some(a) = &f.allocation {
        allocation_table(a, &mut h);
    }
    if let Some(e) = &f.expected_failures {
        expected_table(e, &mut h);
    }
    h
}

fn expected_table(e: &ExpectedFailures, h: &mut String) {
    let _ = writeln!(
        h,
        "<h3>Sections expected to fail with the errors fitted from surveys</h3>\n<p>A Monte Carlo \
         of {} samples at the fitted σ = {} mm (from {} surveys) and one under each of {} \
         resampled fits; the range joins the 95 % Clopper–Pearson interval and the resampled \
         fractions.</p>",
        e.samples,
        crate::units::short(e.sigma_mm),
        e.surveys,
        e.resampled_fits.len()
    );
    h.push_str(
        "<table>\n<tr><th>limit</th><th>admissible [-]</th><th>expected to fail [-]</th>\
         <th>95 % interval [-]</th><th>with the fit's uncertainty [-]</th></tr>\n",
    );
    for c in &e.criteria {
        let _ = writeln!(
            h,
            "<tr><td><code>{}</code></td><td>{}</td><td>{:.4}</td><td>{:.4}–{:.4}</td>\
             <td>{:.4}–{:.4}</td></tr>",
            esc(&c.key),
            c.limit,
            c.estimate,
            c.interval.0,
            c.interval.1,
            c.range.0,
            c.range.1
        );
    }
    h.push_str("</table>\n");
}

fn specification(model: &str, s: &Specification, h: &mut String) {
    let _ = writeln!(
        h,
        "<p class=\"answer\">Error model: {}. Specify <b>± {} mm</b> from the design height and \
         <b>± {} mm</b> between adjacent supports (k = {} × the largest std of each: {} mm and \
         {} mm, the latter across a {} m span; next to the two fixed end supports the difference is the \
         support's own offset, held to the ± T_abs above); long-wave std r·σ* = {} mm.</p>",
        esc(model),
        num_span(
            SRC,
            "/specification/tolerance_abs_mm",
            s.tolerance_abs_mm,
            1
        ),
        num_span(
            SRC,
            "/specification/tolerance_adj_mm",
            s.tolerance_adj_mm,
            1
        ),
        s.k,
        num_span(SRC, "/specification/absolute_std_mm", s.absolute_std_mm, 3),
        num_span(SRC, "/specification/adjacent_std_mm", s.adjacent_std_mm, 3),
        crate::units::short(s.adjacent_span_m),
        num_span(
            SRC,
            "/specification/long_wave_sigma_mm",
            s.long_wave_sigma_mm,
            3
        ),
    );
    if s.classes.is_empty() {
        return;
    }
    let rows = s.classes.iter().map(|c| {
        (
            c.name.as_str(),
            c.supports,
            c.sigma_ratio,
            c.std_mm,
            c.tolerance_mm,
        )
    });
    class_table("/specification/classes", "std_mm", "std [mm]", rows, h);
}

/// A table of classes: name, supports, ρ, a std or σ (`value`) and ±tolerance, each number read
/// from tolerance.json at `path`/i/….
fn class_table<'a>(
    path: &str,
    value: &str,
    head: &str,
    rows: impl Iterator<Item = (&'a str, usize, f64, f64, f64)>,
    h: &mut String,
) {
    let _ = writeln!(
        h,
        "<table>\n<tr><th>class</th><th>supports</th><th>ρ [-]</th><th>{head}</th>\
         <th>± tolerance [mm]</th></tr>"
    );
    for (i, (name, supports, ratio, v, tol)) in rows.enumerate() {
        let p = |k: &str| format!("{path}/{i}/{k}");
        let _ = writeln!(
            h,
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            esc(name),
            supports,
            num_span(SRC, &p("sigma_ratio"), ratio, 3),
            num_span(SRC, &p(value), v, 3),
            num_span(SRC, &p("tolerance_mm"), tol, 1),
        );
    }
    h.push_str("</table>\n");
}

fn frontier_table(f: &Frontier, h: &mut String) {
    let _ = writeln!(
        h,
        "<h3>Frontier over the long-wave ratio</h3>\n<p>σ* along each ray δ = σ·(z + r·L z′), \
         ℓ = {} m, on the same samples (frontier.csv; figure below).</p>",
        crate::units::short(f.correlation_length_m)
    );
    h.push_str(
        "<table>\n<tr><th>r [-]</th><th>short-wave σ* [mm]</th><th>long-wave r·σ* [mm]</th>\
         <th>± T_abs [mm]</th><th>± T_adj [mm]</th><th>active limit</th></tr>\n",
    );
    for (i, p) in f.points.iter().enumerate() {
        let cell = |k: &str, v: Option<f64>, dec: usize| {
            v.map_or("–".to_string(), |x| {
                num_span(SRC, &format!("/frontier/points/{i}/{k}"), x, dec)
            })
        };
        let _ = writeln!(
            h,
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            crate::units::short(p.ratio),
            cell("sigma_mm", p.sigma_mm, 3),
            cell("long_wave_sigma_mm", p.long_wave_sigma_mm, 3),
            cell("tolerance_abs_mm", p.tolerance_abs_mm, 1),
            cell("tolerance_adj_mm", p.tolerance_adj_mm, 1),
            esc(p
                .active_limit
                .as_deref()
                .or(p.no_answer.as_deref())
                .unwrap_or("")),
        );
    }
    h.push_str("</table>\n");
}

fn allocation_table(a: &Allocation, h: &mut String) {
    let _ = writeln!(
        h,
        "<h3>Allocation between support classes</h3>\n<p>Maximising Σ n_c·ln σ_c ({}) over the \
         class ratios ({}, {} exact σ*): σ* = {} mm against one common σ* = {} mm; the geometric \
         mean of the supports' tolerances is {} % wider. Confirmation with seed {}: {}.</p>",
        esc(&a.objective),
        esc(&a.search),
        a.evaluations,
        num_span(SRC, "/allocation/sigma_star_mm", a.sigma_star_mm, 3),
        num_span(SRC, "/allocation/common_sigma_mm", a.common_sigma_mm, 3),
        format_args!("{:+.1}", a.geometric_mean_gain * 100.0),
        a.confirmation.seed,
        a.confirmation
            .criteria
            .iter()
            .map(|c| format!("{} {:.4} (limit {})", esc(&c.name), c.estimate, c.limit))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let rows = a.classes.iter().map(|c| {
        (
            c.name.as_str(),
            c.supports,
            c.sigma_ratio,
            c.sigma_mm,
            c.tolerance_mm,
        )
    });
    class_table("/allocation/classes", "sigma_mm", "σ_c [mm]", rows, h);
    if a.at_bound {
        h.push_str(
            "<p>A ratio sits at its bound (<code>errors.allocation.max_ratio</code>): the limits \
             would allow more, and the gain is set by the bound.</p>\n",
        );
    }
}

/// frontier.svg, when the run has a frontier with an admissible ray.
pub(super) fn figure(f: &ToleranceFile, study: &str) -> Result<Option<Figure>, ReportError> {
    let Some(fr) = &f.frontier else {
        return Ok(None);
    };
    let file = "frontier.svg";
    let title = format!("{study}: admissible short- and long-wave errors");
    let Some(svg) = frontier_figure::frontier(fr, &title).map_err(fig_err(file))? else {
        return Ok(None);
    };
    Ok(Some(Figure {
        file: file.into(),
        svg,
        caption: "Each dashed ray from the origin is one ratio r of long-wave to short-wave std; \
                  its errors are admissible up to the red point (σ*, r·σ*), so the green region \
                  is what an installation may have. The grey arc is the paper's ±3 cm read as \
                  ±k × the absolute std."
            .into(),
    }))
}
