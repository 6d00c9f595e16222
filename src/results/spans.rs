//! spans.json (every layout's σ* and the refined optimum), layouts.csv and candidates.csv.

use std::fmt::Write as _;

use serde::{Deserialize, Serialize};

use super::csv_format as fmt;
use super::{ResultHeader, Units, units};
use crate::layout::chart::{ChartEntry, Reach, SpeedSpans};
use crate::layout::{self, Candidate, Row, Source, SpanStudy};
use crate::study::spans::{Objective, OptMethod};

/// File names of a span study.
/// Units of spans.json's fields (field name → unit).
pub fn spans_units() -> Units {
    units(&[
        ("format_version", "-"),
        ("seed", "-"),
        ("samples", "-"),
        ("error_model", "-"),
        ("regular_length_m", "m"),
        ("window_length_m", "m"),
        ("span_m", "m"),
        ("speed_kmh", "km/h"),
        ("parameters", "the study key's unit (in its name)"),
        ("n_supports", "-"),
        ("regular_spans", "-"),
        ("window_spans", "-"),
        ("n_flanges", "-"),
        ("section_m", "m"),
        ("window_m", "m"),
        ("x_start_m", "m"),
        ("supports_per_km", "1/km"),
        ("static_sag_mm", "mm"),
        ("achievable_sigma_mm", "mm"),
        ("speeds_kmh", "km/h"),
        ("v_max_kmh", "km/h"),
        ("bracket_kmh", "km/h"),
        ("crossing_kmh", "km/h"),
        ("trials", "[km/h, mm]"),
        ("spans_m", "m"),
        ("admissible_m", "m"),
        ("chart_evaluations", "-"),
        ("chart_s", "s"),
        ("max", "N"),
        ("min", "N"),
        ("mean", "N"),
        ("std", "N"),
        ("sigma_star_mm", "mm"),
        ("tolerance_mm", "mm"),
        ("direct_samples", "-"),
        ("distinct_layouts", "-"),
        ("shared_elements", "-"),
        ("shared_filters", "-"),
        ("grid_best", "-"),
        ("fixed_counts", "-"),
        ("range", "the optimised parameter's unit"),
        ("bracket", "the optimised parameter's unit"),
        ("value", "the optimised parameter's unit"),
        ("evaluations", "-"),
        ("elapsed_s", "s"),
        ("layouts_s", "s"),
        ("refinement_s", "s"),
    ])
}

/// One layout in spans.json.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LayoutReport {
    /// Regular span [m].
    pub span_m: f64,
    /// Speed [km/h].
    pub speed_kmh: f64,
    /// Further study keys of the case (dotted path → value).
    pub parameters: std::collections::BTreeMap<String, f64>,
    /// Supports, end supports included.
    pub n_supports: usize,
    /// Regular spans.
    pub regular_spans: usize,
    /// Regular spans in the window.
    pub window_spans: usize,
    /// Flanges.
    pub n_flanges: usize,
    /// Section length [m].
    pub section_m: f64,
    /// Window [m].
    pub window_m: [f64; 2],
    /// Static-contact start [m].
    pub x_start_m: f64,
    /// Whether the counts were held fixed (refinement) instead of rounded from the span.
    pub counts_fixed: bool,
    /// Supports per km of line (1000 m / L).
    pub supports_per_km: f64,
    /// Largest static sag of the rail between adjacent supports from their chord [mm].
    pub static_sag_mm: f64,
    /// Judged nominal window indicators [N].
    pub nominal: layout::Nominal,
    /// Whether the nominal section loses contact in the window.
    pub nominal_contact_loss: bool,
    /// Largest admissible σ [mm] (null: no admissible σ, see `no_answer`).
    pub sigma_star_mm: Option<f64>,
    /// Tolerance to specify ±k·σ* [mm].
    pub tolerance_mm: Option<f64>,
    /// Study key of the binding limit.
    pub active_limit: Option<String>,
    /// Why no σ is admissible.
    pub no_answer: Option<String>,
    /// Samples whose thresholds needed direct simulation.
    pub direct_samples: usize,
    /// Wall time of this layout [s].
    pub elapsed_s: f64,
}

impl From<&Row> for LayoutReport {
    fn from(r: &Row) -> Self {
        let l = &r.layout;
        let o = &r.outcome;
        Self {
            span_m: r.case.span_m,
            speed_kmh: r.case.speed_kmh,
            parameters: r.case.set.iter().cloned().collect(),
            n_supports: l.n_supports,
            regular_spans: l.regular_spans,
            window_spans: l.window_spans,
            n_flanges: l.n_flanges,
            section_m: l.section_m,
            window_m: [l.window_m.0, l.window_m.1],
            x_start_m: l.x_start_m,
            counts_fixed: r.case.fixed_counts.is_some(),
            supports_per_km: l.supports_per_km(),
            static_sag_mm: o.static_sag_m * 1e3,
            nominal: o.nominal,
            nominal_contact_loss: o.nominal_contact_loss,
            sigma_star_mm: o.sigma_star_mm,
            tolerance_mm: o.tolerance_mm,
            active_limit: o.active_limit.clone(),
            no_answer: o.no_answer.clone(),
            direct_samples: o.direct_samples,
            elapsed_s: o.elapsed_s,
        }
    }
}

/// The optimum in spans.json.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BestReport {
    /// Parameter optimised.
    pub parameter: String,
    /// Objective.
    pub objective: Objective,
    /// argmin minimiser.
    pub method: OptMethod,
    /// Range searched.
    pub range: [f64; 2],
    /// Index of the best grid point in `layouts`.
    pub grid_best: usize,
    /// Bracket of the refinement.
    pub bracket: [f64; 2],
    /// (regular spans, window spans) held fixed in the bracket.
    pub fixed_counts: Option<(usize, usize)>,
    /// The best grid point lies at an end of its grid line.
    pub at_grid_edge: bool,
    /// Best parameter value.
    pub value: f64,
    /// Grid point or refinement.
    pub source: Source,
    /// Evaluations of the refinement.
    pub evaluations: usize,
    /// Why argmin stopped.
    pub termination: Option<String>,
    /// The best layout.
    pub layout: LayoutReport,
    /// The caveat of the refinement.
    pub note: String,
}

/// One line of the design chart in spans.json.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ChartEntryReport {
    /// The installers' achievable σ X [mm].
    pub achievable_sigma_mm: f64,
    /// Regular span L [m].
    pub span_m: f64,
    /// Further study keys of the line (dotted path → value).
    pub parameters: std::collections::BTreeMap<String, f64>,
    /// The evaluated speeds of the line [km/h].
    pub speeds_kmh: Vec<f64>,
    /// What the speeds say: `root`, `every-speed` or `no-speed`.
    pub reach: Reach,
    /// The highest speed with σ* ≥ X [km/h] (null unless `reach` = `root`).
    pub v_max_kmh: Option<f64>,
    /// The evaluated speeds that bracket the first crossing [km/h].
    pub bracket_kmh: Option<[f64; 2]>,
    /// The root search's final bracket [km/h]: v_max (σ* ≥ X) and the lowest evaluated speed
    /// above it with σ* < X.
    pub crossing_kmh: Option<[f64; 2]>,
    /// σ* at v_max (root), at the highest speed (every-speed) or the lowest (no-speed) [mm].
    pub sigma_star_mm: Option<f64>,
    /// The limit that binds there (`limits.max_static_sag_mm` when the sag exceeds it).
    pub active_limit: Option<String>,
    /// Whether the static sag is within `limits.max_static_sag_mm` (false: the span is not
    /// admissible at any speed).
    pub sag_ok: bool,
    /// Supports per km of line.
    pub supports_per_km: f64,
    /// Largest static sag between adjacent supports [mm].
    pub static_sag_mm: f64,
    /// Layouts the root search evaluated.
    pub evaluations: usize,
    /// (speed [km/h], σ* [mm] or null) of every evaluation of the root search, in order.
    pub trials: Vec<(f64, Option<f64>)>,
    /// argmin's termination reason.
    pub termination: Option<String>,
    /// The answer in words.
    pub note: String,
}

impl From<&ChartEntry> for ChartEntryReport {
    fn from(e: &ChartEntry) -> Self {
        let mm = |s: Option<f64>| s.map(|s| s * 1e3);
        Self {
            achievable_sigma_mm: e.achievable_sigma_m * 1e3,
            span_m: e.span_m,
            parameters: e.set.iter().cloned().collect(),
            speeds_kmh: e.speeds_kmh.clone(),
            reach: e.reach,
            v_max_kmh: e.v_max_kmh,
            bracket_kmh: e.bracket_kmh,
            crossing_kmh: e.crossing_kmh,
            sigma_star_mm: mm(e.sigma_star_m),
            active_limit: e.active_limit.clone(),
            sag_ok: e.sag_ok,
            supports_per_km: e.supports_per_km,
            static_sag_mm: e.static_sag_m * 1e3,
            evaluations: e.evaluations,
            trials: e.trials.iter().map(|&(v, s)| (v, mm(s))).collect(),
            termination: e.termination.clone(),
            note: e.note.clone(),
        }
    }
}

/// The admissible spans at one speed in spans.json.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpeedSpansReport {
    /// The installers' achievable σ X [mm].
    pub achievable_sigma_mm: f64,
    /// Speed [km/h].
    pub speed_kmh: f64,
    /// Further study keys (dotted path → value).
    pub parameters: std::collections::BTreeMap<String, f64>,
    /// The evaluated spans at this speed [m].
    pub spans_m: Vec<f64>,
    /// Those with σ* ≥ X and the static sag within its limit [m].
    pub admissible_m: Vec<f64>,
}

impl From<&SpeedSpans> for SpeedSpansReport {
    fn from(s: &SpeedSpans) -> Self {
        Self {
            achievable_sigma_mm: s.achievable_sigma_m * 1e3,
            speed_kmh: s.speed_kmh,
            parameters: s.set.iter().cloned().collect(),
            spans_m: s.spans_m.clone(),
            admissible_m: s.admissible_m.clone(),
        }
    }
}

/// spans.json (and the `--json` output).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpansReport {
    /// What produced it (no model hash: the layouts are different models).
    #[serde(flatten)]
    pub header: ResultHeader,
    /// Master seed of the samples (the same samples for every layout).
    pub seed: u64,
    /// Samples per layout.
    pub samples: usize,
    /// Indicators judged by the std and force limits: raw or filtered.
    pub indicators: String,
    /// The error model in words, as tolerance.json's `error_model` (every layout's σ* is the σ of
    /// its ray, its `tolerance_mm` ±T_abs).
    #[serde(default)]
    pub error_model: String,
    /// Layout rule constants: regular spans = round(regular_length_m / L), window spans =
    /// round(window_length_m / L) [m].
    pub regular_length_m: f64,
    /// See `regular_length_m`.
    pub window_length_m: f64,
    /// Every layout, in the order of the grid, then the cases.
    pub layouts: Vec<LayoutReport>,
    /// Distinct layouts evaluated (equal layouts are evaluated once).
    pub distinct_layouts: usize,
    /// Distinct element matrices computed, each once for all layouts.
    pub shared_elements: usize,
    /// Distinct low-pass filters designed, each once for all layouts.
    pub shared_filters: usize,
    /// The refined optimum (null without `[spans.optimise]`).
    pub best: Option<BestReport>,
    /// The design chart per span line and achievable σ (empty without
    /// `[spans] achievable_sigma_mm`).
    pub design_chart: Vec<ChartEntryReport>,
    /// The admissible spans per evaluated speed and achievable σ (empty without a chart).
    pub admissible_spans: Vec<SpeedSpansReport>,
    /// Layouts evaluated by the design chart's root searches.
    pub chart_evaluations: usize,
    /// Wall time of the design chart's root searches [s].
    pub chart_s: f64,
    /// Wall time of the layouts, of the refinement and in total [s].
    pub layouts_s: f64,
    /// See `layouts_s`.
    pub refinement_s: f64,
    /// See `layouts_s`.
    pub elapsed_s: f64,
}

pub const SPANS: &str = "spans.json";
pub const LAYOUTS: &str = "layouts.csv";
pub const CANDIDATES: &str = "candidates.csv";

fn opt(v: Option<f64>) -> String {
    v.map_or(String::new(), |x| format!("{x}"))
}

fn quote(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// The parameter keys of the study's layouts, in first-seen order.
fn param_keys(rows: &[&Row]) -> Vec<String> {
    let mut keys: Vec<String> = Vec::new();
    for r in rows {
        for (k, _) in &r.case.set {
            if !keys.contains(k) {
                keys.push(k.clone());
            }
        }
    }
    keys
}

fn row_cells(r: &Row, keys: &[String]) -> String {
    let l = &r.layout;
    let o = &r.outcome;
    let mm = |v: Option<f64>| v.map_or(String::new(), fmt::length_mm);
    let mut s = format!("{},{}", fmt::length_m(r.case.span_m), r.case.speed_kmh);
    for k in keys {
        let _ = write!(s, ",{}", opt(r.case.get(k)));
    }
    let cells = [
        fmt::count(l.n_supports),
        fmt::count(l.regular_spans),
        fmt::count(l.window_spans),
        fmt::length_m(l.section_m),
        fmt::length_m(l.window_m.0),
        fmt::length_m(l.window_m.1),
        format!("{:.6}", l.supports_per_km()),
        fmt::length_mm(o.static_sag_m * 1e3),
        fmt::force_n(o.nominal.mean),
        fmt::force_n(o.nominal.std),
        fmt::force_n(o.nominal.max),
        fmt::force_n(o.nominal.min),
        mm(o.sigma_star_mm),
        mm(o.tolerance_mm),
        o.active_limit.as_deref().unwrap_or("").to_string(),
        quote(o.no_answer.as_deref().unwrap_or("")),
        fmt::count(o.direct_samples),
        fmt::flag(o.nominal_contact_loss),
    ];
    for c in cells {
        let _ = write!(s, ",{c}");
    }
    s
}

fn header_cells(keys: &[String]) -> String {
    let mut s = String::from("span_m,speed_kmh");
    for k in keys {
        let _ = write!(s, ",{}", quote(k));
    }
    s.push_str(
        ",n_supports,regular_spans,window_spans,section_m,window_start_m,window_end_m,\
         supports_per_km,static_sag_mm,nominal_mean_n,nominal_std_n,nominal_max_n,nominal_min_n,\
         sigma_star_mm,tolerance_mm,\
         active_limit,no_answer,direct_samples,nominal_contact_loss",
    );
    s
}

/// layouts.csv: one row per layout (no timings: the file is identical for any thread count).
pub fn layouts_csv(r: &SpanStudy) -> String {
    let rows: Vec<&Row> = r.layouts.iter().collect();
    let keys = param_keys(&rows);
    let mut s = format!("layout,{}\n", header_cells(&keys));
    for (i, row) in r.layouts.iter().enumerate() {
        let _ = writeln!(s, "{i},{}", row_cells(row, &keys));
    }
    s
}

/// candidates.csv: every candidate of the optimisation in evaluation order.
pub fn candidates_csv(r: &SpanStudy) -> String {
    let c: &[Candidate] = &r.candidates;
    let objective = r
        .optimum
        .as_ref()
        .map_or(Objective::SigmaStar, |o| o.objective);
    let rows: Vec<&Row> = c.iter().map(|c| &c.row).collect();
    let keys = param_keys(&rows);
    let mut s = format!(
        "order,source,layout,value,cost,counts_fixed,{}\n",
        header_cells(&keys)
    );
    for c in c {
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{}",
            c.order,
            match c.source {
                Source::Grid => "grid",
                Source::Refinement => "refinement",
            },
            c.layout_index.map_or(String::new(), |i| i.to_string()),
            c.value,
            match objective {
                Objective::SigmaStar => fmt::length_mm(c.cost),
                Objective::NominalStd => fmt::force_n(c.cost),
            },
            c.row.case.fixed_counts.is_some(),
            row_cells(&c.row, &keys)
        );
    }
    s
}
