//! multifidelity.json: `ocrtol montecarlo` with stiffness or position errors.

use serde::{Deserialize, Serialize};

use super::{Phase, ResultHeader, Units, units};
use crate::tolerance::multifidelity::MfMonteCarlo;

/// The file's name.
pub const MF_RESULT: &str = "multifidelity.json";

/// The multi-fidelity Monte Carlo of a study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct McMfFile {
    /// What produced it.
    #[serde(flatten)]
    pub header: ResultHeader,
    /// The estimates.
    #[serde(flatten)]
    pub body: MfMonteCarlo,
    /// Wall time [s].
    pub elapsed_s: f64,
    /// Wall time of each phase [s].
    pub phases_s: Vec<Phase>,
}

/// Units of multifidelity.json's fields.
pub fn mf_units() -> Units {
    units(&[
        ("sigma_mm", "mm"),
        ("samples", "-"),
        ("direct", "-"),
        ("rounds", "-"),
        ("mean_std_n", "N"),
        ("mean_force_n", "N"),
        (
            "estimate",
            "as its quantity (N for the means, - for probabilities)",
        ),
        ("se", "as its quantity"),
        ("direct_mean", "as its quantity"),
        ("low_mean", "as its quantity"),
        ("exceedance", "[limit key, estimate, upper bound (-)]"),
        ("alpha", "-"),
        ("rho", "-"),
        ("direct_equivalent", "-"),
        ("penalty_runs", "-"),
        ("tangent_parameters", "-"),
        ("tangent_build_s", "s"),
        ("elapsed_s", "s"),
    ])
}
