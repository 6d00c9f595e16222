//! The table "height σ* against each other error's level": for every error type of the study,
//! σ* at each of its levels with the other types at their study levels (the same
//! installations scaled: common random numbers). A row whose every level is 0 is the heights
//! alone, answered exactly; every other row by the multi-fidelity scan with a fixed number of
//! direct simulations.

use serde::{Deserialize, Serialize};

use super::super::Context;
use super::super::limits::Criteria;
use super::samples::{SampleSet, direct_thresholds};
use super::scan::{MfScan, scan};
use crate::errors::assembly::{AssemblyErrors, Levels};
use crate::progress::Observe;
use crate::sim::SimError;
use crate::surrogate::tangent::TangentModel;

/// One row of the table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LevelRow {
    /// The error type varied: `support_stiffness`, `support_position`, `flange_position`.
    pub varied: String,
    /// Its level: cv [-] or σ [mm].
    pub level: f64,
    /// The unit of `level`: "" (cv) or "mm".
    pub unit: String,
    /// Height σ* [m].
    #[serde(rename = "sigma_star_mm", with = "crate::units::mm")]
    pub sigma_star: f64,
    /// Its binding limit.
    pub active_limit: String,
    /// How it was found: "exact" (heights alone), "multifidelity", or "result" (the study's
    /// own levels: the main answer).
    pub method: String,
    /// Direct simulations of the row.
    pub direct: usize,
}

/// The levels of every row: (type key, level in the file's unit, unit, levels).
fn rows_of(
    e: &crate::study::ErrorSettings,
    base: Levels,
) -> Vec<(&'static str, f64, &'static str, Levels)> {
    let mut rows = Vec::new();
    if let Some(s) = &e.support_stiffness
        && base.cv > 0.0
    {
        for l in s.table_levels() {
            rows.push(("support_stiffness", l, "", Levels { cv: l, ..base }));
        }
    }
    if let Some(p) = &e.support_position
        && base.support_sigma > 0.0
    {
        for l in p.table_levels_mm() {
            let lv = Levels {
                support_sigma: l * 1e-3,
                ..base
            };
            rows.push(("support_position", l, "mm", lv));
        }
    }
    if let Some(p) = &e.flange_position
        && base.flange_sigma > 0.0
    {
        for l in p.table_levels_mm() {
            let lv = Levels {
                flange_sigma: l * 1e-3,
                ..base
            };
            rows.push(("flange_position", l, "mm", lv));
        }
    }
    rows
}

/// The table. `heights_alone` is the exact σ* without the other errors [m] and its binding
/// limit; `result` the main
/// answer (scan and direct count) at the study's levels.
#[allow(clippy::too_many_arguments)]
pub fn level_table(
    ctx: &Context,
    criteria: &Criteria,
    tangent: &TangentModel,
    errors: &AssemblyErrors,
    direct: usize,
    heights_alone: (f64, &str),
    result: (&MfScan, usize),
    cap: f64,
    obs: &dyn Observe,
) -> Result<Vec<LevelRow>, SimError> {
    let base = errors.levels();
    let big_n = ctx.model.settings().samples;
    let mut out = Vec::new();
    for (varied, level, unit, lv) in rows_of(ctx.model.settings(), base) {
        let row = |sigma_star: f64, active: &str, method: &str, direct: usize| LevelRow {
            varied: varied.into(),
            level,
            unit: unit.into(),
            sigma_star,
            active_limit: active.into(),
            method: method.into(),
            direct,
        };
        if lv == base {
            out.push(row(
                result.0.sigma_star,
                &result.0.active_limit,
                "result",
                result.1,
            ));
            continue;
        }
        if lv.is_zero() {
            out.push(row(heights_alone.0, heights_alone.1, "exact", 0));
            continue;
        }
        if errors.check_levels(lv).is_err() {
            continue;
        }
        let e = errors.with_levels(lv);
        let low = SampleSet::new(tangent, ctx, criteria, &e, big_n, obs);
        let hf = direct_thresholds(ctx, criteria, &e, 0..direct, cap, obs)?;
        let s = scan(criteria, &low.sigma, &hf.sigma);
        out.push(row(s.sigma_star, &s.active_limit, "multifidelity", direct));
    }
    Ok(out)
}
