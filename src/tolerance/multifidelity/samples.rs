//! The thresholds of every sample under both models: the low-fidelity ones of all N samples
//! (affine map + tangents, in batches) and the direct ones of the first n (the installed
//! section simulated, two bilateral lanes each, in parallel).

use rayon::prelude::*;

use super::super::Context;
use super::super::limits::Criteria;
use super::super::thresholds::{affine_thresholds, levels};
use super::Histogram;
use crate::errors::assembly::AssemblyErrors;
use crate::model::ElementLibrary;
use crate::progress::Observe;
use crate::sim::SimError;
use crate::surrogate::installed::Installed;
use crate::surrogate::tangent::TangentModel;
use crate::surrogate::{AffineMoments, Touches};

/// The thresholds σ [m] of a set of samples (one row per sample, one value per criterion),
/// with the window moments along σ and where they stop being affine.
#[derive(Debug, Clone, Default)]
pub struct SampleSet {
    /// Thresholds per sample, in the order of `Criteria::list`.
    pub sigma: Vec<Vec<f64>>,
    /// Raw window moments along σ.
    pub moments: Vec<AffineMoments>,
    /// Penalty simulations run to resolve thresholds beyond a touch before the window.
    pub penalty_runs: usize,
    /// Installed sections simulated by the banded solver (their modes failed the check).
    pub banded: usize,
}

impl SampleSet {
    /// Appends `other`'s samples.
    pub fn extend(&mut self, other: SampleSet) {
        self.sigma.extend(other.sigma);
        self.moments.extend(other.moments);
        self.penalty_runs += other.penalty_runs;
        self.banded += other.banded;
    }

    /// Samples held.
    pub fn len(&self) -> usize {
        self.sigma.len()
    }

    /// Whether it holds none.
    pub fn is_empty(&self) -> bool {
        self.sigma.is_empty()
    }
}

/// A sample's thresholds from its touches and moments: the closed forms, each capped at the
/// first touch of zero before the window (beyond it the window is no longer affine). Only
/// `direct_values` uses it, for a σ below that touch, where the cap changes nothing.
fn thresholds(criteria: &Criteria, t: &Touches, m: &AffineMoments) -> Vec<f64> {
    affine_thresholds(criteria, t, m)
        .into_iter()
        .map(|s| s.min(t.loss_before))
        .collect()
}

/// The low-fidelity samples.
pub type LowFidelity = SampleSet;

impl SampleSet {
    /// The low-fidelity thresholds of samples 0..n (phase "low-fidelity thresholds").
    pub fn new(
        tangent: &TangentModel,
        ctx: &Context,
        criteria: &Criteria,
        errors: &AssemblyErrors,
        n: usize,
        obs: &dyn Observe,
    ) -> Self {
        obs.start("low-fidelity thresholds", n);
        let thetas: Vec<Vec<f64>> = (0..n).map(|i| errors.theta(i as u64)).collect();
        let ws: Vec<Vec<f64>> = (0..n).map(|i| ctx.model.unit_offsets(i)).collect();
        let dirs = tangent.directions(&thetas, &ws, levels(criteria));
        obs.inc(n);
        obs.finish();
        // the window's closed forms, not capped at a touch before the window: the direct side
        // resolves such a touch by simulation and mostly finds no failure (on the paper section
        // every such sample passed), so the uncapped thresholds correlate better with it; a
        // control variate may be any function of the sample
        Self {
            sigma: dirs
                .iter()
                .map(|(t, m)| affine_thresholds(criteria, t, m))
                .collect(),
            moments: dirs.iter().map(|(_, m)| *m).collect(),
            penalty_runs: 0,
            banded: 0,
        }
    }
}

/// Bisection steps of a direct threshold beyond a touch before the window: (cap − touch)/2¹⁰,
/// at most 14 µm at the paper section's cap of 14 mm.
const BISECTIONS: usize = 10;

/// The direct thresholds of one installed sample: the closed forms, and where its force
/// touches zero before the window below a threshold (beyond it the window is no longer
/// affine) that threshold by bisection over (touch, `cap`] with penalty simulations of the
/// installed section, taking the sample to fail from the first σ at which it fails (as the
/// exact method's direct root search does); ∞ when it does not fail at `cap`. Returns the
/// thresholds and the penalty runs taken.
fn resolved_thresholds(
    s: &Installed,
    ctx: &Context,
    criteria: &Criteria,
    cap: f64,
) -> (Vec<f64>, usize) {
    let touch = s.touches.loss_before;
    let mut runs = 0;
    let sigma = affine_thresholds(criteria, &s.touches, &s.moments)
        .into_iter()
        .zip(&criteria.list)
        .map(|(t, &(c, _))| {
            if t <= touch {
                return t;
            }
            if touch >= cap {
                // beyond the resolved range: counted as failing from the touch (conservative)
                return touch;
            }
            let mut fails = |sigma: f64| {
                runs += 1;
                criteria.fails(c, &s.simulate_at(sigma, ctx.surrogate))
            };
            if !fails(cap) {
                return f64::INFINITY;
            }
            let (mut lo, mut hi) = (touch, cap);
            for _ in 0..BISECTIONS {
                let mid = 0.5 * (lo + hi);
                if fails(mid) { hi = mid } else { lo = mid }
            }
            hi
        })
        .collect();
    (sigma, runs)
}

/// The direct thresholds of samples `ids` (phase "direct simulations"), resolved by direct
/// simulation up to `cap` [m] where a touch before the window leaves the closed forms.
pub fn direct_thresholds(
    ctx: &Context,
    criteria: &Criteria,
    errors: &AssemblyErrors,
    ids: std::ops::Range<usize>,
    cap: f64,
    obs: &dyn Observe,
) -> Result<SampleSet, SimError> {
    let lib = ElementLibrary::new();
    let lv = levels(criteria);
    obs.start("direct simulations", ids.len());
    let rows: Vec<(Vec<f64>, AffineMoments, usize, bool)> = ids
        .into_par_iter()
        .map(|i| {
            let theta = errors.theta(i as u64);
            let w = ctx.model.unit_offsets(i);
            let s = Installed::new(ctx.surrogate, errors, &theta, w, lv, &lib)?;
            let (sigma, runs) = resolved_thresholds(&s, ctx, criteria, cap);
            obs.inc(1);
            Ok((sigma, s.moments, runs, s.sim.modes().is_none()))
        })
        .collect::<Result<_, SimError>>()?;
    obs.finish();
    let penalty_runs = rows.iter().map(|r| r.2).sum();
    let banded = rows.iter().filter(|r| r.3).count();
    let (sigma, moments) = rows.into_iter().map(|r| (r.0, r.1)).unzip();
    Ok(SampleSet {
        sigma,
        moments,
        penalty_runs,
        banded,
    })
}

/// Bins of the std histogram.
const BINS: usize = 24;

/// The window std at σ of the samples that keep contact in the window there, low-fidelity and
/// direct, over common bins.
pub fn histogram(low: &SampleSet, direct: &SampleSet, sigma: f64) -> Histogram {
    let stds = |s: &SampleSet| -> (Vec<f64>, u64) {
        let mut lost = 0;
        let mut v = Vec::new();
        for (th, m) in s.sigma.iter().zip(&s.moments) {
            if th[0] <= sigma {
                lost += 1;
            } else {
                v.push(m.std(sigma));
            }
        }
        (v, lost)
    };
    let ((lo, llost), (di, dlost)) = (stds(low), stds(direct));
    let all = lo.iter().chain(&di);
    let min = all.clone().copied().fold(f64::INFINITY, f64::min);
    let max = all.copied().fold(f64::NEG_INFINITY, f64::max);
    let (min, max) = if min.is_finite() && max > min {
        (min, max)
    } else {
        (0.0, 1.0)
    };
    let width = (max - min) / BINS as f64;
    let edges_n = (0..=BINS).map(|k| min + width * k as f64).collect();
    let count = |v: &[f64]| {
        let mut c = vec![0u64; BINS];
        for &x in v {
            c[(((x - min) / width) as usize).min(BINS - 1)] += 1;
        }
        c
    };
    Histogram {
        edges_n,
        low: count(&lo),
        direct: count(&di),
        lost: (llost, dlost),
    }
}

/// The direct window indicators of a set of samples at one σ [m].
#[derive(Debug, Clone, Default)]
pub struct DirectValues {
    /// Window std of the raw force [N].
    pub std: Vec<f64>,
    /// Window mean force [N].
    pub mean: Vec<f64>,
    /// Whether each criterion fails.
    pub fails: Vec<Vec<bool>>,
    /// Samples simulated with the penalty model at σ (their force touched zero below σ).
    pub penalty_runs: usize,
}

impl DirectValues {
    /// Appends `other`'s samples.
    pub fn extend(&mut self, other: DirectValues) {
        self.std.extend(other.std);
        self.mean.extend(other.mean);
        self.fails.extend(other.fails);
        self.penalty_runs += other.penalty_runs;
    }
}

/// The direct indicators of samples `ids` at every σ of `sigmas` [m] (one entry per σ): each
/// installed section simulated once (two bilateral lanes), the closed forms of its series
/// where they hold, a penalty simulation at a σ where its force touched zero below it.
pub fn direct_values(
    ctx: &Context,
    criteria: &Criteria,
    errors: &AssemblyErrors,
    sigmas: &[f64],
    ids: std::ops::Range<usize>,
    obs: &dyn Observe,
) -> Result<Vec<DirectValues>, SimError> {
    let lib = ElementLibrary::new();
    let lv = levels(criteria);
    obs.start("direct simulations", ids.len());
    type Row = Vec<(f64, f64, Vec<bool>, bool)>;
    let rows: Vec<Row> = ids
        .into_par_iter()
        .map(|i| {
            let theta = errors.theta(i as u64);
            let w = ctx.model.unit_offsets(i);
            let s = Installed::new(ctx.surrogate, errors, &theta, w, lv, &lib)?;
            let thr = thresholds(criteria, &s.touches, &s.moments);
            let row = sigmas
                .iter()
                .map(|&sigma| {
                    if sigma < s.touches.loss_before.min(s.touches.loss_window) {
                        let fails = thr.iter().map(|&t| t <= sigma).collect();
                        (s.moments.std(sigma), s.moments.mean(sigma), fails, false)
                    } else {
                        let ind = s.simulate_at(sigma, ctx.surrogate);
                        let fails = criteria
                            .list
                            .iter()
                            .map(|&(c, _)| criteria.fails(c, &ind))
                            .collect();
                        (ind.std, ind.mean, fails, true)
                    }
                })
                .collect();
            obs.inc(1);
            Ok(row)
        })
        .collect::<Result<_, SimError>>()?;
    obs.finish();
    Ok((0..sigmas.len())
        .map(|k| DirectValues {
            std: rows.iter().map(|r| r[k].0).collect(),
            mean: rows.iter().map(|r| r[k].1).collect(),
            fails: rows.iter().map(|r| r[k].2.clone()).collect(),
            penalty_runs: rows.iter().filter(|r| r[k].3).count(),
        })
        .collect())
}
