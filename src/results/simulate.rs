//! indicators.json: the window indicators of one simulated section.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::ResultHeader;
use super::asbuilt::Judged;
use crate::sim::Indicators;

/// Result of `ocrtol simulate` (indicators.json, and the `--json` output).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimulateReport {
    /// What produced it.
    #[serde(flatten)]
    pub header: ResultHeader,
    /// Window indicators.
    #[serde(flatten)]
    pub indicators: Indicators,
    /// Time steps integrated.
    pub steps: usize,
    /// Wall time of the whole command's computation [s].
    pub elapsed_s: f64,
    /// Wall time to assemble the model and its modal basis or factorisation [s].
    pub build_s: f64,
    /// Wall time of the time integration [s].
    pub run_s: f64,
    /// Rail modes kept (modal solver).
    pub modes: Option<usize>,
    /// Window [m].
    pub window_m: (f64, f64),
    /// Every limit of the study's `[limits]` judged on this section, as `asbuilt` judges them
    /// (absent when the study sets no std, max or min force limit).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub verdict: Option<BTreeMap<String, Judged>>,
    /// Whether the section meets every limit of `verdict` (absent with it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pass: Option<bool>,
}
