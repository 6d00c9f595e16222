//! The acceptance criteria of a study's `[limits]`, judged on one section's window indicators.

use crate::sim::Indicators;
use crate::study::{JudgedIndicators, LimitSettings};

/// One acceptance criterion of a section.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Criterion {
    /// Contact loss at a window record (raw force ≤ 0).
    Loss,
    /// Window std above `std_max_n` [N].
    StdAbs(f64),
    /// Window std above the ratio × window mean force.
    StdRatio(f64),
    /// Window max force at or above this [N].
    Max(f64),
    /// Window min force at or below this [N].
    Min(f64),
}

use serde::Serialize;

impl Criterion {
    /// Short name used in result files and messages.
    pub fn name(&self) -> &'static str {
        match self {
            Criterion::Loss => "loss",
            Criterion::StdAbs(_) | Criterion::StdRatio(_) => "std",
            Criterion::Max(_) => "max",
            Criterion::Min(_) => "min",
        }
    }

    /// The study key of the limit.
    pub fn key(&self) -> &'static str {
        match self {
            Criterion::Loss => "limits.p_loss_max",
            Criterion::StdAbs(_) => "limits.std_max_n",
            Criterion::StdRatio(_) => "limits.std_max_ratio",
            Criterion::Max(_) => "limits.max_force_n",
            Criterion::Min(_) => "limits.min_force_n",
        }
    }

    /// Human description with unit, e.g. "window std ≤ 0.3 × mean force".
    pub fn describe(&self, filtered: bool) -> String {
        let f = if filtered { "filtered " } else { "" };
        match self {
            Criterion::Loss => "no contact loss in the window (raw force > 0)".into(),
            Criterion::StdAbs(s) => format!("{f}window std ≤ {s} N"),
            Criterion::StdRatio(r) => format!("{f}window std ≤ {r} × {f}window mean force"),
            Criterion::Max(x) => format!("{f}window max force < {x} N"),
            Criterion::Min(x) => format!("{f}window min force > {x} N"),
        }
    }
}

/// Margin [N] of a section that loses contact in the window, at least (any positive value would
/// do: it marks the step for the root finder).
pub const LOST_MARGIN_N: f64 = 1.0;

/// The criteria of a study with their admissible exceedance probabilities.
#[derive(Debug, Clone, PartialEq)]
pub struct Criteria {
    /// (criterion, admissible probability), contact loss first.
    pub list: Vec<(Criterion, f64)>,
    /// Whether std and force limits judge the filtered indicators.
    pub filtered: bool,
    /// Confidence of the one-sided upper bounds.
    pub confidence: f64,
    /// k of the tolerance ±k·σ*.
    pub k_tolerance: f64,
    /// σ* of the contact-loss criterion from elsewhere [m] (the importance-sampling search,
    /// `tolerance::rare`), used instead of the samples' count when `p_loss_max` is below what
    /// the sample count can certify. None: from the samples.
    pub loss_sigma_star: Option<f64>,
}

impl Criteria {
    /// The criteria of validated `[limits]`.
    pub fn new(l: &LimitSettings) -> Self {
        let mut list = vec![(Criterion::Loss, l.p_loss_max)];
        if let Some(r) = l.std_max_ratio {
            list.push((Criterion::StdRatio(r), l.std_exceed_prob_or_default()));
        }
        if let Some(s) = l.std_max_n {
            list.push((Criterion::StdAbs(s), l.std_exceed_prob_or_default()));
        }
        if let (Some(x), Some(p)) = (l.max_force_n, l.max_exceed_prob) {
            list.push((Criterion::Max(x), p));
        }
        if let (Some(x), Some(p)) = (l.min_force_n, l.min_exceed_prob) {
            list.push((Criterion::Min(x), p));
        }
        Self {
            list,
            filtered: l.indicators == JudgedIndicators::Filtered,
            confidence: l.confidence,
            k_tolerance: l.k_tolerance,
            loss_sigma_star: None,
        }
    }

    /// The judged (mean, std, max, min) [N] of `ind`: raw or filtered as the study says.
    pub fn judged(&self, ind: &Indicators) -> (f64, f64, f64, f64) {
        ind.judged(self.filtered)
    }

    /// Failing count of every criterion (in the order of `list`) over sections with window
    /// indicators `inds`.
    pub fn failing<'a>(&self, inds: impl Iterator<Item = &'a Indicators> + Clone) -> Vec<u64> {
        self.list
            .iter()
            .map(|&(c, _)| inds.clone().filter(|i| self.fails(c, i)).count() as u64)
            .collect()
    }

    /// Signed margin [N] of criterion `c` at window indicators `ind`: positive where `fails` is
    /// true (max / min: also 0 at the level), negative or 0 where it passes, continuous in the
    /// offsets while contact holds. Contact loss: minus the raw window min force. A section
    /// that loses contact in the window has a margin of at least [`LOST_MARGIN_N`].
    pub fn margin(&self, c: Criterion, ind: &Indicators) -> f64 {
        let (mean, std, max, min) = self.judged(ind);
        let m = match c {
            Criterion::Loss => -ind.min,
            Criterion::StdAbs(s) => std - s,
            Criterion::StdRatio(r) => std - r * mean,
            Criterion::Max(x) => max - x,
            Criterion::Min(x) => x - min,
        };
        if ind.contact_loss {
            m.max(LOST_MARGIN_N)
        } else {
            m
        }
    }

    /// Whether a section with window indicators `ind` fails criterion `c`. A section that loses
    /// contact in the window fails every criterion.
    pub fn fails(&self, c: Criterion, ind: &Indicators) -> bool {
        if ind.contact_loss {
            return true;
        }
        let (mean, std, max, min) = self.judged(ind);
        match c {
            Criterion::Loss => false,
            Criterion::StdAbs(s) => std > s,
            Criterion::StdRatio(r) => std > r * mean,
            Criterion::Max(x) => max >= x,
            Criterion::Min(x) => min <= x,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ind(mean: f64, std: f64, max: f64, min: f64, lost: bool) -> Indicators {
        Indicators {
            max,
            min,
            mean,
            std,
            filtered_max: max,
            filtered_min: min,
            filtered_mean: mean,
            filtered_std: std,
            stat_max: mean + 3.0 * std,
            stat_min: mean - 3.0 * std,
            contact_loss: lost,
            loss_time_fraction: if lost { 0.01 } else { 0.0 },
            loss_any: lost,
            first_loss_x_m: None,
        }
    }

    /// The root finder's margin has the sign of `fails` for every criterion, on both sides of
    /// each limit and with contact lost.
    #[test]
    fn margin_sign_matches_fails() {
        let criteria = Criteria {
            list: vec![
                (Criterion::Loss, 0.01),
                (Criterion::StdRatio(0.3), 0.05),
                (Criterion::StdAbs(20.0), 0.05),
                (Criterion::Max(200.0), 0.05),
                (Criterion::Min(20.0), 0.05),
            ],
            filtered: false,
            confidence: 0.95,
            k_tolerance: 3.0,
            loss_sigma_star: None,
        };
        let cases = [
            ind(100.0, 10.0, 150.0, 40.0, false), // passes all
            ind(100.0, 31.0, 150.0, 40.0, false), // std ratio
            ind(100.0, 25.0, 250.0, 10.0, false), // std abs, max, min
            ind(100.0, 10.0, 150.0, 0.0, true),   // lost: fails all
        ];
        for i in &cases {
            for &(c, _) in &criteria.list {
                let m = criteria.margin(c, i);
                assert_eq!(m > 0.0, criteria.fails(c, i), "{c:?} at {i:?}: margin {m}");
            }
        }
        assert!(criteria.margin(Criterion::Loss, &cases[3]) >= LOST_MARGIN_N);
        // continuous approach to a loss: the margin is minus the window min force
        assert_eq!(criteria.margin(Criterion::Loss, &cases[0]), -40.0);
    }
}
