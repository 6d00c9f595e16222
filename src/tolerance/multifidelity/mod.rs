//! σ* of the support heights given errors that change the system matrices (stiffness,
//! positions), by multi-fidelity Monte Carlo. This is not the exact-threshold method of the
//! heights alone: there the affine map *is* the simulation; here it is only the low-fidelity
//! model. Both models are still affine in σ for a fixed installation θ, so every sample has a
//! threshold σ per limit under each model in closed form (`samples`): N low-fidelity samples
//! (affine map + tangents), the first n of them also simulated directly (the installed
//! section, two bilateral lanes). At a σ, each limit's exceedance probability is the
//! control-variate estimate of `stats::control_variate` over the failure indicators (α = 1),
//! and σ is admissible when every limit's one-sided upper bound ŷ + z·max(se, 1/n) is within
//! its admissible probability: the 1/n keeps the bound from trusting the low-fidelity model
//! further than n direct samples can check (one disagreement in n). The bound is a step
//! function of σ, so σ* is read off exactly by a scan over the sorted thresholds (`scan`),
//! not by a root search. n doubles from `direct_min` until σ* moves by less than
//! `sigma_rel_tol` or n reaches `direct_max`. Pure: no files, no terminal.

mod monte_carlo;
mod samples;
mod scan;
mod table;

pub use monte_carlo::{MfMonteCarlo, mf_montecarlo};
pub use samples::{DirectValues, LowFidelity, direct_thresholds, direct_values};
pub use scan::{MfCriterion, MfScan, scan};
pub use table::{LevelRow, level_table};

use serde::{Deserialize, Serialize};

use super::Context;
use super::limits::Criteria;
use crate::errors::assembly::{AssemblyErrors, Levels};
use crate::progress::Observe;
use crate::sim::SimError;
use crate::surrogate::tangent::TangentModel;

/// Relative change of σ* between two rounds of direct simulations below which n stops growing.
pub const SIGMA_REL_TOL: f64 = 0.02;

/// Direct thresholds beyond a touch before the window are resolved up to this multiple of the
/// heights-alone σ* (thresholds above it read ∞: they decide σ* only if the other errors raise
/// it by more than a quarter, which `MfDesign::beyond_cap` flags).
pub const DIRECT_CAP_FACTOR: f64 = 1.25;

/// The cap of the direct resolution for a heights-alone σ* [m] (1 m when it is 0 or unknown).
pub fn direct_cap(heights_alone: f64) -> f64 {
    let c = DIRECT_CAP_FACTOR * heights_alone;
    if c.is_finite() && c > 0.0 { c } else { 1.0 }
}

/// One round of the adaptive choice of n.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Round {
    /// Direct simulations so far.
    pub direct: usize,
    /// σ* with them [m].
    #[serde(rename = "sigma_star_mm", with = "crate::units::mm")]
    pub sigma_star: f64,
}

/// A histogram of the window std at σ* [N].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Histogram {
    /// Bin edges [N].
    pub edges_n: Vec<f64>,
    /// Low-fidelity samples per bin (all N).
    pub low: Vec<u64>,
    /// Directly simulated samples per bin (the n).
    pub direct: Vec<u64>,
    /// Samples left out: contact lost in the window at σ* (low, direct).
    pub lost: (u64, u64),
}

/// The multi-fidelity answer (tolerance.json `multifidelity`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MfDesign {
    /// `multifidelity`, or `direct` (every sample simulated).
    pub method: String,
    /// Penalty simulations that resolved direct thresholds beyond a touch of zero before the
    /// window.
    pub penalty_runs: usize,
    /// Installed sections simulated by the banded solver (their modes failed the residual
    /// check).
    pub banded: usize,
    /// Upper end of the direct resolution beyond touches before the window [m].
    #[serde(rename = "direct_cap_mm", with = "crate::units::mm")]
    pub direct_cap: f64,
    /// Whether σ* reached that cap (a threshold above it read ∞ and may have decided it).
    pub beyond_cap: bool,
    /// What the errors are, in words.
    pub errors: String,
    /// Stiffness cv [-], support and flange position σ [mm].
    pub stiffness_cv: f64,
    /// Support position std [mm].
    pub support_position_mm: f64,
    /// Flange position std [mm].
    pub flange_position_mm: f64,
    /// Low-fidelity samples N.
    pub samples: usize,
    /// Direct simulations n (the first n samples).
    pub direct: usize,
    /// Whether n stopped at `direct_max` before σ* settled.
    pub direct_capped: bool,
    /// The rounds of the adaptive choice of n.
    pub rounds: Vec<Round>,
    /// σ* and every limit at it.
    pub scan: MfScan,
    /// The tolerance ±k·σ* (×the largest scale of a support's offset) [mm].
    #[serde(rename = "tolerance_mm", with = "crate::units::mm")]
    pub tolerance: f64,
    /// Tangent parameters and the build time of the low-fidelity model [s].
    pub tangent_parameters: usize,
    /// Wall time of the tangents [s].
    pub tangent_build_s: f64,
    /// Wall time of the direct simulations [s].
    pub direct_s: f64,
    /// Window std at σ*, low-fidelity against direct.
    pub histogram: Histogram,
    /// Height σ* against each other error's level.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub table: Vec<LevelRow>,
}

/// The settings the engine takes (from `[errors.multifidelity]`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MfRun {
    /// First round of direct simulations.
    pub direct_min: usize,
    /// Cap.
    pub direct_max: usize,
    /// Compute the table.
    pub table: bool,
    /// Every sample simulated directly (`--method direct`): no low-fidelity model, the scan's
    /// estimate the plain direct one.
    pub direct_only: bool,
}

/// The multi-fidelity σ* of `ctx` given `errors` at their levels, with the table of levels.
/// Phases: "tangents", "low-fidelity thresholds", "direct simulations" (per round), and per
/// table row the last two again.
pub fn mf_design(
    ctx: &Context,
    errors: &AssemblyErrors,
    run: MfRun,
    heights_alone: (f64, &str),
    obs: &dyn Observe,
) -> Result<MfDesign, SimError> {
    let criteria = Criteria::new(ctx.limits);
    let big_n = ctx.model.settings().samples;
    let cap = direct_cap(heights_alone.0);
    if run.direct_only {
        return direct_design(ctx, &criteria, errors, cap, obs);
    }
    let tangent = TangentModel::build(ctx.surrogate, errors, obs)?;
    let lf = LowFidelity::new(&tangent, ctx, &criteria, errors, big_n, obs);
    let t0 = std::time::Instant::now();
    let n_max = run.direct_max.min(big_n);
    let mut n = run.direct_min.min(n_max);
    let mut hf = direct_thresholds(ctx, &criteria, errors, 0..n, cap, obs)?;
    let mut s = scan(&criteria, &lf.sigma, &hf.sigma);
    let mut rounds = vec![Round {
        direct: n,
        sigma_star: s.sigma_star,
    }];
    let mut capped = n >= n_max && n < big_n;
    while n < n_max {
        let n2 = (2 * n).min(n_max);
        let more = direct_thresholds(ctx, &criteria, errors, n..n2, cap, obs)?;
        hf.extend(more);
        let s2 = scan(&criteria, &lf.sigma, &hf.sigma);
        // σ* = 0 twice is the 1/n floor of the bound, not a settled answer
        let settled = s2.sigma_star > 0.0
            && (s2.sigma_star - s.sigma_star).abs() <= SIGMA_REL_TOL * s2.sigma_star;
        n = n2;
        s = s2;
        rounds.push(Round {
            direct: n,
            sigma_star: s.sigma_star,
        });
        capped = !settled && n >= n_max;
        if settled {
            break;
        }
    }
    let direct_s = t0.elapsed().as_secs_f64();
    let histogram = samples::histogram(&lf, &hf, s.sigma_star);
    let table = if run.table {
        level_table(
            ctx,
            &criteria,
            &tangent,
            errors,
            n,
            heights_alone,
            (&s, n),
            cap,
            obs,
        )?
    } else {
        Vec::new()
    };
    Ok(MfDesign {
        direct_capped: capped,
        rounds,
        tangent_parameters: tangent.params().len(),
        tangent_build_s: tangent.build_s,
        direct_s,
        histogram,
        table,
        ..assemble(ctx, &criteria, errors, "multifidelity", &hf, s, cap)
    })
}

/// The answer of `s` from the direct samples `hf` (rounds, timings, histogram and table left
/// empty for the caller).
fn assemble(
    ctx: &Context,
    criteria: &Criteria,
    errors: &AssemblyErrors,
    method: &str,
    hf: &samples::SampleSet,
    s: MfScan,
    cap: f64,
) -> MfDesign {
    let lv = errors.levels();
    MfDesign {
        method: method.into(),
        errors: describe(lv),
        stiffness_cv: lv.cv,
        support_position_mm: lv.support_sigma * 1e3,
        flange_position_mm: lv.flange_sigma * 1e3,
        samples: ctx.model.settings().samples,
        direct: hf.len(),
        direct_capped: false,
        rounds: Vec::new(),
        penalty_runs: hf.penalty_runs,
        banded: hf.banded,
        direct_cap: cap,
        beyond_cap: s.sigma_star >= cap,
        tolerance: criteria.k_tolerance * s.sigma_star * ctx.model.largest_scale(),
        histogram: Histogram {
            edges_n: Vec::new(),
            low: Vec::new(),
            direct: Vec::new(),
            lost: (0, 0),
        },
        scan: s,
        tangent_parameters: 0,
        tangent_build_s: 0.0,
        direct_s: 0.0,
        table: Vec::new(),
    }
}

/// Every sample simulated directly: the scan with the direct samples as their own
/// low-fidelity ones (α = 1, f = 1: the plain estimate and its binomial standard error).
fn direct_design(
    ctx: &Context,
    criteria: &Criteria,
    errors: &AssemblyErrors,
    cap: f64,
    obs: &dyn Observe,
) -> Result<MfDesign, SimError> {
    let big_n = ctx.model.settings().samples;
    let t0 = std::time::Instant::now();
    let hf = direct_thresholds(ctx, criteria, errors, 0..big_n, cap, obs)?;
    let s = scan(criteria, &hf.sigma, &hf.sigma);
    Ok(MfDesign {
        rounds: vec![Round {
            direct: big_n,
            sigma_star: s.sigma_star,
        }],
        histogram: samples::histogram(&hf, &hf, s.sigma_star),
        direct_s: t0.elapsed().as_secs_f64(),
        ..assemble(ctx, criteria, errors, "direct", &hf, s, cap)
    })
}

/// The errors at `lv`, in words.
pub fn describe(lv: Levels) -> String {
    let mut parts = Vec::new();
    if lv.cv > 0.0 {
        parts.push(format!(
            "support stiffness cv {} %",
            crate::units::short(lv.cv * 100.0)
        ));
    }
    if lv.support_sigma > 0.0 {
        parts.push(format!(
            "support position σ {} mm",
            crate::units::short(lv.support_sigma * 1e3)
        ));
    }
    if lv.flange_sigma > 0.0 {
        parts.push(format!(
            "flange position σ {} mm",
            crate::units::short(lv.flange_sigma * 1e3)
        ));
    }
    if parts.is_empty() {
        "none".into()
    } else {
        parts.join(", ")
    }
}

/// The multi-fidelity estimates at one σ (what `montecarlo` reports per σ, and the check
/// against plain direct Monte Carlo).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MfAtSigma {
    /// σ [m].
    #[serde(rename = "sigma_mm", with = "crate::units::mm")]
    pub sigma: f64,
    /// Low-fidelity samples N.
    pub samples: usize,
    /// Direct simulations n.
    pub direct: usize,
    /// Mean window std of the raw force [N] (α optimal).
    pub mean_std_n: crate::stats::control_variate::CvEstimate,
    /// Mean window mean force [N] (α optimal).
    pub mean_force_n: crate::stats::control_variate::CvEstimate,
    /// Exceedance probability of every limit (α = 1), in the order of the criteria, with the
    /// one-sided upper bound ŷ + z·max(se, 1/n).
    pub exceedance: Vec<(String, crate::stats::control_variate::CvEstimate, f64)>,
    /// Direct samples that lost contact before or in the window at σ and were simulated with the
    /// penalty model there.
    pub penalty_runs: usize,
}

/// The estimates at σ [m] from N low-fidelity samples and the first `n` simulated directly.
pub fn estimate_at(
    ctx: &Context,
    errors: &AssemblyErrors,
    tangent: &TangentModel,
    sigma: f64,
    n: usize,
    obs: &dyn Observe,
) -> Result<MfAtSigma, SimError> {
    let criteria = Criteria::new(ctx.limits);
    let big_n = ctx.model.settings().samples;
    let low = LowFidelity::new(tangent, ctx, &criteria, errors, big_n, obs);
    let direct = direct_values(ctx, &criteria, errors, &[sigma], 0..n, obs)?;
    Ok(combine(&criteria, Some(&low), &direct[0], sigma))
}

/// The estimates at σ of the low-fidelity samples `low` (all N) and the direct values of the
/// first n; without `low` (every sample simulated directly) the plain direct estimates.
pub fn combine(
    criteria: &Criteria,
    low: Option<&LowFidelity>,
    direct: &samples::DirectValues,
    sigma: f64,
) -> MfAtSigma {
    use crate::stats::control_variate::{Alpha, PairSums, estimate};
    let n = direct.std.len();
    let mean_var = |v: &[f64]| {
        let m = v.iter().sum::<f64>() / v.len() as f64;
        let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() as f64 - 1.0).max(1.0);
        (m, var)
    };
    let cv = |x: &[f64], y: &[f64], alpha: Alpha| {
        let (m, v) = mean_var(x);
        estimate(&PairSums::of(y, &x[..n]), m, v, x.len(), alpha)
    };
    let (lstd, lmean): (Vec<f64>, Vec<f64>) = match low {
        Some(l) => l
            .moments
            .iter()
            .map(|m| (m.std(sigma), m.mean(sigma)))
            .unzip(),
        None => (direct.std.clone(), direct.mean.clone()),
    };
    let z = crate::stats::normal::inv_phi(criteria.confidence);
    let exceedance = criteria
        .list
        .iter()
        .enumerate()
        .map(|(c, (crit, _))| {
            let y: Vec<f64> = direct.fails.iter().map(|f| f64::from(f[c])).collect();
            let x: Vec<f64> = match low {
                Some(l) => l.sigma.iter().map(|t| f64::from(t[c] <= sigma)).collect(),
                None => y.clone(),
            };
            let e = cv(&x, &y, Alpha::Unit);
            let upper = (e.estimate + z * e.se.max(1.0 / n as f64)).clamp(0.0, 1.0);
            (crit.key().to_string(), e, upper)
        })
        .collect();
    MfAtSigma {
        sigma,
        samples: lstd.len(),
        direct: n,
        mean_std_n: cv(&lstd, &direct.std, Alpha::Optimal),
        mean_force_n: cv(&lmean, &direct.mean, Alpha::Optimal),
        exceedance,
        penalty_runs: direct.penalty_runs,
    }
}
