//! The maximum of the likelihood by argmin's Nelder–Mead in free parameters
//! u = (ln σ, ln σ_l, v), ℓ = exp(ln ℓ_min + (ln ℓ_max − ln ℓ_min)·logistic(v)): every u is a
//! valid model, ℓ stays in [`MIN_LENGTH_M`], [`MAX_LENGTH_M`]. The search restarts once from
//! its best point with a fresh simplex (a collapsed simplex is Nelder–Mead's known failure).

use argmin::core::{CostFunction, Error, Executor, State};
use argmin::solver::neldermead::NelderMead;

use super::likelihood::log_likelihood;
use super::{MAX_LENGTH_M, MIN_LENGTH_M, Params};

/// ln σ and ln σ_l are clamped to this range [ln m] (1e-11 m to 7 m): far outside any survey,
/// it keeps exp finite when the search runs σ_l towards 0.
const LN_STD_RANGE: (f64, f64) = (-25.0, 2.0);
/// Edge of the initial simplex in u.
const STEP: f64 = 0.5;
/// Nelder–Mead stops when the std of the simplex's costs is below this (log-likelihood units).
const SD_TOLERANCE: f64 = 1e-9;
/// Iterations per search.
const MAX_ITERS: u64 = 2000;
/// Starting lengths tried for ℓ [m].
const START_LENGTHS_M: [f64; 5] = [2.0, 10.0, 50.0, 250.0, 1250.0];

fn logistic(v: f64) -> f64 {
    1.0 / (1.0 + (-v).exp())
}

/// The parameters of free parameters `u`.
pub(crate) fn params(u: &[f64]) -> Params {
    let (lo, hi) = (MIN_LENGTH_M.ln(), MAX_LENGTH_M.ln());
    let std = |v: f64| v.clamp(LN_STD_RANGE.0, LN_STD_RANGE.1).exp();
    Params {
        sigma_m: std(u[0]),
        long_wave_sigma_m: std(u[1]),
        correlation_length_m: (lo + (hi - lo) * logistic(u[2]))
            .exp()
            .clamp(MIN_LENGTH_M, MAX_LENGTH_M),
    }
}

/// The free parameters of `p` (ℓ clamped into the guard range).
pub(crate) fn free(p: &Params) -> Vec<f64> {
    let (lo, hi) = (MIN_LENGTH_M.ln(), MAX_LENGTH_M.ln());
    let t = ((p.correlation_length_m.ln() - lo) / (hi - lo)).clamp(1e-9, 1.0 - 1e-9);
    let floor = LN_STD_RANGE.0.exp();
    vec![
        p.sigma_m.max(floor).ln(),
        p.long_wave_sigma_m.max(floor).ln(),
        (t / (1.0 - t)).ln(),
    ]
}

/// −log-likelihood over the free parameters.
struct Cost<'a> {
    x: &'a [f64],
    d: &'a [Vec<f64>],
    noise: f64,
}

impl CostFunction for Cost<'_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, u: &Vec<f64>) -> Result<f64, Error> {
        let ll = log_likelihood(self.x, self.d, &params(u), self.noise);
        // a covariance that round-off makes indefinite is never the optimum
        Ok(if ll.is_finite() { -ll } else { f64::MAX })
    }
}

/// A starting point: the variance of adjacent differences splits the total variance into a
/// short-wave part (it dominates the differences) and a long-wave part; ℓ is the best of
/// [`START_LENGTHS_M`] by likelihood.
pub(crate) fn start(x: &[f64], d: &[Vec<f64>], noise: f64) -> Params {
    let (mut total, mut diff, mut nt, mut nd) = (0.0, 0.0, 0usize, 0usize);
    for s in d {
        total += s.iter().map(|v| v * v).sum::<f64>();
        diff += s.windows(2).map(|w| (w[1] - w[0]).powi(2)).sum::<f64>();
        nt += s.len();
        nd += s.len() - 1;
    }
    let total = (total / nt as f64 - noise).max(1e-12);
    let short = (diff / nd as f64 / 2.0 - noise).clamp(0.05 * total, total);
    let long = (total - short).max(0.05 * total);
    START_LENGTHS_M
        .iter()
        .map(|&ell| Params {
            sigma_m: short.sqrt(),
            long_wave_sigma_m: long.sqrt(),
            correlation_length_m: ell,
        })
        .max_by(|a, b| log_likelihood(x, d, a, noise).total_cmp(&log_likelihood(x, d, b, noise)))
        .expect("starting lengths")
}

/// One Nelder–Mead search from `u0`: the best point, its cost and the evaluations.
fn search(cost: Cost<'_>, u0: &[f64]) -> (Vec<f64>, f64, u64) {
    let mut simplex = vec![u0.to_vec()];
    for k in 0..u0.len() {
        let mut v = u0.to_vec();
        v[k] += STEP;
        simplex.push(v);
    }
    let solver = NelderMead::new(simplex)
        .with_sd_tolerance(SD_TOLERANCE)
        .expect("a non-negative tolerance");
    let res = Executor::new(cost, solver)
        .configure(|s| s.max_iters(MAX_ITERS).counting(true))
        .run()
        .expect("the cost never fails");
    let st = res.state();
    let best = st.get_best_param().expect("a best point").clone();
    let evals = st.get_func_counts().get("cost_count").copied().unwrap_or(0);
    (best, st.get_best_cost(), evals)
}

/// The maximum-likelihood parameters from `start`, the log-likelihood there and the
/// evaluations it took.
pub(crate) fn maximise(
    x: &[f64],
    d: &[Vec<f64>],
    noise: f64,
    start: &Params,
) -> (Params, f64, u64) {
    let cost = || Cost { x, d, noise };
    let (u1, _, e1) = search(cost(), &free(start));
    let (u2, c2, e2) = search(cost(), &u1);
    (params(&u2), -c2, e1 + e2)
}
