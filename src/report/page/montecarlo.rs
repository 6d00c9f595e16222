//! The Monte Carlo part of the page: the table of window indicators per σ (summary.json), the
//! histograms of samples.csv (the std histogram with the study's std limit) and the rare-event
//! figure (with `limits.p_loss_max`).

use std::fmt::Write as _;

use super::{ReportError, fig_err};
use crate::report::figures::{self, PanelLimit};
use crate::report::html::{Figure, exact_cell, num_cell, num_span};
use crate::report::inputs::{InputError, MonteCarlo};
use crate::report::rare_figure::{RarePoint, rare_events};
use crate::report::table::Table;
use crate::results::montecarlo::McSummary;
use crate::study::{JudgedIndicators, LimitSettings};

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

/// One σ case of samples.csv: σ [mm], and per sample the window max, min and std, and the
/// window mean of the raw and of the filtered force [N].
struct Case {
    sigma_mm: f64,
    per: [Vec<f64>; 5],
}

/// The σ cases of samples.csv, in the order of its rows.
fn cases(t: &Table) -> Result<Vec<Case>, InputError> {
    let sigma = t.numbers(&["sigma_mm"])?;
    let cols = [
        t.numbers(&["max_n", "max"])?,
        t.numbers(&["min_n", "min"])?,
        t.numbers(&["std_n", "std"])?,
        t.numbers(&["mean_n", "mean"])?,
        t.numbers(&["filtered_mean_n", "filtered_mean"])?,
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

/// The study's std limit on each σ panel of the (raw) std histogram: the absolute `std_max_n`,
/// or `std_max_ratio` × the mean over the panel's samples of their raw window mean force. None
/// without a std limit, and for limits on the filtered force (not the quantity drawn).
fn std_limit(l: &LimitSettings, cases: &[Case]) -> Option<PanelLimit> {
    if l.indicators == JudgedIndicators::Filtered {
        return None;
    }
    let (panels, which) = if let Some(r) = l.std_max_ratio {
        let at = |c: &Case| {
            let m = &c.per[3];
            let mean = m.iter().sum::<f64>() / m.len().max(1) as f64;
            let words = format!("std limit {r} × mean {mean:.2} N = {:.2} N", r * mean);
            (r * mean, words)
        };
        (cases.iter().map(at).collect(), "std_max_ratio")
    } else {
        let n = l.std_max_n?;
        let words = format!("std limit {n} N");
        (
            cases.iter().map(|_| (n, words.clone())).collect(),
            "std_max_n",
        )
    };
    Some(PanelLimit {
        legend: format!("std limit (limits.{which})"),
        panels,
    })
}

/// Why the std histogram draws no std limit although the study has one: None where it draws it
/// or there is none.
fn undrawn_std_limit(l: &LimitSettings) -> Option<&'static str> {
    let has = l.std_max_ratio.is_some() || l.std_max_n.is_some();
    (has && l.indicators == JudgedIndicators::Filtered).then_some(
        "; the study's std limit judges the filtered force's std, which this figure does not \
         show, so it is not drawn",
    )
}

/// The histograms of the window max, min and std per σ (the std with the study's std limit
/// where `limits` has one), and the rare-event figure where summary.json holds its estimates.
pub(super) fn figures(
    mc: &MonteCarlo,
    limits: Option<&LimitSettings>,
    out: &mut Vec<Figure>,
) -> Result<(), ReportError> {
    let cases = cases(&mc.samples)?;
    let std_limit = limits.and_then(|l| std_limit(l, &cases));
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
        let limit = std_limit.as_ref().filter(|_| q == "std");
        let svg = figures::histograms(q, "N", &per, nominal, limit, &format!("{title} per σ"))
            .map_err(fig_err(&file))?;
        let limit_words = match (q, limit) {
            (_, Some(_)) => {
                "; the solid dark grey line is the study's std limit, set as each panel's title \
                 says (a ratio limit applies to each section's own mean force: the line is at \
                 the ratio × the panel's average of it)"
            }
            ("std", None) => limits.and_then(undrawn_std_limit).unwrap_or(""),
            _ => "",
        };
        out.push(Figure {
            file,
            svg,
            caption: format!(
                "Distribution of the window {q} over the samples, one panel per σ on a shared \
                 axis; the dashed red line is the nominal section's value{limit_words}."
            ),
        });
    }
    out.extend(rare_figure(&mc.summary, limits.map(|l| l.p_loss_max))?);
    Ok(())
}

/// P(loss) against σ when summary.json holds the rare-event estimates (`montecarlo
/// --rare-events`).
fn rare_figure(s: &McSummary, p_loss_max: Option<f64>) -> Result<Option<Figure>, ReportError> {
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
        p_loss_max,
        "Contact loss in the window: importance sampling on the affine map",
    )
    .map_err(fig_err("p_loss_rare.svg"))?;
    Ok(Some(Figure {
        file: "p_loss_rare.svg".into(),
        svg,
        caption: "Probability that a section loses contact in the window against σ, on a log \
                  scale: the importance-sampling estimate on the exact affine map with its 95 % \
                  interval (blue), the bounds max P_t ≤ P ≤ ΣP_t of the union of half-spaces (band), \
                  the plain Monte Carlo fraction with its Clopper–Pearson interval where a \
                  sample lost contact (red), and the study's admissible probability p_loss_max \
                  (dashed grey) where study.resolved.toml is in the folder."
            .into(),
    }))
}
