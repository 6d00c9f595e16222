//! Allocation of σ between support classes (`[errors.allocation] objective = "log-cost"`):
//! maximise Σ_c n_c·log σ_c, σ_c = ρ_c·σ*(ρ), over the class ratios ρ (the reference class keeps
//! ρ = 1), subject to every limit — each evaluation is the exact σ* of the engine along the ray
//! of ρ, on the same samples. Σ n_c·log σ_c is the cost Σ n_c·(−log σ_c), the k → 0 limit of the
//! reciprocal-power cost–tolerance family cost ∝ σ^(−k): every halving of a class's σ costs the
//! same per support. One free ratio: a grid of 5 log-spaced ratios, then Brent on the bracket of
//! the best; more: Nelder–Mead from the study's ratios. Pure.

use argmin::core::{CostFunction, Error, Executor, State};
use argmin::solver::brent::BrentOpt;
use argmin::solver::neldermead::NelderMead;
use serde::{Deserialize, Serialize};

use super::design::{Confirmation, Context, DesignSettings, design};
use crate::errors::ErrorModel;
use crate::progress::{Observe, Silent};

/// Grid points of the one-ratio scan before Brent.
const GRID: usize = 5;
/// Tolerance of the searches on log ρ (2 % in ρ: finer than any specification is written).
const LOG_TOL: f64 = 2e-2;
/// Evaluations of Nelder–Mead at most.
const NM_ITERATIONS: u64 = 60;

/// One class of the allocation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AllocatedClass {
    /// Class name.
    pub name: String,
    /// Supports in it.
    pub supports: usize,
    /// ρ found.
    pub sigma_ratio: f64,
    /// σ_c = ρ·σ* [mm] (the short-wave part with a long-wave component).
    pub sigma_mm: f64,
    /// ±k·σ_c [mm].
    pub tolerance_mm: f64,
}

/// The allocation found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Allocation {
    /// The cost model.
    pub objective: String,
    /// The class whose ratio stays 1.
    pub reference: String,
    /// Every class.
    pub classes: Vec<AllocatedClass>,
    /// σ* with every ratio 1 (one common σ) [mm].
    pub common_sigma_mm: f64,
    /// σ* of the allocation's ray [mm].
    pub sigma_star_mm: f64,
    /// Study key of the binding limit there.
    pub active_limit: String,
    /// Σ n_c·log(σ_c / 1 mm), allocated.
    pub objective_value: f64,
    /// The same with one common σ*.
    pub common_objective_value: f64,
    /// exp((allocated − common) / Σ n_c) − 1: how much wider the geometric mean of the
    /// supports' tolerances is than one common tolerance.
    pub geometric_mean_gain: f64,
    /// Exact σ* evaluations.
    pub evaluations: usize,
    /// Which search ran: "grid + Brent" or "Nelder–Mead".
    pub search: String,
    /// Whether some class's ratio sits at 1/`max_ratio` or `max_ratio`: the optimum is then the
    /// bound's, and the gain is set by `max_ratio`, not by the limits.
    pub at_bound: bool,
    /// The allocation's own Monte Carlo at its σ* with seed + 1.
    pub confirmation: Confirmation,
    /// Wall time [s].
    pub elapsed_s: f64,
}

/// What the allocation could not do.
pub const NEEDS_CLASSES: &str = "[errors.allocation] needs at least two support classes \
    (the listed ones and \"other\"): every interior support is in one class";

/// The objective of ratios `rho` (one per class of `model`): Σ n_c·log(ρ_c·σ*/1 mm), and σ*.
struct Objective<'a> {
    ctx: Context<'a>,
    /// The classes' ratios are exp(u) at the free classes, 1 at the reference.
    reference: usize,
    counts: Vec<f64>,
    /// Every σ* computed, by ratios: the grid's ρ = 1 is the common σ*, Brent revisits points.
    seen: std::sync::Mutex<Vec<(Vec<f64>, Option<f64>)>>,
}

impl Objective<'_> {
    fn ratios(&self, u: &[f64]) -> Vec<f64> {
        let mut it = u.iter();
        (0..self.counts.len())
            .map(|c| {
                if c == self.reference {
                    1.0
                } else {
                    it.next().map_or(1.0, |v| v.exp())
                }
            })
            .collect()
    }

    /// Σ n_c·log(ρ_c·σ*) [log mm], −∞ without an admissible σ.
    fn value(&self, rho: &[f64]) -> f64 {
        match self.sigma_star(rho) {
            Some(s) => objective(&self.counts, rho, s),
            None => f64::NEG_INFINITY,
        }
    }

    /// The exact σ* [m] along the ray of `rho` (None without an admissible σ), computed once.
    fn sigma_star(&self, rho: &[f64]) -> Option<f64> {
        if let Some((_, s)) = self.seen().iter().find(|(r, _)| r.as_slice() == rho) {
            return *s;
        }
        let model = self.ctx.model.with_class_ratios(rho);
        let ray = Context {
            model: &model,
            ..self.ctx
        };
        let s = design(&ray, &DesignSettings::layout(), &Silent)
            .ok()
            .map(|d| d.sigma_star);
        self.seen().push((rho.to_vec(), s));
        s
    }

    fn seen(&self) -> std::sync::MutexGuard<'_, Vec<(Vec<f64>, Option<f64>)>> {
        self.seen.lock().expect("not poisoned")
    }
}

fn objective(counts: &[f64], rho: &[f64], sigma: f64) -> f64 {
    counts
        .iter()
        .zip(rho)
        .map(|(n, r)| n * (r * sigma * 1e3).ln())
        .sum()
}

impl CostFunction for Objective<'_> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, u: &Vec<f64>) -> Result<f64, Error> {
        Ok(-self.value(&self.ratios(u)).max(-1e300))
    }
}

/// A one-dimensional view for Brent.
struct OneRatio<'a, 'b>(&'b Objective<'a>);

impl CostFunction for OneRatio<'_, '_> {
    type Param = f64;
    type Output = f64;
    fn cost(&self, u: &f64) -> Result<f64, Error> {
        self.0.cost(&vec![*u])
    }
}

/// The allocation of `ctx`'s classes, bounds ρ ∈ [1/`max_ratio`, `max_ratio`]; `progress` gets
/// the phase "allocation". Err names why it cannot run.
pub fn allocate(
    ctx: &Context,
    max_ratio: f64,
    progress: &dyn Observe,
) -> Result<Allocation, String> {
    let t0 = std::time::Instant::now();
    let classes = ctx.model.classes();
    if classes.len() < 2 {
        return Err(NEEDS_CLASSES.into());
    }
    progress.start("allocation", 0);
    let reference = classes
        .iter()
        .position(|c| c.name == crate::errors::OTHER)
        .unwrap_or(0);
    let obj = Objective {
        ctx: *ctx,
        reference,
        counts: classes.iter().map(|c| c.supports.len() as f64).collect(),
        seen: std::sync::Mutex::new(Vec::new()),
    };
    let bound = max_ratio.ln();
    let (u, search) = if classes.len() == 2 {
        (vec![one_ratio(&obj, bound)?], "grid + Brent")
    } else {
        (simplex(&obj, bound, ctx.model)?, "Nelder–Mead")
    };
    let rho = obj.ratios(&u);
    let common = vec![1.0; classes.len()];
    let done = finish(&obj, bound, &rho, &common, ctx, t0, search)?;
    progress.finish();
    Ok(done)
}

/// The best log ratio of the one free class: the grid's best, then Brent on its bracket.
fn one_ratio(obj: &Objective, bound: f64) -> Result<f64, String> {
    let grid: Vec<(f64, f64)> = (0..GRID)
        .map(|i| {
            let u = -bound + 2.0 * bound * i as f64 / (GRID - 1) as f64;
            (u, obj.cost(&vec![u]).unwrap_or(f64::INFINITY))
        })
        .collect();
    let best = (0..GRID)
        .min_by(|&a, &b| grid[a].1.total_cmp(&grid[b].1))
        .expect("a grid");
    if grid[best].1 >= 1e299 {
        return Err("no ratio of the grid has an admissible σ".into());
    }
    let lo = grid[best.saturating_sub(1)].0;
    let hi = grid[(best + 1).min(GRID - 1)].0;
    let solver = BrentOpt::new(lo, hi).set_tolerance(f64::EPSILON.sqrt(), LOG_TOL / 4.0);
    let res = Executor::new(OneRatio(obj), solver)
        .configure(|s| s.max_iters(8))
        .run()
        .map_err(|e| e.to_string())?;
    let u = *res.state().get_best_param().unwrap_or(&grid[best].0);
    // Brent keeps its best; the grid's best stays the answer when Brent found nothing better
    let better = res.state().get_best_cost() <= grid[best].1;
    Ok(if better { u } else { grid[best].0 })
}

/// Nelder–Mead over the free log ratios from the study's ratios (clamped to the bounds).
fn simplex(obj: &Objective, bound: f64, model: &ErrorModel) -> Result<Vec<f64>, String> {
    let start: Vec<f64> = model
        .classes()
        .iter()
        .enumerate()
        .filter(|&(c, _)| c != obj.reference)
        .map(|(_, c)| c.sigma_ratio.ln().clamp(-bound, bound))
        .collect();
    let mut points = vec![start.clone()];
    for i in 0..start.len() {
        let mut p = start.clone();
        p[i] += if p[i] + 0.5 <= bound { 0.5 } else { -0.5 };
        points.push(p);
    }
    let solver = NelderMead::new(points)
        .with_sd_tolerance(LOG_TOL)
        .map_err(|e| e.to_string())?;
    let clamped = Clamped(obj, bound);
    let res = Executor::new(clamped, solver)
        .configure(|s| s.max_iters(NM_ITERATIONS))
        .run()
        .map_err(|e| e.to_string())?;
    let u = res.state().get_best_param().cloned().unwrap_or(start);
    Ok(u.into_iter().map(|v| v.clamp(-bound, bound)).collect())
}

/// The objective with its parameters clamped to the bounds (Nelder–Mead is unconstrained).
struct Clamped<'a, 'b>(&'b Objective<'a>, f64);

impl CostFunction for Clamped<'_, '_> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, u: &Vec<f64>) -> Result<f64, Error> {
        let c: Vec<f64> = u.iter().map(|v| v.clamp(-self.1, self.1)).collect();
        self.0.cost(&c)
    }
}

/// The allocation at ratios `rho`: its design with the confirmation, and the common σ*'s.
fn finish(
    obj: &Objective,
    bound: f64,
    rho: &[f64],
    common: &[f64],
    ctx: &Context,
    t0: std::time::Instant,
    search: &str,
) -> Result<Allocation, String> {
    let model = ctx.model.with_class_ratios(rho);
    let ray = Context {
        model: &model,
        ..*ctx
    };
    let settings = DesignSettings {
        confirm: true,
        ..DesignSettings::layout()
    };
    let d = design(&ray, &settings, &Silent).map_err(|e| e.to_string())?;
    let c = obj
        .sigma_star(common)
        .ok_or("one common σ has no admissible value")?;
    let k = ctx.limits.k_tolerance;
    let value = objective(&obj.counts, rho, d.sigma_star);
    let common_value = objective(&obj.counts, common, c);
    let total: f64 = obj.counts.iter().sum();
    Ok(Allocation {
        objective: "log-cost".into(),
        reference: model.classes()[obj.reference].name.clone(),
        classes: model
            .classes()
            .iter()
            .map(|cl| AllocatedClass {
                name: cl.name.clone(),
                supports: cl.supports.len(),
                sigma_ratio: cl.sigma_ratio,
                sigma_mm: cl.sigma_ratio * d.sigma_star * 1e3,
                tolerance_mm: k * cl.sigma_ratio * d.sigma_star * 1e3,
            })
            .collect(),
        common_sigma_mm: c * 1e3,
        sigma_star_mm: d.sigma_star * 1e3,
        active_limit: d.active_limit,
        objective_value: value,
        common_objective_value: common_value,
        geometric_mean_gain: ((value - common_value) / total).exp() - 1.0,
        evaluations: obj.seen().len() + 1,
        search: search.into(),
        at_bound: rho
            .iter()
            .any(|r| (r.ln().abs() - bound).abs() <= 1e-9 * bound.max(1.0)),
        confirmation: d
            .confirmation
            .ok_or("the allocation's confirmation did not run")?,
        elapsed_s: t0.elapsed().as_secs_f64(),
    })
}
