//! What fraction of sections is expected to fail each limit with the errors fitted from surveys
//! (`[errors.survey_fit]`, written by `ocrtol errors-fit`): a Monte Carlo of the study's samples
//! at the fitted σ under the fitted model (exact: the affine map while in contact, direct
//! simulation after a loss), with its 95 % Clopper–Pearson interval, and the same Monte Carlo
//! under each resampled fit, whose range carries the uncertainty of the fit itself. Pure.

use serde::{Deserialize, Serialize};

use super::design::Context;
use super::limits::Criteria;
use crate::errors::ErrorModel;
use crate::progress::{Observe, Silent};
use crate::stats::summary::clopper_pearson;
use crate::study::FittedErrors;
use crate::surrogate::{Method, run_case};

/// Confidence of the two-sided interval of each fraction.
const LEVEL: f64 = 0.95;

/// One limit's expected failing fraction.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ExpectedCriterion {
    /// Short name: loss, std, max, min.
    pub name: String,
    /// Study key of the limit.
    pub key: String,
    /// Admissible probability.
    pub limit: f64,
    /// Samples failing at the fitted errors.
    pub failing: u64,
    /// Fraction failing (point estimate).
    pub estimate: f64,
    /// Its two-sided 95 % Clopper–Pearson interval (sampling only).
    pub interval: (f64, f64),
    /// The fraction under each resampled fit.
    pub resampled: Vec<f64>,
    /// [smallest, largest] of the estimate, the interval's ends and the resampled fractions:
    /// sampling and fit uncertainty together.
    pub range: (f64, f64),
}

/// The expected failures at the fitted errors.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ExpectedFailures {
    /// The fitted short-wave σ [mm].
    pub sigma_mm: f64,
    /// Surveys of the fit.
    pub surveys: usize,
    /// Samples per Monte Carlo.
    pub samples: usize,
    /// The resampled fits used.
    pub resampled_fits: Vec<FittedErrors>,
    /// Per limit.
    pub criteria: Vec<ExpectedCriterion>,
    /// Wall time [s].
    pub elapsed_s: f64,
}

/// The expected failures of `ctx` at σ = `sigma_mm` (the study's fitted σ) and under each of
/// `fits`; `progress.inc` after each Monte Carlo.
pub fn expected_failures(
    ctx: &Context,
    sigma_mm: f64,
    surveys: usize,
    fits: &[FittedErrors],
    progress: &dyn Observe,
) -> ExpectedFailures {
    let t0 = std::time::Instant::now();
    let criteria = Criteria::new(ctx.limits);
    let n = ctx.model.settings().samples;
    progress.start("expected failures", 1 + fits.len());
    let count = |model: &ErrorModel, sigma_mm: f64| -> Vec<u64> {
        let case = run_case(
            ctx.surrogate,
            model,
            sigma_mm,
            n,
            Method::Surrogate,
            &Silent,
        );
        progress.inc(1);
        criteria.failing(case.samples.iter().map(|r| &r.indicators))
    };
    let fitted = count(ctx.model, sigma_mm);
    let resampled: Vec<Vec<u64>> = fits
        .iter()
        .map(|f| {
            let r = f.long_wave_sigma_mm / f.sigma_mm;
            count(
                &ctx.model.with_long_wave(r, f.correlation_length_m),
                f.sigma_mm,
            )
        })
        .collect();
    progress.finish();
    let nf = n as f64;
    let list = criteria
        .list
        .iter()
        .enumerate()
        .map(|(c, &(crit, limit))| {
            let k = fitted[c];
            let interval = clopper_pearson(k, n as u64, LEVEL).unwrap_or((0.0, 1.0));
            let res: Vec<f64> = resampled.iter().map(|v| v[c] as f64 / nf).collect();
            let all = res.iter().copied().chain([interval.0, interval.1]);
            let range = all.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
                (a.min(x), b.max(x))
            });
            ExpectedCriterion {
                name: crit.name().into(),
                key: crit.key().into(),
                limit,
                failing: k,
                estimate: k as f64 / nf,
                interval,
                resampled: res,
                range,
            }
        })
        .collect();
    ExpectedFailures {
        sigma_mm,
        surveys,
        samples: n,
        resampled_fits: fits.to_vec(),
        criteria: list,
        elapsed_s: t0.elapsed().as_secs_f64(),
    }
}
