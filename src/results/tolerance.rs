//! tolerance.json (the header and the engine's [`Design`]), thresholds.csv and curves.csv.

use std::fmt::Write as _;

use serde::{Deserialize, Serialize};

use super::{INDICATOR_UNITS, Phase, ResultHeader, Units, units};
use crate::stats::summary::upper_bound_one_sided;
use crate::tolerance::curves::{Curves, Fits};
use crate::tolerance::fit::QuantileFit;
use crate::tolerance::{Criteria, Design, Thresholds};

/// File names of a tolerance run.
pub const TOLERANCE: &str = "tolerance.json";
/// The per-sample thresholds.
pub const THRESHOLDS: &str = "thresholds.csv";
/// The curves over σ.
pub const CURVES: &str = "curves.csv";

/// tolerance.json (and the `--json` output).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ToleranceFile {
    /// What produced it.
    #[serde(flatten)]
    pub header: ResultHeader,
    /// The answer.
    #[serde(flatten)]
    pub design: Design,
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
        ("sigma_ref", "m"),
        (
            "coefficients",
            "as the fit's model: probit fits in probit units of u = ln(σ/sigma_ref); std quantile fits N, N/m, N/m²",
        ),
        ("rms_residual", "probit units (criteria) or N (std quantiles)"),
        ("points", "-"),
        ("iterations", "-"),
        ("solve_time_s", "s"),
        ("elapsed_s", "s"),
        ("seconds", "s"),
    ]));
    u
}

/// A σ [m] in mm at full precision (the shortest decimal that reads back to the same value).
fn mm(v: f64) -> String {
    if v.is_finite() {
        format!("{}", v * 1e3)
    } else {
        "inf".into()
    }
}

/// thresholds.csv: one row per sample, each criterion's threshold [mm].
pub fn thresholds_csv(thr: &Thresholds, criteria: &Criteria) -> String {
    let mut s = String::from("sample");
    for (c, _) in &criteria.list {
        let _ = write!(s, ",{}_mm", c.name());
    }
    s.push_str(",affine_until_mm,method\n");
    for (i, t) in thr.samples.iter().enumerate() {
        let _ = write!(s, "{i}");
        for &v in &t.sigma {
            let _ = write!(s, ",{}", mm(v));
        }
        let _ = writeln!(s, ",{},{}", mm(t.affine_until), t.method.as_str());
    }
    s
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
        let _ = write!(s, "{:.6}", sigma * 1e3);
        for ((&(_, p), k), cf) in criteria.list.iter().zip(&c.failing).zip(&f.criteria) {
            let k = k[j];
            let fit = cf
                .fit
                .as_ref()
                .map_or(String::new(), |f| format!("{:.6e}", f.p(sigma)));
            let _ = write!(
                s,
                ",{k},{:.6e},{:.6e},{p},{fit},{}",
                k as f64 / n as f64,
                upper_bound_one_sided(k, n, criteria.confidence),
                (k == 0 || !c.exact[j]) && cf.fit.is_some()
            );
        }
        let qf = |q: &Option<QuantileFit>| {
            q.as_ref()
                .map_or(String::new(), |q| format!("{:.6}", q.at(sigma)))
        };
        let _ = writeln!(
            s,
            ",{:.6},{:.6},{:.6},{},{},{}",
            c.std_p50[j],
            c.std_p95[j],
            c.std_unknown[j],
            qf(&f.std_p50),
            qf(&f.std_p95),
            c.exact[j]
        );
    }
    s
}
