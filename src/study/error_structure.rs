//! The structure of the installation errors beyond independent heights (issue 22): correlation
//! between supports, a long-wave component, classes of supports and the allocation of σ between
//! them. Every model is δ = σ·A·z for a fixed matrix A (`crate::errors`).

use serde::{Deserialize, Serialize};

use crate::model::{ModelError, check_non_negative, check_positive, invalid};

/// Correlation of the offsets of different supports (`errors.correlation`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Correlation {
    /// Every support independent (the paper case).
    #[default]
    Independent,
    /// corr(δᵢ, δⱼ) = exp(−|xᵢ − xⱼ| / ℓ), ℓ = `errors.correlation_length_m`.
    Exponential,
}

/// A long-wave component added to the offsets (`[errors.long_wave]`): δ = σ·(z + r·L z′), with
/// L L ᵀ the exponential correlation of length ℓ between supports.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LongWaveSettings {
    /// r: std of the long-wave part over the short-wave σ, ≥ 0.
    pub sigma_ratio: f64,
    /// ℓ of the long-wave part [m], > 0.
    pub correlation_length_m: f64,
    /// The ratios r of the rays of `tolerance --frontier`, each ≥ 0. Default [0, 0.5, 1, 2, 4, 8].
    #[serde(default = "default_frontier_ratios")]
    pub frontier_ratios: Vec<f64>,
}

fn default_frontier_ratios() -> Vec<f64> {
    vec![0.0, 0.5, 1.0, 2.0, 4.0, 8.0]
}

/// A rule that picks the members of a support class.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ClassRule {
    /// The interior supports at either end of a span shorter than the section's longest span
    /// (with the span rule: the supports of the end spans).
    EndSpans,
    /// For every flange, the interior support nearest to it.
    FlangeAdjacent,
}

/// One class of supports (`[[errors.classes]]`): its offsets have std ρ·σ.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClassSettings {
    /// Name in the results, not empty.
    pub name: String,
    /// Members: support numbers counted from 0 at the section start (interior supports only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub supports: Option<Vec<usize>>,
    /// Members by rule, instead of `supports`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rule: Option<ClassRule>,
    /// ρ: the class's std over σ, > 0. Default 1.
    #[serde(default = "one")]
    pub sigma_ratio: f64,
}

fn one() -> f64 {
    1.0
}

/// The cost model the allocation minimises (`errors.allocation.objective`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Objective {
    /// Cost Σ_c n_c·(−log σ_c): the limit of the reciprocal-power cost–tolerance family
    /// cost ∝ σ^(−k) as k → 0; maximising Σ_c n_c·log σ_c.
    LogCost,
}

/// Allocation of σ between the support classes (`[errors.allocation]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AllocationSettings {
    /// The cost model. Default `log-cost`.
    #[serde(default = "log_cost")]
    pub objective: Objective,
    /// Each class's ratio to the reference class is searched in [1/this, this], > 1. Default 8.
    #[serde(default = "eight")]
    pub max_ratio: f64,
}

fn log_cost() -> Objective {
    Objective::LogCost
}

fn eight() -> f64 {
    8.0
}

/// Checks the correlation keys of `[errors]`.
pub(crate) fn check_correlation(c: Correlation, length_m: Option<f64>) -> Result<(), ModelError> {
    match (c, length_m) {
        (Correlation::Exponential, None) => Err(invalid(
            "errors.correlation_length_m",
            "missing",
            "errors.correlation = \"exponential\" needs its correlation length [m]",
        )),
        (Correlation::Independent, Some(l)) => Err(invalid(
            "errors.correlation_length_m",
            l,
            "applies only with errors.correlation = \"exponential\"",
        )),
        (_, Some(l)) => check_positive("errors.correlation_length_m", l),
        _ => Ok(()),
    }
}

impl LongWaveSettings {
    /// Checks every field, naming the first offending key.
    pub fn validate(&self) -> Result<(), ModelError> {
        check_non_negative("errors.long_wave.sigma_ratio", self.sigma_ratio)?;
        check_positive(
            "errors.long_wave.correlation_length_m",
            self.correlation_length_m,
        )?;
        if self.frontier_ratios.is_empty() {
            return Err(invalid(
                "errors.long_wave.frontier_ratios",
                "[]",
                "needs at least one ratio",
            ));
        }
        for (i, &r) in self.frontier_ratios.iter().enumerate() {
            check_non_negative(&format!("errors.long_wave.frontier_ratios[{i}]"), r)?;
        }
        Ok(())
    }
}

/// Checks the classes, naming the first offending key (membership is resolved on the section).
pub(crate) fn check_classes(classes: &[ClassSettings]) -> Result<(), ModelError> {
    for (i, c) in classes.iter().enumerate() {
        let key = |k: &str| format!("errors.classes[{i}].{k}");
        if c.name.trim().is_empty() {
            return Err(invalid(&key("name"), "\"\"", "needs a name"));
        }
        if let Some(j) = classes[..i].iter().position(|o| o.name == c.name) {
            return Err(invalid(
                &key("name"),
                &c.name,
                &format!("is already the name of errors.classes[{j}]"),
            ));
        }
        match (&c.supports, c.rule) {
            (None, None) => {
                return Err(invalid(
                    &key("supports"),
                    "missing",
                    "give the members as supports = [...] or rule = \"end-spans\" | \
                     \"flange-adjacent\"",
                ));
            }
            (Some(_), Some(_)) => {
                return Err(invalid(
                    &key("rule"),
                    "given with supports",
                    "give either supports or rule, not both",
                ));
            }
            (Some(s), None) if s.is_empty() => {
                return Err(invalid(
                    &key("supports"),
                    "[]",
                    "needs at least one support",
                ));
            }
            _ => {}
        }
        check_positive(&key("sigma_ratio"), c.sigma_ratio)?;
    }
    Ok(())
}

/// Checks that every listed support of a class is an interior support of a section with
/// `supports` supports (numbered from 0), naming the class key.
pub fn check_class_supports(classes: &[ClassSettings], supports: usize) -> Result<(), ModelError> {
    let free = 1..supports.saturating_sub(1);
    for (i, c) in classes.iter().enumerate() {
        if let Some(&bad) = c.supports.iter().flatten().find(|&&k| !free.contains(&k)) {
            return Err(invalid(
                &format!("errors.classes[{i}].supports"),
                bad as f64,
                &format!(
                    "is not an interior support: use {} … {} (counted from 0 at the section \
                     start; the end supports get no errors)",
                    free.start,
                    free.end.saturating_sub(1)
                ),
            ));
        }
    }
    Ok(())
}

impl AllocationSettings {
    /// Checks every field, naming the first offending key.
    pub fn validate(&self, classes: usize) -> Result<(), ModelError> {
        if classes == 0 {
            return Err(invalid(
                "errors.allocation",
                "given",
                "allocates σ between support classes: add at least one [[errors.classes]]",
            ));
        }
        if !(self.max_ratio.is_finite() && self.max_ratio > 1.0) {
            return Err(invalid(
                "errors.allocation.max_ratio",
                self.max_ratio,
                "must be > 1",
            ));
        }
        Ok(())
    }
}

/// The uncertainty of errors fitted from surveys (`[errors.survey_fit]`, written by
/// `ocrtol errors-fit`): `tolerance` then also says what fraction of sections is expected to
/// fail each limit at the fitted errors, over these resampled fits.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SurveyFitSettings {
    /// Surveyed sections the fit used, ≥ 1.
    pub surveys: usize,
    /// Fits to resampled surveys (parametric bootstrap), at least one.
    pub resampled: Vec<FittedErrors>,
}

/// One fitted set of the two-component model's parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FittedErrors {
    /// Short-wave σ [mm], > 0.
    pub sigma_mm: f64,
    /// Long-wave std [mm], ≥ 0.
    pub long_wave_sigma_mm: f64,
    /// Long-wave correlation length ℓ [m], > 0.
    pub correlation_length_m: f64,
}

impl SurveyFitSettings {
    /// Checks every field, naming the first offending key.
    pub fn validate(&self) -> Result<(), ModelError> {
        if self.surveys == 0 {
            return Err(invalid("errors.survey_fit.surveys", 0.0, "must be ≥ 1"));
        }
        if self.resampled.is_empty() {
            return Err(invalid(
                "errors.survey_fit.resampled",
                "[]",
                "needs at least one resampled fit",
            ));
        }
        for (i, f) in self.resampled.iter().enumerate() {
            let key = |k: &str| format!("errors.survey_fit.resampled[{i}].{k}");
            check_positive(&key("sigma_mm"), f.sigma_mm)?;
            check_non_negative(&key("long_wave_sigma_mm"), f.long_wave_sigma_mm)?;
            check_positive(&key("correlation_length_m"), f.correlation_length_m)?;
        }
        Ok(())
    }
}
