//! The tolerance part of the page: σ* and the tolerance with every criterion and the
//! confirmation (tolerance.json), the exceedance curves and std quantiles (curves.csv) and the
//! CDF of the per-sample thresholds (thresholds.csv). tolerance.json holds lengths in metres
//! once read; the page shows them in mm, as the file writes them.

use std::fmt::Write as _;

use super::{ReportError, fig_err};
use crate::report::figures;
use crate::report::html::{Figure, esc, num_cell, num_span, sci_span};
use crate::report::table::Table;
use crate::report::text::count;
use crate::results::tolerance::{ToleranceFile, threshold_column};
use crate::tolerance::design::{Confirmation, CriterionReport};
use crate::tolerance::{Design, Method};

const SRC: &str = "tolerance.json";

/// A length [m] of the design in mm.
fn mm(v: f64) -> f64 {
    v * 1e3
}

/// The tolerance section: the answer, every criterion just below σ*, the confirmation.
pub(super) fn section(f: &ToleranceFile) -> String {
    let d = &f.design;
    let mut h = String::from("<h2>Tolerance</h2>\n");
    if let Some(m) = &f.multifidelity {
        super::multifidelity::section(m, d.k_tolerance, &mut h);
        let _ = writeln!(
            h,
            "<h3>The heights alone (no {}), exact method</h3>",
            esc(&m.errors)
        );
    }
    let of = if !crate::errors::is_structured(&d.error_model) {
        "× σ*"
    } else {
        "× the largest std of a support from its design height; σ* is the model's σ, see the \
         error model below"
    };
    let _ = writeln!(
        h,
        "<p class=\"answer\">Largest admissible σ* = {} mm; specify <b>± {} mm</b> (k = {} {of}); \
         active limit <code>{}</code>. A support installed with σ* falls outside ±T with probability \
         {}.</p>",
        num_span(SRC, "/sigma_star_mm", mm(d.sigma_star), 3),
        num_span(SRC, "/tolerance_mm", mm(d.tolerance), 1),
        num_span(SRC, "/k_tolerance", d.k_tolerance, 1),
        esc(&d.active_limit),
        sci_span(
            SRC,
            "/p_support_outside_tolerance",
            d.p_support_outside_tolerance
        ),
    );
    let _ = writeln!(
        h,
        "<p>{} samples (seed {}), method {}; limits judged on the {} indicators; one-sided \
         Clopper–Pearson upper bounds at {} % confidence. Each criterion just below σ*:</p>",
        d.samples,
        d.seed,
        method_name(d.method),
        esc(&d.indicators),
        d.confidence * 100.0
    );
    criteria_table(&d.criteria, &mut h);
    if let Some(c) = &d.confirmation {
        confirmation_table(c, &mut h);
    }
    let _ = writeln!(
        h,
        "<p>Samples whose thresholds needed direct simulation: {} ({}).</p>",
        d.direct_samples,
        count(d.direct_runs as u64, "run")
    );
    h.push_str(&super::error_structure::section(f));
    h
}

/// The method as tolerance.json spells it.
fn method_name(m: Method) -> &'static str {
    match m {
        Method::Exact | Method::Multifidelity | Method::Direct => "exact",
        Method::Search => "search",
    }
}

fn criteria_table(criteria: &[CriterionReport], h: &mut String) {
    h.push_str(
        "<table>\n<tr><th>criterion</th><th>key</th><th>admissible probability [-]</th>\
         <th>failing [samples]</th><th>estimate [-]</th><th>upper bound [-]</th>\
         <th>σ* of this limit alone [mm]</th></tr>\n",
    );
    for (i, c) in criteria.iter().enumerate() {
        let k = |f: &str| format!("/criteria/{i}/{f}");
        let alone = match c.sigma_star {
            Some(v) => num_cell(SRC, &k("sigma_star_mm"), mm(v), Some(3)),
            None => "<td>–</td>".into(),
        };
        let _ = writeln!(
            h,
            "<tr><td>{}</td><td><code>{}</code></td>{}{}{}{}{}</tr>",
            esc(&c.description),
            esc(&c.key),
            num_cell(SRC, &k("limit"), c.limit, Some(4)),
            num_cell(SRC, &k("failing"), c.failing as f64, Some(0)),
            num_cell(SRC, &k("estimate"), c.estimate, Some(4)),
            num_cell(SRC, &k("upper_bound"), c.upper_bound, Some(4)),
            alone
        );
    }
    h.push_str("</table>\n");
}

fn confirmation_table(c: &Confirmation, h: &mut String) {
    let _ = writeln!(
        h,
        "<p>Confirmation: an independent Monte Carlo at σ* with seed {} and {} samples ({} \
         simulated directly):</p>\n<table>\n<tr><th>criterion</th><th>failing [samples]</th>\
         <th>estimate [-]</th><th>upper bound [-]</th><th>admissible [-]</th></tr>",
        c.seed, c.samples, c.direct_samples
    );
    for (i, r) in c.criteria.iter().enumerate() {
        let k = |f: &str| format!("/confirmation/criteria/{i}/{f}");
        let _ = writeln!(
            h,
            "<tr><td>{}</td>{}{}{}{}</tr>",
            esc(&r.name),
            num_cell(SRC, &k("failing"), r.failing as f64, Some(0)),
            num_cell(SRC, &k("estimate"), r.estimate, Some(4)),
            num_cell(SRC, &k("upper_bound"), r.upper_bound, Some(4)),
            num_cell(SRC, &k("limit"), r.limit, Some(4)),
        );
    }
    h.push_str("</table>\n");
}

/// The sentence on the range beyond the direct-resolution cap (empty: nothing cut).
fn beyond_text(d: &Design) -> String {
    d.direct_cap.map_or(String::new(), |c| {
        format!(
            " Beyond {:.2} mm (grey) some samples' thresholds were not resolved, so the curves \
             there are lower bounds.",
            mm(c)
        )
    })
}

/// The figures of the tolerance results: one exceedance curve per criterion, the threshold
/// CDF (where thresholds.csv is there) and the std quantiles.
pub(super) fn figures(
    d: &Design,
    curves: &Table,
    thresholds: Option<&Table>,
    out: &mut Vec<Figure>,
) -> Result<(), ReportError> {
    let sigma = curves.numbers(&["sigma_mm"])?;
    for c in &d.criteria {
        out.push(exceedance(d, c, curves, &sigma)?);
    }
    if let Some(t) = thresholds {
        out.push(threshold_cdf(d, t, &sigma)?);
    }
    out.push(std_quantiles(d, curves, &sigma)?);
    Ok(())
}

/// The exceedance of criterion `c` over σ.
fn exceedance(
    d: &Design,
    c: &CriterionReport,
    curves: &Table,
    sigma: &[f64],
) -> Result<Figure, ReportError> {
    let (name, desc) = (&c.name, &c.description);
    let est = curves.numbers(&[&format!("{name}_estimate")])?;
    let up = curves.numbers(&[&format!("{name}_upper_bound")])?;
    let fit = curves.numbers(&[&format!("{name}_fit")])?;
    let file = format!("exceedance_{name}.svg");
    let star = mm(d.sigma_star);
    let svg = figures::exceedance(
        sigma,
        &est,
        &up,
        &fit,
        c.limit,
        star,
        c.sigma_star.map(mm),
        d.direct_cap.map(mm),
        d.confidence,
        &format!("Exceedance of the limit \"{desc}\""),
    )
    .map_err(fig_err(&file))?;
    Ok(Figure {
        file,
        svg,
        caption: format!(
            "Fraction of sections failing \"{desc}\" over σ (blue) with its one-sided upper \
             confidence bound (shaded up to it); σ is admissible for this limit while the bound \
             stays below the dashed red line; the solid vertical line is σ* = {star:.3} mm of \
             all limits, the dashed one this limit's own.{}",
            beyond_text(d)
        ),
    })
}

/// The empirical CDF of every criterion's per-sample thresholds.
fn threshold_cdf(d: &Design, t: &Table, sigma: &[f64]) -> Result<Figure, ReportError> {
    let x_max = sigma.iter().copied().fold(0.0, f64::max);
    let mut per = Vec::new();
    for c in &d.criteria {
        per.push((c.name.clone(), t.numbers(&[&threshold_column(&c.name)])?));
    }
    let svg = figures::threshold_cdf(
        &per,
        mm(d.sigma_star),
        x_max,
        d.direct_cap.map(mm),
        "Per-sample thresholds: empirical CDF",
    )
    .map_err(fig_err("thresholds_cdf.svg"))?;
    let beyond = beyond_text(d);
    Ok(Figure {
        file: "thresholds_cdf.svg".into(),
        svg,
        caption: format!(
            "Each sample fails a limit from its own threshold σᵢ on; the curve is the \
             fraction of samples with σᵢ ≤ σ, the failing fraction at every σ at once.{}",
            if beyond.is_empty() {
                " All thresholds are resolved over the whole axis."
            } else {
                &beyond
            }
        ),
    })
}

/// The median and 95th percentile of the window std over σ, with their fits and the limit.
fn std_quantiles(d: &Design, curves: &Table, sigma: &[f64]) -> Result<Figure, ReportError> {
    let p50 = curves.numbers(&["std_p50_n"])?;
    let p95 = curves.numbers(&["std_p95_n"])?;
    let f50 = curves.numbers(&["std_p50_fit_n"])?;
    let f95 = curves.numbers(&["std_p95_fit_n"])?;
    let svg = figures::std_quantiles(
        sigma,
        &p50,
        &p95,
        (&f50, &f95),
        std_limit_n(d),
        "Window std of the contact force over σ: median and 95th percentile",
    )
    .map_err(fig_err("std_quantiles.svg"))?;
    Ok(Figure {
        file: "std_quantiles.svg".into(),
        svg,
        caption: "Half the sections have a window std below the p50 curve and 95 % below the \
                  p95 curve; dashed grey: the clarabel fits (non-decreasing, through the nominal \
                  std); dashed red: the std limit (for a ratio limit, its value at the nominal \
                  mean force: each section is judged against its own mean)."
            .into(),
    })
}

/// The std limit in N for the std-quantile figure, read off the std criterion's description
/// (a ratio limit at the nominal mean force).
fn std_limit_n(d: &Design) -> Option<(f64, String)> {
    let c = d.criteria.iter().find(|c| c.name == "std")?;
    let v: f64 = c
        .description
        .split("≤ ")
        .nth(1)?
        .split(' ')
        .next()?
        .parse()
        .ok()?;
    if c.key.ends_with("std_max_ratio") {
        let n = v * d.nominal.mean;
        Some((n, format!("≈ limit: {v} × nominal mean = {n:.1} N")))
    } else {
        Some((v, format!("limit {v} N")))
    }
}
