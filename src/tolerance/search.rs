//! σ* read off the sorted per-sample thresholds. With common random numbers, the number of
//! samples failing criterion c at σ is exactly kᶜ(σ) = #{i : σᵢᶜ ≤ σ}, a non-decreasing step
//! function, and so is its one-sided upper Clopper–Pearson bound. σ is admissible while every
//! bound is within its limit, so σ* = minᶜ of the (k̂ᶜ+1)-th smallest threshold of c, with k̂ᶜ the
//! largest failure count whose upper bound is still admissible.

use serde::Serialize;

use super::ToleranceError;
use super::limits::{Criteria, Criterion};
use crate::sim::Indicators;
use crate::stats::summary::upper_bound_one_sided;

/// One criterion's standing just below σ*.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CriterionAtSigma {
    /// The criterion.
    pub criterion: Criterion,
    /// Admissible exceedance probability.
    pub limit: f64,
    /// Samples failing just below σ*.
    pub failing: u64,
    /// Point estimate failing / n.
    pub estimate: f64,
    /// One-sided upper Clopper–Pearson bound at the study's confidence.
    pub upper_bound: f64,
    /// The largest admissible σ of this criterion alone [m].
    pub sigma_star: f64,
}

/// The answer of the tolerance search.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SigmaStar {
    /// Largest admissible σ [m]: every σ below it is admissible, σ* itself is not.
    pub sigma_star: f64,
    /// Index of the active (binding) criterion in `Criteria::list`.
    pub active: usize,
    /// Every criterion just below σ*.
    pub criteria: Vec<CriterionAtSigma>,
    /// Samples.
    pub samples: u64,
}

/// The largest failure count k ≤ n whose one-sided upper bound is ≤ p (None if even k = 0 is not).
pub fn largest_admissible_count(n: u64, p: f64, confidence: f64) -> Option<u64> {
    if upper_bound_one_sided(0, n, confidence) > p {
        return None;
    }
    let (mut lo, mut hi) = (0u64, n); // U(lo) ≤ p; U(n) = 1 > p
    while hi - lo > 1 {
        let mid = lo + (hi - lo) / 2;
        if upper_bound_one_sided(mid, n, confidence) <= p {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(lo)
}

/// Samples whose threshold is at most σ (thresholds sorted ascending).
pub fn failing_at(sorted: &[f64], sigma: f64) -> u64 {
    sorted.partition_point(|&t| t <= sigma) as u64
}

/// Samples whose threshold lies below σ (sorted ascending): the count just below σ.
pub fn failing_below(sorted: &[f64], sigma: f64) -> u64 {
    sorted.partition_point(|&t| t < sigma) as u64
}

/// σ* from the per-criterion thresholds (`thresholds[c]` over the samples, in the order of
/// `criteria.list`, [m], ∞ where a sample never fails within reach). `nominal` names the cause
/// when a limit fails already at σ = 0. σ* is ∞ when too few samples fail any limit at all
/// (callers decide what that means).
pub fn sigma_star(
    thresholds: &[Vec<f64>],
    criteria: &Criteria,
    nominal: &Indicators,
) -> Result<SigmaStar, ToleranceError> {
    assert_eq!(thresholds.len(), criteria.list.len());
    let n = thresholds[0].len() as u64;
    // a limit the nominal section fails is the clearest message: check all of them first
    for (t, &(c, _)) in thresholds.iter().zip(&criteria.list) {
        if t.iter().any(|&v| v <= 0.0) {
            return Err(ToleranceError::NominalFails {
                limit: c.key().into(),
                why: nominal_failure(c, criteria, nominal),
            });
        }
    }
    let mut per = Vec::with_capacity(thresholds.len());
    let mut sorted_all = Vec::with_capacity(thresholds.len());
    for (t, &(c, p)) in thresholds.iter().zip(&criteria.list) {
        let mut s = t.clone();
        s.sort_by(f64::total_cmp);
        if let (Criterion::Loss, Some(sc)) = (c, criteria.loss_sigma_star) {
            // σ* of contact loss from the importance-sampling search (the samples' count cannot
            // certify p_loss_max)
            per.push(sc);
            sorted_all.push(s);
            continue;
        }
        let Some(k) = largest_admissible_count(n, p, criteria.confidence) else {
            return Err(ToleranceError::Uncertifiable {
                limit: c.key().into(),
                p,
                samples: n,
                confidence: criteria.confidence,
                need: (-(1.0 - criteria.confidence).ln() / p).ceil() as u64,
                exact_would_answer: false,
            });
        };
        let sc = if (k as usize) < s.len() {
            s[k as usize]
        } else {
            f64::INFINITY
        };
        if sc <= 0.0 {
            return Err(ToleranceError::NominalFails {
                limit: c.key().into(),
                why: nominal_failure(c, criteria, nominal),
            });
        }
        per.push(sc);
        sorted_all.push(s);
    }
    let (active, &star) = per
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(b.1))
        .expect("at least the loss criterion");

    let conf = criteria.confidence;
    let at = criteria
        .list
        .iter()
        .zip(&sorted_all)
        .zip(&per)
        .map(|((&(c, p), s), &sc)| {
            let k = failing_below(s, star);
            CriterionAtSigma {
                criterion: c,
                limit: p,
                failing: k,
                estimate: k as f64 / n as f64,
                upper_bound: upper_bound_one_sided(k, n, conf),
                sigma_star: sc,
            }
        })
        .collect();
    Ok(SigmaStar {
        sigma_star: star,
        active,
        criteria: at,
        samples: n,
    })
}

fn nominal_failure(c: Criterion, criteria: &Criteria, nom: &Indicators) -> String {
    let (mean, std, max, min) = criteria.judged(nom);
    let what = match c {
        Criterion::Loss => "the nominal section loses contact in the window".to_string(),
        Criterion::StdAbs(s) => format!("the nominal window std {std:.3} N already exceeds {s} N"),
        Criterion::StdRatio(r) => format!(
            "the nominal window std {std:.3} N already exceeds {r} × mean {mean:.3} N = {:.3} N",
            r * mean
        ),
        Criterion::Max(x) => format!("the nominal window max {max:.3} N already reaches {x} N"),
        Criterion::Min(x) => {
            format!("the nominal window min {min:.3} N is already at or below {x} N")
        }
    };
    format!("it fails at σ = 0: {what}; no installation tolerance can meet it")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::LimitSettings;

    #[test]
    fn admissible_count_bounds() {
        // 95 % one-sided upper bound for 0 of 10 000 is 1 − 0.05^(1/10000) = 2.9953e-4
        assert_eq!(largest_admissible_count(10_000, 2.9e-4, 0.95), None);
        assert_eq!(largest_admissible_count(10_000, 3.0e-4, 0.95), Some(0));
        let k = largest_admissible_count(10_000, 0.01, 0.95).unwrap();
        assert!(upper_bound_one_sided(k, 10_000, 0.95) <= 0.01);
        assert!(upper_bound_one_sided(k + 1, 10_000, 0.95) > 0.01);
        // about 0.01·n − 1.645·√(n·0.01·0.99) ≈ 83.6
        assert!((80..=86).contains(&k), "{k}");
    }

    #[test]
    fn sigma_star_is_the_next_threshold_after_the_admissible_count() {
        let criteria = Criteria::new(&LimitSettings {
            p_loss_max: 0.5,
            ..Default::default()
        });
        // 10 samples; k̂ = largest k with U(k, 10) ≤ 0.5
        let k = largest_admissible_count(10, 0.5, 0.95).unwrap() as usize;
        let t: Vec<f64> = (1..=10).rev().map(|i| i as f64 * 1e-3).collect();
        let nominal =
            Indicators::from_moments((1.0, 1.0, 1.0, 0.0), (1.0, 1.0, 1.0, 0.0), 0.0, false);
        let s = sigma_star(&[t], &criteria, &nominal).unwrap();
        assert!((s.sigma_star - (k + 1) as f64 * 1e-3).abs() < 1e-15);
        assert_eq!(s.criteria[0].failing, k as u64);
        // a threshold at 0 beyond the admissible count: the nominal fails
        let zeros = vec![0.0; 10];
        let e = sigma_star(&[zeros], &criteria, &nominal).unwrap_err();
        assert!(e.to_string().contains("p_loss_max"), "{e}");
    }
}
