//! verdict.json (the as-built verdict and the plan) and plan.csv.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::{INDICATOR_UNITS, ResultHeader, Units, units};
use crate::plan::{LimitCheck, Margins, PlanSettings, SolverReport};
use crate::sim::Indicators;
use crate::surrogate::SampleMethod;

/// The finished result of `asbuilt --out`: written last.
pub const VERDICT: &str = "verdict.json";
/// The plan, one row per support.
pub const PLAN_CSV: &str = "plan.csv";
/// Units of verdict.json's fields.
pub fn asbuilt_units() -> Units {
    let mut u = units(INDICATOR_UNITS);
    u.extend(units(&[
        ("format_version", "-"),
        ("value", "N"),
        ("limit", "N"),
        ("margin", "N"),
        ("share", "-"),
        ("support", "-"),
        ("x_m", "m"),
        ("offset_mm", "mm"),
        ("measured_mm", "mm"),
        ("adjust_mm", "mm"),
        ("corrected_mm", "mm"),
        ("total_adjust_mm", "mm"),
        ("smallest_std_n", "N"),
        ("max_difference_n", "N"),
        ("loss_n", "N"),
        ("std_n", "N"),
        ("max_n", "N"),
        ("min_n", "N"),
        ("margin_n", "N"),
        ("max_adjust_mm", "mm"),
        ("max_supports", "-"),
        ("iterations", "-"),
        ("solve_s", "s"),
        ("solves", "-"),
        ("active_records", "-"),
        ("records", "-"),
        ("build_s", "s"),
        ("elapsed_s", "s"),
    ]));
    u
}

/// One limit judged, as verdict.json writes it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Judged {
    /// The section's value [N].
    pub value: f64,
    /// The limit [N].
    pub limit: f64,
    /// How far inside the limit [N] (> 0 passes).
    pub margin: f64,
    /// Whether it passes.
    pub pass: bool,
    /// The study key of the limit.
    pub key: String,
    /// The limit in words.
    pub describe: String,
}

pub fn judged(checks: &[LimitCheck]) -> BTreeMap<String, Judged> {
    checks
        .iter()
        .map(|c| {
            (
                c.name.to_string(),
                Judged {
                    value: c.value,
                    limit: c.limit,
                    margin: c.margin,
                    pass: c.pass,
                    key: c.key.into(),
                    describe: c.describe.clone(),
                },
            )
        })
        .collect()
}

/// One support's row of a plan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Adjustment {
    /// Support index (from 0).
    pub support: usize,
    /// Its position [m].
    pub x_m: f64,
    /// Surveyed offset [mm].
    pub measured_mm: f64,
    /// Correction to apply [mm] (raise: +).
    pub adjust_mm: f64,
    /// Offset after the correction [mm].
    pub corrected_mm: f64,
}

/// A support's share of the deviation, as written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Share {
    /// Support index (from 0).
    pub support: usize,
    /// Its position [m].
    pub x_m: f64,
    /// Surveyed offset [mm].
    pub offset_mm: f64,
    /// Share of the deviation from the nominal window force (shares add up to 1).
    pub share: f64,
}

/// The plan part of verdict.json.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanReport {
    /// Whether corrections within the bounds meet every limit (on the affine map).
    pub feasible: bool,
    /// Why not, when not.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub why: Option<String>,
    /// Smallest window std the bounds allow [N], when infeasible with a std limit.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub smallest_std_n: Option<f64>,
    /// Supports corrected (|adjust| ≥ 0.001 mm), in support order.
    pub adjustments: Vec<Adjustment>,
    /// Σ |adjust| [mm].
    pub total_adjust_mm: f64,
    /// Margins kept from each limit [N].
    pub margins: Margins,
    /// How the plan was chosen.
    pub settings: PlanSettings,
    /// Indicators the affine map predicts for the corrected section.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub predicted: Option<Indicators>,
    /// Indicators of the direct nonlinear simulation of the corrected section.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub direct: Option<Indicators>,
    /// The limits judged on the direct run.
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    pub direct_verdict: BTreeMap<String, Judged>,
    /// Largest |predicted − direct| over the force indicators [N].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_difference_n: Option<f64>,
    /// Whether the plan is valid: the direct run passes every limit and agrees with the
    /// prediction to 1e-6 N.
    pub valid: bool,
    /// What clarabel did.
    pub solver: SolverReport,
}

/// verdict.json, and the `--json` output.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AsbuiltReport {
    /// What produced it (no model hash).
    #[serde(flatten)]
    pub header: ResultHeader,
    /// The survey file as given.
    pub survey: String,
    /// Fingerprint of the surveyed offsets.
    pub survey_hash: String,
    /// Every limit judged on the surveyed section.
    pub verdict: BTreeMap<String, Judged>,
    /// Whether the surveyed section passes every limit.
    pub pass: bool,
    /// How its indicators were obtained.
    pub method: SampleMethod,
    /// Its window indicators.
    pub indicators: Indicators,
    /// The supports contributing most to the deviation from nominal (largest share first).
    pub contributions: Vec<Share>,
    /// The plan (with `--plan`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub plan: Option<PlanReport>,
    /// Wall time to build the model and the affine map [s].
    pub build_s: f64,
    /// Wall time of the whole command [s].
    pub elapsed_s: f64,
}
