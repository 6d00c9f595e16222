//! Refinement of a grid optimum: the bracket around the best grid point, and a one-dimensional
//! minimisation inside it with argmin (Brent's method or golden-section search). The minimiser
//! only finds the optimum the bracket holds: the grid must be fine enough to bracket it.

use std::sync::Mutex;

use argmin::core::{CostFunction, Error, Executor, State};
use argmin::solver::brent::BrentOpt;
use argmin::solver::goldensectionsearch::GoldenSectionSearch;
use serde::Serialize;

use crate::study::spans::OptMethod;

/// The bracket [lo, hi] around the best of `points` (x, cost), minimising the cost among the
/// points with x inside `range`: its neighbours in x (the best point itself at an end of the
/// grid), clipped to `range`. Returns (index of the best point in `points`, lo, hi); None when
/// no point lies in the range.
pub fn bracket(points: &[(f64, f64)], range: (f64, f64)) -> Option<(usize, f64, f64)> {
    let mut order: Vec<usize> = (0..points.len()).collect();
    order.sort_by(|&a, &b| points[a].0.total_cmp(&points[b].0));
    let inside = |i: usize| points[i].0 >= range.0 && points[i].0 <= range.1;
    // the smallest cost; of equal costs the smallest x, so ties do not depend on the order given
    let pos = (0..order.len())
        .filter(|&k| inside(order[k]))
        .min_by(|&a, &b| {
            points[order[a]]
                .1
                .total_cmp(&points[order[b]].1)
                .then(points[order[a]].0.total_cmp(&points[order[b]].0))
        })?;
    let best = order[pos];
    let x = points[best].0;
    let lo = if pos > 0 { points[order[pos - 1]].0 } else { x };
    let hi = if pos + 1 < order.len() {
        points[order[pos + 1]].0
    } else {
        x
    };
    Some((best, lo.max(range.0), hi.min(range.1)))
}

/// Result of a one-dimensional minimisation.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Minimum {
    /// Best x found.
    pub x: f64,
    /// Cost there.
    pub cost: f64,
    /// Every evaluation (x, cost) in the order the minimiser asked for them.
    pub evaluations: Vec<(f64, f64)>,
    /// Why the minimiser stopped (argmin's termination reason).
    pub termination: String,
}

struct Problem<'a> {
    f: &'a (dyn Fn(f64) -> f64 + Sync),
    log: &'a Mutex<Vec<(f64, f64)>>,
    range: (f64, f64),
}

impl CostFunction for Problem<'_> {
    type Param = f64;
    type Output = f64;
    fn cost(&self, x: &f64) -> Result<f64, Error> {
        // never outside the bracket, whatever the minimiser's arithmetic does
        let x = x.clamp(self.range.0, self.range.1);
        let c = (self.f)(x);
        self.log.lock().expect("log").push((x, c));
        Ok(if c.is_finite() { c } else { f64::MAX })
    }
}

/// Minimises `f` over (lo, hi) with argmin, to the absolute tolerance `tol` in x, with at most
/// `max_evaluations` ≥ 2 calls of `f`. Every x evaluated lies in [lo, hi].
pub fn minimise(
    f: &(dyn Fn(f64) -> f64 + Sync),
    lo: f64,
    hi: f64,
    method: OptMethod,
    tol: f64,
    max_evaluations: usize,
) -> Result<Minimum, String> {
    minimise_from(f, lo, hi, 0.5 * (lo + hi), method, tol, max_evaluations)
}

/// [`minimise`] with the golden-section search started at `start` (clamped to [lo, hi]; one of
/// its first two points): the best grid point, whose cost is known. Brent's method always starts
/// at its golden point lo + 0.382 (hi − lo).
pub fn minimise_from(
    f: &(dyn Fn(f64) -> f64 + Sync),
    lo: f64,
    hi: f64,
    start: f64,
    method: OptMethod,
    tol: f64,
    max_evaluations: usize,
) -> Result<Minimum, String> {
    if lo >= hi || lo.is_nan() || hi.is_nan() {
        return Err(format!("empty bracket [{lo}, {hi}]"));
    }
    let log = Mutex::new(Vec::new());
    let problem = Problem {
        f,
        log: &log,
        range: (lo, hi),
    };
    let termination = match method {
        OptMethod::Brent => {
            // Brent's accuracy is 3 (eps |x| + t): eps at its floor, t a quarter of the
            // tolerance, so 3 (eps |x| + t) < tol while eps |x| < tol / 12
            let solver = BrentOpt::new(lo, hi).set_tolerance(f64::EPSILON.sqrt(), tol / 4.0);
            let res = Executor::new(problem, solver)
                .configure(|s| s.max_iters(max_evaluations.saturating_sub(1) as u64))
                .run()
                .map_err(|e| e.to_string())?;
            res.state()
                .get_termination_reason()
                .map(|r| r.text().to_string())
        }
        OptMethod::GoldenSection => {
            let solver = GoldenSectionSearch::new(lo, hi)
                // argmin stops when the bracket is narrower than tolerance · (|x1| + |x2|), the
                // two inner points: with tol / (2 max |x|) that width is at most tol
                .and_then(|s| s.with_tolerance(tol / (2.0 * lo.abs().max(hi.abs()))))
                .map_err(|e| e.to_string())?;
            let res = Executor::new(problem, solver)
                .configure(|s| {
                    s.param(start.clamp(lo, hi))
                        .max_iters(max_evaluations.saturating_sub(2) as u64)
                })
                .run()
                .map_err(|e| e.to_string())?;
            res.state()
                .get_termination_reason()
                .map(|r| r.text().to_string())
        }
    };
    let evaluations = log.into_inner().expect("log");
    let &(x, cost) = evaluations
        .iter()
        .min_by(|a, b| a.1.total_cmp(&b.1).then(a.0.total_cmp(&b.0)))
        .ok_or("the minimiser evaluated nothing")?;
    Ok(Minimum {
        x,
        cost,
        evaluations,
        termination: termination.unwrap_or_else(|| "not terminated".into()),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bracket_of_the_best_point() {
        let p = [(6.0, 3.0), (7.0, 1.0), (8.0, 2.0), (9.0, 0.5)];
        assert_eq!(bracket(&p, (6.0, 9.0)), Some((3, 8.0, 9.0)));
        assert_eq!(bracket(&p, (6.0, 8.5)), Some((1, 6.0, 8.0)));
        assert_eq!(bracket(&p, (6.5, 7.5)), Some((1, 6.5, 7.5)));
        assert_eq!(bracket(&p, (6.0, 6.0)), Some((0, 6.0, 6.0)));
        assert_eq!(bracket(&p, (9.5, 10.0)), None);
    }
}
