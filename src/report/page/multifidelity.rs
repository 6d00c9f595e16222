//! The tolerance section's answer with stiffness and position errors (issue 23): the height σ*
//! given them, the multi-fidelity evidence of every limit (n, N, disagreements, ρ, variance
//! reduction), the rounds of n, the table of σ* against each error's level, and the figure of
//! the direct samples' window std beside the low-fidelity ones.

use std::fmt::Write as _;

use super::{ReportError, fig_err};
use crate::report::html::{Figure, esc, num_span};
use crate::report::mf_figure;
use crate::tolerance::multifidelity::MfDesign;

const SRC: &str = "tolerance.json";

/// The answer and its evidence.
pub(super) fn section(m: &MfDesign, k: f64, h: &mut String) {
    let s = &m.scan;
    let how = if m.method == "direct" {
        format!("every one of {} samples simulated directly", m.samples)
    } else {
        format!(
            "multi-fidelity Monte Carlo: {} low-fidelity samples (the affine map in the heights \
             plus {} tangents), the first {} of them simulated directly{}",
            m.samples,
            m.tangent_parameters,
            m.direct,
            if m.direct_capped {
                " — the cap: σ* had not settled"
            } else {
                ""
            }
        )
    };
    let _ = writeln!(
        h,
        "<p class=\"answer\">With {}: largest admissible height σ* = {} mm; specify <b>± {} mm</b> \
         (k = {k} × σ*); active limit <code>{}</code>. Found by {how}.</p>",
        esc(&m.errors),
        num_span(
            SRC,
            "/multifidelity/scan/sigma_star_mm",
            s.sigma_star * 1e3,
            3
        ),
        num_span(SRC, "/multifidelity/tolerance_mm", m.tolerance * 1e3, 1),
        esc(&s.active_limit)
    );
    let _ = writeln!(
        h,
        "<p>These errors change the system matrices, so this is not the exact-threshold method of \
         the heights alone: each limit's exceedance probability is the control-variate estimate \
         over both models' failures, and σ is admissible while every upper bound ŷ + z·max(se, \
         1/n) is within its limit. Each limit just below σ*:</p>"
    );
    h.push_str(
        "<table>\n<tr><th>limit</th><th>admissible [-]</th><th>low-fidelity fails</th>\
         <th>direct fails</th><th>disagree</th><th>estimate [-]</th><th>se [-]</th>\
         <th>upper bound [-]</th><th>ρ [-]</th><th>variance reduction [×]</th></tr>\n",
    );
    for c in &s.criteria {
        let _ = writeln!(
            h,
            "<tr><td><code>{}</code></td><td>{}</td><td>{} / {}</td><td>{} / {}</td><td>{}</td>\
             <td>{:.4}</td><td>{:.2e}</td><td>{:.4}</td><td>{}</td><td>{:.1}</td></tr>",
            esc(&c.key),
            c.limit,
            c.low_failing,
            m.samples,
            c.direct_failing,
            m.direct,
            c.disagreeing,
            c.mf.estimate,
            c.mf.se,
            c.upper_bound,
            crate::report::text::tolerance::rho(c.mf.rho, c.direct_failing),
            c.mf.variance_reduction(m.direct)
        );
    }
    h.push_str("</table>\n");
    let rounds: Vec<String> = m
        .rounds
        .iter()
        .map(|r| format!("{} → {:.3} mm", r.direct, r.sigma_star * 1e3))
        .collect();
    let _ = writeln!(
        h,
        "<p>Direct simulations and σ* by round: {}. Tangents built in {:.1} s, direct simulations \
         {:.1} s; {} penalty simulations resolved thresholds beyond a touch of zero before the \
         window; {} installed sections ran the banded solver.</p>",
        rounds.join(", "),
        m.tangent_build_s,
        m.direct_s,
        m.penalty_runs,
        m.banded
    );
    table(m, h);
}

fn table(m: &MfDesign, h: &mut String) {
    if m.table.is_empty() {
        return;
    }
    h.push_str(
        "<h3>Height σ* against each other error's level</h3>\n<p>Each row varies one error, the \
         others at the study's levels, with the same installations scaled and as many direct \
         simulations as the answer took.</p>\n<table>\n<tr><th>error varied</th><th>level</th>\
         <th>height σ* [mm]</th><th>active limit</th><th>how</th></tr>\n",
    );
    for r in &m.table {
        let level = if r.unit.is_empty() {
            format!("cv {} %", crate::units::short(r.level * 100.0))
        } else {
            format!("σ {} {}", crate::units::short(r.level), esc(&r.unit))
        };
        let how = match r.method.as_str() {
            "exact" => "exact, heights alone".to_string(),
            "result" => "the answer above".to_string(),
            _ => format!("multi-fidelity, {} direct", r.direct),
        };
        let _ = writeln!(
            h,
            "<tr><td>{}</td><td>{level}</td><td>{:.3}</td><td><code>{}</code></td><td>{how}</td></tr>",
            esc(&r.varied),
            r.sigma_star * 1e3,
            esc(&r.active_limit)
        );
    }
    h.push_str("</table>\n");
}

/// multifidelity.svg.
pub(super) fn figure(m: &MfDesign, study: &str) -> Result<Option<Figure>, ReportError> {
    let file = "multifidelity.svg";
    let title = format!("{study}: window std at σ*, direct beside low-fidelity");
    let sigma_mm = m.scan.sigma_star * 1e3;
    let Some(svg) = mf_figure::histogram(&m.histogram, sigma_mm, &title).map_err(fig_err(file))?
    else {
        return Ok(None);
    };
    Ok(Some(Figure {
        file: file.into(),
        svg,
        caption: format!(
            "The window std of every sample at σ* = {sigma_mm:.3} mm that keeps contact in the \
             window there ({} low-fidelity and {} direct samples lost it and are left out): the \
             directly simulated installed sections (red steps) against the low-fidelity model \
             (blue bars), both as densities. The closer they lie, the higher the correlation the \
             estimate rests on.",
            m.histogram.lost.0, m.histogram.lost.1
        ),
    }))
}
