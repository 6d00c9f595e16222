//! The verdict of one surveyed section: its window indicators (exact through the affine map,
//! direct simulation where it loses contact), each limit's value, margin and pass/fail, and each
//! support's share of the deviation from the nominal force.

use serde::Serialize;

use super::limits::{LimitCheck, SectionLimits};
use crate::sim::Indicators;
use crate::surrogate::{AffineSurrogate, SampleMethod};

/// Verdict of one section.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Verdict {
    /// Every limit, contact loss first.
    pub checks: Vec<LimitCheck>,
    /// Whether every limit passes.
    pub pass: bool,
    /// The window indicators judged.
    pub indicators: Indicators,
    /// How they were obtained (`surrogate`: exact, contact held; `direct`: simulated).
    pub method: SampleMethod,
}

/// The verdict of offsets `d` of the free supports [m].
pub fn verdict(sur: &AffineSurrogate, limits: &SectionLimits, d: &[f64]) -> Verdict {
    let r = sur.evaluate(d);
    let checks = limits.check(&r.indicators);
    Verdict {
        pass: checks.iter().all(|c| c.pass),
        checks,
        indicators: r.indicators,
        method: r.method,
    }
}

/// One support's share of the deviation of the window force from nominal.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Contribution {
    /// Support index (from 0 at the start of the section).
    pub support: usize,
    /// Its offset [m].
    pub offset_m: f64,
    /// Share ⟨g_j·δ_j, ΔF⟩ / ‖ΔF‖² of the deviation ΔF = G·δ over the judged window force
    /// (raw or filtered): the shares add up to 1; a negative share offsets others.
    pub share: f64,
}

/// Every free support with an offset: its share of the affine deviation from nominal over the
/// judged window force, largest share first (ties by support). Empty when the deviation is
/// zero.
pub fn contributions(sur: &AffineSurrogate, filtered: bool, d: &[f64]) -> Vec<Contribution> {
    let rows = sur.window_rows(filtered);
    let nk = rows.nk;
    let mut dot = vec![0.0; nk];
    let mut norm2 = 0.0;
    for i in 0..rows.len() {
        let g = rows.row(i);
        let dev: f64 = g.iter().zip(d).map(|(a, b)| a * b).sum();
        norm2 += dev * dev;
        for k in 0..nk {
            dot[k] += g[k] * d[k] * dev;
        }
    }
    if norm2 == 0.0 {
        return Vec::new();
    }
    let mut out: Vec<Contribution> = sur
        .free_indices()
        .iter()
        .zip(d)
        .zip(&dot)
        .filter(|((_, offset_m), _)| **offset_m != 0.0)
        .map(|((&support, &offset_m), &x)| Contribution {
            support,
            offset_m,
            share: x / norm2,
        })
        .collect();
    out.sort_by(|a, b| b.share.total_cmp(&a.share).then(a.support.cmp(&b.support)));
    out
}
