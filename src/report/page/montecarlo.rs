//! The Monte Carlo part of the page: the table of window indicators per σ (summary.json), the
//! histograms of samples.csv and the rare-event figure.

use std::fmt::Write as _;

use super::{ReportError, fig_err};
use crate::report::figures;
use crate::report::html::{Figure, exact_cell, num_cell, num_span};
use crate::report::inputs::{InputError, MonteCarlo};
use crate::report::rare_figure::{RarePoint, rare_events};
use crate::report::table::Table;
use crate::results::montecarlo::McSummary;

const SRC: &str = "summary.json";

/// The table of window indicators per σ.
pub(super) fn section(s: &McSummary) -> String {
    let mut h = String::from(
        "<h2>Monte Carlo: window indicators per σ</h2>\n<p>Window indicators of the raw contact \
         force over the study's samples per σ (distribution over the samples: median p50 and \
         95th percentile p95; the minimum's 5th percentile p05). p_loss: fraction of sections \
         with contact loss in the window, with its 95 % Clopper–Pearson interval; p_loss_any: \
         contact loss anywhere from the start to the window end.</p>\n<table>\n<tr><th>σ [mm]</th>\
         <th>samples</th><th>direct</th><th>std p50 [N]</th><th>std p95 [N]</th><th>max p50 [N]</th>\
         <th>max p95 [N]</th><th>min p05 [N]</th><th>p_loss [-]</th><th>95 % interval [-]</th>\
         <th>p_loss_any [-]</th></tr>\n",
    );
    for (i, c) in s.cases.iter().enumerate() {
        let k = |f: &str| format!("/cases/{i}/{f}");
        let _ = writeln!(
            h,
            "<tr>{}{}{}{}{}{}{}{}{}<td class=\"num\">[{}, {}]</td>{}</tr>",
            exact_cell(SRC, &k("sigma_mm"), c.sigma_mm),
            num_cell(SRC, &k("samples"), c.samples as f64, Some(0)),
            num_cell(SRC, &k("direct_samples"), c.direct_samples as f64, Some(0)),
            num_cell(SRC, &k("std/p50"), c.std.p50, Some(3)),
            num_cell(SRC, &k("std/p95"), c.std.p95, Some(3)),
            num_cell(SRC, &k("max/p50"), c.max.p50, Some(2)),
            num_cell(SRC, &k("max/p95"), c.max.p95, Some(2)),
            num_cell(SRC, &k("min/p05"), c.min.p05, Some(2)),
            num_cell(SRC, &k("p_loss"), c.p_loss, Some(4)),
            num_span(SRC, &k("p_loss_ci/0"), c.p_loss_ci.0, 4),
            num_span(SRC, &k("p_loss_ci/1"), c.p_loss_ci.1, 4),
            num_cell(SRC, &k("p_loss_any"), c.p_loss_any, Some(4)),
        );
    }
    h.push_str("</table>\n");
    h
}

/// One σ case of samples.csv: σ [mm], and per sample the window max, min and std [N].
struct Case {
    sigma_mm: f64,
    per: [Vec<f64>; 3],
}

/// The σ cases of samples.csv, in the order of its rows.
fn cases(t: &Table) -> Result<Vec<Case>, InputError> {
    let sigma = t.numbers(&["sigma_mm"])?;
    let cols = [
        t.numbers(&["max_n", "max"])?,
        t.numbers(&["min_n", "min"])?,
        t.numbers(&["std_n", "std"])?,
    ];
    let mut cases: Vec<Case> = Vec::new();
    for (i, &s) in sigma.iter().enumerate() {
        if cases.last().is_none_or(|c| c.sigma_mm != s) {
            cases.push(Case {
                sigma_mm: s,
                per: Default::default(),
            });
        }
        let c = cases.last_mut().expect("a case");
        for (per, col) in c.per.iter_mut().zip(&cols) {
            per.push(col[i]);
        }
    }
    Ok(cases)
}

/// The histograms of the window max, min and std per σ, and the rare-event figure where
/// summary.json holds its estimates.
pub(super) fn figures(mc: &MonteCarlo, out: &mut Vec<Figure>) -> Result<(), ReportError> {
    let cases = cases(&mc.samples)?;
    let n = &mc.summary.nominal;
    for (idx, (q, title, nominal)) in [
        ("max", "Window maximum of the raw contact force", n.max),
        ("min", "Window minimum of the raw contact force", n.min),
        (
            "std",
            "Window standard deviation of the raw contact force",
            n.std,
        ),
    ]
    .into_iter()
    .enumerate()
    {
        let per: Vec<(f64, Vec<f64>)> = cases
            .iter()
            .map(|c| (c.sigma_mm, c.per[idx].clone()))
            .collect();
        let file = format!("histogram_{q}.svg");
        let svg = figures::histograms(q, "N", &per, nominal, &format!("{title} per σ"))
            .map_err(fig_err(&file))?;
        out.push(Figure {
            file,
            svg,
            caption: format!(
                "Distribution of the window {q} over the samples, one panel per σ on a shared \
                 axis; the dashed red line is the nominal section's value."
            ),
        });
    }
    out.extend(rare_figure(&mc.summary)?);
    Ok(())
}

/// P(loss) against σ when summary.json holds the rare-event estimates (`montecarlo
/// --rare-events`).
fn rare_figure(s: &McSummary) -> Result<Option<Figure>, ReportError> {
    let pts: Vec<RarePoint> = s
        .cases
        .iter()
        .filter_map(|c| {
            let r = c.rare.as_ref()?;
            let p = c.p_loss;
            Some(RarePoint {
                sigma_mm: c.sigma_mm,
                is: (r.p_loss_is.estimate, r.p_loss_is.ci.0, r.p_loss_is.ci.1),
                bounds: r.p_loss_bounds,
                mc: (p > 0.0).then_some((p, c.p_loss_ci.0, c.p_loss_ci.1)),
            })
        })
        .collect();
    if pts.iter().all(|p| p.is.0 <= 0.0) {
        return Ok(None);
    }
    let svg = rare_events(
        &pts,
        "Contact loss in the window: importance sampling on the affine map",
    )
    .map_err(fig_err("p_loss_rare.svg"))?;
    Ok(Some(Figure {
        file: "p_loss_rare.svg".into(),
        svg,
        caption: "Probability that a section loses contact in the window against σ, on a log \
                  scale: the importance-sampling estimate on the exact affine map with its 95 % \
                  interval (blue), the bounds max P_t ≤ P ≤ ΣP_t of the union of half-spaces (band), \
                  and the plain Monte Carlo fraction with its Clopper–Pearson interval where a \
                  sample lost contact (red)."
            .into(),
    }))
}
