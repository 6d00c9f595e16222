//! Tolerance design: per-sample thresholds σᵢ of every acceptance limit from the exact affine map,
//! the largest admissible σ* read off their sorted values, and the ± tolerance k·σ*.
//! Pure: no files, no terminal.

pub mod allocation;
pub mod curves;
pub mod design;
mod direct_threshold;
pub mod exact;
pub mod expected;
pub mod fit;
pub mod frontier;
pub mod limits;
pub mod loss_is;
pub mod multifidelity;
pub mod rare;
pub mod root_search;
pub mod search;
pub mod search_method;
pub mod thresholds;

pub use design::{Context, Design, DesignSettings, Method, design};
pub use exact::{Resolve, exact_sigma_star};
pub use limits::{Criteria, Criterion};
pub use search::{CriterionAtSigma, SigmaStar, sigma_star};
pub use thresholds::{
    SampleThresholds, ThresholdMethod, Thresholds, compute_thresholds, resolve_direct,
};

/// Outcomes that leave no admissible σ (exit code 3 at the command line). Each message starts
/// with "no admissible σ: limit <study key>:".
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ToleranceError {
    /// The nominal section (σ = 0) already fails the limit.
    NominalFails {
        /// The study key of the limit.
        limit: String,
        /// How the nominal section fails it.
        why: String,
    },
    /// The samples cannot certify the limit's admissible probability even without a failure.
    Uncertifiable {
        /// The study key of the limit.
        limit: String,
        /// The admissible probability.
        p: f64,
        /// Samples.
        samples: u64,
        /// Confidence of the one-sided bound.
        confidence: f64,
        /// Samples needed for no failure to certify it.
        need: u64,
        /// Whether the exact method would answer by importance sampling (search method,
        /// `p_loss_max` with normal errors); the message says so.
        exact_would_answer: bool,
    },
    /// No limit binds in the range searched: there is no largest σ.
    Unbounded {
        /// The study key of the limit (or `limits`).
        limit: String,
        /// Up to where and how it was searched.
        why: String,
    },
    /// The root search over σ failed (search method).
    SearchFailed(String),
}

impl ToleranceError {
    /// The study key of the limit the message names.
    pub fn limit(&self) -> &str {
        match self {
            ToleranceError::NominalFails { limit, .. }
            | ToleranceError::Uncertifiable { limit, .. }
            | ToleranceError::Unbounded { limit, .. } => limit,
            ToleranceError::SearchFailed(_) => "limits",
        }
    }
}

impl std::fmt::Display for ToleranceError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "no admissible σ: limit {}: ", self.limit())?;
        match self {
            ToleranceError::NominalFails { why, .. } | ToleranceError::Unbounded { why, .. } => {
                f.write_str(why)
            }
            ToleranceError::Uncertifiable {
                p,
                samples: n,
                confidence,
                need,
                exact_would_answer,
                ..
            } => write!(
                f,
                "an admissible probability of {p} cannot be certified with {n} sample{} at {} % \
                 confidence: even no failure gives an upper bound of {:.2e}; use at least {need} \
                 samples{}",
                if *n == 1 { "" } else { "s" },
                confidence * 100.0,
                crate::stats::summary::upper_bound_one_sided(0, *n, *confidence),
                if *exact_would_answer {
                    "; or use the exact method (the default), which judges p_loss_max by \
                     importance sampling then"
                } else {
                    ""
                }
            ),
            ToleranceError::SearchFailed(why) => write!(f, "root search failed: {why}"),
        }
    }
}
