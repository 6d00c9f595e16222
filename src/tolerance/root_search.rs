//! The independent verification path: σ* found by a root search over σ (argmin's Brent root
//! finder), each trial σ judged by a whole Monte Carlo at that σ (common random numbers). The
//! criterion f(σ) = maxᶜ (upper boundᶜ(σ) − limitᶜ) is ≤ 0 exactly where σ is admissible; it is a
//! step function of σ, so the search converges to the step (σ*) within its tolerance.

use argmin::core::{CostFunction, Error, Executor, State};
use argmin::solver::brent::BrentRoot;

use super::ToleranceError;
use super::limits::Criteria;
use crate::stats::summary::upper_bound_one_sided;

/// The margin f(σ) of one trial: positive when some bound exceeds its limit.
pub fn margin(counts: &[u64], n: u64, criteria: &Criteria) -> f64 {
    counts
        .iter()
        .zip(&criteria.list)
        .map(|(&k, &(_, p))| upper_bound_one_sided(k, n, criteria.confidence) - p)
        .fold(f64::NEG_INFINITY, f64::max)
}

struct Margin<'a, E: Fn(f64) -> Vec<u64>> {
    eval: &'a E,
    n: u64,
    criteria: &'a Criteria,
}

impl<E: Fn(f64) -> Vec<u64>> CostFunction for Margin<'_, E> {
    type Param = f64;
    type Output = f64;
    fn cost(&self, sigma: &f64) -> Result<f64, Error> {
        Ok(margin(&(self.eval)(*sigma), self.n, self.criteria))
    }
}

/// Result of the root search.
#[derive(Debug, Clone, PartialEq)]
pub struct SearchResult {
    /// σ* within `tol` [m]: the failing end of the final bracket (inadmissible).
    pub sigma_star: f64,
    /// The admissible end of the final bracket [m], σ* − passing ≤ `tol`.
    pub passing: f64,
    /// Failing counts at `passing` (the standing just below σ*).
    pub counts_passing: Vec<u64>,
    /// Monte Carlo runs (trial σ values) it took, bracketing included.
    pub evaluations: usize,
}

/// Searches σ* [m] to within `tol` [m]. `eval(σ)` returns the failing count of every criterion
/// (in the order of `criteria.list`) over `n` samples at σ. The bracket starts at [0, `first`] and
/// grows its upper end by a quarter until σ is inadmissible there (at most 60 steps; gently,
/// because large σ send many samples to direct simulation). After Brent, the bracket is closed
/// to within `tol` around the step: a failing σ* and an admissible σ* − tol.
pub fn search_sigma_star<E: Fn(f64) -> Vec<u64>>(
    eval: &E,
    n: u64,
    criteria: &Criteria,
    first: f64,
    tol: f64,
) -> Result<SearchResult, ToleranceError> {
    let counter = std::cell::Cell::new(0usize);
    let counted = |s: f64| {
        counter.set(counter.get() + 1);
        eval(s)
    };
    let f0 = margin(&counted(0.0), n, criteria);
    if f0 > 0.0 {
        return Err(ToleranceError::NominalFails {
            limit: "limits".into(),
            why: "σ = 0 is not admissible (the nominal section or the sample count fails a limit)"
                .into(),
        });
    }
    let mut hi = first;
    let mut steps = 0;
    while margin(&counted(hi), n, criteria) <= 0.0 {
        hi *= 1.25;
        steps += 1;
        if steps > 60 {
            return Err(ToleranceError::Unbounded {
                limit: "limits".into(),
                why: format!("every σ up to {:.3} m is admissible: no upper bound", hi),
            });
        }
    }
    let problem = Margin {
        eval: &counted,
        n,
        criteria,
    };
    let solver = BrentRoot::new(0.0, hi, tol);
    let res = Executor::new(problem, solver)
        .configure(|s| s.max_iters(200))
        .run()
        .map_err(|e| ToleranceError::SearchFailed(e.to_string()))?;
    // the last iterate, not the "best" one: |f| is no distance to the step of a step function
    let b = *res.state().get_param().unwrap_or(&hi);
    // close the bracket: a failing σ* and an admissible σ* − tol (a few steps at most)
    let (mut fail, mut pass);
    let cb = counted(b);
    if margin(&cb, n, criteria) > 0.0 {
        fail = b;
        pass = (b - tol).max(0.0);
        let mut cp = counted(pass);
        while margin(&cp, n, criteria) > 0.0 {
            fail = pass;
            pass = (pass - tol).max(0.0);
            cp = counted(pass);
        }
        return Ok(SearchResult {
            sigma_star: fail,
            passing: pass,
            counts_passing: cp,
            evaluations: counter.get(),
        });
    }
    pass = b;
    let mut cp = cb;
    loop {
        fail = pass + tol;
        let cf = counted(fail);
        if margin(&cf, n, criteria) > 0.0 {
            break;
        }
        pass = fail;
        cp = cf;
    }
    Ok(SearchResult {
        sigma_star: fail,
        passing: pass,
        counts_passing: cp,
        evaluations: counter.get(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::LimitSettings;

    #[test]
    fn finds_the_step_of_a_synthetic_threshold_set() {
        // 1000 samples with thresholds i·10 µm: k(σ) = #{tᵢ ≤ σ}
        let criteria = Criteria::new(&LimitSettings {
            p_loss_max: 0.1,
            ..Default::default()
        });
        let n = 1000u64;
        let t: Vec<f64> = (1..=n).map(|i| i as f64 * 1e-5).collect();
        let eval = |s: f64| vec![t.iter().filter(|&&x| x <= s).count() as u64];
        let exact = {
            let k = super::super::search::largest_admissible_count(n, 0.1, 0.95).unwrap();
            t[k as usize]
        };
        let r = search_sigma_star(&eval, n, &criteria, 1e-3, 1e-7).unwrap();
        assert!(
            (r.sigma_star - exact).abs() <= 1e-7,
            "{} vs {exact}",
            r.sigma_star
        );
        assert!(r.evaluations < 60, "{}", r.evaluations);
    }
}
