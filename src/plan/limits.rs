//! The section-level limits of a study's `[limits]` (what one section must meet, without the
//! exceedance probabilities of the tolerance design), judged on one section's indicators.

use serde::Serialize;

use crate::sim::Indicators;
use crate::study::{JudgedIndicators, LimitSettings};

/// The window std limit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum StdLimit {
    /// std ≤ this [N] (`limits.std_max_n`).
    Abs(f64),
    /// std ≤ this ratio × the window mean force (`limits.std_max_ratio`).
    Ratio(f64),
}

/// What one section must meet.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SectionLimits {
    /// Window std limit, if any.
    pub std: Option<StdLimit>,
    /// Window max force < this [N], if any.
    pub max_force_n: Option<f64>,
    /// Window min force > this [N], if any. Contact loss (raw min force ≤ 0 N) always fails.
    pub min_force_n: Option<f64>,
    /// Whether std, max and min judge the filtered force (contact loss always the raw one).
    pub filtered: bool,
}

impl SectionLimits {
    /// The section-level part of validated `[limits]`.
    pub fn from_study(l: &LimitSettings) -> Self {
        Self {
            std: l
                .std_max_ratio
                .map(StdLimit::Ratio)
                .or(l.std_max_n.map(StdLimit::Abs)),
            max_force_n: l.max_force_n,
            min_force_n: l.min_force_n,
            filtered: l.indicators == JudgedIndicators::Filtered,
        }
    }

    /// Whether the study sets a section limit (std, max or min force). Without one, `simulate`
    /// judges nothing: contact loss alone is judged by `asbuilt` only.
    pub fn any(&self) -> bool {
        self.std.is_some() || self.max_force_n.is_some() || self.min_force_n.is_some()
    }

    /// Each limit judged on `ind`: contact loss first, then std, max, min as the study has them.
    pub fn check(&self, ind: &Indicators) -> Vec<LimitCheck> {
        let f = if self.filtered { "filtered " } else { "" };
        let (mean, std, max, min) = ind.judged(self.filtered);
        let mut out = vec![LimitCheck::lower(
            "loss",
            "limits (contact loss)",
            "raw window min force > 0 N (no contact loss)".into(),
            ind.min,
            0.0,
        )];
        match self.std {
            Some(StdLimit::Abs(s)) => out.push(LimitCheck::upper(
                "std",
                "limits.std_max_n",
                format!("{f}window std ≤ {s} N"),
                std,
                s,
                true,
            )),
            Some(StdLimit::Ratio(r)) => out.push(LimitCheck::upper(
                "std",
                "limits.std_max_ratio",
                format!("{f}window std ≤ {r} × {f}window mean force ({mean:.3} N)"),
                std,
                r * mean,
                true,
            )),
            None => {}
        }
        if let Some(x) = self.max_force_n {
            out.push(LimitCheck::upper(
                "max",
                "limits.max_force_n",
                format!("{f}window max force < {x} N"),
                max,
                x,
                false,
            ));
        }
        if let Some(x) = self.min_force_n {
            out.push(LimitCheck::lower(
                "min",
                "limits.min_force_n",
                format!("{f}window min force > {x} N"),
                min,
                x,
            ));
        }
        out
    }
}

/// One limit judged on one section.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LimitCheck {
    /// Short name: `loss`, `std`, `max`, `min`.
    pub name: &'static str,
    /// The study key the limit comes from.
    pub key: &'static str,
    /// The limit in words, with its unit.
    pub describe: String,
    /// The section's value [N].
    pub value: f64,
    /// The limit [N] (for the std ratio: ratio × the section's mean force).
    pub limit: f64,
    /// How far the value is inside the limit [N]: positive passes, ≤ 0 fails (std: 0 passes).
    pub margin: f64,
    /// Whether the section meets the limit.
    pub pass: bool,
}

impl LimitCheck {
    fn upper(
        name: &'static str,
        key: &'static str,
        describe: String,
        value: f64,
        limit: f64,
        inclusive: bool,
    ) -> Self {
        let margin = limit - value;
        Self {
            name,
            key,
            describe,
            value,
            limit,
            margin,
            pass: if inclusive {
                margin >= 0.0
            } else {
                margin > 0.0
            },
        }
    }
    fn lower(
        name: &'static str,
        key: &'static str,
        describe: String,
        value: f64,
        limit: f64,
    ) -> Self {
        let margin = value - limit;
        Self {
            name,
            key,
            describe,
            value,
            limit,
            margin,
            pass: margin > 0.0,
        }
    }
}

/// The least margin [N] a plan keeps from any limit: far above clarabel's tolerance on forces
/// of ~100 N (1e-8 relative, ~1e-6 N), far below anything a force limit resolves.
pub const MIN_MARGIN_N: f64 = 1e-3;

/// The margins [N] a plan keeps from each limit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
pub struct Margins {
    /// Raw force stays ≥ this at every record that decides contact [N], > 0.
    pub loss_n: f64,
    /// Below the std limit [N].
    pub std_n: f64,
    /// Below `max_force_n` [N].
    pub max_n: f64,
    /// Above `min_force_n` [N].
    pub min_n: f64,
}

impl Margins {
    /// `margin_n` for every limit, or (None) 5 % of each limit's value: of the std limit at the
    /// nominal section (`nominal`: its indicators), of `max_force_n`, of `min_force_n`, and for
    /// contact loss of the nominal window mean force. Every margin of a limit the study has is
    /// at least [`MIN_MARGIN_N`], so that the corrected section keeps contact and meets every
    /// limit whatever `margin_n` says (a plan on the limit itself would pass or fail by
    /// clarabel's round-off).
    pub fn new(limits: &SectionLimits, margin_n: Option<f64>, nominal: &Indicators) -> Self {
        const SHARE: f64 = 0.05;
        let mean = if limits.filtered {
            nominal.filtered_mean
        } else {
            nominal.mean
        };
        let of = |x: f64| margin_n.unwrap_or(SHARE * x.abs()).max(MIN_MARGIN_N);
        Self {
            loss_n: of(nominal.mean),
            std_n: match limits.std {
                Some(StdLimit::Abs(s)) => of(s),
                Some(StdLimit::Ratio(r)) => of(r * mean),
                None => 0.0,
            },
            max_n: limits.max_force_n.map_or(0.0, of),
            min_n: limits.min_force_n.map_or(0.0, of),
        }
    }
}
