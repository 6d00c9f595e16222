//! One sample's thresholds beyond its affine range, on the direct model: where the prediction
//! touches zero outside the window at σ = `lo` below a threshold, the window indicators above
//! `lo` are no longer affine, so the threshold is found by argmin's Brent root finder over σ on
//! the criterion's signed margin (`Criteria::margin`), each trial σ a direct simulation resumed
//! from the surrogate's stored states.
//!
//! The sample passes at `lo` (exact, affine) and is simulated at the middle of (lo, cap] and at
//! `cap`; the first of these probes at which a criterion fails closes its bracket, and a
//! criterion it passes at both is taken to pass on the whole of (lo, cap]: its threshold lies
//! beyond the resolved range (∞). The margin is continuous in σ while contact
//! holds and steps up where contact is lost in the window, so Brent converges to the first
//! failing σ either way (its bisection steps guarantee it); the threshold reported is the
//! smallest failing σ evaluated, within `tol` of a passing one where the margin is monotone.

use std::cell::RefCell;

use argmin::core::{CostFunction, Error, Executor};
use argmin::solver::brent::BrentRoot;

use super::limits::Criteria;
use crate::sim::Indicators;
use crate::surrogate::{AffineSurrogate, SampleMethod};

/// Brent iterations at most per threshold (it needs about 10 on the paper study).
const MAX_ITERS: u64 = 100;

/// The direct indicators of one sample along its direction z, memoised per σ.
struct Along<'a> {
    sur: &'a AffineSurrogate<'a>,
    z: &'a [f64],
    seen: RefCell<Vec<(f64, Indicators)>>,
    runs: RefCell<usize>,
}

impl Along<'_> {
    fn at(&self, sigma: f64) -> Indicators {
        if let Some((_, ind)) = self.seen.borrow().iter().find(|(s, _)| *s == sigma) {
            return *ind;
        }
        let d = offsets_at(self.z, sigma);
        let r = self.sur.evaluate(&d);
        if r.method == SampleMethod::Direct {
            *self.runs.borrow_mut() += 1;
        }
        self.seen.borrow_mut().push((sigma, r.indicators));
        r.indicators
    }
}

/// The margin of criterion `c` along σ, as argmin's cost.
struct MarginOf<'a> {
    along: &'a Along<'a>,
    criteria: &'a Criteria,
    c: usize,
}

impl CostFunction for MarginOf<'_> {
    type Param = f64;
    type Output = f64;
    fn cost(&self, sigma: &f64) -> Result<f64, Error> {
        let crit = self.criteria.list[self.c].0;
        Ok(self.criteria.margin(crit, &self.along.at(*sigma)))
    }
}

/// The two probes of (lo, cap] [m]: its middle and its end.
pub(crate) fn probe_sigmas(lo: f64, cap: f64) -> [f64; 2] {
    [0.5 * (lo + cap), cap]
}

/// The offsets σ·z [m] of the sample with standardised draws `z` at σ [m].
pub(crate) fn offsets_at(z: &[f64], sigma: f64) -> Vec<f64> {
    z.iter().map(|v| v * sigma).collect()
}

/// Resolves the thresholds `sigma` [m] (order of `criteria.list`) of the sample with standardised
/// draws `z` that lie above `lo` [m], its first outside touch, up to `cap` [m] (> `lo`), to
/// within `tol` [m]. Thresholds at or below `lo` are exact already and kept. `probes` are the
/// indicators at [`probe_sigmas`] when already simulated (as lanes of a shared run). Returns
/// the direct simulations run here.
pub(crate) fn resolve_sample(
    sur: &AffineSurrogate,
    criteria: &Criteria,
    z: &[f64],
    (lo, cap): (f64, f64),
    tol: f64,
    probes: Option<[Indicators; 2]>,
    sigma: &mut [f64],
) -> usize {
    let seen = match probes {
        Some([a, b]) => {
            let [m, c] = probe_sigmas(lo, cap);
            vec![(m, a), (c, b)]
        }
        None => Vec::new(),
    };
    let along = Along {
        sur,
        z,
        seen: RefCell::new(seen),
        runs: RefCell::new(0),
    };
    // just below the touch the prediction is exact (no direct run) and passes every criterion
    // whose threshold lies above it
    let below = lo * (1.0 - 1e-9);
    for (c, sc) in sigma.iter_mut().enumerate() {
        if *sc <= lo {
            continue;
        }
        let crit = criteria.list[c].0;
        // probes at the middle and the end of (lo, cap]: the first failing one closes the bracket
        let [mid, cap] = probe_sigmas(lo, cap);
        let (a, b) = if criteria.fails(crit, &along.at(mid)) {
            (below, mid)
        } else if criteria.fails(crit, &along.at(cap)) {
            (mid, cap)
        } else {
            *sc = f64::INFINITY;
            continue;
        };
        let problem = MarginOf {
            along: &along,
            criteria,
            c,
        };
        // Brent's result is only a starting point for the read-out below: with a step in the
        // margin the iterate with the smallest |f| need not be the failing end.
        let brent = Executor::new(problem, BrentRoot::new(a, b, tol))
            .configure(|s| s.max_iters(MAX_ITERS))
            .run();
        if brent.is_err() {
            // no sign change seen by Brent (a margin of exactly 0 at an end): plain bisection
            let (mut a, mut b) = (a, b);
            while b - a > tol {
                let mid = 0.5 * (a + b);
                if criteria.fails(crit, &along.at(mid)) {
                    b = mid;
                } else {
                    a = mid;
                }
            }
        }
        // the smallest failing σ evaluated (conservative where the margin is not monotone)
        let seen = along.seen.borrow();
        let first_fail = seen
            .iter()
            .filter(|(_, ind)| criteria.fails(crit, ind))
            .map(|(s, _)| *s)
            .fold(f64::INFINITY, f64::min);
        *sc = first_fail;
    }
    along.runs.into_inner()
}
