//! `ocrtol tolerance`: the largest admissible σ of the support height errors and the ± tolerance
//! to specify, from the exact per-sample thresholds of the affine map, with an independent
//! confirmation Monte Carlo. Results in a folder.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::Serialize;

use super::{AppError, io_fail, progress_bar, write_resolved_study};
use crate::report::files::write_atomic;
use crate::sim::{Indicators, Simulator};
use crate::stats::normal::two_sided_tail;
use crate::stats::summary::{quantile_sorted, upper_bound_one_sided};
use crate::study::{Distribution, ErrorSettings, Study};
use crate::surrogate::{AffineSurrogate, Method, SampleMethod, run_case};
use crate::tolerance::fit::{ProbitFit, QuantileFit, fit_probit, fit_quantile};
use crate::tolerance::root_search::search_sigma_star;
use crate::tolerance::search::{CriterionAtSigma, failing_at};
use crate::tolerance::{
    Criteria, Progress, Resolve, SigmaStar, Thresholds, ToleranceError, exact_sigma_star,
};

/// How σ* is found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum TolMethod {
    /// Sorted exact per-sample thresholds of the affine map.
    Exact,
    /// Root search over σ (argmin Brent), a Monte Carlo per trial σ (verification).
    Search,
}

/// Tolerance of the root search [m] (0.001 mm, the precision σ* is reported with).
const SEARCH_TOL: f64 = 1e-6;

/// Options of the command line that override the study.
#[derive(Debug, Clone)]
pub struct TolOptions {
    /// Samples (default: the study's `errors.samples`).
    pub samples: Option<usize>,
    /// Exact (default) or search.
    pub method: TolMethod,
    /// Output folder.
    pub out: Option<PathBuf>,
    /// Show progress bars on stderr.
    pub progress: bool,
    /// Replace the finished result of a different study in the output folder.
    pub force: bool,
}

/// Memory a tolerance run takes per sample [bytes], measured (docs/performance.md): the
/// per-sample thresholds, moments and indicators of the samples and of the confirmation run.
pub const TOL_BYTES_PER_SAMPLE: u64 = 400;

/// One criterion in tolerance.json.
#[derive(Debug, Clone, Serialize)]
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
    /// Largest admissible σ of this criterion alone [mm] (exact method only).
    pub sigma_star_mm: Option<f64>,
    /// Whether `sigma_star_mm` is exact; false: it lies beyond the range resolved by direct
    /// simulation and is an upper bound.
    pub sigma_star_exact: bool,
}

/// The confirmation Monte Carlo at σ* with another seed.
#[derive(Debug, Clone, Serialize)]
pub struct Confirmation {
    /// Seed (the study's + 1).
    pub seed: u64,
    /// Samples.
    pub samples: usize,
    /// σ [mm] (σ*).
    pub sigma_mm: f64,
    /// Samples simulated directly (contact lost).
    pub direct_samples: usize,
    /// Per criterion: failing samples, estimate and upper bound at σ*.
    pub criteria: Vec<ConfirmedCriterion>,
}

/// One criterion of the confirmation.
#[derive(Debug, Clone, Serialize)]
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

/// tolerance.json (and the `--json` output).
#[derive(Debug, Clone, Serialize)]
pub struct ToleranceReport {
    /// Version of this file's layout.
    pub format_version: u32,
    /// Fingerprint of the study's physics (see docs/guide.md, "Reading the report").
    pub model_hash: String,
    /// Fingerprint of the whole resolved study (see docs/reference/result-files.md, "Run-folder safety").
    pub study_hash: String,
    /// Study name.
    pub study: String,
    /// ocrtol version that produced it.
    pub tool_version: String,
    /// Command line that produced it.
    pub command_line: String,
    /// Field name → unit of every number in this file.
    pub units: super::Units,
    /// How σ* was found.
    pub method: TolMethod,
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
    /// Largest admissible σ [mm]: every smaller σ is admissible.
    pub sigma_star_mm: f64,
    /// k of the tolerance.
    pub k_tolerance: f64,
    /// The tolerance to specify, ± k·σ* [mm].
    pub tolerance_mm: f64,
    /// Population standard deviation of the offsets sampled at σ* [mm] (σ* for `normal`; see
    /// docs/reference/study-file.md, `[errors]`, on what σ means for `truncated-normal` and `uniform`).
    pub offset_std_at_sigma_star_mm: f64,
    /// Study key of the binding limit.
    pub active_limit: String,
    /// Every criterion just below σ*.
    pub criteria: Vec<CriterionReport>,
    /// Probability that one support installed with σ* falls outside ±T.
    pub p_support_outside_tolerance: f64,
    /// Independent Monte Carlo at σ* with seed + 1.
    pub confirmation: Confirmation,
    /// Samples whose thresholds needed direct simulation (prediction touching zero outside the
    /// window below a threshold); with `search`, the samples simulated directly at σ*.
    pub direct_samples: usize,
    /// Direct simulations run for them.
    pub direct_runs: usize,
    /// Thresholds of those samples are resolved up to this σ [mm]; above it they are reported as
    /// not failing (∞). Null when no sample needed it.
    pub direct_cap_mm: Option<f64>,
    /// Window indicators of the nominal section.
    pub nominal: Indicators,
    /// Nominal window std of the judged indicators (raw or filtered) [N].
    pub nominal_std_judged: f64,
    /// Shape-constrained fits of the curves (clarabel); exact method only.
    pub fits: Option<Fits>,
    /// Contact loss judged by importance sampling (when `p_loss_max` is below what the
    /// samples can certify); absent otherwise.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub loss_importance_sampling: Option<LossIs>,
    /// Wall time [s].
    pub elapsed_s: f64,
    /// Wall time of each phase [s], in the order they ran.
    pub phases_s: Vec<Phase>,
}

/// Wall time of one phase of the run.
#[derive(Debug, Clone, Serialize)]
pub struct Phase {
    /// What ran: model, surrogate, thresholds, direct, search, confirmation, fits.
    pub phase: String,
    /// Wall time [s].
    pub seconds: f64,
}

/// Collects phase times.
#[derive(Default)]
struct Clock {
    phases: std::sync::Mutex<Vec<Phase>>,
    started: std::sync::Mutex<Option<(String, Instant)>>,
}

impl Clock {
    fn start(&self, phase: &str) {
        *self.started.lock().expect("clock") = Some((phase.into(), Instant::now()));
    }
    fn stop(&self) {
        if let Some((phase, t)) = self.started.lock().expect("clock").take() {
            self.phases.lock().expect("clock").push(Phase {
                phase,
                seconds: t.elapsed().as_secs_f64(),
            });
        }
    }
    fn take(&self) -> Vec<Phase> {
        std::mem::take(&mut *self.phases.lock().expect("clock"))
    }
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

/// Units of tolerance.json's fields.
fn tolerance_units() -> super::Units {
    let mut u = super::units(super::INDICATOR_UNITS);
    u.extend(super::units(&[
        ("format_version", "-"),
        ("loss_importance_sampling", "-"),
        ("is_samples", "-"),
        ("evaluations", "-"),
        ("touch_before_range", "-"),
        ("std_error", "-"),
        ("search_evaluations", "-"),
        ("seed", "-"),
        ("samples", "-"),
        ("confidence", "-"),
        ("sigma_star_mm", "mm"),
        ("k_tolerance", "-"),
        ("tolerance_mm", "mm"),
        ("offset_std_at_sigma_star_mm", "mm"),
        ("limit", "-"),
        ("failing", "-"),
        ("estimate", "-"),
        ("upper_bound", "-"),
        ("p_support_outside_tolerance", "-"),
        ("sigma_mm", "mm"),
        ("direct_samples", "-"),
        ("direct_runs", "-"),
        ("direct_cap_mm", "mm"),
        ("nominal_std_judged", "N"),
        ("fitted_sigma_mm", "mm"),
        ("sigma_ref", "m"),
        ("coefficients", "as the fit's model: probit fits in probit units of u = ln(σ/sigma_ref); std quantile fits N, N/m, N/m²"),
        ("rms_residual", "probit units (criteria) or N (std quantiles)"),
        ("points", "-"),
        ("iterations", "-"),
        ("solve_time_s", "s"),
        ("elapsed_s", "s"),
        ("seconds", "s"),
    ]));
    u
}

const TOLERANCE: &str = "tolerance.json";
const THRESHOLDS: &str = "thresholds.csv";
const CURVES: &str = "curves.csv";

/// A σ [m] in mm at full precision (the shortest decimal that reads back to the same value).
fn mm(v: f64) -> String {
    if v.is_finite() {
        format!("{}", v * 1e3)
    } else {
        "inf".into()
    }
}

fn thresholds_csv(thr: &Thresholds, criteria: &Criteria) -> String {
    let mut s = String::from("sample");
    for (c, _) in &criteria.list {
        let _ = write!(s, ",{}_mm", c.name());
    }
    s.push_str(",affine_until_mm,method\n");
    for (i, t) in thr.samples.iter().enumerate() {
        let _ = write!(s, "{i}");
        for &v in &t.sigma {
            let _ = write!(s, ",{}", mm(v));
        }
        let _ = writeln!(s, ",{},{}", mm(t.affine_until), t.method.as_str());
    }
    s
}

/// The curves over σ that tolerance.json, curves.csv and the fits use.
struct Curves {
    /// σ grid [m], 0 to 1.5 σ*.
    sigma: Vec<f64>,
    /// Failing count per criterion and grid point.
    failing: Vec<Vec<u64>>,
    /// Whether the grid point lies in the range resolved exactly.
    exact: Vec<bool>,
    /// p50 and p95 of the window std [N] (samples without an exact std count as above).
    std_p50: Vec<f64>,
    std_p95: Vec<f64>,
    /// Fraction of samples without an exact std at the grid point.
    std_unknown: Vec<f64>,
}

const GRID_POINTS: usize = 60;

fn curves(thr: &Thresholds, criteria: &Criteria, star: f64) -> Curves {
    let sorted: Vec<Vec<f64>> = (0..criteria.list.len())
        .map(|c| {
            let mut s = thr.of(c);
            s.sort_by(f64::total_cmp);
            s
        })
        .collect();
    let sigma: Vec<f64> = (0..=GRID_POINTS)
        .map(|j| 1.5 * star * j as f64 / GRID_POINTS as f64)
        .collect();
    let failing = sorted
        .iter()
        .map(|t| sigma.iter().map(|&s| failing_at(t, s)).collect())
        .collect();
    let n = thr.samples.len() as f64;
    let (mut p50, mut p95, mut unknown) = (Vec::new(), Vec::new(), Vec::new());
    for &s in &sigma {
        let mut v: Vec<f64> = thr
            .samples
            .iter()
            .map(|t| t.std_at(s).unwrap_or(f64::INFINITY))
            .collect();
        v.sort_by(f64::total_cmp);
        p50.push(quantile_sorted(&v, 0.5));
        p95.push(quantile_sorted(&v, 0.95));
        unknown.push(v.iter().filter(|x| x.is_infinite()).count() as f64 / n);
    }
    Curves {
        exact: sigma.iter().map(|&s| s <= thr.direct_cap).collect(),
        sigma,
        failing,
        std_p50: p50,
        std_p95: p95,
        std_unknown: unknown,
    }
}

/// The fits of tolerance.json.
#[derive(Debug, Clone, Serialize)]
pub struct Fits {
    /// One probit fit per criterion (None where too few σ resolve failures).
    pub criteria: Vec<CriterionFit>,
    /// p50 of the window std over σ.
    pub std_p50: Option<QuantileFit>,
    /// p95 of the window std over σ.
    pub std_p95: Option<QuantileFit>,
}

/// The probit fit of one criterion's exceedance probability.
#[derive(Debug, Clone, Serialize)]
pub struct CriterionFit {
    /// Short name.
    pub name: String,
    /// The fit, or why there is none.
    pub fit: Option<ProbitFit>,
    /// Why there is no fit.
    pub no_fit: Option<String>,
    /// σ [mm] at which the *fitted* probability equals the admissible one (a point estimate,
    /// without the confidence margin of σ*, so at or above it).
    pub fitted_sigma_mm: Option<f64>,
}

fn fits(c: &Curves, criteria: &Criteria, n: u64, star: f64, nominal_std: f64) -> Fits {
    let exact: Vec<usize> = (0..c.sigma.len()).filter(|&j| c.exact[j]).collect();
    let xs: Vec<f64> = exact.iter().map(|&j| c.sigma[j]).collect();
    let per = criteria
        .list
        .iter()
        .zip(&c.failing)
        .map(|(&(cr, p), k)| {
            let ks: Vec<u64> = exact.iter().map(|&j| k[j]).collect();
            match fit_probit(&xs, &ks, n, star, 1.5 * star) {
                Ok(f) => CriterionFit {
                    name: cr.name().into(),
                    fitted_sigma_mm: f.sigma_at(p, 1.5 * star).map(|s| s * 1e3),
                    fit: Some(f),
                    no_fit: None,
                },
                Err(e) => CriterionFit {
                    name: cr.name().into(),
                    fit: None,
                    no_fit: Some(e),
                    fitted_sigma_mm: None,
                },
            }
        })
        .collect();
    let q = |v: &[f64]| {
        let ys: Vec<f64> = exact.iter().map(|&j| v[j]).collect();
        fit_quantile(&xs, &ys, nominal_std).ok()
    };
    Fits {
        criteria: per,
        std_p50: q(&c.std_p50),
        std_p95: q(&c.std_p95),
    }
}

fn curves_csv(c: &Curves, criteria: &Criteria, n: u64, f: &Fits) -> String {
    let mut s = String::from("sigma_mm");
    for (cr, _) in &criteria.list {
        let _ = write!(
            s,
            ",{0}_failing,{0}_estimate,{0}_upper_bound,{0}_limit,{0}_fit,{0}_fit_model_based",
            cr.name()
        );
    }
    s.push_str(",std_p50_n,std_p95_n,std_unknown_fraction,std_p50_fit_n,std_p95_fit_n,exact\n");
    for j in 0..c.sigma.len() {
        let sigma = c.sigma[j];
        let _ = write!(s, "{:.6}", sigma * 1e3);
        for ((&(_, p), k), cf) in criteria.list.iter().zip(&c.failing).zip(&f.criteria) {
            let k = k[j];
            let fit = cf
                .fit
                .as_ref()
                .map_or(String::new(), |f| format!("{:.6e}", f.p(sigma)));
            let _ = write!(
                s,
                ",{k},{:.6e},{:.6e},{p},{fit},{}",
                k as f64 / n as f64,
                upper_bound_one_sided(k, n, criteria.confidence),
                (k == 0 || !c.exact[j]) && cf.fit.is_some()
            );
        }
        let qf = |q: &Option<QuantileFit>| {
            q.as_ref()
                .map_or(String::new(), |q| format!("{:.6}", q.at(sigma)))
        };
        let _ = writeln!(
            s,
            ",{:.6},{:.6},{:.6},{},{},{}",
            c.std_p50[j],
            c.std_p95[j],
            c.std_unknown[j],
            qf(&f.std_p50),
            qf(&f.std_p95),
            c.exact[j]
        );
    }
    s
}

fn no_answer(e: ToleranceError) -> AppError {
    AppError::NoAnswer(e.to_string())
}

/// IS draws per σ of the contact-loss search by importance sampling.
pub const LOSS_IS_DRAWS: usize = 10_000;

/// How contact loss was judged when `p_loss_max` is below what the samples can certify.
#[derive(Debug, Clone, Serialize)]
pub struct LossIs {
    /// Why the samples' count was not used.
    pub reason: String,
    /// σ* of the contact-loss criterion alone [mm].
    pub sigma_star_mm: f64,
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

/// With normal errors and `p_loss_max` below what `errors.samples` can certify (even no failure
/// gives an upper bound above it), σ* of contact loss by importance sampling on the affine map
/// (exact method only; the search method keeps the count and its message).
fn loss_by_importance_sampling(
    sur: &AffineSurrogate,
    study: &Study,
    o: &TolOptions,
    clock: &Clock,
) -> Result<Option<LossIs>, AppError> {
    let l = &study.limits;
    let n = study.errors.samples as u64;
    if o.method != TolMethod::Exact
        || study.errors.distribution != crate::study::Distribution::Normal
        || crate::tolerance::search::largest_admissible_count(n, l.p_loss_max, l.confidence)
            .is_some()
    {
        return Ok(None);
    }
    let u0 = crate::stats::summary::upper_bound_one_sided(0, n, l.confidence);
    clock.start("importance sampling");
    let r = crate::tolerance::rare::loss_sigma_star(
        sur,
        l.p_loss_max,
        l.confidence,
        LOSS_IS_DRAWS,
        study.errors.seed,
    );
    clock.stop();
    let Some(r) = r else {
        return Err(AppError::NoAnswer(format!(
            "no admissible σ: limit limits.p_loss_max: P(contact loss) stays below {} up to σ = \
             1000 mm by importance sampling, so there is no largest σ to report",
            l.p_loss_max
        )));
    };
    Ok(Some(LossIs {
        reason: format!(
            "limits.p_loss_max = {} is below what {n} sample{} can certify at {} % confidence \
             (no failure gives an upper bound of {u0:.2e}): contact loss is judged by importance \
             sampling on the affine map, {LOSS_IS_DRAWS} draws per σ (the event: the prediction \
             touches zero at a window record; a loss in the run-in is counted, not modelled, and \
             the confirmation Monte Carlo below counts the nonlinear model's losses)",
            l.p_loss_max,
            if n == 1 { "" } else { "s" },
            l.confidence * 100.0
        ),
        sigma_star_mm: r.sigma_star * 1e3,
        estimate: r.at.estimate,
        std_error: r.at.std_error,
        upper_bound: r.upper_bound,
        is_samples: LOSS_IS_DRAWS,
        evaluations: r.evaluations,
        touch_before_range: r.at.touch_before_range,
    }))
}

/// Runs the tolerance search; writes study.resolved.toml, thresholds.csv, curves.csv and
/// tolerance.json (last: a folder holds a finished run exactly when it holds tolerance.json).
pub fn tolerance(study: &Study, o: &TolOptions) -> Result<(ToleranceReport, PathBuf), AppError> {
    let t0 = Instant::now();
    let clock = Clock::default();
    let study = super::with_samples(study, o.samples)?;
    super::run_dir::check_memory(
        "this tolerance run",
        super::run_dir::samples_key(o.samples),
        study.errors.samples,
        TOL_BYTES_PER_SAMPLE,
    )?;
    clock.start("model");
    let sim = Simulator::new(&study.model())?;
    let dir = o.out.clone().unwrap_or_else(|| super::default_out(&study));
    let study_hash = super::study_hash(&study, Some(&sim));
    let identity: super::run_dir::Identity = vec![
        ("study_hash", study_hash.clone().into()),
        (
            "method",
            serde_json::to_value(o.method).expect("method serialises"),
        ),
    ];
    let rd = super::run_dir::take(&dir, "tolerance", TOLERANCE, &identity, o.force, false)?;
    write_resolved_study(&rd.work, &study, Some(&sim))?;
    let mut criteria = Criteria::new(&study.limits);
    let nominal_trace = sim.simulate_offsets(&vec![0.0; sim.supports()]);
    let nominal = sim.indicators(&nominal_trace.force);
    clock.stop();
    clock.start("surrogate");
    let sur = AffineSurrogate::build(&sim);
    clock.stop();
    let n = study.errors.samples;
    let loss_is = loss_by_importance_sampling(&sur, &study, o, &clock)?;
    criteria.loss_sigma_star = loss_is.as_ref().map(|l| l.sigma_star_mm * 1e-3);

    let (star, thr, evaluations, search_direct) = match o.method {
        TolMethod::Exact => {
            let (star, thr) = exact(&sur, &criteria, &study.errors, &nominal, o.progress, &clock)?;
            (star, Some(thr), None, 0)
        }
        TolMethod::Search => {
            clock.start("search");
            let normal = study.errors.distribution == crate::study::Distribution::Normal;
            let (star, ev, d) = search(&sur, &criteria, &study.errors, &nominal, o.progress)
                .map_err(|e| match e {
                    AppError::NoAnswer(m)
                        if normal
                            && m.contains("limits.p_loss_max")
                            && m.contains("cannot be certified") =>
                    {
                        AppError::NoAnswer(format!(
                            "{m}; or use the exact method (the default), which judges p_loss_max \
                             by importance sampling then"
                        ))
                    }
                    e => e,
                })?;
            clock.stop();
            (star, None, Some(ev), d)
        }
    };

    // Confirmation: an independent Monte Carlo at σ* with seed + 1.
    let mut conf_errors = study.errors.clone();
    conf_errors.seed = study.errors.seed.wrapping_add(1);
    clock.start("confirmation");
    let bar = progress_bar(n as u64, "samples", o.progress);
    bar.set_message("confirmation");
    let case = run_case(
        &sur,
        &conf_errors,
        star.sigma_star * 1e3,
        n,
        Method::Surrogate,
        &|k| bar.inc(k as u64),
    );
    bar.finish_and_clear();
    clock.stop();
    let confirmation = Confirmation {
        seed: conf_errors.seed,
        samples: n,
        sigma_mm: star.sigma_star * 1e3,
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
    };
    let k = criteria.k_tolerance;
    let mut report = ToleranceReport {
        format_version: 1,
        model_hash: super::model_hash(&study, &sim),
        study_hash,
        study: study.name.clone(),
        tool_version: super::TOOL_VERSION.into(),
        command_line: super::command_line(),
        units: tolerance_units(),
        method: o.method,
        search_evaluations: evaluations,
        seed: study.errors.seed,
        samples: n,
        indicators: if criteria.filtered { "filtered" } else { "raw" }.into(),
        confidence: criteria.confidence,
        sigma_star_mm: star.sigma_star * 1e3,
        k_tolerance: k,
        tolerance_mm: k * star.sigma_star * 1e3,
        offset_std_at_sigma_star_mm: star.sigma_star
            * 1e3
            * crate::stats::sampling::draw_std(
                study.errors.distribution,
                study.errors.truncation_sigmas,
            ),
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
                sigma_star_mm: thr.as_ref().map(|_| c.sigma_star * 1e3),
                sigma_star_exact: thr.as_ref().is_some_and(|t| c.sigma_star <= t.direct_cap),
            })
            .collect(),
        p_support_outside_tolerance: p_outside(&study.errors, k),
        loss_importance_sampling: loss_is.clone(),
        confirmation,
        direct_samples: thr.as_ref().map_or(search_direct, |t| t.direct_samples),
        direct_runs: thr.as_ref().map_or(0, |t| t.direct_runs),
        direct_cap_mm: thr
            .as_ref()
            .filter(|t| t.direct_cap.is_finite())
            .map(|t| t.direct_cap * 1e3),
        nominal,
        nominal_std_judged: criteria.judged(&nominal).1,
        fits: None,
        elapsed_s: t0.elapsed().as_secs_f64(),
        phases_s: Vec::new(),
    };
    clock.start("fits");
    let cf = thr.as_ref().map(|t| {
        let c = curves(t, &criteria, star.sigma_star);
        let f = fits(
            &c,
            &criteria,
            n as u64,
            star.sigma_star,
            report.nominal_std_judged,
        );
        (c, f)
    });
    if loss_is.is_some() {
        // the loss row's estimate and bound: importance sampling just below σ*
        let h = crate::surrogate::rare::HalfSpaces::new(
            &sur,
            crate::surrogate::rare::RareLimit::Loss,
            false,
        );
        let r = h.estimate(
            star.sigma_star * (1.0 - 1e-9),
            LOSS_IS_DRAWS,
            study.errors.seed,
        );
        let z = crate::stats::normal::inv_phi(criteria.confidence);
        if let Some(c) = report.criteria.iter_mut().find(|c| c.name == "loss") {
            c.estimate = r.estimate;
            c.upper_bound = (r.estimate + z * r.std_error).min(r.bounds.1);
        }
    }
    report.fits = cf.as_ref().map(|(_, f)| f.clone());
    clock.stop();
    report.phases_s = clock.take();
    report.elapsed_s = t0.elapsed().as_secs_f64();
    super::section_files::write_section_files(&rd.work, &sim, &sur)?;
    write_results(
        &rd.work,
        thr.as_ref(),
        &criteria,
        cf.as_ref().map(|(c, f)| (c, f)),
        &report,
    )?;
    rd.finish(TOLERANCE, &[THRESHOLDS, CURVES])?;
    Ok((report, dir))
}

/// The command line's progress bars as a [`Progress`] observer.
struct Bars<'a> {
    show: bool,
    bar: std::sync::Mutex<indicatif::ProgressBar>,
    clock: &'a Clock,
}

impl Progress for Bars<'_> {
    fn start(&self, phase: &str, total: usize) {
        let b = progress_bar(total as u64, "samples", self.show);
        b.set_message(phase.to_string());
        *self.bar.lock().expect("progress bar") = b;
        self.clock.start(phase);
    }
    fn inc(&self, k: usize) {
        self.bar.lock().expect("progress bar").inc(k as u64);
    }
    fn finish(&self) {
        self.bar.lock().expect("progress bar").finish_and_clear();
        self.clock.stop();
    }
}

/// σ* from the exact per-sample thresholds.
fn exact(
    sur: &AffineSurrogate,
    criteria: &Criteria,
    errors: &ErrorSettings,
    nominal: &Indicators,
    show: bool,
    clock: &Clock,
) -> Result<(SigmaStar, Thresholds), AppError> {
    let bars = Bars {
        show,
        bar: std::sync::Mutex::new(indicatif::ProgressBar::hidden()),
        clock,
    };
    exact_sigma_star(sur, criteria, errors, nominal, Resolve::EveryLimit, &bars).map_err(no_answer)
}

/// Failing count of every criterion over a Monte Carlo of `errors` at σ [m].
fn failing_counts(
    sur: &AffineSurrogate,
    criteria: &Criteria,
    errors: &ErrorSettings,
    sigma: f64,
    progress: &(dyn Fn(usize) + Sync),
) -> (Vec<u64>, usize) {
    let n = errors.samples;
    let case = run_case(sur, errors, sigma * 1e3, n, Method::Surrogate, progress);
    let counts = criteria.failing(case.samples.iter().map(|r| &r.indicators));
    let direct = case
        .samples
        .iter()
        .filter(|r| r.method == SampleMethod::Direct)
        .count();
    (counts, direct)
}

/// σ* by the root search (verification path).
fn search(
    sur: &AffineSurrogate,
    criteria: &Criteria,
    errors: &ErrorSettings,
    nominal: &Indicators,
    show: bool,
) -> Result<(SigmaStar, usize, usize), AppError> {
    let n = errors.samples as u64;
    // the checks of the exact method first, for the same messages: a limit the nominal section
    // fails, or one the sample count cannot certify
    let pre: Vec<Vec<f64>> = criteria
        .list
        .iter()
        .map(|&(c, _)| {
            let t = if criteria.fails(c, nominal) {
                0.0
            } else {
                f64::INFINITY
            };
            vec![t; errors.samples]
        })
        .collect();
    crate::tolerance::sigma_star(&pre, criteria, nominal).map_err(no_answer)?;
    let bar = progress_bar(0, "Monte Carlo runs", show);
    bar.set_message("search");
    let eval = |sigma: f64| {
        bar.inc_length(1);
        let c = failing_counts(sur, criteria, errors, sigma, &|_| {}).0;
        bar.inc(1);
        c
    };
    let r = search_sigma_star(&eval, n, criteria, 5e-3, SEARCH_TOL).map_err(no_answer)?;
    bar.finish_and_clear();
    let conf = criteria.confidence;
    let at: Vec<CriterionAtSigma> = criteria
        .list
        .iter()
        .zip(&r.counts_passing)
        .map(|(&(c, p), &k)| CriterionAtSigma {
            criterion: c,
            limit: p,
            failing: k,
            estimate: k as f64 / n as f64,
            upper_bound: upper_bound_one_sided(k, n, conf),
            sigma_star: f64::NAN,
        })
        .collect();
    // the active limit: the one that fails at σ*
    let (at_star, direct) = failing_counts(sur, criteria, errors, r.sigma_star, &|_| {});
    let active = criteria
        .list
        .iter()
        .zip(&at_star)
        .position(|(&(_, p), &k)| upper_bound_one_sided(k, n, conf) > p)
        .unwrap_or(0);
    Ok((
        SigmaStar {
            sigma_star: r.sigma_star,
            active,
            criteria: at,
            samples: n,
        },
        r.evaluations + 1,
        direct,
    ))
}

fn write_results(
    dir: &Path,
    thr: Option<&Thresholds>,
    criteria: &Criteria,
    curves: Option<(&Curves, &Fits)>,
    report: &ToleranceReport,
) -> Result<(), AppError> {
    if let Some(thr) = thr {
        let p = dir.join(THRESHOLDS);
        write_atomic(&p, thresholds_csv(thr, criteria).as_bytes()).map_err(io_fail(&p))?;
    }
    if let Some((c, f)) = curves {
        let p = dir.join(CURVES);
        let text = curves_csv(c, criteria, report.samples as u64, f);
        write_atomic(&p, text.as_bytes()).map_err(io_fail(&p))?;
    }
    super::write_json(&dir.join(TOLERANCE), report)
}

/// A probability for the table: four decimals, or three significant digits below 1e-3 (an
/// importance-sampling estimate near p_loss_max = 1e-4 printed as 0.0001 would hide it).
fn prob(p: f64) -> String {
    if p > 0.0 && p < 1e-3 {
        format!("{p:.3e}")
    } else {
        format!("{p:.4}")
    }
}

/// Human-readable answer.
pub fn tolerance_table(r: &ToleranceReport) -> String {
    let mut t = format!(
        "study {}: {} (seed {}), {} indicators, {:.0} % one-sided confidence\n",
        r.study,
        super::count(r.samples as u64, "sample"),
        r.seed,
        r.indicators,
        r.confidence * 100.0
    );
    let _ = writeln!(
        t,
        "largest admissible σ*  {:.3} mm   (active limit: {})",
        r.sigma_star_mm, r.active_limit
    );
    let _ = writeln!(
        t,
        "tolerance to specify   ±{:.1} mm  (k = {} × σ*; a support installed with σ* falls outside it with probability {:.2e})",
        r.tolerance_mm, r.k_tolerance, r.p_support_outside_tolerance
    );
    if let Some(l) = &r.loss_importance_sampling {
        let _ = writeln!(t, "{}", l.reason);
        let _ = writeln!(
            t,
            "  contact loss alone: σ* {:.3} mm, P(loss) there {:.3e} ± {:.1e} (upper bound {:.3e}; \
             {} estimates; {} of {} draws also touch zero before the window); the loss row below: \
             failing counts of the samples, estimate and upper bound by importance sampling",
            l.sigma_star_mm,
            l.estimate,
            l.std_error,
            l.upper_bound,
            l.evaluations,
            l.touch_before_range,
            l.is_samples
        );
    }
    let _ = writeln!(
        t,
        "{:<62} {:>8} {:>10} {:>10} {:>12} {:>12} {:>12}",
        "criterion (just below σ*)",
        "limit",
        "failing",
        "estimate",
        "upper bound",
        "σ* alone",
        "confirm est."
    );
    let _ = writeln!(
        t,
        "{:<62} {:>8} {:>10} {:>10} {:>12} {:>12} {:>12}",
        "", "[-]", "[samples]", "[-]", "[-]", "[mm]", "[-]"
    );
    for (c, k) in r.criteria.iter().zip(&r.confirmation.criteria) {
        let _ = writeln!(
            t,
            "{:<62} {:>8} {:>10} {:>10} {:>12} {:>12} {:>12}",
            c.description,
            c.limit,
            c.failing,
            prob(c.estimate),
            prob(c.upper_bound),
            match (c.sigma_star_mm, c.sigma_star_exact) {
                (Some(v), true) => format!("{v:.3}"),
                (Some(v), false) => format!("≤{v:.3}"),
                (None, _) => "–".into(),
            },
            prob(k.estimate)
        );
    }
    if let Some(f) = &r.fits {
        for c in &f.criteria {
            match (&c.fit, c.fitted_sigma_mm) {
                (Some(pf), s) => {
                    let _ = writeln!(
                        t,
                        "fit of {} (clarabel, {}, {} points, rms {:.3} probit units): fitted probability reaches its limit at σ = {}",
                        c.name,
                        pf.fit.status,
                        pf.fit.points,
                        pf.fit.rms_residual,
                        s.map_or("– (beyond the fitted range)".into(), |v| format!(
                            "{v:.3} mm (point estimate, no confidence margin)"
                        ))
                    );
                }
                (None, _) => {
                    let _ = writeln!(
                        t,
                        "fit of {}: none ({})",
                        c.name,
                        c.no_fit.as_deref().unwrap_or("")
                    );
                }
            }
        }
        if let Some(q) = &f.std_p95 {
            let _ = writeln!(
                t,
                "fit of the window-std p95: {:.3} N + {:.1} N/m·σ + {:.0} N/m²·σ² (rms {:.3} N)",
                q.fit.coefficients[0],
                q.fit.coefficients[1],
                q.fit.coefficients[2],
                q.fit.rms_residual
            );
        }
    }
    let _ = writeln!(
        t,
        "confirmation: {} new samples at σ* (seed {}), {} simulated directly",
        r.confirmation.samples, r.confirmation.seed, r.confirmation.direct_samples
    );
    match r.search_evaluations {
        Some(k) => {
            let _ = writeln!(
                t,
                "root search (argmin Brent, tolerance {:.3} mm): {}; total {:.1} s",
                SEARCH_TOL * 1e3,
                super::count(k as u64, "Monte Carlo run"),
                r.elapsed_s
            );
        }
        None => {
            let _ = writeln!(
                t,
                "thresholds needing direct simulation: {}, {}; total {:.1} s",
                super::count(r.direct_samples as u64, "sample"),
                super::count(r.direct_runs as u64, "run"),
                r.elapsed_s
            );
        }
    }
    let phases: Vec<String> = r
        .phases_s
        .iter()
        .map(|p| format!("{} {:.1} s", p.phase, p.seconds))
        .collect();
    let _ = writeln!(t, "time by phase: {}", phases.join(", "));
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn outside_probability_per_distribution() {
        let mut e = ErrorSettings::default();
        assert!((p_outside(&e, 3.0) - 0.002699796063260189).abs() < 1e-15);
        e.distribution = Distribution::Uniform;
        e.truncation_sigmas = 3.0;
        assert!((p_outside(&e, 1.5) - 0.5).abs() < 1e-15);
        assert_eq!(p_outside(&e, 3.0), 0.0);
        e.distribution = Distribution::TruncatedNormal;
        assert_eq!(p_outside(&e, 3.0), 0.0);
        assert!(p_outside(&e, 2.0) > 0.0 && p_outside(&e, 2.0) < two_sided_tail(2.0));
    }
}
