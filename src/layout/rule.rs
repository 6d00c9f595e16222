//! The layout rule of the paper section, and the cases of a span study.
//!
//! A layout with regular span L [m] has: the study's end spans (1, 3, 5 m) at both ends, mirrored;
//! N = round(`regular_length_m` / L) regular spans of length L (344 m: 43 at 8 m); one flange
//! `section.flange_offset_m` after the first support of every regular span and none in the end
//! spans; the window over the central W = round(`window_length_m` / L) regular spans (200 m: 25 at
//! 8 m), shifted by one span towards the start when N − W is odd; the static-contact start at the
//! first regular support; the end supports `section.end_height_offset_mm` (20 mm) high; errors on
//! every interior support. L = 8 m gives the paper section.

use serde::Serialize;

use crate::model::{ModelError, Section, invalid};
use crate::study::Study;
use crate::study::spans::{SpansSettings, Values};
use crate::units::short;

/// Keys a span study may not set through `parameters` or `cases`: the layout rule owns them.
pub const RULE_KEYS: &[&str] = &[
    "name",
    "section.spans_m",
    "section.regular_span_m",
    "section.supports",
    "section.flange_min_span_m",
    "window.spans",
    "window.start_m",
    "window.end_m",
    "run.x_start_m",
    "run.speed_kmh",
    "errors.sigma_mm",
];

/// One point of a span study: a regular span, a speed, further study keys.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Case {
    /// Regular span L [m].
    pub span_m: f64,
    /// Speed [km/h].
    pub speed_kmh: f64,
    /// Further study keys (dotted path, value), in the order of the grid.
    pub set: Vec<(String, f64)>,
    /// Holds (regular spans, window spans) fixed instead of rounding from L (the optimum
    /// refinement, so the objective is continuous in L).
    pub fixed_counts: Option<(usize, usize)>,
    /// Where the case comes from, for messages: `spans.span_m`, `spans.cases[2]`, …
    #[serde(skip)]
    pub origin: String,
    /// The study key of the span value, for messages, when it is an element of a list
    /// (`spans.span_m[1]`); None otherwise (and once the span is changed by [`Case::with`]).
    #[serde(skip)]
    pub span_key: Option<String>,
}

impl Case {
    /// The case in words for messages: `span_m = 8 m, speed_kmh = 130 km/h, key = v (origin)`.
    pub fn describe(&self) -> String {
        let mut s = format!(
            "span_m = {} m, speed_kmh = {} km/h",
            short(self.span_m),
            short(self.speed_kmh)
        );
        for (k, v) in &self.set {
            s.push_str(&format!(", {k} = {}", short(*v)));
        }
        format!("{s} ({})", self.origin)
    }

    /// Whether the case is a grid point (not one of `spans.cases`).
    pub fn is_grid(&self) -> bool {
        self.origin == "spans.span_m"
    }

    /// The value of a parameter of the case (`span_m`, `speed_kmh` or a dotted key).
    pub fn get(&self, parameter: &str) -> Option<f64> {
        match parameter {
            "span_m" => Some(self.span_m),
            "speed_kmh" => Some(self.speed_kmh),
            k => self.set.iter().find(|(n, _)| n == k).map(|(_, v)| *v),
        }
    }

    /// The case with one parameter changed.
    pub fn with(&self, parameter: &str, v: f64) -> Case {
        let mut c = self.clone();
        match parameter {
            "span_m" => {
                c.span_m = v;
                c.span_key = None;
            }
            "speed_kmh" => c.speed_kmh = v,
            k => {
                if let Some(e) = c.set.iter_mut().find(|(n, _)| n == k) {
                    e.1 = v;
                } else {
                    c.set.push((k.to_string(), v));
                }
            }
        }
        c
    }
}

/// The section a case generates, in numbers.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Layout {
    /// Regular span L [m].
    pub span_m: f64,
    /// Regular spans N.
    pub regular_spans: usize,
    /// Regular spans in the window W.
    pub window_spans: usize,
    /// Supports, both end supports included.
    pub n_supports: usize,
    /// Flanges.
    pub n_flanges: usize,
    /// Section length [m].
    pub section_m: f64,
    /// Window [m].
    pub window_m: (f64, f64),
    /// Static-contact start [m].
    pub x_start_m: f64,
}

impl Layout {
    /// Supports per kilometre of line with these regular spans (1000 m / L): the count a line
    /// of this span needs, the end spans of one section left out.
    pub fn supports_per_km(&self) -> f64 {
        1000.0 / self.span_m
    }
}

/// Every case of a span study, grid first, then the explicit cases. `base` gives the values a
/// case leaves out.
pub fn cases(base: &Study, spans: &SpansSettings) -> Result<Vec<Case>, ModelError> {
    spans.validate()?;
    let mut out = Vec::new();
    let grid_given =
        spans.span_m.is_some() || spans.speed_kmh.is_some() || !spans.parameters.is_empty();
    if grid_given || spans.cases.is_empty() {
        let ls = match &spans.span_m {
            Some(v) => v.expand("spans.span_m")?,
            None => vec![base.section.regular_span_m],
        };
        let vs = match &spans.speed_kmh {
            Some(v) => v.expand("spans.speed_kmh")?,
            None => vec![base.run.speed_kmh],
        };
        let mut params: Vec<(String, Vec<f64>)> = Vec::new();
        for (k, v) in &spans.parameters {
            let key = format!("spans.parameters.\"{k}\"");
            check_settable(&key, k, &["span_m", "speed_kmh"])?;
            params.push((k.clone(), v.expand(&key)?));
        }
        let combos: usize = params.iter().map(|(_, v)| v.len()).product();
        let listed = matches!(spans.span_m, Some(Values::List(_)));
        for (i, &l) in ls.iter().enumerate() {
            for &v in &vs {
                for k in 0..combos {
                    // mixed-radix digits of k, the last parameter fastest
                    let mut rest = k;
                    let mut set = vec![(String::new(), 0.0); params.len()];
                    for (j, (name, vals)) in params.iter().enumerate().rev() {
                        set[j] = (name.clone(), vals[rest % vals.len()]);
                        rest /= vals.len();
                    }
                    out.push(Case {
                        span_m: l,
                        speed_kmh: v,
                        set,
                        fixed_counts: None,
                        origin: "spans.span_m".into(),
                        span_key: listed.then(|| format!("spans.span_m[{i}]")),
                    });
                }
            }
        }
    }
    for (i, c) in spans.cases.iter().enumerate() {
        let origin = format!("spans.cases[{i}]");
        let mut case = Case {
            span_m: base.section.regular_span_m,
            speed_kmh: base.run.speed_kmh,
            set: Vec::new(),
            fixed_counts: None,
            origin: origin.clone(),
            span_key: None,
        };
        for (k, &v) in c {
            match k.as_str() {
                "span_m" => case.span_m = v,
                "speed_kmh" => case.speed_kmh = v,
                _ => {
                    check_settable(&format!("{origin}.\"{k}\""), k, &[])?;
                    case.set.push((k.clone(), v));
                }
            }
        }
        out.push(case);
    }
    Ok(out)
}

fn check_settable(key: &str, k: &str, reserved: &[&str]) -> Result<(), ModelError> {
    let owned = RULE_KEYS
        .iter()
        .any(|r| k == *r || k.starts_with(&format!("{r}[")))
        || k.starts_with("spans")
        || reserved.contains(&k);
    if owned {
        return Err(invalid(
            key,
            k,
            "is set by the layout rule or by span_m / speed_kmh: vary span_m or speed_kmh instead",
        ));
    }
    Ok(())
}

/// Sets the numeric study key `path` (dotted, with `[i]` for an array element) to `v` in the
/// TOML form of a study. Errors name `key` when the path is not a numeric key of the study.
fn set_path(doc: &mut toml::Value, path: &str, v: f64, key: &str) -> Result<(), ModelError> {
    let not_numeric = || {
        invalid(
            key,
            path,
            "is not a numeric key of the study (write it as in study.resolved.toml, e.g. \
             damping.beta_s or pantograph.stiffness_n_per_m[0])",
        )
    };
    let mut cur = doc;
    for part in path.split('.') {
        let (name, index) = match part.split_once('[') {
            Some((n, rest)) => {
                let i: usize = rest
                    .strip_suffix(']')
                    .and_then(|s| s.parse().ok())
                    .ok_or_else(not_numeric)?;
                (n, Some(i))
            }
            None => (part, None),
        };
        cur = cur
            .as_table_mut()
            .and_then(|t| t.get_mut(name))
            .ok_or_else(not_numeric)?;
        if let Some(i) = index {
            cur = cur
                .as_array_mut()
                .and_then(|a| a.get_mut(i))
                .ok_or_else(not_numeric)?;
        }
    }
    match cur {
        toml::Value::Float(_) => *cur = toml::Value::Float(v),
        toml::Value::Integer(_) => {
            if v.fract() != 0.0 || v.abs() > 9.0e15 {
                return Err(invalid(key, v, &format!("{path} takes an integer")));
            }
            *cur = toml::Value::Integer(v as i64);
        }
        _ => return Err(not_numeric()),
    }
    Ok(())
}

/// A study error of a generated layout, named by where its value comes from: a key the case
/// sets is named as written in `[spans]`, the speed as `spans.speed_kmh` (or the case's), any
/// other key keeps its name and says which layout it belongs to.
fn from_case(m: ModelError, case: &Case) -> ModelError {
    let ModelError::Invalid { key, value, why } = m else {
        return m;
    };
    let src = |k: &str| {
        if case.is_grid() {
            format!("spans.parameters.\"{k}\"")
        } else {
            format!("{}.\"{k}\"", case.origin)
        }
    };
    let key = if case.set.iter().any(|(k, _)| *k == key) {
        src(&key)
    } else if key == "run.speed_kmh" {
        if case.is_grid() {
            "spans.speed_kmh".into()
        } else {
            format!("{}.speed_kmh", case.origin)
        }
    } else {
        return ModelError::Invalid {
            key,
            value,
            why: format!("{why} (in the layout {})", case.describe()),
        };
    };
    ModelError::Invalid { key, value, why }
}

/// The study of one case: `base` with the case's keys set and the section, window, start and
/// speed of the layout rule. Errors name the `[spans]` key the case comes from.
pub fn layout_study(
    base: &Study,
    spans: &SpansSettings,
    case: &Case,
) -> Result<(Study, Layout), ModelError> {
    let mut study = base.clone();
    study.spans = None;
    if !case.set.is_empty() {
        let mut doc = toml::Value::try_from(&study).expect("a study serialises");
        for (k, v) in &case.set {
            let key = if case.is_grid() {
                format!("spans.parameters.\"{k}\"")
            } else {
                format!("{}.\"{k}\"", case.origin)
            };
            set_path(&mut doc, k, *v, &key)?;
        }
        study = doc.try_into().map_err(|e: toml::de::Error| {
            invalid(&case.origin, "", &format!("gives no valid study: {e}"))
        })?;
    }
    let key = if case.origin.starts_with("spans.cases") {
        format!("{}.span_m", case.origin)
    } else {
        case.span_key.clone().unwrap_or_else(|| case.origin.clone())
    };
    let l = case.span_m;
    if !(l.is_finite() && l > 0.0) {
        return Err(invalid(&key, l, "must be a finite span > 0 m"));
    }
    let sec = &study.section;
    if sec.spans_m.is_some() {
        return Err(invalid(
            "section.spans_m",
            "given",
            "a span study generates every layout by the layout rule: remove section.spans_m",
        ));
    }
    let longest_end = sec.end_spans_m.iter().copied().fold(0.0, f64::max);
    if l <= longest_end {
        return Err(invalid(
            &key,
            l,
            &format!(
                "must be longer than the longest end span ({longest_end} m): the rule puts a \
                 flange in every regular span and none in the end spans"
            ),
        ));
    }
    if sec.flange_offset_m >= l {
        return Err(invalid(
            &key,
            l,
            &format!(
                "must be longer than section.flange_offset_m = {} m",
                sec.flange_offset_m
            ),
        ));
    }
    let (n, w) = match case.fixed_counts {
        Some(c) => c,
        None => (
            (spans.regular_length_m / l).round() as usize,
            (spans.window_length_m / l).round() as usize,
        ),
    };
    if n == 0 || w == 0 {
        return Err(invalid(
            &key,
            l,
            &format!(
                "cannot fill the section: round({} m / L) = {n} regular spans and round({} m / \
                 L) = {w} window spans; each must be ≥ 1",
                spans.regular_length_m, spans.window_length_m
            ),
        ));
    }
    if w > n {
        return Err(invalid(
            &key,
            l,
            &format!("gives a window of {w} spans on {n} regular spans"),
        ));
    }
    let ends = sec.end_spans_m.len();
    study.section.regular_span_m = l;
    study.section.supports = n + 2 * ends + 1;
    study.section.flange_min_span_m = l;
    study.window.spans = w;
    study.window.start_m = None;
    study.window.end_m = None;
    study.run.x_start_m = None;
    study.run.speed_kmh = case.speed_kmh;
    study.validate().map_err(|e| match e {
        crate::study::StudyError::Invalid(m) => from_case(m, case),
        crate::study::StudyError::Parse(s) => invalid(&case.origin, "", &s),
    })?;
    let section = Section::new(&study.section).map_err(|m| from_case(m, case))?;
    let window = study
        .window
        .resolve(&section.support_x)
        .map_err(|m| from_case(m, case))?;
    // the window must be the central regular spans: (N + 2e − W) / 2 from the start
    if section.support_x[ends + (n - w) / 2] != window.0 {
        return Err(invalid(
            &key,
            l,
            &format!(
                "the generated window starts at {} m, not at the central regular spans ({} m): \
                 the layout rule is broken (a bug: please report it)",
                window.0,
                section.support_x[ends + (n - w) / 2]
            ),
        ));
    }
    let layout = Layout {
        span_m: l,
        regular_spans: n,
        window_spans: w,
        n_supports: section.supports(),
        n_flanges: section.flange_x.len(),
        section_m: section.length(),
        window_m: window,
        x_start_m: section.support_x[ends],
    };
    Ok((study, layout))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::spans::{RangeSpec, Values};

    #[test]
    fn grid_then_cases() {
        let s = SpansSettings {
            span_m: Some(Values::Range(RangeSpec {
                from: 6.0,
                to: 7.0,
                step: 0.5,
            })),
            speed_kmh: Some(Values::List(vec![100.0, 130.0])),
            parameters: [("damping.beta_s".to_string(), Values::List(vec![1e-4, 2e-4]))]
                .into_iter()
                .collect(),
            cases: vec![[("speed_kmh".to_string(), 90.0)].into_iter().collect()],
            ..Default::default()
        };
        let c = cases(&Study::default(), &s).unwrap();
        assert_eq!(c.len(), 3 * 2 * 2 + 1);
        assert_eq!(
            (c[0].span_m, c[0].speed_kmh, c[0].set[0].1),
            (6.0, 100.0, 1e-4)
        );
        assert_eq!(
            (c[1].span_m, c[1].speed_kmh, c[1].set[0].1),
            (6.0, 100.0, 2e-4)
        );
        assert_eq!((c[2].span_m, c[2].speed_kmh), (6.0, 130.0));
        assert_eq!((c[12].span_m, c[12].speed_kmh), (8.0, 90.0));
        let (st, lay) = layout_study(&Study::default(), &s, &c[1]).unwrap();
        assert_eq!(st.damping.beta_s, 2e-4);
        assert_eq!(lay.regular_spans, 57); // round(344 / 6)
        assert_eq!(lay.window_spans, 33); // round(200 / 6)
    }

    #[test]
    fn rule_keys_and_unknown_paths_are_named() {
        let c = Case {
            span_m: 8.0,
            speed_kmh: 130.0,
            set: vec![("damping.beta".into(), 1.0)],
            fixed_counts: None,
            origin: "spans.cases[0]".into(),
            span_key: None,
        };
        let e = layout_study(&Study::default(), &SpansSettings::default(), &c)
            .unwrap_err()
            .to_string();
        assert!(e.contains("spans.cases[0].\"damping.beta\""), "{e}");
        let s = SpansSettings {
            parameters: [("window.spans".to_string(), Values::One(3.0))]
                .into_iter()
                .collect(),
            ..Default::default()
        };
        let e = cases(&Study::default(), &s).unwrap_err().to_string();
        assert!(e.contains("window.spans"), "{e}");
    }
}
