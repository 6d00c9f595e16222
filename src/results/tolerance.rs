//! tolerance.json (the header and the engine's [`Design`]), thresholds.csv and curves.csv.

use std::fmt::Write as _;

use serde::{Deserialize, Serialize};

use super::csv_format::{count, flag, force_n, length_mm, probability};
use super::{INDICATOR_UNITS, Phase, ResultHeader, Units, units};
use crate::stats::summary::upper_bound_one_sided;
use crate::tolerance::allocation::Allocation;
use crate::tolerance::curves::{Curves, Fits};
use crate::tolerance::expected::ExpectedFailures;
use crate::tolerance::fit::QuantileFit;
use crate::tolerance::frontier::Frontier;
use crate::tolerance::{Criteria, Design, Thresholds};

/// File names of a tolerance run.
pub const TOLERANCE: &str = "tolerance.json";
/// The per-sample thresholds.
pub const THRESHOLDS: &str = "thresholds.csv";
/// The curves over σ.
pub const CURVES: &str = "curves.csv";
/// The frontier (`--frontier`).
pub const FRONTIER: &str = "frontier.csv";

/// tolerance.json (and the `--json` output).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ToleranceFile {
    /// What produced it.
    #[serde(flatten)]
    pub header: ResultHeader,
    /// The answer.
    #[serde(flatten)]
    pub design: Design,
    /// σ* along each long-wave ratio (`--frontier`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frontier: Option<Frontier>,
    /// The allocation of σ between the support classes (`[errors.allocation]`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub allocation: Option<Allocation>,
    /// The fraction of sections expected to fail each limit at the errors fitted from surveys
    /// (`[errors.survey_fit]`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub expected_failures: Option<ExpectedFailures>,
    /// σ* of the heights given the stiffness and position errors (multi-fidelity or direct);
    /// `design` beside it is the heights alone.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub multifidelity: Option<crate::tolerance::multifidelity::MfDesign>,
    /// Wall time [s].
    pub elapsed_s: f64,
    /// Wall time of each phase [s], in the order they ran.
    pub phases_s: Vec<Phase>,
}

/// Units of tolerance.json's fields.
pub fn tolerance_units() -> Units {
    let mut u = units(INDICATOR_UNITS);
    u.extend(units(&[
        ("format_version", "-"),
        ("loss_importance_sampling", "-"),
        ("is_samples", "-"),
        ("evaluations", "-"),
        ("touch_before_range", "-"),
        ("std_error", "-"),
        ("search_evaluations", "-"),
        ("seed", "-"),
        ("samples", "-"),
        ("confidence", "-"),
        ("sigma_star_mm", "mm"),
        ("k_tolerance", "-"),
        ("tolerance_mm", "mm"),
        ("offset_std_at_sigma_star_mm", "mm"),
        ("limit", "-"),
        ("failing", "-"),
        ("estimate", "-"),
        ("upper_bound", "-"),
        ("p_support_outside_tolerance", "-"),
        ("sigma_mm", "mm"),
        ("direct_samples", "-"),
        ("direct_runs", "-"),
        ("direct_cap_mm", "mm"),
        ("nominal_std_judged", "N"),
        ("fitted_sigma_mm", "mm"),
        ("sigma_ref_mm", "mm"),
        (
            "coefficients",
            "as the fit's model: probit fits in probit units of u = ln(σ/sigma_ref_mm); std quantile fits N, N/mm, N/mm² (σ in mm)",
        ),
        ("rms_residual", "probit units (criteria) or N (std quantiles)"),
        ("points", "-"),
        ("iterations", "-"),
        ("solve_time_s", "s"),
        ("elapsed_s", "s"),
        ("seconds", "s"),
        ("error_model", "-"),
        ("specification", "-"),
        ("long_wave_sigma_mm", "mm"),
        ("absolute_std_mm", "mm"),
        ("adjacent_std_mm", "mm"),
        ("adjacent_span_m", "m"),
        ("k", "-"),
        ("tolerance_abs_mm", "mm"),
        ("tolerance_adj_mm", "mm"),
        ("classes", "-"),
        ("name", "-"),
        ("supports", "-"),
        ("sigma_ratio", "-"),
        ("std_mm", "mm"),
        ("frontier", "-"),
        ("correlation_length_m", "m"),
        ("ratio", "-"),
        ("active_limit", "-"),
        ("no_answer", "-"),
        ("allocation", "-"),
        ("objective", "-"),
        ("reference", "-"),
        ("common_sigma_mm", "mm"),
        ("objective_value", "log mm (Σ supports × ln(σ / 1 mm))"),
        ("common_objective_value", "log mm (Σ supports × ln(σ / 1 mm))"),
        ("geometric_mean_gain", "-"),
        ("search", "-"),
        ("at_bound", "-"),
        ("expected_failures", "-"),
        ("surveys", "-"),
        ("resampled_fits", "-"),
        ("interval", "-"),
        ("resampled", "-"),
        ("range", "-"),
        ("key", "-"),
    ]));
    u
}

/// thresholds.csv: one row per sample, each criterion's threshold σ [mm] (`inf` where the
/// sample meets that limit at every σ of the resolved range).
pub fn thresholds_csv(thr: &Thresholds, criteria: &Criteria) -> String {
    let mut s = String::from("sample");
    for (c, _) in &criteria.list {
        let _ = write!(s, ",{}", threshold_column(c.name()));
    }
    s.push_str(",sigma_affine_valid_until_mm,method\n");
    let mm = |v: f64| length_mm(v * 1e3);
    for (i, t) in thr.samples.iter().enumerate() {
        s.push_str(&count(i));
        for &v in &t.sigma {
            let _ = write!(s, ",{}", mm(v));
        }
        let _ = writeln!(s, ",{},{}", mm(t.affine_until), t.method.as_str());
    }
    s
}

/// The thresholds.csv column of criterion `name` (`loss`, `std`, `max`, `min`).
pub fn threshold_column(name: &str) -> String {
    format!("sigma_first_fail_{name}_mm")
}

/// curves.csv: one row per σ of the grid, each criterion's counts and fit, the std quantiles.
pub fn curves_csv(c: &Curves, criteria: &Criteria, n: u64, f: &Fits) -> String {
    let mut s = String::from("sigma_mm");
    for (cr, _) in &criteria.list {
        let _ = write!(
            s,
            ",{0}_failing,{0}_estimate,{0}_upper_bound,{0}_limit,{0}_fit,{0}_fit_model_based",
            cr.name()
        );
    }
    s.push_str(",std_p50_n,std_p95_n,std_unknown_fraction,std_p50_fit_n,std_p95_fit_n,exact\n");
    for j in 0..c.sigma.len() {
        let sigma = c.sigma[j];
        s.push_str(&length_mm(sigma * 1e3));
        for ((&(_, p), k), cf) in criteria.list.iter().zip(&c.failing).zip(&f.criteria) {
            let k = k[j];
            let fit = cf
                .fit
                .as_ref()
                .map_or(String::new(), |f| probability(f.p(sigma)));
            let _ = write!(
                s,
                ",{k},{},{},{},{fit},{}",
                probability(k as f64 / n as f64),
                probability(upper_bound_one_sided(k, n, criteria.confidence)),
                probability(p),
                flag((k == 0 || !c.exact[j]) && cf.fit.is_some())
            );
        }
        let qf =
            |q: &Option<QuantileFit>| q.as_ref().map_or(String::new(), |q| force_n(q.at(sigma)));
        let _ = writeln!(
            s,
            ",{},{},{},{},{},{}",
            force_n(c.std_p50[j]),
            force_n(c.std_p95[j]),
            probability(c.std_unknown[j]),
            qf(&f.std_p50),
            qf(&f.std_p95),
            flag(c.exact[j])
        );
    }
    s
}

/// frontier.csv: one row per ratio r, σ* of each component, the tolerances and the active limit
/// (empty cells on a ray without an admissible σ).
pub fn frontier_csv(f: &Frontier) -> String {
    let mut s = String::from(
        "ratio,sigma_short_mm,sigma_long_mm,absolute_std_mm,adjacent_std_mm,tolerance_abs_mm,\
         tolerance_adj_mm,active_limit\n",
    );
    let mm = |v: Option<f64>| v.map(length_mm).unwrap_or_default();
    for p in &f.points {
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{}",
            crate::units::short(p.ratio),
            mm(p.sigma_mm),
            mm(p.long_wave_sigma_mm),
            mm(p.absolute_std_mm),
            mm(p.adjacent_std_mm),
            mm(p.tolerance_abs_mm),
            mm(p.tolerance_adj_mm),
            p.active_limit.as_deref().unwrap_or("")
        );
    }
    s
}
