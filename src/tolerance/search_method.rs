//! The search method of the engine: σ* by the root search over σ ([`search_sigma_star`]), each
//! trial σ judged by a whole Monte Carlo of the study's samples on the affine map (the
//! verification path of the exact method).

use super::ToleranceError;
use super::design::Context;
use super::limits::Criteria;
use super::root_search::search_sigma_star;
use super::search::{CriterionAtSigma, SigmaStar, sigma_star};
use crate::progress::{Observe, Silent};
use crate::stats::summary::upper_bound_one_sided;
use crate::study::Distribution;
use crate::surrogate::{Method, SampleMethod, run_case};

/// Tolerance of the root search [m] (0.001 mm, the precision σ* is reported with).
pub const SEARCH_TOL: f64 = 1e-6;

/// Failing count of every criterion over the study's Monte Carlo at σ [m], and the samples
/// simulated directly.
fn failing_counts(ctx: &Context, criteria: &Criteria, sigma: f64) -> (Vec<u64>, usize) {
    let n = ctx.model.settings().samples;
    let case = run_case(
        ctx.surrogate,
        ctx.model,
        sigma * 1e3,
        n,
        Method::Surrogate,
        &Silent,
    );
    let counts = criteria.failing(case.samples.iter().map(|r| &r.indicators));
    let direct = case
        .samples
        .iter()
        .filter(|r| r.method == SampleMethod::Direct)
        .count();
    (counts, direct)
}

/// The checks of the exact method first, for the same messages: a limit the nominal section
/// fails, or one the sample count cannot certify (with normal errors the exact method would
/// judge `p_loss_max` by importance sampling then, and the message says so).
fn precheck(ctx: &Context, criteria: &Criteria) -> Result<(), ToleranceError> {
    let pre: Vec<Vec<f64>> = criteria
        .list
        .iter()
        .map(|&(c, _)| {
            let t = if criteria.fails(c, ctx.nominal) {
                0.0
            } else {
                f64::INFINITY
            };
            vec![t; ctx.model.settings().samples]
        })
        .collect();
    match sigma_star(&pre, criteria, ctx.nominal) {
        Err(ToleranceError::Uncertifiable {
            limit,
            p,
            samples,
            confidence,
            need,
            ..
        }) => Err(ToleranceError::Uncertifiable {
            exact_would_answer: limit == "limits.p_loss_max"
                && ctx.model.settings().distribution == Distribution::Normal,
            limit,
            p,
            samples,
            confidence,
            need,
        }),
        r => r.map(|_| ()),
    }
}

/// σ* by the root search: the answer, the Monte Carlo runs and the samples simulated directly
/// at σ*.
pub fn search(
    ctx: &Context,
    criteria: &Criteria,
    obs: &dyn Observe,
) -> Result<(SigmaStar, usize, usize), ToleranceError> {
    let n = ctx.model.settings().samples as u64;
    precheck(ctx, criteria)?;
    obs.start("search", 0);
    let eval = |sigma: f64| {
        let c = failing_counts(ctx, criteria, sigma).0;
        obs.inc(1);
        c
    };
    let r = search_sigma_star(&eval, n, criteria, 5e-3, SEARCH_TOL);
    obs.finish();
    let r = r?;
    let conf = criteria.confidence;
    let at: Vec<CriterionAtSigma> = criteria
        .list
        .iter()
        .zip(&r.counts_passing)
        .map(|(&(c, p), &k)| CriterionAtSigma {
            criterion: c,
            limit: p,
            failing: k,
            estimate: k as f64 / n as f64,
            upper_bound: upper_bound_one_sided(k, n, conf),
            sigma_star: f64::NAN,
        })
        .collect();
    // the active limit: the one that fails at σ*
    let (at_star, direct) = failing_counts(ctx, criteria, r.sigma_star);
    let active = criteria
        .list
        .iter()
        .zip(&at_star)
        .position(|(&(_, p), &k)| upper_bound_one_sided(k, n, conf) > p)
        .unwrap_or(0);
    let star = SigmaStar {
        sigma_star: r.sigma_star,
        active,
        criteria: at,
        samples: n,
    };
    Ok((star, r.evaluations + 1, direct))
}
