//! Study-file table `[spans]`: which layouts and operating parameters a span study runs, the
//! constants of the layout rule, and the optional refinement of the optimum.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::model::{ModelError, invalid};

/// Values of one parameter: one number, a list, or an inclusive range `{ from, to, step }`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Values {
    /// One value.
    One(f64),
    /// Explicit values, in the order given (at least one).
    List(Vec<f64>),
    /// `from, from + step, …` up to `to` inclusive (within 1e-9 of a step).
    Range(RangeSpec),
}

/// An inclusive range of values.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RangeSpec {
    /// First value, finite.
    pub from: f64,
    /// Last value, ≥ `from`.
    pub to: f64,
    /// Increment, > 0.
    pub step: f64,
}

/// Most values a range may expand to (a guard against a step typed in the wrong unit).
pub const MAX_RANGE_VALUES: usize = 10_000;

impl Values {
    /// The values, checked: finite, a list not empty, a range not inverted and with step > 0.
    /// Errors name `key` (e.g. `spans.span_m.step`).
    pub fn expand(&self, key: &str) -> Result<Vec<f64>, ModelError> {
        let v = match self {
            Values::One(x) => vec![*x],
            Values::List(v) => {
                if v.is_empty() {
                    return Err(invalid(key, "[]", "needs at least one value"));
                }
                v.clone()
            }
            Values::Range(r) => {
                for (k, x) in [("from", r.from), ("to", r.to), ("step", r.step)] {
                    if !x.is_finite() {
                        return Err(invalid(&format!("{key}.{k}"), x, "must be finite"));
                    }
                }
                if r.step <= 0.0 {
                    return Err(invalid(&format!("{key}.step"), r.step, "must be > 0"));
                }
                if r.to < r.from {
                    return Err(invalid(
                        &format!("{key}.to"),
                        r.to,
                        &format!("is below from = {}: the range is inverted (empty)", r.from),
                    ));
                }
                let n = ((r.to - r.from) / r.step + 1e-9).floor() as usize + 1;
                if n > MAX_RANGE_VALUES {
                    return Err(invalid(
                        &format!("{key}.step"),
                        r.step,
                        &format!("gives {n} values, more than {MAX_RANGE_VALUES}"),
                    ));
                }
                // from + i·step, the last one snapped to `to` where it lands within a
                // millionth of a step of it (so 1e-4 + 2·1e-4 is 3e-4, not 3.0000000000000003e-4)
                (0..n)
                    .map(|i| {
                        let x = r.from + r.step * i as f64;
                        if (x - r.to).abs() <= 1e-6 * r.step {
                            r.to
                        } else {
                            x
                        }
                    })
                    .collect()
            }
        };
        for (i, x) in v.iter().enumerate() {
            if !x.is_finite() {
                let k = match self {
                    Values::List(_) => format!("{key}[{i}]"),
                    _ => key.to_string(),
                };
                return Err(invalid(&k, x, "must be finite"));
            }
        }
        Ok(v)
    }
}

/// What the optimum refinement minimises or maximises.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Objective {
    /// Maximise σ*, the largest admissible σ of the support errors (a layout without an
    /// admissible σ counts as σ* = 0).
    SigmaStar,
    /// Minimise the nominal window std of the contact force (raw or filtered as `[limits]`
    /// judges it).
    NominalStd,
}

impl Objective {
    /// The study-file spelling.
    pub fn as_str(&self) -> &'static str {
        match self {
            Objective::SigmaStar => "sigma-star",
            Objective::NominalStd => "nominal-std",
        }
    }
}

/// The one-dimensional minimiser of the refinement (argmin).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum OptMethod {
    /// Brent's method (parabolic interpolation with golden-section safeguard).
    Brent,
    /// Golden-section search.
    GoldenSection,
}

/// Refinement of the best grid point (study-file table `[spans.optimise]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OptimiseSettings {
    /// Parameter refined: `span_m`, `speed_kmh` or a dotted key of `[spans.parameters]`; it must
    /// take at least two grid values. Default `span_m`.
    pub parameter: String,
    /// Objective. Default `sigma-star`.
    pub objective: Objective,
    /// Range the optimum must lie in, [lo, hi] in the parameter's unit (m for `span_m`),
    /// lo < hi. Grid points outside it are not candidates. Default: the whole grid.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub range: Option<[f64; 2]>,
    /// Minimiser. Default `brent`.
    pub method: OptMethod,
    /// Absolute tolerance on the parameter, in its unit, > 0. Default 0.02 (2 cm of span).
    pub tolerance: f64,
    /// Most objective evaluations of the refinement (each one a whole layout: model, surrogate,
    /// σ*), 2..=50. Default 8.
    pub max_evaluations: usize,
}

impl Default for OptimiseSettings {
    fn default() -> Self {
        Self {
            parameter: "span_m".into(),
            objective: Objective::SigmaStar,
            range: None,
            method: OptMethod::Brent,
            tolerance: 0.02,
            max_evaluations: 8,
        }
    }
}

/// What a span study varies (study-file table `[spans]`). The grid is the product of `span_m`,
/// `speed_kmh` and every `parameters` entry (in that order, the parameters by key); `cases`
/// follow it. Every layout is generated by the layout rule (`layout::rule`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SpansSettings {
    /// Regular span lengths L [m], each > the longest end span and ≤ `regular_length_m`.
    /// Default: the study's `section.regular_span_m`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub span_m: Option<Values>,
    /// Speeds [km/h], each in (0, 600]. Default: the study's `run.speed_kmh`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub speed_kmh: Option<Values>,
    /// Further numeric study keys by dotted path (`"damping.beta_s"`,
    /// `"pantograph.stiffness_n_per_m[0]"`), each with its values. Keys the layout rule sets
    /// (section layout, window, start, speed) are not allowed. Default: none.
    pub parameters: BTreeMap<String, Values>,
    /// Explicit cases after the grid: each a table of `span_m`, `speed_kmh` and dotted keys with
    /// one value each; what a case leaves out takes the study's value. Default: none.
    pub cases: Vec<BTreeMap<String, f64>>,
    /// Length covered by the regular spans of the paper section [m], > 0: a layout has
    /// round(regular_length_m / L) regular spans. Default 344 (43 × 8 m).
    pub regular_length_m: f64,
    /// Length of the evaluation window [m], > 0: the window is the central
    /// round(window_length_m / L) regular spans. Default 200 (25 × 8 m).
    pub window_length_m: f64,
    /// The σ of the support height errors the installers achieve [mm] (one value or a list,
    /// each > 0): the design chart gives, for every span of the study, the highest speed at which
    /// σ* ≥ this σ, and for every speed the admissible spans. Optional: no chart without it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub achievable_sigma_mm: Option<Values>,
    /// Refinement of the optimum over one parameter (optional).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub optimise: Option<OptimiseSettings>,
}

impl Default for SpansSettings {
    fn default() -> Self {
        Self {
            span_m: None,
            speed_kmh: None,
            parameters: BTreeMap::new(),
            cases: Vec::new(),
            regular_length_m: 344.0,
            window_length_m: 200.0,
            achievable_sigma_mm: None,
            optimise: None,
        }
    }
}

fn positive(key: &str, v: f64) -> Result<(), ModelError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(invalid(key, v, "must be a finite number > 0"))
    }
}

impl SpansSettings {
    /// Checks the ranges that need no study (values, ranges, speeds, the optimisation); the
    /// layout rule checks the rest when it builds each layout. Errors name the key.
    pub fn validate(&self) -> Result<(), ModelError> {
        positive("spans.regular_length_m", self.regular_length_m)?;
        positive("spans.window_length_m", self.window_length_m)?;
        if self.window_length_m > self.regular_length_m {
            return Err(invalid(
                "spans.window_length_m",
                self.window_length_m,
                "must not exceed spans.regular_length_m",
            ));
        }
        if let Some(v) = &self.span_m {
            let l = v.expand("spans.span_m")?;
            for (i, &x) in l.iter().enumerate() {
                positive(&indexed("spans.span_m", v, i), x)?;
            }
        }
        if let Some(v) = &self.speed_kmh {
            let s = v.expand("spans.speed_kmh")?;
            for (i, &x) in s.iter().enumerate() {
                check_speed(&indexed("spans.speed_kmh", v, i), x)?;
            }
        }
        for (k, v) in &self.parameters {
            v.expand(&format!("spans.parameters.\"{k}\""))?;
        }
        for (i, c) in self.cases.iter().enumerate() {
            if c.is_empty() {
                return Err(invalid(
                    &format!("spans.cases[{i}]"),
                    "{}",
                    "needs at least one value",
                ));
            }
            for (k, &v) in c {
                let key = format!("spans.cases[{i}].{k}");
                if !v.is_finite() {
                    return Err(invalid(&key, v, "must be finite"));
                }
                match k.as_str() {
                    "span_m" => positive(&key, v)?,
                    "speed_kmh" => check_speed(&key, v)?,
                    _ => {}
                }
            }
        }
        if let Some(v) = &self.achievable_sigma_mm {
            let x = v.expand("spans.achievable_sigma_mm")?;
            for (i, &s) in x.iter().enumerate() {
                positive(&indexed("spans.achievable_sigma_mm", v, i), s)?;
            }
        }
        if let Some(o) = &self.optimise {
            o.validate()?;
        }
        Ok(())
    }

    /// The achievable σ values of the design chart [m], ascending and distinct (empty without
    /// `achievable_sigma_mm`). Call after [`SpansSettings::validate`].
    pub fn achievable_sigma(&self) -> Vec<f64> {
        let mut x: Vec<f64> = match &self.achievable_sigma_mm {
            Some(v) => v.expand("spans.achievable_sigma_mm").unwrap_or_default(),
            None => Vec::new(),
        };
        x.sort_by(f64::total_cmp);
        x.dedup();
        x.into_iter().map(|s| s * 1e-3).collect()
    }
}

fn indexed(key: &str, v: &Values, i: usize) -> String {
    match v {
        Values::List(_) => format!("{key}[{i}]"),
        _ => key.to_string(),
    }
}

fn check_speed(key: &str, v: f64) -> Result<(), ModelError> {
    if !(v.is_finite() && v > 0.0 && v <= 600.0) {
        return Err(invalid(key, v, "must be a speed in (0, 600] km/h"));
    }
    Ok(())
}

impl OptimiseSettings {
    /// Checks every field, naming the first offending key.
    pub fn validate(&self) -> Result<(), ModelError> {
        if self.parameter.is_empty() {
            return Err(invalid(
                "spans.optimise.parameter",
                "\"\"",
                "must name a parameter of the grid",
            ));
        }
        if let Some([lo, hi]) = self.range {
            if !(lo.is_finite() && hi.is_finite()) {
                return Err(invalid(
                    "spans.optimise.range",
                    format!("[{lo}, {hi}]"),
                    "must be finite",
                ));
            }
            if hi <= lo {
                return Err(invalid(
                    "spans.optimise.range",
                    format!("[{lo}, {hi}]"),
                    "must be [lo, hi] with lo < hi (the range is inverted or empty)",
                ));
            }
        }
        positive("spans.optimise.tolerance", self.tolerance)?;
        if !(2..=50).contains(&self.max_evaluations) {
            return Err(invalid(
                "spans.optimise.max_evaluations",
                self.max_evaluations,
                "must be 2..=50",
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn range_expands_inclusively() {
        let r = Values::Range(RangeSpec {
            from: 6.0,
            to: 10.0,
            step: 0.5,
        });
        let v = r.expand("k").unwrap();
        assert_eq!(v.len(), 9);
        assert_eq!(v[0], 6.0);
        assert_eq!(v[8], 10.0);
    }

    /// Regression (review of issue 8): 1e-4 + 2·1e-4 overshot to 3.0000000000000003e-4, so the
    /// last grid point fell outside an optimisation range ending at 3e-4.
    #[test]
    fn regression_range_end_lands_on_to() {
        let r = Values::Range(RangeSpec {
            from: 1e-4,
            to: 3e-4,
            step: 1e-4,
        });
        let v = r.expand("k").unwrap();
        assert_eq!(v, vec![1e-4, 2e-4, 3e-4]);
    }

    #[test]
    fn bad_ranges_are_named() {
        let r = |from, to, step| Values::Range(RangeSpec { from, to, step });
        let e = r(6.0, 10.0, 0.0).expand("spans.span_m").unwrap_err();
        assert!(e.to_string().contains("spans.span_m.step"), "{e}");
        let e = r(10.0, 6.0, 0.5).expand("spans.span_m").unwrap_err();
        assert!(e.to_string().contains("spans.span_m.to"), "{e}");
        let e = Values::List(vec![]).expand("spans.span_m").unwrap_err();
        assert!(e.to_string().contains("spans.span_m"), "{e}");
    }
}
