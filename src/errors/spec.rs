//! What a contractor's specification says for σ* under an error model: how far a support may sit
//! from its design height (±T_abs) and from its neighbour (±T_adj), and per support class.

use serde::{Deserialize, Serialize};

use super::ErrorModel;

/// The specification at σ* [m] with ±k·std.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Specification {
    /// The short-wave (or only) σ* [mm].
    pub sigma_mm: f64,
    /// The long-wave std r·σ* [mm] (0 without `[errors.long_wave]`).
    pub long_wave_sigma_mm: f64,
    /// The largest std of one support's offset from its design height [mm] (σ*·√(1 + r²) with a
    /// long-wave part; the largest class's ρ·σ* with classes).
    pub absolute_std_mm: f64,
    /// The largest std of the difference between two adjacent interior supports [mm]. The two
    /// pairs next to the fixed end supports are not included: there the difference is the
    /// interior support's own offset, held to ±T_abs.
    pub adjacent_std_mm: f64,
    /// Span between the adjacent pair with that largest std [m].
    pub adjacent_span_m: f64,
    /// k.
    pub k: f64,
    /// ±T_abs = k·`absolute_std_mm` [mm] (k·σ*·the largest scale for non-normal draws, as the
    /// independent ±k·σ*).
    pub tolerance_abs_mm: f64,
    /// ±T_adj = k·`adjacent_std_mm` [mm].
    pub tolerance_adj_mm: f64,
    /// Per support class (empty without classes).
    pub classes: Vec<ClassSpec>,
}

/// One class's share of the specification.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ClassSpec {
    /// Class name.
    pub name: String,
    /// Supports in it.
    pub supports: usize,
    /// ρ.
    pub sigma_ratio: f64,
    /// Its std ρ·σ* (times the long-wave factor, when there is one) [mm].
    pub std_mm: f64,
    /// ±k·ρ·σ* (times √(1 + r²) with a long-wave part) [mm]: k·`std_mm` for normal draws.
    pub tolerance_mm: f64,
}

impl ErrorModel {
    /// The specification at σ* `sigma` [m]: each tolerance is ±`k` × σ* × the scale of that
    /// offset (its std for normal draws; the convention of the independent ±k·σ* otherwise).
    pub fn specification(&self, sigma: f64, k: f64) -> Specification {
        let mm = sigma * 1e3;
        let d = self.draw_variance().sqrt();
        let scale: Vec<f64> = self.marginal_std().iter().map(|v| v / d).collect();
        let adjacent: Vec<f64> = self.adjacent_std().iter().map(|v| v / d).collect();
        // the largest pair; of equal ones (classes of ρ = 1) the longest span
        let span = |i: usize| self.x[i + 1] - self.x[i];
        let at = (0..adjacent.len()).max_by(|&a, &b| {
            let close = (adjacent[a] - adjacent[b]).abs() <= 1e-12 * adjacent[a].max(1e-300);
            if close {
                span(a).total_cmp(&span(b))
            } else {
                adjacent[a].total_cmp(&adjacent[b])
            }
        });
        let adj = at.map_or(0.0, |i| adjacent[i]);
        let absolute = scale.iter().copied().fold(0.0, f64::max);
        let r = self
            .settings
            .long_wave
            .as_ref()
            .map_or(0.0, |l| l.sigma_ratio);
        let classes = self
            .classes
            .iter()
            .map(|c| {
                let s = c
                    .supports
                    .iter()
                    .filter_map(|s| self.support.binary_search(s).ok())
                    .map(|i| scale[i])
                    .fold(0.0, f64::max)
                    * mm;
                ClassSpec {
                    name: c.name.clone(),
                    supports: c.supports.len(),
                    sigma_ratio: c.sigma_ratio,
                    std_mm: s * d,
                    tolerance_mm: k * s,
                }
            })
            .collect();
        Specification {
            sigma_mm: mm,
            long_wave_sigma_mm: r * mm,
            absolute_std_mm: absolute * d * mm,
            adjacent_std_mm: adj * d * mm,
            adjacent_span_m: at.map_or(0.0, span),
            k,
            tolerance_abs_mm: k * absolute * mm,
            tolerance_adj_mm: k * adj * mm,
            classes,
        }
    }
}
