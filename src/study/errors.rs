//! Installation errors sampled by the Monte Carlo (`[errors]`) and acceptance limits (`[limits]`).

use serde::{Deserialize, Serialize};

use super::assembly_errors::{MultiFidelitySettings, PositionErrors, StiffnessErrors};

use super::error_structure::{
    AllocationSettings, ClassSettings, Correlation, LongWaveSettings, SurveyFitSettings,
    check_classes, check_correlation,
};
use crate::model::{ModelError, check_non_negative, check_positive, invalid};

/// Distribution of the standardised support offsets z; offsets are δ = σ z.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Distribution {
    /// Standard normal.
    Normal,
    /// Standard normal truncated at ±`truncation`.
    TruncatedNormal,
    /// Uniform on ±`truncation` (in units of σ).
    Uniform,
}

/// Installation errors (study-file table `[errors]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ErrorSettings {
    /// Standard deviations of the support height offsets [mm], each ≥ 0. Default [0, 1, 3.5, 10].
    pub sigma_mm: Vec<f64>,
    /// Samples per σ, ≥ 1. Default 10 000.
    pub samples: usize,
    /// Master seed of the random streams. Default 20 240 611.
    pub seed: u64,
    /// Distribution of z. Default `normal`.
    pub distribution: Distribution,
    /// Truncation bound T of `truncated-normal` and half-width of `uniform`, in units of σ, in
    /// [0.5, 10]. Default 3.
    pub truncation_sigmas: f64,
    /// Correlation between supports. Default `independent`.
    pub correlation: Correlation,
    /// ℓ of `correlation = "exponential"` [m], > 0; only with it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub correlation_length_m: Option<f64>,
    /// A long-wave component (`[errors.long_wave]`). Optional.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub long_wave: Option<LongWaveSettings>,
    /// Classes of supports with their own ratio of σ (`[[errors.classes]]`). Default none.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub classes: Vec<ClassSettings>,
    /// Allocation of σ between the classes (`[errors.allocation]`). Optional.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub allocation: Option<AllocationSettings>,
    /// The uncertainty of errors fitted from surveys (`[errors.survey_fit]`, written by
    /// `ocrtol errors-fit`). Optional.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub survey_fit: Option<SurveyFitSettings>,
    /// Support stiffness errors (`[errors.support_stiffness]`). Optional.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub support_stiffness: Option<StiffnessErrors>,
    /// Support position errors along the track (`[errors.support_position]`). Optional.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub support_position: Option<PositionErrors>,
    /// Flange position errors within their spans (`[errors.flange_position]`). Optional.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub flange_position: Option<PositionErrors>,
    /// The multi-fidelity Monte Carlo of those errors (`[errors.multifidelity]`). Optional.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub multifidelity: Option<MultiFidelitySettings>,
}

impl Default for ErrorSettings {
    fn default() -> Self {
        Self {
            sigma_mm: vec![0.0, 1.0, 3.5, 10.0],
            samples: 10_000,
            seed: 20_240_611,
            distribution: Distribution::Normal,
            truncation_sigmas: 3.0,
            correlation: Correlation::Independent,
            correlation_length_m: None,
            long_wave: None,
            classes: Vec::new(),
            allocation: None,
            survey_fit: None,
            support_stiffness: None,
            support_position: None,
            flange_position: None,
            multifidelity: None,
        }
    }
}

impl ErrorSettings {
    /// Checks every field, naming the first offending key.
    pub fn validate(&self) -> Result<(), ModelError> {
        if self.sigma_mm.is_empty() {
            return Err(invalid("errors.sigma_mm", "[]", "needs at least one σ"));
        }
        for (i, &s) in self.sigma_mm.iter().enumerate() {
            check_non_negative(&format!("errors.sigma_mm[{i}]"), s)?;
            if s > 1000.0 {
                return Err(invalid(
                    &format!("errors.sigma_mm[{i}]"),
                    s,
                    "must be ≤ 1000 mm",
                ));
            }
        }
        if self.samples == 0 {
            return Err(invalid("errors.samples", 0, "must be ≥ 1"));
        }
        let t = self.truncation_sigmas;
        if !(t.is_finite() && (0.5..=10.0).contains(&t)) {
            return Err(invalid(
                "errors.truncation_sigmas",
                t,
                "must be in [0.5, 10] (below 0.5 the rejection sampler of truncated-normal slows \
                 down sharply)",
            ));
        }
        self.validate_structure()
    }

    /// Whether any error beyond the heights is present at a level > 0 (a stiffness cv, a
    /// support or flange position σ): then the response is not affine in the errors and
    /// `tolerance` and `montecarlo` take the multi-fidelity method. At level 0 (or absent)
    /// every result is today's, bit for bit.
    pub fn has_assembly_errors(&self) -> bool {
        self.support_stiffness.as_ref().is_some_and(|s| s.cv > 0.0)
            || self
                .support_position
                .as_ref()
                .is_some_and(|p| p.sigma_mm > 0.0)
            || self
                .flange_position
                .as_ref()
                .is_some_and(|p| p.sigma_mm > 0.0)
    }

    /// The multi-fidelity settings (default when not written).
    pub fn multifidelity_or_default(&self) -> MultiFidelitySettings {
        self.multifidelity.clone().unwrap_or_default()
    }

    /// Whether offsets of different supports are correlated (a correlation or a long-wave part).
    pub fn is_correlated(&self) -> bool {
        self.correlation != Correlation::Independent || self.long_wave.is_some()
    }

    fn validate_assembly(&self) -> Result<(), ModelError> {
        if let Some(s) = &self.support_stiffness {
            s.validate()?;
        }
        if let Some(p) = &self.support_position {
            p.validate("errors.support_position")?;
        }
        if let Some(p) = &self.flange_position {
            p.validate("errors.flange_position")?;
        }
        if let Some(m) = &self.multifidelity {
            m.validate()?;
        }
        if !self.has_assembly_errors() {
            return Ok(());
        }
        for (given, key) in [
            (self.allocation.is_some(), "errors.allocation"),
            (self.survey_fit.is_some(), "errors.survey_fit"),
        ] {
            if given {
                return Err(invalid(
                    key,
                    "given",
                    "is not built for stiffness or position errors (their multi-fidelity \
                     method judges one error model at a time): remove it or the other errors",
                ));
            }
        }
        Ok(())
    }

    fn validate_structure(&self) -> Result<(), ModelError> {
        self.validate_assembly()?;
        check_correlation(self.correlation, self.correlation_length_m)?;
        if let Some(l) = &self.long_wave {
            l.validate()?;
        }
        check_classes(&self.classes)?;
        if let Some(a) = &self.allocation {
            a.validate(self.classes.len())?;
        }
        if let Some(f) = &self.survey_fit {
            f.validate()?;
            if self.long_wave.is_none() {
                return Err(invalid(
                    "errors.survey_fit",
                    "given",
                    "describes a fit of the two-component model: it needs [errors.long_wave] \
                     (paste the whole block ocrtol errors-fit prints)",
                ));
            }
            if self.sigma_mm.len() != 1 || self.sigma_mm[0] <= 0.0 {
                return Err(invalid(
                    "errors.sigma_mm",
                    format!("{:?}", self.sigma_mm),
                    "with [errors.survey_fit] it is the fitted σ: one value > 0",
                ));
            }
        }
        if self.is_correlated() && self.distribution != Distribution::Normal {
            let key = if self.long_wave.is_some() {
                "errors.long_wave"
            } else {
                "errors.correlation"
            };
            return Err(invalid(
                "errors.distribution",
                match self.distribution {
                    Distribution::Uniform => "\"uniform\"",
                    _ => "\"truncated-normal\"",
                },
                &format!("correlated errors ({key}) are Gaussian: use distribution = \"normal\""),
            ));
        }
        Ok(())
    }
}

/// Which window indicators the std and force limits judge (contact loss is always judged on the
/// raw force).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum JudgedIndicators {
    /// The raw contact force.
    Raw,
    /// The 20 Hz low-pass filtered contact force.
    Filtered,
}

/// Acceptance limits of one section, judged on its window indicators (study-file table
/// `[limits]`). A σ of the installation errors is admissible when the one-sided upper
/// Clopper–Pearson bound (at `confidence`) of every limit's exceedance probability is within its
/// admissible probability.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LimitSettings {
    /// Indicators judged by the std and force limits. Default `raw`.
    pub indicators: JudgedIndicators,
    /// Window std ≤ this ratio × window mean force (EN 50367: 0.3), in (0, 10]. Optional;
    /// excludes `std_max_n`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub std_max_ratio: Option<f64>,
    /// Window std ≤ this [N], > 0. Optional; excludes `std_max_ratio`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub std_max_n: Option<f64>,
    /// Admissible probability that a section exceeds its std limit, in (0, 1). Default 0.05
    /// (`DEFAULT_STD_EXCEED_PROB`); only with `std_max_ratio` or `std_max_n`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub std_exceed_prob: Option<f64>,
    /// Admissible probability of contact loss in the window, in (0, 1). Default 0.01.
    pub p_loss_max: f64,
    /// Window max force < this [N] (a section reaching it fails), > 0. Optional; needs
    /// `max_exceed_prob`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_force_n: Option<f64>,
    /// Admissible probability of exceeding `max_force_n`, in (0, 1).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_exceed_prob: Option<f64>,
    /// Window min force > this [N] (a section reaching it fails), ≥ 0. Optional; needs
    /// `min_exceed_prob`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub min_force_n: Option<f64>,
    /// Admissible probability of falling below `min_force_n`, in (0, 1).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub min_exceed_prob: Option<f64>,
    /// Confidence of the one-sided upper bounds, in (0.5, 1). Default 0.95.
    pub confidence: f64,
    /// The specified tolerance is ±k·σ*; k > 0. Default 3.
    pub k_tolerance: f64,
    /// Largest static sag of the rail under its own weight between two adjacent supports,
    /// measured from their chord [mm], > 0. Optional; judged by `ocrtol spans` on every layout
    /// (a property of the span layout, not of the installation errors).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_static_sag_mm: Option<f64>,
}

impl Default for LimitSettings {
    fn default() -> Self {
        Self {
            indicators: JudgedIndicators::Raw,
            std_max_ratio: None,
            std_max_n: None,
            std_exceed_prob: None,
            p_loss_max: 0.01,
            max_force_n: None,
            max_exceed_prob: None,
            min_force_n: None,
            min_exceed_prob: None,
            confidence: 0.95,
            k_tolerance: 3.0,
            max_static_sag_mm: None,
        }
    }
}

fn check_prob(key: &str, p: f64) -> Result<(), ModelError> {
    if p.is_finite() && p > 0.0 && p < 1.0 {
        Ok(())
    } else {
        Err(invalid(key, p, "must be a probability in (0, 1)"))
    }
}

fn check_pair(
    force_key: &str,
    force: Option<f64>,
    prob_key: &str,
    prob: Option<f64>,
) -> Result<(), ModelError> {
    match (force, prob) {
        (Some(_), None) => Err(invalid(
            prob_key,
            "missing",
            &format!("{force_key} needs its admissible probability {prob_key}"),
        )),
        (None, Some(p)) => Err(invalid(
            force_key,
            "missing",
            &format!("{prob_key} = {p} is given without the limit {force_key}"),
        )),
        (Some(_), Some(p)) => check_prob(prob_key, p),
        (None, None) => Ok(()),
    }
}

/// Admissible probability of exceeding the std limit when `std_exceed_prob` is not given.
pub const DEFAULT_STD_EXCEED_PROB: f64 = 0.05;

impl LimitSettings {
    /// `std_exceed_prob`, or its default 0.05.
    pub fn std_exceed_prob_or_default(&self) -> f64 {
        self.std_exceed_prob.unwrap_or(DEFAULT_STD_EXCEED_PROB)
    }

    /// Checks every field, naming the first offending key.
    pub fn validate(&self) -> Result<(), ModelError> {
        if let (Some(r), Some(n)) = (self.std_max_ratio, self.std_max_n) {
            return Err(invalid(
                "limits.std_max_n",
                n,
                &format!("give either std_max_ratio (= {r}) or std_max_n, not both"),
            ));
        }
        if let Some(r) = self.std_max_ratio
            && !(r.is_finite() && r > 0.0 && r <= 10.0)
        {
            return Err(invalid("limits.std_max_ratio", r, "must be in (0, 10]"));
        }
        if let Some(n) = self.std_max_n {
            check_positive("limits.std_max_n", n)?;
        }
        if let Some(p) = self.std_exceed_prob {
            check_prob("limits.std_exceed_prob", p)?;
            if self.std_max_ratio.is_none() && self.std_max_n.is_none() {
                return Err(invalid(
                    "limits.std_exceed_prob",
                    p,
                    "has no std limit to apply to: set limits.std_max_ratio or limits.std_max_n, \
                     or remove it",
                ));
            }
        }
        check_prob("limits.p_loss_max", self.p_loss_max)?;
        check_pair(
            "limits.max_force_n",
            self.max_force_n,
            "limits.max_exceed_prob",
            self.max_exceed_prob,
        )?;
        check_pair(
            "limits.min_force_n",
            self.min_force_n,
            "limits.min_exceed_prob",
            self.min_exceed_prob,
        )?;
        if let Some(f) = self.max_force_n {
            check_positive("limits.max_force_n", f)?;
        }
        if let Some(f) = self.min_force_n {
            check_non_negative("limits.min_force_n", f)?;
        }
        if let (Some(a), Some(b)) = (self.min_force_n, self.max_force_n)
            && a >= b
        {
            return Err(invalid(
                "limits.min_force_n",
                a,
                &format!("must be below limits.max_force_n = {b}"),
            ));
        }
        if !(self.confidence.is_finite() && self.confidence > 0.5 && self.confidence < 1.0) {
            return Err(invalid(
                "limits.confidence",
                self.confidence,
                "must be in (0.5, 1)",
            ));
        }
        if let Some(s) = self.max_static_sag_mm {
            check_positive("limits.max_static_sag_mm", s)?;
        }
        check_positive("limits.k_tolerance", self.k_tolerance)
    }
}
