//! Plausibility warnings of a valid study (issue 20, item 5): values the tool accepts but a user
//! may well have misread — a speed typed in m/s, a study without a std limit, flanges dropped by
//! `flange_min_span_m`. Pure: the commands print them (`warning: …` on stderr, also with
//! `--quiet`) and go on.

use crate::model::Section;
use crate::units::short;

use super::Study;

/// Slowest speed that draws no warning [km/h].
pub const SLOW_KMH: f64 = 20.0;

/// Fastest speed that draws no warning [km/h].
pub const FAST_KMH: f64 = 400.0;

impl Study {
    /// The plausibility warnings of this (validated) study, each one sentence naming its key;
    /// empty for the bundled studies.
    pub fn warnings(&self) -> Vec<String> {
        let mut w = self.speed_warnings();
        if self.limits.std_max_ratio.is_none() && self.limits.std_max_n.is_none() {
            let judged = if self.limits.max_force_n.is_some() || self.limits.min_force_n.is_some() {
                "only contact loss and the force limits are judged"
            } else {
                "only contact loss is judged"
            };
            w.push(format!(
                "[limits] sets no std limit (std_max_ratio or std_max_n): {judged}"
            ));
        }
        w.extend(self.flange_warning());
        w
    }

    /// Each speed of the study outside [`SLOW_KMH`] … [`FAST_KMH`]: `run.speed_kmh` (unless
    /// `[spans]` gives its own speeds), every `[spans] speed_kmh` and every case's.
    fn speed_warnings(&self) -> Vec<String> {
        let mut speeds = Vec::new();
        match self.spans.as_ref() {
            Some(s) => {
                match s.speed_kmh.as_ref().and_then(|v| v.expand("").ok()) {
                    Some(v) => speeds.extend(v.into_iter().map(|x| ("spans.speed_kmh".into(), x))),
                    None => speeds.push(("run.speed_kmh".to_string(), self.run.speed_kmh)),
                }
                for (i, c) in s.cases.iter().enumerate() {
                    if let Some(&x) = c.get("speed_kmh") {
                        speeds.push((format!("spans.cases[{i}].speed_kmh"), x));
                    }
                }
            }
            None => speeds.push(("run.speed_kmh".to_string(), self.run.speed_kmh)),
        }
        speeds
            .into_iter()
            .filter(|(_, v)| !(SLOW_KMH..=FAST_KMH).contains(v))
            .map(|(k, v)| {
                format!(
                    "{k} = {} km/h is outside {SLOW_KMH} … {FAST_KMH} km/h: speeds are in km/h \
                     ({} km/h is {} m/s)",
                    short(v),
                    short(v),
                    short((v / 3.6 * 1e3).round() / 1e3)
                )
            })
            .collect()
    }

    /// Regular spans shorter than `flange_min_span_m` carry no flange; with `spans_m`, a section
    /// without any flange. None for a span study (its rule puts a flange in every regular span).
    fn flange_warning(&self) -> Option<String> {
        let s = &self.section;
        if self.spans.is_some() {
            return None;
        }
        let flanges = Section::new(s).map_or(0, |sec| sec.flange_x.len());
        match &s.spans_m {
            None if s.regular_span_m < s.flange_min_span_m => Some(format!(
                "section.regular_span_m = {} m is shorter than section.flange_min_span_m = {} m: \
                 the regular spans carry no flange ({flanges} flanges in the section)",
                short(s.regular_span_m),
                short(s.flange_min_span_m)
            )),
            Some(_) if flanges == 0 => Some(format!(
                "no span of section.spans_m reaches section.flange_min_span_m = {} m: the \
                 section carries no flange",
                short(s.flange_min_span_m)
            )),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // What: the paper study draws no warning. Goal: empty (the bundled studies stay quiet).
    #[test]
    fn paper_study_draws_no_warning() {
        let mut s = Study::default();
        s.limits.std_max_ratio = Some(0.3);
        assert_eq!(s.warnings(), Vec::<String>::new());
    }

    // What: issue 20, row 11. Setup: the default study (no std limit) at 7 m regular spans and
    // 10 km/h. Goal: three warnings naming their keys, the flange count 0.
    #[test]
    fn slow_speed_no_std_limit_and_dropped_flanges_are_warned() {
        let mut s = Study::default();
        s.section.regular_span_m = 7.0;
        s.run.speed_kmh = 10.0;
        let w = s.warnings();
        assert_eq!(w.len(), 3, "{w:?}");
        assert!(w[0].starts_with("run.speed_kmh = 10 km/h") && w[0].contains("2.778 m/s"));
        assert!(w[1].contains("only contact loss is judged"), "{}", w[1]);
        assert!(w[2].contains("(0 flanges in the section)"), "{}", w[2]);
    }
}
