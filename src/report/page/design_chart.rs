//! The design chart on the page: the table "span → maximum speed, supports per km, sag, active
//! limit" per achievable σ, the admissible spans per speed, and design_chart.svg.

use std::fmt::Write as _;

use super::ReportError;
use crate::report::html::{Figure, esc, exact_cell, num_cell};
use crate::report::inputs::InputError;
use crate::report::text::design_chart::{admissible_line, v_max_cell};
use crate::results::spans::SpansReport;

const SRC: &str = "spans.json";

/// The chart's table and the admissible spans (empty without a chart).
pub(super) fn section(s: &SpansReport) -> String {
    if s.design_chart.is_empty() {
        return String::new();
    }
    let mut h = String::from(
        "<h3>Design chart: the highest speed for the installers' σ</h3>\n<p>For every span, the \
         highest speed v_max at which σ* ≥ the achievable σ: the root of σ*(v) − σ found by \
         argmin's Brent method between the two evaluated speeds that bracket the first crossing \
         (each trial a whole layout). “&gt; v” and “&lt; v”: σ* ≥ σ at every evaluated speed, \
         or at none. A span whose static sag exceeds <code>limits.max_static_sag_mm</code> is \
         not admissible at any speed.</p>\n<table>\n<tr><th>achievable σ [mm]</th><th>span [m]\
         </th><th>maximum speed [km/h]</th><th>σ* there [mm]</th><th>supports per km</th>\
         <th>static sag [mm]</th><th>active limit</th><th>layouts evaluated</th></tr>\n",
    );
    let keyed = s.design_chart.iter().any(|e| !e.parameters.is_empty());
    if keyed {
        h = h.replace(
            "</th><th>maximum speed",
            "</th><th>further keys</th><th>maximum speed",
        );
    }
    for (i, e) in s.design_chart.iter().enumerate() {
        let k = |f: &str| format!("/design_chart/{i}/{f}");
        let keys = if keyed {
            let words: Vec<String> = e
                .parameters
                .iter()
                .map(|(k, v)| format!("<code>{}</code> = {v}", esc(k)))
                .collect();
            format!("<td>{}</td>", words.join(", "))
        } else {
            String::new()
        };
        let star = e.sigma_star_mm.map_or("<td>–</td>".into(), |v| {
            num_cell(SRC, &k("sigma_star_mm"), v, Some(3))
        });
        let active = e.active_limit.as_deref().map_or(String::new(), |a| {
            let tail = if e.sag_ok {
                ""
            } else {
                ": not admissible at any speed"
            };
            format!("<code>{}</code>{tail}", esc(a))
        });
        let _ = writeln!(
            h,
            "<tr>{}{}{keys}<td title=\"{}\">{}</td>{star}{}{}<td>{active}</td><td>{}</td></tr>",
            exact_cell(SRC, &k("achievable_sigma_mm"), e.achievable_sigma_mm),
            exact_cell(SRC, &k("span_m"), e.span_m),
            esc(&e.note),
            esc(&v_max_cell(e)),
            num_cell(SRC, &k("supports_per_km"), e.supports_per_km, Some(1)),
            num_cell(SRC, &k("static_sag_mm"), e.static_sag_mm, Some(2)),
            e.evaluations
        );
    }
    h.push_str("</table>\n<ul>\n");
    for a in &s.admissible_spans {
        let _ = writeln!(h, "<li>{}</li>", esc(&admissible_line(a)));
    }
    h.push_str("</ul>\n");
    if keyed {
        h.push_str(
            "<p>The figure design_chart.svg is drawn only for a study without \
             <code>spans.parameters</code> (one chart per set of further keys would be needed).</p>\n",
        );
    }
    h
}

/// design_chart.svg, when the study has a chart.
pub(super) fn figure(s: &SpansReport, out: &mut Vec<Figure>) -> Result<(), ReportError> {
    let file = "design_chart.svg";
    let svg = crate::report::design_chart::design_chart(s)
        .map_err(|e| InputError::new(file.as_ref(), format!("figure could not be drawn: {e}")))?;
    if let Some(svg) = svg {
        out.push(Figure {
            file: file.into(),
            svg,
            caption: "σ* [mm] of every evaluated layout over span and speed (the cells), and for \
                      each achievable σ the line through the highest speeds v_max its root \
                      searches found (marked; the values are in the table below), markers at the top or bottom \
                      edge where v_max lies beyond the speeds evaluated; greyed spans sag more \
                      than limits.max_static_sag_mm"
                .into(),
        });
    }
    Ok(())
}
