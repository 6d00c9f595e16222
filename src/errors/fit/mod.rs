//! Maximum-likelihood fit of the two-component error model to surveys of installed sections
//! (`ocrtol errors-fit`, docs/assumptions.md "Errors fitted from surveys"). The interior offsets
//! d of every surveyed section are modelled as independent draws of
//!   d ~ N(0, σ²·I + σ_l²·C(ℓ) + q²/12·I),
//! σ the short-wave std, σ_l the long-wave std, C the exponential correlation of length ℓ
//! between the interior supports, q the survey resolution (rounding taken as known uniform
//! noise of variance q²/12). The estimate maximises the likelihood by Nelder–Mead in
//! log-parameters (`optimise`); 95 % intervals are percentile intervals of a seeded parametric
//! bootstrap (`bootstrap`); the whitened residuals L⁻¹d give a Q–Q check (`qq`).
//! Pure: no files, no terminal; lengths in metres.

mod bootstrap;
mod likelihood;
mod optimise;
mod qq;

pub use bootstrap::{log_basic, synthetic_surveys};
pub use likelihood::log_likelihood;
pub use qq::{QqCheck, QqPoint};

/// The shortest correlation length the fit considers [m]: below it, at support spacings of a
/// few metres, the long-wave part is indistinguishable from independent short-wave noise.
pub const MIN_LENGTH_M: f64 = 0.5;
/// The longest correlation length the fit considers [m] (10 km): beyond it, over a section of a
/// few hundred metres, the long-wave part is a constant shift of the whole section.
pub const MAX_LENGTH_M: f64 = 10_000.0;
/// The fewest bootstrap replicates for a 95 % percentile interval (each tail then holds at
/// least half a replicate).
pub const MIN_BOOTSTRAP: usize = 20;

/// The parameters of the two-component model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Params {
    /// Short-wave (independent) std σ [m].
    pub sigma_m: f64,
    /// Long-wave std σ_l [m].
    pub long_wave_sigma_m: f64,
    /// Long-wave correlation length ℓ [m].
    pub correlation_length_m: f64,
}

impl Params {
    /// The std of one support's offset from its design height, √(σ² + σ_l²) [m].
    pub fn absolute_std_m(&self) -> f64 {
        self.sigma_m.hypot(self.long_wave_sigma_m)
    }
}

/// How to fit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitSettings {
    /// Survey resolution q [m], > 0: the offsets are rounded to multiples of it.
    pub resolution_m: f64,
    /// Parametric bootstrap replicates, ≥ [`MIN_BOOTSTRAP`].
    pub bootstrap: usize,
    /// Resampled fits to keep (the first replicates), 1 to `bootstrap`.
    pub resampled: usize,
    /// Master seed of the bootstrap streams (replicate b draws from stream b).
    pub seed: u64,
}

/// A 95 % interval [lo, hi].
pub type Interval = [f64; 2];

/// The fit of the model to a set of surveys.
#[derive(Debug, Clone, PartialEq)]
pub struct SurveyFit {
    /// The maximum-likelihood estimate.
    pub estimate: Params,
    /// 95 % percentile-bootstrap intervals of σ, σ_l and ℓ [m].
    pub sigma_interval_m: Interval,
    /// Of σ_l [m].
    pub long_wave_interval_m: Interval,
    /// Of ℓ [m].
    pub length_interval_m: Interval,
    /// Of √(σ² + σ_l²) [m].
    pub absolute_interval_m: Interval,
    /// The log-likelihood at the estimate (offsets in m).
    pub log_likelihood: f64,
    /// Whether ℓ̂ lies at one of the guard bounds (within 1 %).
    pub length_at_bound: bool,
    /// The Q–Q check of the whitened residuals.
    pub qq: QqCheck,
    /// The first `resampled` bootstrap fits.
    pub resampled: Vec<Params>,
    /// Every bootstrap refit, in replicate order.
    pub replicates: Vec<Params>,
    /// Evaluations of the likelihood by the estimate's optimisation.
    pub evaluations: u64,
}

/// What cannot be fitted.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FitError {
    /// No survey at all.
    #[error("no surveys: need at least one surveyed section")]
    NoSurveys,
    /// A section without interior supports.
    #[error("the section has {supports} interior supports: need at least 2 to fit a correlation")]
    TooFewSupports {
        /// Interior supports.
        supports: usize,
    },
    /// A survey with another number of interior offsets than the section.
    #[error("survey {survey} (counted from 0) has {got} interior offsets, the section {want}")]
    SurveyLength {
        /// The survey.
        survey: usize,
        /// Its offsets.
        got: usize,
        /// The section's interior supports.
        want: usize,
    },
    /// A NaN or infinite offset.
    #[error("survey {survey} (counted from 0): interior offset {support} is not finite")]
    NotFinite {
        /// The survey.
        survey: usize,
        /// The interior support (counted from 0).
        support: usize,
    },
    /// A resolution that is not a positive finite length.
    #[error("resolution {value} m: must be a finite length > 0")]
    Resolution {
        /// The value [m].
        value: f64,
    },
    /// Too few bootstrap replicates or resampled fits out of range.
    #[error(
        "bootstrap {bootstrap} replicates, {resampled} resampled fits: need ≥ {MIN_BOOTSTRAP} \
         replicates and 1 to that many resampled fits"
    )]
    Bootstrap {
        /// Replicates asked for.
        bootstrap: usize,
        /// Resampled fits asked for.
        resampled: usize,
    },
}

/// Checks the surveys and settings.
fn check(x_m: &[f64], surveys: &[Vec<f64>], s: &FitSettings) -> Result<(), FitError> {
    if surveys.is_empty() {
        return Err(FitError::NoSurveys);
    }
    if x_m.len() < 2 {
        return Err(FitError::TooFewSupports {
            supports: x_m.len(),
        });
    }
    if !(s.resolution_m.is_finite() && s.resolution_m > 0.0) {
        return Err(FitError::Resolution {
            value: s.resolution_m,
        });
    }
    if s.bootstrap < MIN_BOOTSTRAP || s.resampled == 0 || s.resampled > s.bootstrap {
        return Err(FitError::Bootstrap {
            bootstrap: s.bootstrap,
            resampled: s.resampled,
        });
    }
    for (k, d) in surveys.iter().enumerate() {
        if d.len() != x_m.len() {
            return Err(FitError::SurveyLength {
                survey: k,
                got: d.len(),
                want: x_m.len(),
            });
        }
        if let Some(i) = d.iter().position(|v| !v.is_finite()) {
            return Err(FitError::NotFinite {
                survey: k,
                support: i,
            });
        }
    }
    Ok(())
}

/// The maximum-likelihood estimate alone (no intervals): the parameters, the log-likelihood
/// at them and the likelihood evaluations it took. Surveys are the interior offsets [m] at the
/// interior support positions `x_m` [m].
pub fn estimate(x_m: &[f64], surveys: &[Vec<f64>], resolution_m: f64) -> (Params, f64, u64) {
    let noise = resolution_m * resolution_m / 12.0;
    let start = optimise::start(x_m, surveys, noise);
    optimise::maximise(x_m, surveys, noise, &start)
}

/// Fits the model to `surveys` (each the interior offsets [m] of one section, at the interior
/// support positions `x_m` [m]): the estimate, its bootstrap intervals, the Q–Q check and the
/// first resampled fits. The same inputs give the same result for any thread count.
pub fn fit_surveys(
    x_m: &[f64],
    surveys: &[Vec<f64>],
    s: &FitSettings,
) -> Result<SurveyFit, FitError> {
    check(x_m, surveys, s)?;
    let (est, log_likelihood, evaluations) = estimate(x_m, surveys, s.resolution_m);
    let noise = s.resolution_m * s.resolution_m / 12.0;
    let l = likelihood::factor(x_m, &est, noise).expect("the covariance at the estimate is SPD");
    let qq = qq::check(&l, surveys);
    let reps = bootstrap::replicates(x_m, &est, surveys.len(), s);
    let iv = bootstrap::intervals(&reps);
    let at_bound = |v: f64| !(MIN_LENGTH_M * 1.01..=MAX_LENGTH_M * 0.99).contains(&v);
    Ok(SurveyFit {
        estimate: est,
        sigma_interval_m: iv[0],
        long_wave_interval_m: iv[1],
        length_interval_m: iv[2],
        absolute_interval_m: iv[3],
        log_likelihood,
        length_at_bound: at_bound(est.correlation_length_m),
        qq,
        resampled: reps[..s.resampled].to_vec(),
        replicates: reps,
        evaluations,
    })
}

#[cfg(test)]
mod tests;
