//! The frontier of admissible two-component errors (`tolerance --frontier`): for each ratio r of
//! `[errors.long_wave] frontier_ratios`, σ* along the ray δ = σ·(z + r·L z′), each an exact σ* of
//! the engine on the same samples. The points (σ*, r·σ*) bound the admissible region in the plane
//! of the short-wave and long-wave stds: a ray's errors are admissible up to its point. Pure.

use serde::{Deserialize, Serialize};

use super::ToleranceError;
use super::design::{Context, DesignSettings, design};
use crate::progress::{Observe, Silent};

/// σ* along one ray.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FrontierPoint {
    /// r: long-wave std over short-wave std.
    pub ratio: f64,
    /// σ* of the short-wave part [mm]; null without an admissible σ.
    pub sigma_mm: Option<f64>,
    /// The long-wave std r·σ* [mm].
    pub long_wave_sigma_mm: Option<f64>,
    /// Largest std of a support from its design height [mm].
    pub absolute_std_mm: Option<f64>,
    /// Largest std of the difference of two adjacent supports [mm].
    pub adjacent_std_mm: Option<f64>,
    /// ±T_abs = k·`absolute_std_mm` [mm].
    pub tolerance_abs_mm: Option<f64>,
    /// ±T_adj = k·`adjacent_std_mm` [mm].
    pub tolerance_adj_mm: Option<f64>,
    /// Study key of the binding limit.
    pub active_limit: Option<String>,
    /// Why there is no admissible σ on this ray (the engine's message), when there is none.
    pub no_answer: Option<String>,
}

/// The frontier over the study's ratios.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Frontier {
    /// Correlation length of the long-wave part [m].
    pub correlation_length_m: f64,
    /// k of the tolerances.
    pub k: f64,
    /// One point per ratio, in the study's order.
    pub points: Vec<FrontierPoint>,
    /// Wall time [s].
    pub elapsed_s: f64,
}

/// Why the frontier cannot be drawn for a study.
pub const NEEDS_LONG_WAVE: &str = "--frontier: the frontier is over the ratios of \
    [errors.long_wave] frontier_ratios, and the study has no [errors.long_wave] table";

/// σ* along every ray of `ctx`'s long-wave ratios (σ* and its active limit only, as a layout of
/// `spans`); `progress.inc` after each ray. None when the model has no long-wave part.
pub fn frontier(ctx: &Context, progress: &dyn Observe) -> Option<Frontier> {
    let t0 = std::time::Instant::now();
    let lw = ctx.model.settings().long_wave.as_ref()?;
    let k = ctx.limits.k_tolerance;
    progress.start("frontier", lw.frontier_ratios.len());
    let points = lw
        .frontier_ratios
        .iter()
        .map(|&r| {
            let model = ctx.model.with_long_wave_ratio(r);
            let ray = Context {
                model: &model,
                ..*ctx
            };
            let p = point(
                r,
                design(&ray, &DesignSettings::layout(), &Silent),
                &model,
                k,
            );
            progress.inc(1);
            p
        })
        .collect();
    progress.finish();
    Some(Frontier {
        correlation_length_m: lw.correlation_length_m,
        k,
        points,
        elapsed_s: t0.elapsed().as_secs_f64(),
    })
}

/// The point of ratio `r` from the engine's answer on its ray.
fn point(
    r: f64,
    answer: Result<super::Design, ToleranceError>,
    model: &crate::errors::ErrorModel,
    k: f64,
) -> FrontierPoint {
    match answer {
        Ok(d) => {
            let s = model.specification(d.sigma_star, k);
            FrontierPoint {
                ratio: r,
                sigma_mm: Some(s.sigma_mm),
                long_wave_sigma_mm: Some(s.long_wave_sigma_mm),
                absolute_std_mm: Some(s.absolute_std_mm),
                adjacent_std_mm: Some(s.adjacent_std_mm),
                tolerance_abs_mm: Some(s.tolerance_abs_mm),
                tolerance_adj_mm: Some(s.tolerance_adj_mm),
                active_limit: Some(d.active_limit),
                no_answer: None,
            }
        }
        Err(e) => FrontierPoint {
            ratio: r,
            sigma_mm: None,
            long_wave_sigma_mm: None,
            absolute_std_mm: None,
            adjacent_std_mm: None,
            tolerance_abs_mm: None,
            tolerance_adj_mm: None,
            active_limit: None,
            no_answer: Some(e.to_string()),
        },
    }
}
