//! σ* from the thresholds of both models: a scan over their sorted values, the counts of every
//! limit updated at each threshold, the multi-fidelity bound judged after each group of equal
//! thresholds (the state of every σ from there to the next threshold).

use serde::{Deserialize, Serialize};

use super::super::limits::Criteria;
use crate::stats::control_variate::{Alpha, CvEstimate, PairSums, estimate};
use crate::stats::normal::inv_phi;

/// One limit just below σ*.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MfCriterion {
    /// Short name: loss, std, max, min.
    pub name: String,
    /// Study key of the limit.
    pub key: String,
    /// Admissible exceedance probability.
    pub limit: f64,
    /// Low-fidelity samples failing (of N).
    pub low_failing: u64,
    /// Directly simulated samples failing (of n).
    pub direct_failing: u64,
    /// Pairs on which the two models disagree (of n).
    pub disagreeing: u64,
    /// The multi-fidelity estimate.
    pub mf: CvEstimate,
    /// One-sided upper bound ŷ + z·max(se, 1/n).
    pub upper_bound: f64,
}

/// σ* and every limit just below it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MfScan {
    /// Largest admissible σ [m] (every smaller σ is admissible).
    #[serde(rename = "sigma_star_mm", with = "crate::units::mm")]
    pub sigma_star: f64,
    /// Study key of the limit that binds there ("" when none binds in the thresholds).
    pub active_limit: String,
    /// Every limit just below σ*.
    pub criteria: Vec<MfCriterion>,
}

/// Counts of one criterion.
#[derive(Debug, Clone, Copy, Default)]
struct Counts {
    low_all: u64,
    low_paired: u64,
    direct: u64,
    both: u64,
}

/// What a threshold belongs to.
#[derive(Debug, Clone, Copy)]
struct Event {
    sigma: f64,
    criterion: usize,
    sample: usize,
    direct: bool,
}

/// The estimate of a criterion with counts `k` and its upper bound.
fn judge(criteria: &Criteria, k: &Counts, big_n: usize, n: usize) -> (CvEstimate, f64) {
    let nf = n as f64;
    let p = PairSums {
        n: nf,
        y: k.direct as f64,
        x: k.low_paired as f64,
        yy: k.direct as f64,
        xx: k.low_paired as f64,
        xy: k.both as f64,
    };
    let xm = k.low_all as f64 / big_n as f64;
    let xv = xm * (1.0 - xm) * big_n as f64 / (big_n as f64 - 1.0).max(1.0);
    let e = estimate(&p, xm, xv, big_n, Alpha::Unit);
    let z = inv_phi(criteria.confidence);
    let upper = (e.estimate + z * e.se.max(1.0 / nf)).clamp(0.0, 1.0);
    (e, upper)
}

fn report(criteria: &Criteria, counts: &[Counts], big_n: usize, n: usize) -> Vec<MfCriterion> {
    criteria
        .list
        .iter()
        .zip(counts)
        .map(|(&(crit, limit), k)| {
            let (mf, upper_bound) = judge(criteria, k, big_n, n);
            MfCriterion {
                name: crit.name().into(),
                key: crit.key().into(),
                limit,
                low_failing: k.low_all,
                direct_failing: k.direct,
                disagreeing: k.direct + k.low_paired - 2 * k.both,
                mf,
                upper_bound,
            }
        })
        .collect()
}

/// σ* of the thresholds `low` (N samples) and `direct` (the first n of them simulated).
pub fn scan(criteria: &Criteria, low: &[Vec<f64>], direct: &[Vec<f64>]) -> MfScan {
    let (big_n, n) = (low.len(), direct.len());
    let nc = criteria.list.len();
    let mut events = Vec::new();
    for (set, is_direct) in [(low, false), (direct, true)] {
        for (i, row) in set.iter().enumerate() {
            for (c, &s) in row.iter().enumerate() {
                if s.is_finite() {
                    events.push(Event {
                        sigma: s,
                        criterion: c,
                        sample: i,
                        direct: is_direct,
                    });
                }
            }
        }
    }
    events.sort_by(|a, b| a.sigma.total_cmp(&b.sigma));
    let mut counts = vec![Counts::default(); nc];
    let mut low_fail = vec![vec![false; n]; nc];
    let mut direct_fail = vec![vec![false; n]; nc];
    let admissible = |counts: &[Counts]| {
        (0..nc).all(|c| judge(criteria, &counts[c], big_n, n).1 <= criteria.list[c].1)
    };
    let bind = |counts: &[Counts]| {
        (0..nc)
            .find(|&c| judge(criteria, &counts[c], big_n, n).1 > criteria.list[c].1)
            .map_or(String::new(), |c| criteria.list[c].0.key().to_string())
    };
    if !admissible(&counts) {
        return MfScan {
            sigma_star: 0.0,
            active_limit: bind(&counts),
            criteria: report(criteria, &counts, big_n, n),
        };
    }
    let mut i = 0;
    while i < events.len() {
        let before = counts.clone();
        let sigma = events[i].sigma;
        while i < events.len() && events[i].sigma == sigma {
            let e = events[i];
            let k = &mut counts[e.criterion];
            if e.direct {
                k.direct += 1;
                direct_fail[e.criterion][e.sample] = true;
                if low_fail[e.criterion][e.sample] {
                    k.both += 1;
                }
            } else {
                k.low_all += 1;
                if e.sample < n {
                    k.low_paired += 1;
                    low_fail[e.criterion][e.sample] = true;
                    if direct_fail[e.criterion][e.sample] {
                        k.both += 1;
                    }
                }
            }
            i += 1;
        }
        if !admissible(&counts) {
            return MfScan {
                sigma_star: sigma,
                active_limit: bind(&counts),
                criteria: report(criteria, &before, big_n, n),
            };
        }
    }
    MfScan {
        sigma_star: f64::INFINITY,
        active_limit: String::new(),
        criteria: report(criteria, &counts, big_n, n),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::LimitSettings;

    // What: the scan on thresholds built by hand. Setup: one criterion (contact loss, limit
    // 0.5 at 95 %), N = 8 low-fidelity samples with thresholds 1, 2, …, 8 and the first n = 4
    // simulated directly with 1.5, 2.5, 3.5, 4.5 (each fails a little later than its
    // low-fidelity twin). Goal: σ* is the first σ (0 or a threshold) at which the bound
    // ŷ + z·max(se, 1/n), recomputed here from the definitions of the estimator, exceeds 0.5, and
    // it is neither 0 nor the last threshold (the case is not trivial).
    #[test]
    fn scan_stops_at_the_first_inadmissible_threshold() {
        let limits = LimitSettings {
            p_loss_max: 0.5,
            std_max_ratio: None,
            ..LimitSettings::default()
        };
        let criteria = Criteria::new(&limits);
        let low: Vec<Vec<f64>> = (1..=8).map(|s| vec![f64::from(s)]).collect();
        let direct: Vec<Vec<f64>> = [1.5, 2.5, 3.5, 4.5].iter().map(|&s| vec![s]).collect();
        let s = scan(&criteria, &low, &direct);
        // the bound at σ from the definitions, independently of the scan's counts
        let bound = |sigma: f64| {
            let x: Vec<f64> = low.iter().map(|t| f64::from(t[0] <= sigma)).collect();
            let y: Vec<f64> = direct.iter().map(|t| f64::from(t[0] <= sigma)).collect();
            let m = x.iter().sum::<f64>() / 8.0;
            let v = x.iter().map(|a| (a - m).powi(2)).sum::<f64>() / 7.0;
            let e = estimate(&PairSums::of(&y, &x[..4]), m, v, 8, Alpha::Unit);
            (e.estimate + inv_phi(0.95) * e.se.max(0.25)).clamp(0.0, 1.0)
        };
        let mut points: Vec<f64> = low.iter().chain(&direct).map(|t| t[0]).collect();
        points.insert(0, 0.0);
        points.sort_by(f64::total_cmp);
        let first = points.into_iter().find(|&t| bound(t) > 0.5).unwrap();
        assert_eq!(s.sigma_star, first);
        assert!(first > 0.0 && first < 8.0, "{first}");
        assert_eq!(s.active_limit, "limits.p_loss_max");
    }
}
