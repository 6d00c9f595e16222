//! The curves over σ that `ocrtol tolerance` reports beside σ*: each limit's failing count and
//! the window-std quantiles on a grid from 0 to 1.5 σ*, read off the exact per-sample
//! thresholds, and their shape-constrained fits (clarabel).

use serde::{Deserialize, Serialize};

use super::fit::{ProbitFit, QuantileFit, fit_probit, fit_quantile};
use super::limits::Criteria;
use super::search::failing_at;
use super::thresholds::Thresholds;
use crate::stats::summary::quantile_sorted;

/// Grid intervals from 0 to 1.5 σ*.
const GRID_POINTS: usize = 60;

/// The curves over σ.
#[derive(Debug, Clone, PartialEq)]
pub struct Curves {
    /// σ grid [m], 0 to 1.5 σ*.
    pub sigma: Vec<f64>,
    /// Failing count per criterion and grid point.
    pub failing: Vec<Vec<u64>>,
    /// Whether the grid point lies in the range resolved exactly.
    pub exact: Vec<bool>,
    /// p50 of the window std [N] (samples without an exact std count as above).
    pub std_p50: Vec<f64>,
    /// p95 of the window std [N].
    pub std_p95: Vec<f64>,
    /// Fraction of samples without an exact std at the grid point.
    pub std_unknown: Vec<f64>,
}

/// The curves of the thresholds `thr` on the grid up to 1.5 × `star` [m].
pub fn curves(thr: &Thresholds, criteria: &Criteria, star: f64) -> Curves {
    let sigma: Vec<f64> = (0..=GRID_POINTS)
        .map(|j| 1.5 * star * j as f64 / GRID_POINTS as f64)
        .collect();
    let failing = (0..criteria.list.len())
        .map(|c| {
            let mut t = thr.of(c);
            t.sort_by(f64::total_cmp);
            sigma.iter().map(|&s| failing_at(&t, s)).collect()
        })
        .collect();
    let n = thr.samples.len() as f64;
    let (mut p50, mut p95, mut unknown) = (Vec::new(), Vec::new(), Vec::new());
    for &s in &sigma {
        let mut v: Vec<f64> = thr
            .samples
            .iter()
            .map(|t| t.std_at(s).unwrap_or(f64::INFINITY))
            .collect();
        v.sort_by(f64::total_cmp);
        p50.push(quantile_sorted(&v, 0.5));
        p95.push(quantile_sorted(&v, 0.95));
        unknown.push(v.iter().filter(|x| x.is_infinite()).count() as f64 / n);
    }
    Curves {
        exact: sigma.iter().map(|&s| s <= thr.direct_cap).collect(),
        sigma,
        failing,
        std_p50: p50,
        std_p95: p95,
        std_unknown: unknown,
    }
}

/// The fits of the curves (tolerance.json's `fits`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Fits {
    /// One probit fit per criterion (None where too few σ resolve failures).
    pub criteria: Vec<CriterionFit>,
    /// p50 of the window std over σ.
    pub std_p50: Option<QuantileFit>,
    /// p95 of the window std over σ.
    pub std_p95: Option<QuantileFit>,
}

/// The probit fit of one criterion's exceedance probability.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CriterionFit {
    /// Short name.
    pub name: String,
    /// The fit, or why there is none.
    pub fit: Option<ProbitFit>,
    /// Why there is no fit.
    pub no_fit: Option<String>,
    /// σ [m] at which the *fitted* probability equals the admissible one (a point estimate,
    /// without the confidence margin of σ*, so at or above it).
    #[serde(rename = "fitted_sigma_mm", with = "crate::units::mm_opt")]
    pub fitted_sigma: Option<f64>,
}

/// Fits of the curves `c` over their exactly resolved grid points (n samples, σ* `star` [m],
/// nominal judged std [N]).
pub fn fits(c: &Curves, criteria: &Criteria, n: u64, star: f64, nominal_std: f64) -> Fits {
    let exact: Vec<usize> = (0..c.sigma.len()).filter(|&j| c.exact[j]).collect();
    let xs: Vec<f64> = exact.iter().map(|&j| c.sigma[j]).collect();
    let per = criteria
        .list
        .iter()
        .zip(&c.failing)
        .map(|(&(cr, p), k)| {
            let ks: Vec<u64> = exact.iter().map(|&j| k[j]).collect();
            match fit_probit(&xs, &ks, n, star, 1.5 * star) {
                Ok(f) => CriterionFit {
                    name: cr.name().into(),
                    fitted_sigma: f.sigma_at(p, 1.5 * star),
                    fit: Some(f),
                    no_fit: None,
                },
                Err(e) => CriterionFit {
                    name: cr.name().into(),
                    fit: None,
                    no_fit: Some(e),
                    fitted_sigma: None,
                },
            }
        })
        .collect();
    let q = |v: &[f64]| {
        let ys: Vec<f64> = exact.iter().map(|&j| v[j]).collect();
        fit_quantile(&xs, &ys, nominal_std).ok()
    };
    Fits {
        criteria: per,
        std_p50: q(&c.std_p50),
        std_p95: q(&c.std_p95),
    }
}
