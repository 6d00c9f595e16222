//! Settings of the adjustment plan (`ocrtol asbuilt --plan`).

use serde::{Deserialize, Serialize};

/// Bad plan settings (exit code 2 at the command line).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanError {
    /// An option outside its legal range.
    #[error("{key} = {value}: {why}")]
    Invalid {
        /// The option (e.g. `--max-adjust-mm`).
        key: &'static str,
        /// Its value as given.
        value: String,
        /// What it must be.
        why: &'static str,
    },
    /// clarabel ended without a usable answer (neither solved nor infeasible).
    #[error("clarabel ended with status {status} after {iterations} iterations")]
    Solver {
        /// clarabel's status.
        status: String,
        /// clarabel's iterations.
        iterations: u32,
    },
}

/// How the corrections are chosen.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanSettings {
    /// Margin that the corrected section keeps from every limit [N], ≥ 0 and < 1000 (at least
    /// 1 mN is kept whatever it says). None (default): 5 % of each limit's value; for the
    /// contact-loss limit (0 N) 5 % of the nominal window mean force.
    pub margin_n: Option<f64>,
    /// Largest correction of one support [mm], in (0, 1000]. Default 30.
    pub max_adjust_mm: f64,
    /// At most this many supports corrected, ≥ 1. None (default): no count limit. Enforced by
    /// re-weighted L1 passes, then a last pass with only the chosen supports free.
    pub max_supports: Option<usize>,
}

impl Default for PlanSettings {
    fn default() -> Self {
        Self {
            margin_n: None,
            max_adjust_mm: 30.0,
            max_supports: None,
        }
    }
}

impl PlanSettings {
    /// Checks every field's range; the error names the command-line option.
    pub fn validate(&self) -> Result<(), PlanError> {
        if let Some(m) = self.margin_n
            && !(m.is_finite() && (0.0..1000.0).contains(&m))
        {
            return Err(PlanError::Invalid {
                key: "--margin",
                value: format!("{} N", crate::units::short(m)),
                why: "must be a force in [0, 1000) N",
            });
        }
        let a = self.max_adjust_mm;
        if !(a.is_finite() && a > 0.0 && a <= 1000.0) {
            return Err(PlanError::Invalid {
                key: "--max-adjust-mm",
                value: format!("{} mm", crate::units::short(a)),
                why: "must be a length in (0, 1000] mm",
            });
        }
        if self.max_supports == Some(0) {
            return Err(PlanError::Invalid {
                key: "--max-supports",
                value: "0".into(),
                why: "must be at least 1",
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_bad_values_name_the_option() {
        assert!(PlanSettings::default().validate().is_ok());
        let bad = |s: PlanSettings| s.validate().unwrap_err().to_string();
        let e = bad(PlanSettings {
            max_adjust_mm: -1.0,
            ..Default::default()
        });
        assert!(e.starts_with("--max-adjust-mm = -1 mm"), "{e}");
        let e = bad(PlanSettings {
            margin_n: Some(f64::NAN),
            ..Default::default()
        });
        assert!(e.starts_with("--margin = NaN N"), "{e}");
        let e = bad(PlanSettings {
            max_supports: Some(0),
            ..Default::default()
        });
        assert!(e.starts_with("--max-supports = 0"), "{e}");
    }
}
