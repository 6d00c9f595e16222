//! Exact per-sample thresholds. With δ = σ·z (common random numbers), sample i's force is
//! F_nom + σ·G·zᵢ exactly while it keeps contact, so the σ at which it first fails each criterion
//! is a closed form of the affine map (`surrogate::directional`): for contact loss and force
//! levels the first touch over the window records, for the std limit the first positive root of
//! a quadratic in σ. A sample fails every criterion from its window-loss σ on, and is counted as
//! failing a criterion from its threshold on.
//!
//! Where a sample's prediction touches zero *outside* the window below one of its thresholds
//! (before it; for filtered indicators also within the filter's settle distance after it, which
//! the raw window force, lying in its past, never feels), the window indicators beyond that σ
//! are no longer affine: such a threshold is resolved by direct simulation (resumed from
//! the surrogate's stored states) with argmin's Brent root finder between the touch and a cap
//! (`direct_threshold`).

use rayon::prelude::*;
use serde::Serialize;

use super::direct_threshold::{offsets_at, probe_sigmas, resolve_sample};
use super::limits::{Criteria, Criterion};
use crate::errors::ErrorModel;
use crate::progress::Observe;
use crate::surrogate::{AffineMoments, AffineSurrogate, Levels, SampleMethod, Touches};

/// How a sample's thresholds were obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum ThresholdMethod {
    /// Closed forms of the affine map (exact).
    Exact,
    /// At least one threshold by direct simulation (Brent root search over σ).
    Direct,
    /// At least one threshold lies beyond the sample's first outside touch, which lies beyond
    /// the resolved range: that threshold is only known to exceed the range and reads ∞.
    BeyondRange,
}

impl ThresholdMethod {
    /// Name written to thresholds.csv.
    pub fn as_str(&self) -> &'static str {
        match self {
            ThresholdMethod::Exact => "exact",
            ThresholdMethod::Direct => "direct",
            ThresholdMethod::BeyondRange => "beyond-range",
        }
    }
}

/// Thresholds of one sample [m], in the order of `Criteria::list`; ∞ where the sample never
/// fails (within the resolved range for a direct one).
#[derive(Debug, Clone, PartialEq)]
pub struct SampleThresholds {
    /// σ at which each criterion is first failed [m].
    pub sigma: Vec<f64>,
    /// The first σ at which the prediction touches zero outside the window [m] (∞ if never).
    pub affine_until: f64,
    /// How they were obtained.
    pub method: ThresholdMethod,
    /// Window mean and variance along σ (raw or filtered, as the criteria judge), exact while
    /// σ is below both `affine_until` and the window-loss threshold.
    pub moments: AffineMoments,
}

impl SampleThresholds {
    /// Window std [N] at σ [m] while exact, None beyond (contact lost in the window, or the
    /// prediction touched zero outside it).
    pub fn std_at(&self, sigma: f64) -> Option<f64> {
        (sigma < self.affine_until && sigma < self.sigma[0]).then(|| self.moments.std(sigma))
    }
}

/// Thresholds of every sample, ordered by sample id.
#[derive(Debug, Clone, PartialEq)]
pub struct Thresholds {
    /// One entry per sample.
    pub samples: Vec<SampleThresholds>,
    /// Samples resolved by direct simulation.
    pub direct_samples: usize,
    /// Direct simulations run to resolve them.
    pub direct_runs: usize,
    /// Upper end of the σ range resolved by direct simulation [m] (thresholds above it are
    /// reported as ∞); ∞ when no sample needed it.
    pub direct_cap: f64,
}

impl Thresholds {
    /// Thresholds of criterion `c` (index into `Criteria::list`) over all samples [m].
    pub fn of(&self, c: usize) -> Vec<f64> {
        self.samples.iter().map(|s| s.sigma[c]).collect()
    }
}

/// First σ > 0 at which A σ² + 2B σ + C₀ > 0 (C₀ < 0 at σ = 0), in the cancellation-free
/// form σ = −C₀ / (B + √(B² − A C₀)); 0 if C₀ ≥ 0; ∞ if there is no positive root.
pub fn first_positive_root(a: f64, b: f64, c0: f64) -> f64 {
    if c0 >= 0.0 {
        return 0.0;
    }
    let disc = b * b - a * c0;
    if disc < 0.0 {
        return f64::INFINITY;
    }
    let den = b + disc.sqrt();
    if den <= 0.0 { f64::INFINITY } else { -c0 / den }
}

/// σ at which the window std first exceeds its limit, for moments `m` along z.
fn std_threshold(c: Criterion, m: &AffineMoments) -> f64 {
    match c {
        // v0 + 2σc + σ²q > S²
        Criterion::StdAbs(s) => first_positive_root(m.q, m.c, m.v0 - s * s),
        // v0 + 2σc + σ²q > r²(m0 + σμ)²
        Criterion::StdRatio(r) => {
            let r2 = r * r;
            first_positive_root(
                m.q - r2 * m.mu * m.mu,
                m.c - r2 * m.m0 * m.mu,
                m.v0 - r2 * m.m0 * m.m0,
            )
        }
        _ => unreachable!("not a std criterion"),
    }
}

/// The affine thresholds of one sample (before any direct resolution).
pub(crate) fn affine_thresholds(criteria: &Criteria, t: &Touches, m: &AffineMoments) -> Vec<f64> {
    let loss = t.loss_window;
    criteria
        .list
        .iter()
        .map(|&(c, _)| {
            let s = match c {
                Criterion::Loss => loss,
                Criterion::StdAbs(_) | Criterion::StdRatio(_) => std_threshold(c, m),
                Criterion::Max(_) if criteria.filtered => t.filtered_max,
                Criterion::Max(_) => t.max,
                Criterion::Min(_) if criteria.filtered => t.filtered_min,
                Criterion::Min(_) => t.min,
            };
            s.min(loss)
        })
        .collect()
}

pub(crate) fn levels(criteria: &Criteria) -> Levels {
    let mut l = Levels::default();
    for &(c, _) in &criteria.list {
        match c {
            Criterion::Max(x) => l.max_n = Some(x),
            Criterion::Min(x) => l.min_n = Some(x),
            _ => {}
        }
    }
    l
}

/// Samples per batch of the first-touch matrix product.
const BATCH: usize = 64;
/// Tolerance of the direct threshold search [m] (1 µm, a thousandth of the mm to which σ* is
/// reported).
const DIRECT_TOL: f64 = 1e-6;

/// Samples whose probes are simulated together, and lanes per shared run (a group of samples
/// resumes from the earliest stored state of its members: more lanes share more work per step
/// but start earlier).
const PROBE_CHUNK: usize = 32;
const PROBE_LANES: usize = 8;

/// Affine thresholds of samples 0..n, in parallel over batches; `progress.inc` after each batch.
pub fn compute_thresholds(
    sur: &AffineSurrogate,
    criteria: &Criteria,
    model: &ErrorModel,
    n: usize,
    progress: &dyn Observe,
) -> Thresholds {
    let moments = sur.window_moments(criteria.filtered);
    let lv = levels(criteria);
    let ids: Vec<usize> = (0..n).collect();
    let samples: Vec<SampleThresholds> = ids
        .par_chunks(BATCH)
        .flat_map_iter(|chunk| {
            let zs: Vec<Vec<f64>> = chunk.iter().map(|&i| model.unit_offsets(i)).collect();
            let touches = sur.first_touches(&zs, lv);
            let out: Vec<SampleThresholds> = zs
                .iter()
                .zip(&touches)
                .map(|(z, t)| {
                    let m = moments.along(z);
                    SampleThresholds {
                        sigma: affine_thresholds(criteria, t, &m),
                        // raw indicators: only a touch before the window matters
                        affine_until: if criteria.filtered {
                            t.loss_outside
                        } else {
                            t.loss_before
                        },
                        method: ThresholdMethod::Exact,
                        moments: m,
                    }
                })
                .collect();
            progress.inc(chunk.len());
            out
        })
        .collect();
    Thresholds {
        samples,
        direct_samples: 0,
        direct_runs: 0,
        direct_cap: f64::INFINITY,
    }
}

impl SampleThresholds {
    /// Whether some threshold lies beyond the first outside touch (not affine there) and has not
    /// been resolved yet.
    pub fn needs_direct(&self) -> bool {
        self.method == ThresholdMethod::Exact && self.sigma.iter().any(|&s| s > self.affine_until)
    }
}

/// Resolves by direct simulation, over (affine_until, cap], every threshold that lies beyond
/// its sample's first outside touch, for samples whose touch lies below `cap` [m]. Thresholds
/// that do not fail up to `cap` become ∞. `progress.inc` after each resolved sample.
pub fn resolve_direct(
    thr: &mut Thresholds,
    sur: &AffineSurrogate,
    criteria: &Criteria,
    model: &ErrorModel,
    cap: f64,
    progress: &dyn Observe,
) {
    let todo: Vec<usize> = thr
        .samples
        .iter()
        .enumerate()
        .filter(|(_, s)| s.needs_direct() && s.affine_until < cap)
        .map(|(i, _)| i)
        .collect();
    // Both probes of every sample first, as lanes of shared runs (fixed chunks of the sample
    // list, so the runs do not depend on the thread count); then the root searches one by one.
    let resolved: Vec<(usize, Vec<f64>, usize)> = todo
        .par_chunks(PROBE_CHUNK)
        .flat_map_iter(|chunk| {
            let zs: Vec<Vec<f64>> = chunk.iter().map(|&i| model.unit_offsets(i)).collect();
            let ds: Vec<Vec<f64>> = chunk
                .iter()
                .zip(&zs)
                .flat_map(|(&i, z)| {
                    probe_sigmas(thr.samples[i].affine_until, cap).map(|s| offsets_at(z, s))
                })
                .collect();
            let probed = sur.evaluate_lanes(&ds, PROBE_LANES);
            chunk
                .iter()
                .zip(&zs)
                .zip(probed.chunks_exact(2))
                .map(|((&i, z), p)| {
                    let s = &thr.samples[i];
                    let mut sigma = s.sigma.clone();
                    let probe_runs = p
                        .iter()
                        .filter(|r| r.method == SampleMethod::Direct)
                        .count();
                    let runs = resolve_sample(
                        sur,
                        criteria,
                        z,
                        (s.affine_until, cap),
                        DIRECT_TOL,
                        Some([p[0].indicators, p[1].indicators]),
                        &mut sigma,
                    );
                    progress.inc(1);
                    (i, sigma, probe_runs + runs)
                })
                .collect::<Vec<_>>()
        })
        .collect();
    thr.direct_samples = resolved.len();
    // every sample with a threshold beyond its outside touch at or above the cap: that threshold
    // is only known to lie beyond the cap
    let mut any = !resolved.is_empty();
    for s in thr.samples.iter_mut() {
        if s.needs_direct() && s.affine_until >= cap {
            let until = s.affine_until;
            s.sigma
                .iter_mut()
                .filter(|v| **v > until)
                .for_each(|v| *v = f64::INFINITY);
            s.method = ThresholdMethod::BeyondRange;
            any = true;
        }
    }
    if any {
        thr.direct_cap = cap;
    }
    for (i, sigma, runs) in resolved {
        thr.direct_runs += runs;
        thr.samples[i].sigma = sigma;
        thr.samples[i].method = ThresholdMethod::Direct;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn first_positive_root_cases() {
        // σ² − 4 > 0 from σ = 2
        assert!((first_positive_root(1.0, 0.0, -4.0) - 2.0).abs() < 1e-15);
        // already failing
        assert_eq!(first_positive_root(1.0, 0.0, 1.0), 0.0);
        // linear: 2·1·σ − 4 > 0 from σ = 2
        assert!((first_positive_root(0.0, 1.0, -4.0) - 2.0).abs() < 1e-15);
        // linear decreasing: never
        assert_eq!(first_positive_root(0.0, -1.0, -4.0), f64::INFINITY);
        // concave with both roots positive: −σ² + 6σ − 8 > 0 on (2, 4): first root 2
        assert!((first_positive_root(-1.0, 3.0, -8.0) - 2.0).abs() < 1e-14);
        // concave, no real root: never
        assert_eq!(first_positive_root(-1.0, 0.0, -1.0), f64::INFINITY);
        // concave with negative roots: never
        assert_eq!(first_positive_root(-1.0, -3.0, -8.0), f64::INFINITY);
    }
}
