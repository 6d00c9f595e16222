//! σ* of the contact-loss criterion by importance sampling, for an admissible probability below
//! what the sample count can certify (with N samples and no failure the one-sided upper bound
//! is still ≈ 3/N): the largest σ at which the one-sided upper bound estimate + z·se (z at the
//! study's confidence) of the rare-event estimate on the affine map (`surrogate::rare`) stays
//! within `p_loss_max`. The draws are common random numbers across σ; the bound grows with σ
//! (tested on the paper study), and bisection finds where it crosses the limit.

use crate::errors::ErrorModel;
use serde::Serialize;

use crate::stats::normal::inv_phi;
use crate::surrogate::AffineSurrogate;
use crate::surrogate::rare::{HalfSpaces, RareEstimate, RareLimit};

/// The largest σ a study accepts [m].
const MAX_SIGMA: f64 = 1.0;
/// Bisection stops at this bracket width [m] (1 µm, as the direct root search).
const TOL_SIGMA: f64 = 1e-6;

/// The answer.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LossSigmaStar {
    /// Largest σ whose upper bound is within the limit [m] (the bracket's lower end).
    pub sigma_star: f64,
    /// The estimate at σ*.
    pub at: RareEstimate,
    /// The one-sided upper bound at σ* (estimate + z·se).
    pub upper_bound: f64,
    /// z of the study's confidence.
    pub z: f64,
    /// Estimates evaluated.
    pub evaluations: usize,
}

/// σ* of P(contact loss in the window) ≤ `p_max` at one-sided `confidence`, from `draws` IS
/// draws of `seed` per σ. None when even 1 m keeps the bound within `p_max`.
pub fn loss_sigma_star(
    sur: &AffineSurrogate,
    model: &ErrorModel,
    p_max: f64,
    confidence: f64,
    draws: usize,
    seed: u64,
) -> Option<LossSigmaStar> {
    let h = HalfSpaces::new(sur, model, RareLimit::Loss, false);
    let z = inv_phi(confidence);
    let mut evaluations = 0;
    let mut at = |sigma: f64| {
        evaluations += 1;
        let r = h.estimate(sigma, draws, seed);
        let up = (r.estimate + z * r.std_error).min(r.bounds.1);
        (r, up)
    };
    let (mut lo, mut hi) = (0.0, 1e-3);
    let mut lo_est = at(0.0);
    loop {
        let e = at(hi);
        if e.1 > p_max {
            break;
        }
        lo = hi;
        lo_est = e;
        if hi >= MAX_SIGMA {
            return None;
        }
        hi = (2.0 * hi).min(MAX_SIGMA);
    }
    while hi - lo > TOL_SIGMA {
        let mid = 0.5 * (lo + hi);
        let e = at(mid);
        if e.1 > p_max {
            hi = mid;
        } else {
            lo = mid;
            lo_est = e;
        }
    }
    Some(LossSigmaStar {
        sigma_star: lo,
        upper_bound: lo_est.1,
        at: lo_est.0,
        z,
        evaluations,
    })
}
