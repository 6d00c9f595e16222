//! The one tolerance engine: exact per-sample thresholds (or the root search), their direct
//! resolution, σ*, importance sampling where the samples cannot certify `p_loss_max`, the curves
//! and fits, and the confirmation Monte Carlo. `ocrtol tolerance` and every layout of
//! `ocrtol spans` call [`design`]; the [`Design`] it returns is what tolerance.json holds
//! (beside the result header). Pure: no files, no terminal.

use serde::{Deserialize, Serialize};

use super::ToleranceError;
use super::curves::{Curves, Fits, curves, fits};
use super::exact::{Resolve, exact_sigma_star};
use super::limits::Criteria;
use super::loss_is::{LossIs, loss_by_importance_sampling, loss_row};
use super::search::SigmaStar;
use super::search_method::search;
use super::thresholds::Thresholds;
use crate::errors::{ErrorModel, Specification};
use crate::progress::Observe;
use crate::sim::Indicators;
use crate::stats::normal::two_sided_tail;
use crate::stats::summary::upper_bound_one_sided;
use crate::study::{Distribution, ErrorSettings, LimitSettings};
use crate::surrogate::{AffineSurrogate, Method as SampleEval, SampleMethod, run_case};

/// How σ* is found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// Exact per-sample thresholds of the affine map (default).
    Exact,
    /// Root search over σ, one Monte Carlo per trial σ (verification).
    Search,
    /// Multi-fidelity Monte Carlo: the default with stiffness or position errors (their σ*;
    /// the heights alone by the exact method beside it).
    Multifidelity,
    /// Every sample's installed section simulated directly: the plain reference of
    /// `multifidelity` (with stiffness or position errors only).
    Direct,
}

impl Method {
    /// Whether it judges errors that change the system matrices.
    pub fn is_assembly(self) -> bool {
        matches!(self, Method::Multifidelity | Method::Direct)
    }

    /// The method of the heights-alone design beside it: exact for the assembly methods.
    pub fn for_heights(self) -> Method {
        if self.is_assembly() {
            Method::Exact
        } else {
            self
        }
    }

    /// Its name in files and on the command line.
    pub fn as_str(self) -> &'static str {
        match self {
            Method::Exact => "exact",
            Method::Search => "search",
            Method::Multifidelity => "multifidelity",
            Method::Direct => "direct",
        }
    }
}

/// What the engine computes beside σ*.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DesignSettings {
    /// Exact thresholds or root search.
    pub method: Method,
    /// How far thresholds needing direct simulation are resolved.
    pub resolve: Resolve,
    /// Run the confirmation Monte Carlo at σ* (seed + 1).
    pub confirm: bool,
    /// Compute the curves over σ and their fits (exact method only).
    pub fits: bool,
}

impl DesignSettings {
    /// What `ocrtol tolerance` reports: every limit's σ*, curves, fits, confirmation.
    pub fn tolerance(method: Method) -> Self {
        DesignSettings {
            method,
            resolve: Resolve::EveryLimit,
            confirm: true,
            fits: true,
        }
    }

    /// What a layout of `ocrtol spans` needs: σ* and its active limit only (the same σ*).
    pub fn layout() -> Self {
        DesignSettings {
            method: Method::Exact,
            resolve: Resolve::Binding,
            confirm: false,
            fits: false,
        }
    }
}

/// What the engine works on: one section's surrogate and nominal indicators, the study's error
/// model and limits.
#[derive(Clone, Copy)]
pub struct Context<'a> {
    /// The exact affine map of the section.
    pub surrogate: &'a AffineSurrogate<'a>,
    /// Window indicators of the nominal section.
    pub nominal: &'a Indicators,
    /// The error model of the section (`[errors]`).
    pub model: &'a ErrorModel,
    /// The acceptance limits (`[limits]`).
    pub limits: &'a LimitSettings,
}

/// One criterion just below σ*.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CriterionReport {
    /// Short name: loss, std, max, min.
    pub name: String,
    /// Study key of the limit.
    pub key: String,
    /// What it requires of a section.
    pub description: String,
    /// Admissible exceedance probability.
    pub limit: f64,
    /// Samples failing just below σ*.
    pub failing: u64,
    /// Exceedance probability just below σ* (point estimate).
    pub estimate: f64,
    /// Its one-sided upper Clopper–Pearson bound.
    pub upper_bound: f64,
    /// Largest admissible σ of this criterion alone [m] (exact method only).
    #[serde(rename = "sigma_star_mm", with = "crate::units::mm_opt")]
    pub sigma_star: Option<f64>,
    /// Whether `sigma_star` is exact; false: it lies beyond the range resolved by direct
    /// simulation and is an upper bound.
    pub sigma_star_exact: bool,
}

/// The confirmation Monte Carlo at σ* with another seed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Confirmation {
    /// Seed (the study's + 1).
    pub seed: u64,
    /// Samples.
    pub samples: usize,
    /// σ [m] (σ*).
    #[serde(rename = "sigma_mm", with = "crate::units::mm")]
    pub sigma: f64,
    /// Samples simulated directly (contact lost).
    pub direct_samples: usize,
    /// Per criterion: failing samples, estimate and upper bound at σ*.
    pub criteria: Vec<ConfirmedCriterion>,
}

/// One criterion of the confirmation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ConfirmedCriterion {
    /// Short name.
    pub name: String,
    /// Admissible exceedance probability.
    pub limit: f64,
    /// Samples failing at σ*.
    pub failing: u64,
    /// Point estimate.
    pub estimate: f64,
    /// One-sided upper Clopper–Pearson bound.
    pub upper_bound: f64,
}

/// The answer of the engine: σ*, the tolerance, every criterion, and how they were found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Design {
    /// How σ* was found.
    pub method: Method,
    /// Monte Carlo runs of the root search (search method only).
    pub search_evaluations: Option<usize>,
    /// Master seed of the samples.
    pub seed: u64,
    /// Samples.
    pub samples: usize,
    /// Indicators judged by the std and force limits: raw or filtered.
    pub indicators: String,
    /// Confidence of the one-sided upper bounds.
    pub confidence: f64,
    /// Largest admissible σ [m]: every smaller σ is admissible.
    #[serde(rename = "sigma_star_mm", with = "crate::units::mm")]
    pub sigma_star: f64,
    /// k of the tolerance.
    pub k_tolerance: f64,
    /// The tolerance to specify from the design height [m]: ± k·σ* for independent errors,
    /// ± k·σ*·(the largest scale of a support's offset) for a structured model (T_abs: k·σ*·√(1 + r²)
    /// with a long-wave part, k·σ*·max ρ with classes).
    #[serde(rename = "tolerance_mm", with = "crate::units::mm")]
    pub tolerance: f64,
    /// Population standard deviation of the offsets sampled at σ* [m], of the support with the
    /// largest (σ* for independent `normal` errors; σ*·√(1 + r²) with a long-wave part).
    #[serde(rename = "offset_std_at_sigma_star_mm", with = "crate::units::mm")]
    pub offset_std_at_sigma_star: f64,
    /// The error model, in words (`independent` for the paper case).
    #[serde(default)]
    pub error_model: String,
    /// What to specify at σ*: ±T_abs from the design height, ±T_adj between adjacent
    /// supports, and per support class.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub specification: Option<Specification>,
    /// Study key of the binding limit.
    pub active_limit: String,
    /// Every criterion just below σ*.
    pub criteria: Vec<CriterionReport>,
    /// Probability that one support installed with σ* falls outside ±T.
    pub p_support_outside_tolerance: f64,
    /// Independent Monte Carlo at σ* with seed + 1 (absent when not asked for).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub confirmation: Option<Confirmation>,
    /// Samples whose thresholds needed direct simulation; with `search`, the samples simulated
    /// directly at σ*.
    pub direct_samples: usize,
    /// Direct simulations run for them.
    pub direct_runs: usize,
    /// Thresholds of those samples are resolved up to this σ [m]; above it they are reported
    /// as not failing (∞). Null when no sample needed it.
    #[serde(rename = "direct_cap_mm", with = "crate::units::mm_opt")]
    pub direct_cap: Option<f64>,
    /// Window indicators of the nominal section.
    pub nominal: Indicators,
    /// Nominal window std of the judged indicators (raw or filtered) [N].
    pub nominal_std_judged: f64,
    /// Shape-constrained fits of the curves (clarabel); exact method only.
    pub fits: Option<Fits>,
    /// Contact loss judged by importance sampling (when `p_loss_max` is below what the samples
    /// can certify); absent otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub loss_importance_sampling: Option<LossIs>,
    /// The per-sample thresholds (exact method; thresholds.csv).
    #[serde(skip)]
    pub thresholds: Option<Thresholds>,
    /// The curves over σ (when fits were asked for; curves.csv).
    #[serde(skip)]
    pub curves: Option<Curves>,
}

/// Probability that |δ| > k·σ for one support under the study's error model.
pub fn p_outside(errors: &ErrorSettings, k: f64) -> f64 {
    let t = errors.truncation_sigmas;
    match errors.distribution {
        Distribution::Normal => two_sided_tail(k),
        Distribution::TruncatedNormal if k >= t => 0.0,
        Distribution::TruncatedNormal => {
            (two_sided_tail(k) - two_sided_tail(t)) / (1.0 - two_sided_tail(t))
        }
        Distribution::Uniform => (1.0 - k / t).max(0.0),
    }
}

/// σ*, the tolerance and what `settings` asks for beside them. A numerical outcome without an
/// admissible σ is a [`ToleranceError`] variant.
pub fn design(
    ctx: &Context,
    settings: &DesignSettings,
    obs: &dyn Observe,
) -> Result<Design, ToleranceError> {
    let mut criteria = Criteria::new(ctx.limits);
    // the heights alone: the assembly methods' σ* is `multifidelity::mf_design`'s
    let method = settings.method.for_heights();
    let loss_is = match method {
        Method::Search => None,
        _ => loss_by_importance_sampling(ctx, obs)?,
    };
    criteria.loss_sigma_star = loss_is.as_ref().map(|l| l.sigma_star);
    let (star, found) = match method {
        Method::Exact | Method::Multifidelity | Method::Direct => {
            let (star, thr) = exact_sigma_star(
                ctx.surrogate,
                &criteria,
                ctx.model,
                ctx.nominal,
                settings.resolve,
                obs,
            )?;
            (star, Found::Exact(thr))
        }
        Method::Search => {
            let (star, evaluations, direct_samples) = search(ctx, &criteria, obs)?;
            let found = Found::Search {
                evaluations,
                direct_samples,
            };
            (star, found)
        }
    };
    let confirmation = settings
        .confirm
        .then(|| confirm(ctx, &criteria, star.sigma_star, obs));
    let mut d = answer(ctx, &criteria, &star, found, confirmation);
    d.loss_importance_sampling = loss_is;
    obs.start("fits", 0);
    if settings.fits
        && let Some(t) = &d.thresholds
    {
        let c = curves(t, &criteria, d.sigma_star);
        let n = d.samples as u64;
        d.fits = Some(fits(&c, &criteria, n, d.sigma_star, d.nominal_std_judged));
        d.curves = Some(c);
    }
    if d.loss_importance_sampling.is_some() {
        loss_row(ctx, &criteria, &mut d);
    }
    obs.finish();
    Ok(d)
}

/// How σ* was found: the per-sample thresholds, or the root search's work.
enum Found {
    /// The exact method's thresholds.
    Exact(Thresholds),
    /// The search method: Monte Carlo runs, and the samples simulated directly at σ*.
    Search {
        evaluations: usize,
        direct_samples: usize,
    },
}

/// The design of σ* `star` found as `found`, before the fits and the importance sampling.
fn answer(
    ctx: &Context,
    criteria: &Criteria,
    star: &SigmaStar,
    found: Found,
    confirmation: Option<Confirmation>,
) -> Design {
    let e = ctx.model.settings();
    let k = criteria.k_tolerance;
    let s = star.sigma_star;
    let (method, search_evaluations, search_direct, thr) = match found {
        Found::Exact(t) => (Method::Exact, None, 0, Some(t)),
        Found::Search {
            evaluations,
            direct_samples,
        } => (Method::Search, Some(evaluations), direct_samples, None),
    };
    let cap = thr.as_ref().map(|t| t.direct_cap);
    Design {
        method,
        search_evaluations,
        seed: e.seed,
        samples: e.samples,
        indicators: if criteria.filtered { "filtered" } else { "raw" }.into(),
        confidence: criteria.confidence,
        sigma_star: s,
        k_tolerance: k,
        tolerance: k * s * ctx.model.largest_scale(),
        offset_std_at_sigma_star: s * ctx.model.largest_std(),
        error_model: ctx.model.describe(),
        specification: Some(ctx.model.specification(s, k)),
        active_limit: star.criteria[star.active].criterion.key().into(),
        criteria: star
            .criteria
            .iter()
            .map(|c| CriterionReport {
                name: c.criterion.name().into(),
                key: c.criterion.key().into(),
                description: c.criterion.describe(criteria.filtered),
                limit: c.limit,
                failing: c.failing,
                estimate: c.estimate,
                upper_bound: c.upper_bound,
                sigma_star: cap.map(|_| c.sigma_star),
                sigma_star_exact: cap.is_some_and(|cap| c.sigma_star <= cap),
            })
            .collect(),
        p_support_outside_tolerance: p_outside(e, k),
        confirmation,
        direct_samples: thr.as_ref().map_or(search_direct, |t| t.direct_samples),
        direct_runs: thr.as_ref().map_or(0, |t| t.direct_runs),
        direct_cap: cap.filter(|c| c.is_finite()),
        nominal: *ctx.nominal,
        nominal_std_judged: criteria.judged(ctx.nominal).1,
        fits: None,
        loss_importance_sampling: None,
        thresholds: thr,
        curves: None,
    }
}

/// The confirmation: an independent Monte Carlo at σ* [m] with seed + 1.
fn confirm(ctx: &Context, criteria: &Criteria, sigma: f64, obs: &dyn Observe) -> Confirmation {
    let model = ctx
        .model
        .with_seed(ctx.model.settings().seed.wrapping_add(1));
    let n = model.settings().samples;
    obs.start("confirmation", n);
    let case = run_case(
        ctx.surrogate,
        &model,
        sigma * 1e3,
        n,
        SampleEval::Surrogate,
        obs,
    );
    obs.finish();
    Confirmation {
        seed: model.settings().seed,
        samples: n,
        sigma,
        direct_samples: case
            .samples
            .iter()
            .filter(|r| r.method == SampleMethod::Direct)
            .count(),
        criteria: criteria
            .list
            .iter()
            .zip(criteria.failing(case.samples.iter().map(|r| &r.indicators)))
            .map(|(&(c, p), k)| ConfirmedCriterion {
                name: c.name().into(),
                limit: p,
                failing: k,
                estimate: k as f64 / n as f64,
                upper_bound: upper_bound_one_sided(k, n as u64, criteria.confidence),
            })
            .collect(),
    }
}
