//! Tolerance design: per-sample thresholds σᵢ of every acceptance limit from the exact affine map,
//! the largest admissible σ* read off their sorted values, and the ± tolerance k·σ*.
//! Pure: no files, no terminal.

mod direct_threshold;
pub mod exact;
pub mod fit;
pub mod limits;
pub mod rare;
pub mod root_search;
pub mod search;
pub mod thresholds;

pub use exact::{Progress, Resolve, Silent, exact_sigma_star};
pub use limits::{Criteria, Criterion};
pub use search::{CriterionAtSigma, SigmaStar, sigma_star};
pub use thresholds::{
    SampleThresholds, ThresholdMethod, Thresholds, compute_thresholds, resolve_direct,
};

/// Outcomes that leave no admissible σ (exit code 3 at the command line).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ToleranceError {
    /// A limit that no σ ≥ 0 satisfies, or that the sample count cannot certify.
    #[error("no admissible σ: limit {limit}: {why}")]
    NoAdmissible {
        /// The study key of the limit.
        limit: String,
        /// Why no σ passes it.
        why: String,
    },
}
