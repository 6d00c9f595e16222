//! The answer of `ocrtol tolerance` as the terminal shows it.

use std::fmt::Write as _;

use super::count;
use crate::errors::Specification;
use crate::results::tolerance::ToleranceFile;
use crate::tolerance::Design;
use crate::tolerance::allocation::Allocation;
use crate::tolerance::expected::ExpectedFailures;
use crate::tolerance::frontier::Frontier;
use crate::tolerance::multifidelity::MfDesign;
use crate::tolerance::search_method::SEARCH_TOL;

/// A probability for the table: four decimals, or three significant digits below 1e-3 (an
/// importance-sampling estimate near p_loss_max = 1e-4 printed as 0.0001 would hide it).
fn prob(p: f64) -> String {
    if p > 0.0 && p < 1e-3 {
        format!("{p:.3e}")
    } else {
        format!("{p:.4}")
    }
}

/// ρ as the tables print it: "–" when no direct sample fails (the correlation of an indicator
/// that never fires is undefined; the estimator reports 0).
pub(crate) fn rho(rho: f64, direct_failing: u64) -> String {
    if direct_failing == 0 {
        "–".into()
    } else {
        format!("{rho:.3}")
    }
}

/// The multi-fidelity answer: σ*, the evidence of every limit, the rounds and the table.
pub fn multifidelity_lines(m: &MfDesign, k: f64) -> String {
    let s = &m.scan;
    let direct = m.method == "direct";
    let mut t = format!(
        "height σ* given {}  {:.3} mm   (active limit: {}; {})\n",
        m.errors,
        s.sigma_star * 1e3,
        s.active_limit,
        if direct {
            format!("every one of {} samples simulated directly", m.samples)
        } else {
            format!(
                "multi-fidelity Monte Carlo: {} low-fidelity samples, {} simulated directly{}",
                m.samples,
                m.direct,
                if m.direct_capped {
                    " (the cap; σ* had not settled)"
                } else {
                    ""
                }
            )
        }
    );
    let _ = writeln!(
        t,
        "tolerance to specify   ±{:.1} mm  (k = {k} × σ*)",
        m.tolerance * 1e3
    );
    let _ = writeln!(
        t,
        "  limit                admissible  low fails  direct fails  disagree  estimate  ± se       upper bound  ρ      reduction"
    );
    for c in &s.criteria {
        let _ = writeln!(
            t,
            "  {:<20} {:<11} {:>9}  {:>12}  {:>8}  {:<8}  {:<9.2e}  {:<11}  {:<5}  {:.1}×",
            c.key,
            prob(c.limit),
            format!("{}/{}", c.low_failing, m.samples),
            format!("{}/{}", c.direct_failing, m.direct),
            c.disagreeing,
            prob(c.mf.estimate),
            c.mf.se,
            prob(c.upper_bound),
            rho(c.mf.rho, c.direct_failing),
            c.mf.variance_reduction(m.direct)
        );
    }
    if m.rounds.len() > 1 {
        let rounds: Vec<String> = m
            .rounds
            .iter()
            .map(|r| format!("{} → {:.3} mm", r.direct, r.sigma_star * 1e3))
            .collect();
        let _ = writeln!(t, "  direct simulations and σ*: {}", rounds.join(", "));
    }
    if !direct {
        let _ = writeln!(
            t,
            "  low-fidelity model: affine map + {} tangents, built in {:.1} s; direct simulations {:.1} s",
            m.tangent_parameters, m.tangent_build_s, m.direct_s
        );
    }
    if m.beyond_cap {
        let _ = writeln!(
            t,
            "  caution: σ* reached the direct resolution's cap of {:.3} mm (1.25 × the heights-alone \
             σ*): a threshold above it read ∞ and may have decided σ*",
            m.direct_cap * 1e3
        );
    }
    if m.penalty_runs > 0 || m.banded > 0 {
        let _ = writeln!(
            t,
            "  {} penalty simulations resolved direct thresholds beyond a touch of zero before the \
             window; {} installed section{} ran the banded solver (modes failed the residual check)",
            m.penalty_runs,
            m.banded,
            if m.banded == 1 { "" } else { "s" }
        );
    }
    if !m.table.is_empty() {
        let _ = writeln!(
            t,
            "height σ* against each other error's level (the others at the study's):"
        );
        for r in &m.table {
            let level = if r.unit.is_empty() {
                format!("cv {} %", crate::units::short(r.level * 100.0))
            } else {
                format!("σ {} {}", crate::units::short(r.level), r.unit)
            };
            let _ = writeln!(
                t,
                "  {:<18} {:<10} σ* {:>7.3} mm  ({}; {})",
                r.varied,
                level,
                r.sigma_star * 1e3,
                if r.active_limit.is_empty() {
                    "-"
                } else {
                    &r.active_limit
                },
                match r.method.as_str() {
                    "exact" => "exact, heights alone".to_string(),
                    "result" => "the answer above".to_string(),
                    _ => format!("{} direct", r.direct),
                }
            );
        }
    }
    t
}

/// Human-readable answer.
pub fn tolerance_table(f: &ToleranceFile) -> String {
    let r = &f.design;
    let mut t = format!(
        "study {}: {} (seed {}), {} indicators, {:.0} % one-sided confidence\n",
        f.header.study,
        count(r.samples as u64, "sample"),
        r.seed,
        r.indicators,
        r.confidence * 100.0
    );
    if let Some(m) = &f.multifidelity {
        t.push_str(&multifidelity_lines(m, r.k_tolerance));
        let _ = writeln!(t, "\nthe heights alone (no {}), exact method:", m.errors);
    }
    let _ = writeln!(
        t,
        "largest admissible σ*  {:.3} mm   (active limit: {})",
        r.sigma_star * 1e3,
        r.active_limit
    );
    match r
        .specification
        .as_ref()
        .filter(|_| crate::errors::is_structured(&r.error_model))
    {
        Some(spec) => t.push_str(&specification_lines(&r.error_model, spec)),
        None => {
            let _ = writeln!(
                t,
                "tolerance to specify   ±{:.1} mm  (k = {} × σ*; a support installed with σ* falls \
                 outside it with probability {:.2e})",
                r.tolerance * 1e3,
                r.k_tolerance,
                r.p_support_outside_tolerance
            );
        }
    }
    if let Some(l) = &r.loss_importance_sampling {
        let _ = writeln!(t, "{}", l.reason);
        let _ = writeln!(
            t,
            "  contact loss alone: σ* {:.3} mm, P(loss) there {:.3e} ± {:.1e} (upper bound {:.3e}; \
             {} estimates; {} of {} draws also touch zero before the window); the loss row below: \
             failing counts of the samples, estimate and upper bound by importance sampling",
            l.sigma_star * 1e3,
            l.estimate,
            l.std_error,
            l.upper_bound,
            l.evaluations,
            l.touch_before_range,
            l.is_samples
        );
    }
    criteria_rows(r, &mut t);
    fit_lines(r, &mut t);
    if let Some(fr) = &f.frontier {
        t.push_str(&frontier_lines(fr));
    }
    if let Some(a) = &f.allocation {
        t.push_str(&allocation_lines(a));
    }
    if let Some(e) = &f.expected_failures {
        t.push_str(&expected_lines(e));
    }
    run_lines(f, &mut t);
    t
}

/// The table of the criteria just below σ*, with the confirmation's estimates.
fn criteria_rows(r: &Design, t: &mut String) {
    let _ = writeln!(
        t,
        "{:<62} {:>8} {:>10} {:>10} {:>12} {:>12} {:>12}",
        "criterion (just below σ*)",
        "limit",
        "failing",
        "estimate",
        "upper bound",
        "σ* alone",
        "confirm est."
    );
    let _ = writeln!(
        t,
        "{:<62} {:>8} {:>10} {:>10} {:>12} {:>12} {:>12}",
        "", "[-]", "[samples]", "[-]", "[-]", "[mm]", "[-]"
    );
    let confirmed = |i: usize| {
        r.confirmation
            .as_ref()
            .and_then(|c| c.criteria.get(i))
            .map_or("–".into(), |k| prob(k.estimate))
    };
    for (i, c) in r.criteria.iter().enumerate() {
        let _ = writeln!(
            t,
            "{:<62} {:>8} {:>10} {:>10} {:>12} {:>12} {:>12}",
            c.description,
            c.limit,
            c.failing,
            prob(c.estimate),
            prob(c.upper_bound),
            match (c.sigma_star.map(|v| v * 1e3), c.sigma_star_exact) {
                (Some(v), true) => format!("{v:.3}"),
                (Some(v), false) => format!("≤{v:.3}"),
                (None, _) => "–".into(),
            },
            confirmed(i)
        );
    }
}

/// One line per fit of the curves.
fn fit_lines(r: &Design, t: &mut String) {
    if let Some(f) = &r.fits {
        for c in &f.criteria {
            match (&c.fit, c.fitted_sigma.map(|v| v * 1e3)) {
                (Some(pf), s) => {
                    let _ = writeln!(
                        t,
                        "fit of {} (clarabel, {}, {} points, rms {:.3} probit units): fitted probability reaches its limit at σ = {}",
                        c.name,
                        pf.fit.status,
                        pf.fit.points,
                        pf.fit.rms_residual,
                        s.map_or("– (beyond the fitted range)".into(), |v| format!(
                            "{v:.3} mm (point estimate, no confidence margin)"
                        ))
                    );
                }
                (None, _) => {
                    let _ = writeln!(
                        t,
                        "fit of {}: none ({})",
                        c.name,
                        c.no_fit.as_deref().unwrap_or("")
                    );
                }
            }
        }
        if let Some(q) = &f.std_p95 {
            let _ = writeln!(
                t,
                "fit of the window-std p95: {:.3} N + {:.4} N/mm·σ + {:.6} N/mm²·σ² (rms {:.3} N)",
                q.fit.coefficients[0],
                q.fit.coefficients[1] * 1e-3,
                q.fit.coefficients[2] * 1e-6,
                q.fit.rms_residual
            );
        }
    }
}

/// The confirmation, the method's work and the time by phase.
fn run_lines(f: &ToleranceFile, t: &mut String) {
    let r = &f.design;
    if let Some(c) = &r.confirmation {
        let _ = writeln!(
            t,
            "confirmation: {} new samples at σ* (seed {}), {} simulated directly",
            c.samples, c.seed, c.direct_samples
        );
    }
    match r.search_evaluations {
        Some(k) => {
            let _ = writeln!(
                t,
                "root search (argmin Brent, tolerance {:.3} mm): {}; total {:.1} s",
                SEARCH_TOL * 1e3,
                count(k as u64, "Monte Carlo run"),
                f.elapsed_s
            );
        }
        None => {
            let _ = writeln!(
                t,
                "thresholds needing direct simulation: {}, {}; total {:.1} s",
                count(r.direct_samples as u64, "sample"),
                count(r.direct_runs as u64, "run"),
                f.elapsed_s
            );
        }
    }
    let phases: Vec<String> = f
        .phases_s
        .iter()
        .map(|p| format!("{} {:.1} s", p.phase, p.seconds))
        .collect();
    let _ = writeln!(t, "time by phase: {}", phases.join(", "));
}

/// The error model and what to specify under it (a structured model only: for independent
/// errors the ±k·σ* line says it all).
fn specification_lines(model: &str, s: &Specification) -> String {
    let what = if s.long_wave_sigma_mm > 0.0 {
        "the std of the short-wave part"
    } else if !s.classes.is_empty() {
        "the std of a support of ratio ρ = 1"
    } else {
        "every support's std"
    };
    let mut t = format!("error model            {model}; σ* is {what}\n");
    let _ = writeln!(
        t,
        "specify (k = {})        ±{:.1} mm from the design height (largest std {:.3} mm), ±{:.1} mm \
         between adjacent supports (std of the difference {:.3} mm, across a {} m span; next to an \
         end support the difference is the support's own offset, held to ±T_abs)",
        s.k,
        s.tolerance_abs_mm,
        s.absolute_std_mm,
        s.tolerance_adj_mm,
        s.adjacent_std_mm,
        crate::units::short(s.adjacent_span_m)
    );
    if s.long_wave_sigma_mm > 0.0 {
        let _ = writeln!(
            t,
            "                       long-wave std r·σ* = {:.3} mm",
            s.long_wave_sigma_mm
        );
    }
    for c in &s.classes {
        let _ = writeln!(
            t,
            "  class {:<16} {:>3} supports, ρ = {:<6} std {:.3} mm, ±{:.1} mm",
            c.name,
            c.supports,
            crate::units::short(c.sigma_ratio),
            c.std_mm,
            c.tolerance_mm
        );
    }
    t
}

/// The frontier as a table, one ray per line.
fn frontier_lines(f: &Frontier) -> String {
    let mut t = format!(
        "frontier: σ* along each long-wave ratio r (ℓ = {} m, k = {}; {:.1} s)\n",
        crate::units::short(f.correlation_length_m),
        f.k,
        f.elapsed_s
    );
    t.push_str("       r   short σ*   long r·σ*   ±T_abs   ±T_adj  active limit\n");
    t.push_str("     [-]       [mm]        [mm]     [mm]     [mm]\n");
    let mm = |v: Option<f64>, d: usize| v.map_or("-".to_string(), |x| format!("{x:.d$}"));
    for p in &f.points {
        let _ = writeln!(
            t,
            "{:>8} {:>10} {:>11} {:>8} {:>8}  {}",
            crate::units::short(p.ratio),
            mm(p.sigma_mm, 3),
            mm(p.long_wave_sigma_mm, 3),
            mm(p.tolerance_abs_mm, 1),
            mm(p.tolerance_adj_mm, 1),
            p.active_limit
                .as_deref()
                .or(p.no_answer.as_deref())
                .unwrap_or("")
        );
    }
    t
}

/// The allocation: σ_c and ±T_c per class, the gain against one common σ*.
fn allocation_lines(a: &Allocation) -> String {
    let mut t = format!(
        "allocation ({}, maximise Σ n_c·ln σ_c; {} exact σ* by {}, {:.1} s): σ* {:.3} mm \
         (active limit: {}) against one common σ* {:.3} mm\n",
        a.objective,
        a.evaluations,
        a.search,
        a.elapsed_s,
        a.sigma_star_mm,
        a.active_limit,
        a.common_sigma_mm
    );
    for c in &a.classes {
        let _ = writeln!(
            t,
            "  class {:<16} {:>3} supports, ρ = {:.3}, σ_c {:.3} mm, ±{:.1} mm",
            c.name, c.supports, c.sigma_ratio, c.sigma_mm, c.tolerance_mm
        );
    }
    let worst = a
        .confirmation
        .criteria
        .iter()
        .map(|c| format!("{} {:.4} (limit {})", c.name, c.estimate, c.limit))
        .collect::<Vec<_>>()
        .join(", ");
    let _ = writeln!(
        t,
        "  geometric mean of the supports' tolerances {:+.1} % against the common one; \
         confirmation ({} samples, seed {}): {worst}",
        a.geometric_mean_gain * 100.0,
        a.confirmation.samples,
        a.confirmation.seed
    );
    if a.at_bound {
        t.push_str(
            "  a ratio sits at the bound 1/max_ratio or max_ratio: the limits would allow more, the \
             gain is set by errors.allocation.max_ratio\n",
        );
    }
    t
}

/// The fraction of sections expected to fail each limit at the fitted errors.
fn expected_lines(e: &ExpectedFailures) -> String {
    let mut t = format!(
        "with the errors fitted from {} surveys (σ = {} mm; {} samples; {} resampled fits; {:.1} s):\n",
        e.surveys,
        crate::units::short(e.sigma_mm),
        e.samples,
        e.resampled_fits.len(),
        e.elapsed_s
    );
    for c in &e.criteria {
        let _ = writeln!(
            t,
            "  {:<5} expected to fail {:.4} of sections (95 % interval {:.4}–{:.4}; with the \
             fit's uncertainty {:.4}–{:.4}; limit {})",
            c.name, c.estimate, c.interval.0, c.interval.1, c.range.0, c.range.1, c.limit
        );
    }
    t
}
