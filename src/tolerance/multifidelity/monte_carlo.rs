//! The multi-fidelity Monte Carlo at the study's σ values (`ocrtol montecarlo` with stiffness or
//! position errors): per σ the estimates of the mean window std, the mean force and every
//! limit's exceedance probability. n doubles from `direct_min` until every limit at every σ is
//! decided (its upper bound within its admissible probability, or its lower bound
//! ŷ − z·max(se, 1/n) above it) or n reaches `direct_max`.

use serde::{Deserialize, Serialize};

use super::super::Context;
use super::super::limits::Criteria;
use super::samples::{DirectValues, LowFidelity, direct_values};
use super::{MfAtSigma, MfRun, combine};
use crate::errors::assembly::AssemblyErrors;
use crate::progress::Observe;
use crate::sim::SimError;
use crate::surrogate::tangent::TangentModel;

/// The multi-fidelity Monte Carlo of a study (multifidelity.json's body).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MfMonteCarlo {
    /// `multifidelity` or `direct` (every sample simulated).
    pub method: String,
    /// The errors beside the heights, in words.
    pub errors: String,
    /// Samples N per σ.
    pub samples: usize,
    /// Direct simulations n (the first n samples, shared by every σ).
    pub direct: usize,
    /// n of each round.
    pub rounds: Vec<usize>,
    /// Whether n stopped at `direct_max` with a limit still undecided.
    pub direct_capped: bool,
    /// Tangent parameters of the low-fidelity model (0 for `direct`).
    pub tangent_parameters: usize,
    /// Wall time of the tangents [s].
    pub tangent_build_s: f64,
    /// The estimates, one per σ.
    pub estimates: Vec<MfAtSigma>,
}

/// Whether every limit of `e` is decided.
fn decided(criteria: &Criteria, e: &MfAtSigma) -> bool {
    let z = crate::stats::normal::inv_phi(criteria.confidence);
    e.exceedance
        .iter()
        .zip(&criteria.list)
        .all(|((_, est, upper), &(_, limit))| {
            *upper <= limit || est.estimate - z * est.se.max(1.0 / e.direct as f64) > limit
        })
}

/// The Monte Carlo of `sigmas` [m].
pub fn mf_montecarlo(
    ctx: &Context,
    errors: &AssemblyErrors,
    sigmas: &[f64],
    run: MfRun,
    obs: &dyn Observe,
) -> Result<MfMonteCarlo, SimError> {
    let criteria = Criteria::new(ctx.limits);
    let big_n = ctx.model.settings().samples;
    let describe = super::describe(errors.levels());
    if run.direct_only {
        let d = direct_values(ctx, &criteria, errors, sigmas, 0..big_n, obs)?;
        return Ok(MfMonteCarlo {
            method: "direct".into(),
            errors: describe,
            samples: big_n,
            direct: big_n,
            rounds: vec![big_n],
            direct_capped: false,
            tangent_parameters: 0,
            tangent_build_s: 0.0,
            estimates: sigmas
                .iter()
                .zip(&d)
                .map(|(&s, v)| combine(&criteria, None, v, s))
                .collect(),
        });
    }
    let tangent = TangentModel::build(ctx.surrogate, errors, obs)?;
    let low = LowFidelity::new(&tangent, ctx, &criteria, errors, big_n, obs);
    let n_max = run.direct_max.min(big_n);
    let mut n = run.direct_min.min(n_max);
    let mut direct: Vec<DirectValues> = direct_values(ctx, &criteria, errors, sigmas, 0..n, obs)?;
    let estimate = |d: &[DirectValues]| -> Vec<MfAtSigma> {
        sigmas
            .iter()
            .zip(d)
            .map(|(&s, v)| combine(&criteria, Some(&low), v, s))
            .collect()
    };
    let mut estimates = estimate(&direct);
    let mut rounds = vec![n];
    while n < n_max && !estimates.iter().all(|e| decided(&criteria, e)) {
        let n2 = (2 * n).min(n_max);
        let more = direct_values(ctx, &criteria, errors, sigmas, n..n2, obs)?;
        for (d, m) in direct.iter_mut().zip(more) {
            d.extend(m);
        }
        n = n2;
        rounds.push(n);
        estimates = estimate(&direct);
    }
    Ok(MfMonteCarlo {
        method: "multifidelity".into(),
        errors: describe,
        samples: big_n,
        direct: n,
        direct_capped: !estimates.iter().all(|e| decided(&criteria, e)),
        rounds,
        tangent_parameters: tangent.params().len(),
        tangent_build_s: tangent.build_s,
        estimates,
    })
}
