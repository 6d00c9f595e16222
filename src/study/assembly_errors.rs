//! Installation errors beyond the support heights (issue 23): the support's stiffness, the
//! support's position along the track and the flange's position within its span. They change
//! the system matrices, so the response is not affine in them: `tolerance` and `montecarlo`
//! judge them by multi-fidelity Monte Carlo (`crate::tolerance::multifidelity`).

use serde::{Deserialize, Serialize};

use crate::model::{ModelError, check_non_negative, invalid};

/// Every non-affine draw is a standard normal clamped to ±this (so a draw of 4.2 reads 4): it
/// affects 6.3e-5 of the draws and keeps a stiffness above 0 and the supports and flanges in
/// their order for every level the study accepts.
pub const TRUNCATE_AT: f64 = 4.0;

/// The largest stiffness cv the study accepts: below 1/`TRUNCATE_AT`, so that
/// kᵢ = k·(1 + cv·u) ≥ k·(1 − 4 cv) > 0 for every clamped draw u.
pub const MAX_CV: f64 = 0.24;

/// Support stiffness errors (`[errors.support_stiffness]`): kᵢ = k·(1 + εᵢ), εᵢ = cv·uᵢ.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StiffnessErrors {
    /// Coefficient of variation of each interior support's stiffness [-], in [0, 0.24].
    pub cv: f64,
    /// The levels of the table "height σ* against this error's level" [-], each in
    /// [0, 0.24]. Default [0, cv, 2 cv] (2 cv capped at 0.24).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub levels: Option<Vec<f64>>,
}

/// Position errors along the track (`[errors.support_position]`, `[errors.flange_position]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PositionErrors {
    /// Standard deviation of each position error [mm], ≥ 0.
    pub sigma_mm: f64,
    /// The levels of the table "height σ* against this error's level" [mm], each ≥ 0.
    /// Default [0, σ, 2σ] (2σ left out where the section cannot take it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub levels_mm: Option<Vec<f64>>,
}

/// How many samples the multi-fidelity Monte Carlo simulates directly
/// (`[errors.multifidelity]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MultiFidelitySettings {
    /// Direct simulations of the first round, ≥ 10 and ≤ `direct_max`. Default 100.
    pub direct_min: usize,
    /// Cap on the direct simulations (at most the run's samples). Default 800.
    pub direct_max: usize,
    /// Compute the table "height σ* against each other error's level" (each row with as many
    /// direct simulations as the answer took, so that the rows compare). Default true.
    pub table: bool,
}

impl Default for MultiFidelitySettings {
    fn default() -> Self {
        Self {
            direct_min: 100,
            direct_max: 800,
            table: true,
        }
    }
}

impl StiffnessErrors {
    /// Checks `cv` and the levels.
    pub fn validate(&self) -> Result<(), ModelError> {
        check_cv("errors.support_stiffness.cv", self.cv)?;
        for (i, &l) in self.levels.iter().flatten().enumerate() {
            check_cv(&format!("errors.support_stiffness.levels[{i}]"), l)?;
        }
        Ok(())
    }

    /// The table's levels [-].
    pub fn table_levels(&self) -> Vec<f64> {
        self.levels.clone().unwrap_or_else(|| {
            default_levels(self.cv)
                .into_iter()
                .map(|l| l.min(MAX_CV))
                .collect()
        })
    }
}

impl PositionErrors {
    /// Checks σ and the levels (their size against the section: `crate::errors::assembly`).
    pub fn validate(&self, key: &str) -> Result<(), ModelError> {
        check_non_negative(&format!("{key}.sigma_mm"), self.sigma_mm)?;
        for (i, &l) in self.levels_mm.iter().flatten().enumerate() {
            check_non_negative(&format!("{key}.levels_mm[{i}]"), l)?;
        }
        Ok(())
    }

    /// The table's levels [mm] (the default's 2σ is dropped by the caller where too large).
    pub fn table_levels_mm(&self) -> Vec<f64> {
        self.levels_mm
            .clone()
            .unwrap_or_else(|| default_levels(self.sigma_mm))
    }

    /// Whether the levels are the default ones.
    pub fn default_levels(&self) -> bool {
        self.levels_mm.is_none()
    }
}

impl MultiFidelitySettings {
    /// Checks the counts (`direct_max` is capped at the run's samples when it runs).
    pub fn validate(&self) -> Result<(), ModelError> {
        if self.direct_min < 10 {
            return Err(invalid(
                "errors.multifidelity.direct_min",
                self.direct_min,
                "must be ≥ 10 (the correlation of the two models needs pairs)",
            ));
        }
        if self.direct_max < self.direct_min {
            return Err(invalid(
                "errors.multifidelity.direct_max",
                self.direct_max,
                &format!(
                    "must be ≥ errors.multifidelity.direct_min = {}",
                    self.direct_min
                ),
            ));
        }
        Ok(())
    }
}

fn default_levels(x: f64) -> Vec<f64> {
    vec![0.0, x, 2.0 * x]
}

fn check_cv(key: &str, cv: f64) -> Result<(), ModelError> {
    if !(cv.is_finite() && (0.0..=MAX_CV).contains(&cv)) {
        return Err(invalid(
            key,
            cv,
            &format!(
                "must be in [0, {MAX_CV}]: a coefficient of variation (0.1 = 10 %), below \
                 1/{TRUNCATE_AT} so that every stiffness stays > 0 (draws are clamped at \
                 ±{TRUNCATE_AT} std)"
            ),
        ));
    }
    Ok(())
}
