//! The span-study part of the page: one row per layout and the optimum (spans.json), and σ*
//! with the nominal std against span length and against speed.

use std::fmt::Write as _;

use super::ReportError;
use crate::layout::Source;
use crate::report::figures;
use crate::report::html::{Figure, esc, exact_cell, num_cell, num_span};
use crate::report::inputs::InputError;
use crate::results::spans::{BestReport, LayoutReport, SpansReport};

const SRC: &str = "spans.json";

/// The table of layouts and the sentence on the optimum.
pub(super) fn section(s: &SpansReport) -> String {
    let mut h = String::from(
        "<h2>Span layouts and speeds</h2>\n<p>One row per layout of the study's <code>[spans]</code> \
         table: the nominal window std and the exact σ* with its tolerance and active limit.</p>\n\
         <table>\n<tr><th>span [m]</th><th>speed [km/h]</th><th>supports</th><th>section [m]</th>\
         <th>nominal std [N]</th><th>nominal max [N]</th><th>σ* [mm]</th><th>± T [mm]</th>\
         <th>active limit</th></tr>\n",
    );
    for (i, l) in s.layouts.iter().enumerate() {
        layout_row(i, l, &mut h);
    }
    h.push_str("</table>\n");
    h.push_str(&super::design_chart::section(s));
    if let Some(b) = &s.best {
        if s.layouts.iter().any(|l| l.sigma_star_mm.is_some()) {
            optimum(b, &mut h);
        } else {
            h.push_str(
                "<p>No layout has an admissible σ at this sample count (see the reasons in the \
                 table), so there is no optimum.</p>\n",
            );
        }
    }
    h
}

fn layout_row(i: usize, l: &LayoutReport, h: &mut String) {
    let k = |f: &str| format!("/layouts/{i}/{f}");
    let star = match l.sigma_star_mm {
        Some(v) => num_cell(SRC, &k("sigma_star_mm"), v, Some(3)),
        None => "<td>–</td>".into(),
    };
    let t = match l.tolerance_mm {
        Some(v) => num_cell(SRC, &k("tolerance_mm"), v, Some(1)),
        None => "<td>–</td>".into(),
    };
    let active = l
        .active_limit
        .as_deref()
        .map(|a| format!("<code>{}</code>", esc(a)))
        .or_else(|| l.no_answer.as_deref().map(esc))
        .unwrap_or_default();
    let _ = writeln!(
        h,
        "<tr>{}{}{}{}{}{}{star}{t}<td>{active}</td></tr>",
        exact_cell(SRC, &k("span_m"), l.span_m),
        exact_cell(SRC, &k("speed_kmh"), l.speed_kmh),
        num_cell(SRC, &k("n_supports"), l.n_supports as f64, Some(0)),
        exact_cell(SRC, &k("section_m"), l.section_m),
        num_cell(SRC, &k("nominal/std"), l.nominal.std, Some(3)),
        num_cell(SRC, &k("nominal/max"), l.nominal.max, Some(2)),
    );
}

fn optimum(b: &BestReport, h: &mut String) {
    let edge = if b.at_grid_edge {
        " The best grid point lies at an end of the searched range: the objective still \
         improves towards it, so the optimum may lie beyond; widen the range."
    } else {
        ""
    };
    let _ = writeln!(
        h,
        "<p>{} ({}) over {}: {} = {} with σ* = {} mm.{edge} {}</p>",
        capitalised(best_label(b)),
        esc(b.objective.as_str()),
        esc(&b.parameter),
        esc(&b.parameter),
        num_span(SRC, "/best/value", b.value, 3),
        b.layout.sigma_star_mm.map_or_else(
            || "–".into(),
            |v| num_span(SRC, "/best/layout/sigma_star_mm", v, 3)
        ),
        esc(&b.note)
    );
}

/// One figure per varied quantity: which of (span, speed) varies, the word the optimised
/// parameter's name holds when it is that quantity, file, x axis, title (`{}`: the value held
/// fixed) and caption.
const LINES: [(usize, &str, &str, &str, &str, &str); 2] = [
    (
        0,
        "span",
        "spans_length.svg",
        "regular span length L [m]",
        "σ* and nominal window std against span length at {} km/h",
        "Top: the largest admissible σ of the support errors for each regular span length \
         (higher is more tolerant), with the best point in red (the legend says whether a \
         refinement found it or it is the best grid point); bottom: the nominal \
         section's window std.",
    ),
    (
        1,
        "speed",
        "spans_speed.svg",
        "speed [km/h]",
        "σ* and nominal window std against speed with {} m spans",
        "Top: the largest admissible σ at each speed; bottom: the nominal window std: how \
         much installation tolerance a slower or faster service gives or costs.",
    ),
];

/// What the marked point is: the argmin optimum only where a refinement ran and found it;
/// otherwise the best grid point, and why it was not refined.
fn best_label(b: &BestReport) -> &'static str {
    label_of(b.evaluations, b.source, b.at_grid_edge)
}

/// [`best_label`] of a refinement of `evaluations` whose best point is from `source`, the best
/// grid point at an end of its grid line or not.
fn label_of(evaluations: usize, source: Source, at_grid_edge: bool) -> &'static str {
    match (evaluations, source) {
        (0, _) if at_grid_edge => "best grid point (end of range: not refined)",
        (0, _) => "best grid point (not refined)",
        (_, Source::Refinement) => "optimum (argmin)",
        (_, Source::Grid) => "best grid point (the refinement found none better)",
    }
}

fn capitalised(s: &str) -> String {
    let mut c = s.chars();
    c.next()
        .map_or_else(String::new, |f| f.to_uppercase().chain(c).collect())
}

/// The most common value of `v` (the first of equally common ones).
fn mode(v: &[f64]) -> Option<f64> {
    let mut best: Option<(f64, usize)> = None;
    for &x in v {
        let c = v.iter().filter(|&&y| y == x).count();
        if best.is_none_or(|b| c > b.1) {
            best = Some((x, c));
        }
    }
    best.map(|b| b.0)
}

/// σ* and nominal std against span length (at the most common speed) and against speed (at
/// the most common span length), where at least two points vary.
pub(super) fn figures(s: &SpansReport, out: &mut Vec<Figure>) -> Result<(), ReportError> {
    super::design_chart::figure(s, out)?;
    // (span [m], speed [km/h]), σ* [mm], nominal std [N]
    let rows: Vec<([f64; 2], Option<f64>, f64)> = s
        .layouts
        .iter()
        .map(|l| ([l.span_m, l.speed_kmh], l.sigma_star_mm, l.nominal.std))
        .collect();
    let best = s.best.as_ref().and_then(|b| {
        let l = &b.layout;
        Some(([l.span_m, l.speed_kmh], l.sigma_star_mm?))
    });
    let param = s.best.as_ref().map_or("", |b| b.parameter.as_str());
    for (vary, keyword, file, x_desc, title, caption) in LINES {
        let fixed = 1 - vary;
        let Some(at) = mode(&rows.iter().map(|r| r.0[fixed]).collect::<Vec<_>>()) else {
            continue;
        };
        let mut pts: Vec<(f64, Option<f64>, f64)> = rows
            .iter()
            .filter(|r| r.0[fixed] == at)
            .map(|r| (r.0[vary], r.1, r.2))
            .collect();
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        pts.dedup_by(|a, b| a.0 == b.0);
        if pts.len() < 2 {
            continue;
        }
        let b = best
            .filter(|b| b.0[fixed] == at && param.contains(keyword))
            .map(|b| (b.0[vary], b.1));
        // a figure that cannot be drawn is reported as the results folder's, as it always was
        let label = s.best.as_ref().map_or("", best_label);
        let title = title.replace("{}", &at.to_string());
        let svg = figures::span_study(x_desc, &pts, b, label, &title).map_err(|e| {
            InputError::new(file.as_ref(), format!("figure could not be drawn: {e}"))
        })?;
        out.push(Figure {
            file: file.into(),
            svg,
            caption: caption.into(),
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_a_refined_point_is_called_the_optimum() {
        assert_eq!(
            label_of(0, Source::Grid, true),
            "best grid point (end of range: not refined)"
        );
        assert_eq!(
            label_of(0, Source::Grid, false),
            "best grid point (not refined)"
        );
        assert_eq!(label_of(6, Source::Refinement, false), "optimum (argmin)");
        assert!(label_of(6, Source::Grid, false).starts_with("best grid point"));
        assert_eq!(capitalised("best grid point"), "Best grid point");
    }
}
