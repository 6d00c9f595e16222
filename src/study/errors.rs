//! Installation errors sampled by the Monte Carlo (`[errors]`) and acceptance limits (`[limits]`).

use serde::{Deserialize, Serialize};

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
    /// Truncation bound T of `truncated-normal` and half-width of `uniform`, in units of σ, > 0.
    /// Default 3.
    pub truncation_sigmas: f64,
}

impl Default for ErrorSettings {
    fn default() -> Self {
        Self {
            sigma_mm: vec![0.0, 1.0, 3.5, 10.0],
            samples: 10_000,
            seed: 20_240_611,
            distribution: Distribution::Normal,
            truncation_sigmas: 3.0,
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
        check_positive("errors.truncation_sigmas", self.truncation_sigmas)
    }
}

/// Acceptance limits of the tolerance search (study-file table `[limits]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LimitSettings {
    /// Largest acceptable mean of the window std of the contact force [N], > 0. Default 30.
    pub std_max_n: f64,
    /// Largest acceptable probability of contact loss in the window, in [0, 1]. Default 0.01.
    pub p_loss_max: f64,
}

impl Default for LimitSettings {
    fn default() -> Self {
        Self {
            std_max_n: 30.0,
            p_loss_max: 0.01,
        }
    }
}

impl LimitSettings {
    /// Checks every field, naming the first offending key.
    pub fn validate(&self) -> Result<(), ModelError> {
        check_positive("limits.std_max_n", self.std_max_n)?;
        if !(0.0..=1.0).contains(&self.p_loss_max) {
            return Err(invalid(
                "limits.p_loss_max",
                self.p_loss_max,
                "must be in [0, 1]",
            ));
        }
        Ok(())
    }
}
