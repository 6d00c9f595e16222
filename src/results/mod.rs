//! Typed result files: every JSON file a command writes is a struct here (or a domain value it
//! embeds) that derives both `Serialize` and `Deserialize`, with a flattened [`ResultHeader`];
//! `app` writes them, `report` reads them back typed. CSV tables of results are written here
//! too. No files are touched: these are values and their text.

pub mod asbuilt;
pub(crate) mod csv_format;
pub mod errors_fit;
pub mod finite;
pub mod montecarlo;
pub mod montecarlo_mf;
pub mod resolved;
pub mod simulate;
pub mod spans;
pub mod tolerance;

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

/// The `units` map of a JSON result file: field name → unit ("-" for a pure number). A field
/// name has the same unit wherever it appears in its file.
pub type Units = BTreeMap<String, String>;

/// A [`Units`] map from pairs.
pub fn units(pairs: &[(&str, &str)]) -> Units {
    pairs
        .iter()
        .map(|&(k, v)| (k.to_string(), v.to_string()))
        .collect()
}

/// Units of the fields of [`Indicators`](crate::sim::Indicators).
pub const INDICATOR_UNITS: &[(&str, &str)] = &[
    ("max", "N"),
    ("min", "N"),
    ("mean", "N"),
    ("std", "N"),
    ("filtered_max", "N"),
    ("filtered_min", "N"),
    ("filtered_mean", "N"),
    ("filtered_std", "N"),
    ("stat_max", "N"),
    ("stat_min", "N"),
    ("contact_loss", "-"),
    ("loss_time_fraction", "-"),
    ("loss_any", "-"),
    ("first_loss_x_m", "m"),
];

/// What every JSON result file starts with: its layout version, what produced it, the
/// fingerprints of the study, and the unit of every number in it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ResultHeader {
    /// Version of this file's layout.
    pub format_version: u32,
    /// Fingerprint of the study's physics (absent where a file spans several models).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model_hash: Option<String>,
    /// Fingerprint of the whole resolved study (docs/reference/result-files.md, "Run-folder
    /// safety").
    pub study_hash: String,
    /// Study name.
    pub study: String,
    /// ocrtol version that produced it.
    pub tool_version: String,
    /// Command line that produced it.
    pub command_line: String,
    /// Field name → unit of every number in this file.
    pub units: Units,
}

/// Wall time of one phase of a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Phase {
    /// What ran: model, surrogate, thresholds, direct, search, confirmation, fits, ….
    pub phase: String,
    /// Wall time [s].
    pub seconds: f64,
}

/// An offset [m] in mm as written to result files: 12 decimals (1e-15 m), trailing zeros cut
/// (`csv_format::length_mm`).
pub fn offset_mm(v: f64) -> String {
    csv_format::length_mm(v * 1e3)
}
