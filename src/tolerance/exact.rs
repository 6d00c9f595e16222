//! The exact method end to end: per-sample thresholds from the affine map, direct resolution of
//! the thresholds that lie beyond an outside touch (only below the range that decides σ*), σ*.

use super::ToleranceError;
use super::limits::Criteria;
use super::search::{SigmaStar, sigma_star};
use super::thresholds::{Thresholds, compute_thresholds, resolve_direct};
use crate::errors::ErrorModel;
use crate::progress::Observe;
use crate::sim::Indicators;
use crate::surrogate::AffineSurrogate;

/// The largest σ a study accepts [m] (`errors.sigma_mm` ≤ 1000 mm).
const MAX_SIGMA: f64 = 1.0;

/// How far the exact method resolves thresholds that need direct simulation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Resolve {
    /// Every limit's own σ* is exact (up to 1.5 × the overall bound): `ocrtol tolerance`
    /// reports each limit's σ* and fits each limit's exceedance curve.
    EveryLimit,
    /// Only the overall σ* and its active limit are exact: thresholds are resolved up to the
    /// overall optimistic bound, which the true σ* never exceeds (`ocrtol spans`). The other
    /// limits' σ* are then only known to be at least the overall σ*.
    Binding,
}

/// Thresholds with every not-yet-affine threshold taken as never failing (the most optimistic).
fn optimistic(thr: &Thresholds, c: usize) -> Vec<f64> {
    thr.samples
        .iter()
        .map(|s| {
            if s.sigma[c] > s.affine_until {
                f64::INFINITY
            } else {
                s.sigma[c]
            }
        })
        .collect()
}

/// σ* and the per-sample thresholds of samples 0..`errors.samples`.
///
/// With every threshold beyond an outside touch taken as never failing, each criterion's σ*
/// bounds its true value from above; thresholds below those decide the answer, so they are
/// resolved by direct simulation up to the largest of them (at most 1.5 × the overall bound).
/// Above that cap a resolved sample's threshold is reported as ∞ (`Thresholds::direct_cap`).
/// When the optimistic bound is infinite (most samples leave the affine range before failing),
/// the cap is twice the largest finite threshold or outside touch, at most 1 m.
///
/// With [`Resolve::Binding`] the cap is the overall optimistic bound itself: the count of
/// thresholds below any σ ≤ cap is then exact, so the overall σ* (≤ the bound) and its active
/// limit are the same as with [`Resolve::EveryLimit`] up to the 1 µm of the direct root search.
pub fn exact_sigma_star(
    sur: &AffineSurrogate,
    criteria: &Criteria,
    model: &ErrorModel,
    nominal: &Indicators,
    resolve: Resolve,
    progress: &dyn Observe,
) -> Result<(SigmaStar, Thresholds), ToleranceError> {
    let n = model.settings().samples;
    progress.start("thresholds", n);
    let mut thr = compute_thresholds(sur, criteria, model, n, progress);
    progress.finish();
    let opt: Vec<Vec<f64>> = (0..criteria.list.len())
        .map(|c| optimistic(&thr, c))
        .collect();
    let upper = sigma_star(&opt, criteria, nominal)?;
    let mut cap = match resolve {
        Resolve::EveryLimit => upper
            .criteria
            .iter()
            .map(|c| c.sigma_star)
            .fold(0.0, f64::max)
            .min(1.5 * upper.sigma_star),
        Resolve::Binding => upper.sigma_star,
    };
    if !cap.is_finite() {
        // Too many samples leave the affine range for the optimistic bound to be finite: resolve
        // up to twice the largest finite threshold or outside touch (at most 1 m, the largest σ
        // a study accepts).
        let largest = thr
            .samples
            .iter()
            .flat_map(|s| s.sigma.iter().chain(std::iter::once(&s.affine_until)))
            .copied()
            .filter(|v| v.is_finite())
            .fold(0.0, f64::max);
        cap = (2.0 * largest).min(MAX_SIGMA);
    }
    let todo = thr
        .samples
        .iter()
        .filter(|s| s.needs_direct() && s.affine_until < cap)
        .count();
    progress.start("direct", todo);
    resolve_direct(&mut thr, sur, criteria, model, cap, progress);
    progress.finish();
    let per: Vec<Vec<f64>> = (0..criteria.list.len()).map(|c| thr.of(c)).collect();
    let star = sigma_star(&per, criteria, nominal)?;
    if !star.sigma_star.is_finite() {
        return Err(ToleranceError::Unbounded {
            limit: "limits".into(),
            why: format!(
                "no limit binds up to σ = {:.3} mm, the range the samples resolve: every σ there \
                 is admissible, so there is no largest one to report",
                thr.direct_cap.min(MAX_SIGMA) * 1e3
            ),
        });
    }
    Ok((star, thr))
}
