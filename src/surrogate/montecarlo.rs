//! Monte Carlo of support-height errors: for one σ, every sample i takes its standardised draws
//! z from stream (seed, i) (common random numbers across σ), offsets δ = σ z, and its indicators
//! from the surrogate (or by direct simulation). Parallel over samples with rayon; results are
//! ordered by sample id and do not depend on the thread count.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::affine::{AffineSurrogate, SampleMethod, SampleResult};
use crate::errors::ErrorModel;
use crate::progress::Observe;
use crate::stats::summary::{Distribution as Dist, clopper_pearson, describe};

/// How samples are evaluated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// Affine surrogate; direct simulation only for samples predicted to lose contact.
    Surrogate,
    /// Direct nonlinear simulation of every sample (for validation).
    Direct,
}

/// Samples of one σ.
#[derive(Debug, Clone)]
pub struct CaseResult {
    /// σ [mm].
    pub sigma_mm: f64,
    /// Population standard deviation of the offset distribution sampled [mm], of the support
    /// with the largest: σ times the standard deviation of the standardised draws (1 for
    /// `normal`), times √(1 + r²) with a long-wave part, times the largest ρ with classes.
    pub offset_std_mm: f64,
    /// One result per sample, ordered by sample id.
    pub samples: Vec<SampleResult>,
    /// Wall time of the case [s].
    pub elapsed_s: f64,
}

/// Samples evaluated together by one worker (one matrix product).
const BATCH: usize = 64;

/// Offsets [m] of the free supports that sample `i` applies at σ = `sigma_mm`: its unit offsets
/// A·z (draws z from stream (seed, i)) times σ. What [`run_case`] evaluates.
pub fn sample_offsets(model: &ErrorModel, i: usize, sigma_mm: f64) -> Vec<f64> {
    let sigma = sigma_mm * 1e-3;
    model.unit_offsets(i).iter().map(|v| v * sigma).collect()
}

/// Runs `n` samples at σ = `sigma_mm`. `progress` is called with the number of samples just
/// finished (from worker threads).
pub fn run_case(
    sur: &AffineSurrogate,
    model: &ErrorModel,
    sigma_mm: f64,
    n: usize,
    method: Method,
    progress: &dyn Observe,
) -> CaseResult {
    let t0 = std::time::Instant::now();
    let draw = |i: usize| -> Vec<f64> { sample_offsets(model, i, sigma_mm) };
    let ids: Vec<usize> = (0..n).collect();
    let samples: Vec<SampleResult> = ids
        .par_chunks(BATCH)
        .flat_map_iter(|chunk| {
            let ds: Vec<Vec<f64>> = chunk.iter().map(|&i| draw(i)).collect();
            let r: Vec<SampleResult> = match method {
                Method::Surrogate => sur.evaluate_batch(&ds),
                Method::Direct => ds
                    .iter()
                    .map(|d| SampleResult {
                        indicators: sur.direct(d),
                        method: SampleMethod::Direct,
                    })
                    .collect(),
            };
            progress.inc(chunk.len());
            r
        })
        .collect();
    CaseResult {
        sigma_mm,
        offset_std_mm: sigma_mm * model.largest_std(),
        samples,
        elapsed_s: t0.elapsed().as_secs_f64(),
    }
}

/// Summary of one σ (an entry of `cases` in summary.json). Forces in N.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CaseSummary {
    /// σ [mm].
    pub sigma_mm: f64,
    /// Population standard deviation of the offsets actually sampled [mm] (analytic, of the
    /// distribution): σ for `normal`, less for `truncated-normal`, σ·T/√3 for `uniform`.
    pub offset_std_mm: f64,
    /// Samples.
    pub samples: usize,
    /// Samples simulated directly.
    pub direct_samples: usize,
    /// Window max of the raw force [N].
    pub max: Dist,
    /// Window min of the raw force [N].
    pub min: Dist,
    /// Window std of the raw force [N].
    pub std: Dist,
    /// Window max − min of the raw force [N].
    pub range: Dist,
    /// Fraction of samples that lose contact in the window.
    pub p_loss: f64,
    /// 95 % Clopper–Pearson interval of `p_loss`.
    pub p_loss_ci: (f64, f64),
    /// Fraction of samples that lose contact anywhere from the start to the end of the window.
    pub p_loss_any: f64,
    /// Fraction of samples whose window std is below the nominal one (by more than rounding:
    /// a relative 1e-9).
    pub frac_std_below_nominal: f64,
    /// Wall time of the case [s].
    pub elapsed_s: f64,
    /// Rare-event estimates on the affine map (`montecarlo --rare-events`), flattened into the
    /// case: `p_loss_is`, `p_loss_bounds`, ….
    #[serde(flatten)]
    pub rare: Option<super::rare::RareCase>,
}

/// Relative margin below the nominal std that counts as "below": the surrogate and the direct
/// simulation compute the same std in a different order, which differs by ~1e-15.
const STD_TOLERANCE: f64 = 1e-9;

/// Summarises a case against the nominal window std [N].
pub fn summarize(case: &CaseResult, nominal_std: f64) -> CaseSummary {
    let s = &case.samples;
    let pick = |f: &dyn Fn(&SampleResult) -> f64| -> Dist {
        describe(&s.iter().map(f).collect::<Vec<_>>()).expect("at least one finite sample")
    };
    let n = s.len();
    let lost = s.iter().filter(|r| r.indicators.contact_loss).count();
    let any = s.iter().filter(|r| r.indicators.loss_any).count();
    CaseSummary {
        sigma_mm: case.sigma_mm,
        offset_std_mm: case.offset_std_mm,
        samples: n,
        direct_samples: s
            .iter()
            .filter(|r| r.method == SampleMethod::Direct)
            .count(),
        max: pick(&|r| r.indicators.max),
        min: pick(&|r| r.indicators.min),
        std: pick(&|r| r.indicators.std),
        range: pick(&|r| r.indicators.max - r.indicators.min),
        p_loss: lost as f64 / n as f64,
        p_loss_ci: clopper_pearson(lost as u64, n as u64, 0.95).expect("n ≥ 1"),
        p_loss_any: any as f64 / n as f64,
        frac_std_below_nominal: s
            .iter()
            .filter(|r| r.indicators.std < nominal_std * (1.0 - STD_TOLERANCE))
            .count() as f64
            / n as f64,
        elapsed_s: case.elapsed_s,
        rare: None,
    }
}
