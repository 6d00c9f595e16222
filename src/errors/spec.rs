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
    /// The largest std of the difference between two adjacent interior supports [mm].
    pub adjacent_std_mm: f64,
    /// Span between the adjacent pair with that largest std [m].
    pub adjacent_span_m: f64,
    /// k.
    pub k: f64,
    /// ±T_abs = k·`absolute_std_mm` [mm].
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
    /// ±k·`std_mm` [mm].
    pub tolerance_mm: f64,
}

impl ErrorModel {
    /// The specification at σ* `sigma` [m] with ±`k`·std.
    pub fn specification(&self, sigma: f64, k: f64) -> Specification {
        let mm = sigma * 1e3;
        let marginal = self.marginal_std();
        let adjacent = self.adjacent_std();
        let (at, adj) = adjacent
            .iter()
            .copied()
            .enumerate()
            .fold((0, 0.0), |b, (i, v)| if v > b.1 { (i, v) } else { b });
        let absolute = marginal.iter().copied().fold(0.0, f64::max);
        let r = self
            .settings
            .long_wave
            .as_ref()
            .map_or(0.0, |l| l.sigma_ratio);
        let classes = self
            .classes
            .iter()
            .map(|c| {
                let std = c
                    .supports
                    .iter()
                    .filter_map(|s| self.support.binary_search(s).ok())
                    .map(|i| marginal[i])
                    .fold(0.0, f64::max)
                    * mm;
                ClassSpec {
                    name: c.name.clone(),
                    supports: c.supports.len(),
                    sigma_ratio: c.sigma_ratio,
                    std_mm: std,
                    tolerance_mm: k * std,
                }
            })
            .collect();
        Specification {
            sigma_mm: mm,
            long_wave_sigma_mm: r * mm,
            absolute_std_mm: absolute * mm,
            adjacent_std_mm: adj * mm,
            adjacent_span_m: if adjacent.is_empty() {
                0.0
            } else {
                self.x[at + 1] - self.x[at]
            },
            k,
            tolerance_abs_mm: k * absolute * mm,
            tolerance_adj_mm: k * adj * mm,
            classes,
        }
    }
}
