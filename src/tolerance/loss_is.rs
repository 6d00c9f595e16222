//! The engine's fallback for a tight `p_loss_max`: with normal errors and an admissible
//! probability below what `errors.samples` can certify (even no failure gives an upper bound
//! above it), σ* of contact loss by importance sampling on the affine map ([`loss_sigma_star`]),
//! and the loss row's estimate and bound just below σ*.

use serde::{Deserialize, Serialize};

use super::ToleranceError;
use super::design::{Context, Design};
use super::limits::Criteria;
use super::rare::loss_sigma_star;
use super::search::largest_admissible_count;
use crate::progress::Observe;
use crate::stats::normal::inv_phi;
use crate::stats::summary::upper_bound_one_sided;
use crate::study::Distribution;
use crate::surrogate::rare::{HalfSpaces, RareLimit};

/// IS draws per σ of the contact-loss search by importance sampling.
pub const LOSS_IS_DRAWS: usize = 10_000;

/// How contact loss was judged when `p_loss_max` is below what the samples can certify.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LossIs {
    /// Why the samples' count was not used.
    pub reason: String,
    /// σ* of the contact-loss criterion alone [m].
    #[serde(rename = "sigma_star_mm", with = "crate::units::mm")]
    pub sigma_star: f64,
    /// IS estimate of P(loss) at it.
    pub estimate: f64,
    /// Its standard error.
    pub std_error: f64,
    /// One-sided upper bound at the study's confidence (estimate + z·se).
    pub upper_bound: f64,
    /// IS draws per σ.
    pub is_samples: usize,
    /// Estimates evaluated by the bisection.
    pub evaluations: usize,
    /// Draws at σ* whose prediction also reaches zero before the window (run-in check).
    pub touch_before_range: usize,
}

/// Why the samples' count is not used (the `reason` of [`LossIs`]).
fn reason(p: f64, n: u64, confidence: f64) -> String {
    let u0 = upper_bound_one_sided(0, n, confidence);
    format!(
        "limits.p_loss_max = {p} is below what {n} sample{} can certify at {} % confidence (no \
         failure gives an upper bound of {u0:.2e}): contact loss is judged by importance \
         sampling on the affine map, {LOSS_IS_DRAWS} draws per σ (the event: the prediction \
         touches zero at a window record; a loss in the run-in is counted, not modelled, and \
         the confirmation Monte Carlo below counts the nonlinear model's losses)",
        if n == 1 { "" } else { "s" },
        confidence * 100.0
    )
}

/// σ* of contact loss by importance sampling when the samples cannot certify `p_loss_max`
/// with normal errors; None when they can (or the errors are not normal).
pub fn loss_by_importance_sampling(
    ctx: &Context,
    obs: &dyn Observe,
) -> Result<Option<LossIs>, ToleranceError> {
    let l = ctx.limits;
    let n = ctx.model.settings().samples as u64;
    if ctx.model.settings().distribution != Distribution::Normal
        || largest_admissible_count(n, l.p_loss_max, l.confidence).is_some()
    {
        return Ok(None);
    }
    obs.start("importance sampling", 0);
    let r = loss_sigma_star(
        ctx.surrogate,
        ctx.model,
        l.p_loss_max,
        l.confidence,
        LOSS_IS_DRAWS,
        ctx.model.settings().seed,
    );
    obs.finish();
    let Some(r) = r else {
        return Err(ToleranceError::Unbounded {
            limit: "limits.p_loss_max".into(),
            why: format!(
                "P(contact loss) stays below {} up to σ = 1000 mm by importance sampling, so \
                 there is no largest σ to report",
                l.p_loss_max
            ),
        });
    };
    Ok(Some(LossIs {
        reason: reason(l.p_loss_max, n, l.confidence),
        sigma_star: r.sigma_star,
        estimate: r.at.estimate,
        std_error: r.at.std_error,
        upper_bound: r.upper_bound,
        is_samples: LOSS_IS_DRAWS,
        evaluations: r.evaluations,
        touch_before_range: r.at.touch_before_range,
    }))
}

/// The loss row of `d`: estimate and one-sided bound by importance sampling just below σ*.
pub fn loss_row(ctx: &Context, criteria: &Criteria, d: &mut Design) {
    let h = HalfSpaces::new(ctx.surrogate, ctx.model, RareLimit::Loss, false);
    let r = h.estimate(
        d.sigma_star * (1.0 - 1e-9),
        LOSS_IS_DRAWS,
        ctx.model.settings().seed,
    );
    let z = inv_phi(criteria.confidence);
    if let Some(c) = d.criteria.iter_mut().find(|c| c.name == "loss") {
        c.estimate = r.estimate;
        c.upper_bound = (r.estimate + z * r.std_error).min(r.bounds.1);
    }
}
