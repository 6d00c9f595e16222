//! The design chart of a span study: for every span line (the layouts of one span and one set of
//! further keys, which differ only in speed) and every achievable σ X of the installers, the
//! highest speed v_max at which σ* ≥ X, found as the root of σ*(v) − X by argmin's Brent root
//! finder between the two evaluated speeds that bracket the first crossing; and for every
//! evaluated speed the spans that are admissible (σ* ≥ X and the static sag within its limit).
//! Each evaluation of the root search is a whole layout, evaluated as the grid's layouts are.

use std::collections::HashMap;
use std::sync::Mutex;

use argmin::core::{CostFunction, Error, Executor, State};
use argmin::solver::brent::BrentRoot;
use rayon::prelude::*;
use serde::Serialize;

use super::{Case, Row, evaluate_with, layout_study};
use crate::progress::Observe;
use crate::sim::{SharedParts, SimError};
use crate::study::Study;
use crate::study::spans::SpansSettings;

/// Absolute tolerance of the root search on the speed [km/h]: σ* changes by about 0.4 mm per
/// km/h near 130 km/h on the paper section, so 0.1 km/h moves σ* by well under 1 %.
pub const ROOT_TOL_KMH: f64 = 0.1;

/// Most iterations of one root search (each a whole layout); Brent needs 5–8 here.
pub const ROOT_MAX_ITERATIONS: u64 = 20;

/// The key that names the sag limit as the active limit.
pub const SAG_LIMIT: &str = "limits.max_static_sag_mm";

/// What the evaluated speeds of a span line say about v_max.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Reach {
    /// σ* crosses X between two evaluated speeds: v_max is the root found there.
    Root,
    /// σ* ≥ X at every evaluated speed: v_max lies above the highest one.
    EverySpeed,
    /// σ* < X at every evaluated speed: v_max lies below the lowest one.
    NoSpeed,
}

/// One line of the design chart: a span (and its further keys) at one achievable σ.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ChartEntry {
    /// The installers' achievable σ X [m].
    pub achievable_sigma_m: f64,
    /// Regular span L [m].
    pub span_m: f64,
    /// Further study keys of the line (dotted path, value).
    pub set: Vec<(String, f64)>,
    /// The evaluated speeds of the line, ascending [km/h].
    pub speeds_kmh: Vec<f64>,
    /// What the speeds say.
    pub reach: Reach,
    /// The highest speed with σ* ≥ X [km/h] (`Root` only).
    pub v_max_kmh: Option<f64>,
    /// The two evaluated speeds that bracket the first crossing [km/h] (`Root` only).
    pub bracket_kmh: Option<[f64; 2]>,
    /// The final bracket of the root search [km/h]: v_max (σ* ≥ X) and the lowest evaluated
    /// speed above it with σ* < X, at most the search's tolerance apart (`Root` only).
    pub crossing_kmh: Option<[f64; 2]>,
    /// σ* at v_max [m] (`Root`), at the highest speed (`EverySpeed`) or the lowest (`NoSpeed`).
    pub sigma_star_m: Option<f64>,
    /// The limit that binds there (a `[limits]` key; the sag limit when the sag exceeds it).
    pub active_limit: Option<String>,
    /// Whether the span's static sag is within `limits.max_static_sag_mm` (always, without the
    /// limit): a span that sags more is not admissible at any speed, whatever v_max says.
    pub sag_ok: bool,
    /// Supports per km of line (1000 m / L).
    pub supports_per_km: f64,
    /// Largest static sag between adjacent supports from their chord [m].
    pub static_sag_m: f64,
    /// Layouts evaluated by the root search (the bracketing grid layouts are not counted).
    pub evaluations: usize,
    /// Every speed the root search evaluated and σ* there [km/h, m], in order.
    pub trials: Vec<(f64, Option<f64>)>,
    /// argmin's termination reason (`Root` only).
    pub termination: Option<String>,
    /// The answer in words.
    pub note: String,
    /// The layout at v_max (`Root` only), for `--write-layouts`.
    #[serde(skip)]
    pub root: Option<Row>,
}

/// The admissible spans at one evaluated speed and achievable σ.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SpeedSpans {
    /// The installers' achievable σ X [m].
    pub achievable_sigma_m: f64,
    /// Speed [km/h].
    pub speed_kmh: f64,
    /// Further study keys (dotted path, value).
    pub set: Vec<(String, f64)>,
    /// The evaluated spans at this speed, ascending [m].
    pub spans_m: Vec<f64>,
    /// Those with σ* ≥ X and the static sag within its limit [m].
    pub admissible_m: Vec<f64>,
}

/// The design chart.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DesignChart {
    /// Per span line and achievable σ (σ ascending, then the lines in table order).
    pub entries: Vec<ChartEntry>,
    /// Per evaluated speed and achievable σ.
    pub admissible: Vec<SpeedSpans>,
    /// Layouts evaluated by all root searches.
    pub evaluations: usize,
}

/// σ* of a row [m] (None: no admissible σ).
fn sigma_star(r: &Row) -> Option<f64> {
    r.outcome.sigma_star_mm.map(|s| s * 1e-3)
}

fn meets(r: &Row, x: f64) -> bool {
    sigma_star(r).is_some_and(|s| s >= x)
}

fn sag_ok(r: &Row, max_sag: Option<f64>) -> bool {
    max_sag.is_none_or(|m| r.outcome.static_sag_m <= m)
}

/// A span line's key: the span's bits and its further keys.
type LineKey = (u64, Vec<(String, u64)>);

/// The span line of a case: its span and its further keys.
fn line_key(c: &Case) -> LineKey {
    (c.span_m.to_bits(), set_key(&c.set))
}

/// The further keys of a case, sorted by key, as a grouping key.
fn set_key(set: &[(String, f64)]) -> Vec<(String, u64)> {
    let mut k: Vec<(String, u64)> = set.iter().map(|(n, v)| (n.clone(), v.to_bits())).collect();
    k.sort();
    k
}

/// The span lines of the table: the rows of one span and one set of further keys (grid points
/// and cases; refinement rows with fixed counts are left out), each speed once, ascending.
fn lines(layouts: &[Row]) -> Vec<Vec<&Row>> {
    let mut order: Vec<LineKey> = Vec::new();
    let mut by: HashMap<LineKey, Vec<&Row>> = HashMap::new();
    for r in layouts.iter().filter(|r| r.case.fixed_counts.is_none()) {
        let k = line_key(&r.case);
        let line = by.entry(k.clone()).or_insert_with(|| {
            order.push(k);
            Vec::new()
        });
        if !line.iter().any(|q| q.case.speed_kmh == r.case.speed_kmh) {
            line.push(r);
        }
    }
    order
        .into_iter()
        .map(|k| {
            let mut l = by.remove(&k).expect("grouped");
            l.sort_by(|a, b| a.case.speed_kmh.total_cmp(&b.case.speed_kmh));
            l
        })
        .collect()
}

/// Typical evaluations of one root search (3 to 5 on the bundled studies; at most
/// [`ROOT_MAX_ITERATIONS`]), for `check`'s estimate.
pub const TYPICAL_EVALUATIONS: usize = 5;

/// Root searches the chart may run for `cases` and `achievable` σ values: one per span line
/// with at least two speeds and per σ (a line whose speeds do not bracket a crossing runs
/// none).
pub fn possible_searches(cases: &[Case], achievable: usize) -> usize {
    let mut speeds: HashMap<LineKey, Vec<u64>> = HashMap::new();
    for c in cases.iter().filter(|c| c.fixed_counts.is_none()) {
        let v = speeds.entry(line_key(c)).or_default();
        if !v.contains(&c.speed_kmh.to_bits()) {
            v.push(c.speed_kmh.to_bits());
        }
    }
    speeds.values().filter(|v| v.len() >= 2).count() * achievable
}

/// What the chart needs besides the rows.
pub struct ChartInput<'a> {
    /// The span study's base study.
    pub base: &'a Study,
    /// Its `[spans]` table.
    pub spans: &'a SpansSettings,
    /// The achievable σ values [m], ascending.
    pub achievable: &'a [f64],
    /// Element matrices and filters shared with the table's layouts.
    pub parts: &'a SharedParts,
}

impl ChartInput<'_> {
    /// The base study's `limits.max_static_sag_mm` in metres.
    fn max_sag(&self) -> Option<f64> {
        self.base.limits.max_static_sag_mm.map(|m| m * 1e-3)
    }
}

/// The design chart of the evaluated `layouts`: one root search per span line and achievable σ
/// whose evaluated speeds bracket a crossing (in parallel; each search in order, so the result
/// is the same for any thread count). `progress` sees the phase `chart`.
pub fn chart(
    input: &ChartInput,
    layouts: &[Row],
    progress: &dyn Observe,
) -> Result<DesignChart, SimError> {
    let lines = lines(layouts);
    let jobs: Vec<(f64, &Vec<&Row>)> = input
        .achievable
        .iter()
        .flat_map(|&x| lines.iter().map(move |l| (x, l)))
        .collect();
    progress.start("chart", jobs.len());
    let entries: Vec<ChartEntry> = jobs
        .par_iter()
        .map(|&(x, line)| {
            let e = entry(input, line, x);
            progress.inc(1);
            e
        })
        .collect::<Result<_, _>>()?;
    progress.finish();
    let admissible = admissible(input, layouts);
    Ok(DesignChart {
        evaluations: entries.iter().map(|e| e.evaluations).sum(),
        entries,
        admissible,
    })
}

/// The admissible spans at every evaluated speed (and set of further keys), per achievable σ.
fn admissible(input: &ChartInput, layouts: &[Row]) -> Vec<SpeedSpans> {
    let mut out: Vec<SpeedSpans> = Vec::new();
    for &x in input.achievable {
        let first = out.len();
        for r in layouts.iter().filter(|r| r.case.fixed_counts.is_none()) {
            let key = set_key(&r.case.set);
            let at = out[first..]
                .iter()
                .position(|s| s.speed_kmh == r.case.speed_kmh && set_key(&s.set) == key);
            let s = match at {
                Some(i) => &mut out[first + i],
                None => {
                    out.push(SpeedSpans {
                        achievable_sigma_m: x,
                        speed_kmh: r.case.speed_kmh,
                        set: r.case.set.clone(),
                        spans_m: Vec::new(),
                        admissible_m: Vec::new(),
                    });
                    out.last_mut().expect("pushed")
                }
            };
            if s.spans_m.contains(&r.case.span_m) {
                continue;
            }
            s.spans_m.push(r.case.span_m);
            if meets(r, x) && sag_ok(r, input.max_sag()) {
                s.admissible_m.push(r.case.span_m);
            }
        }
        out[first..].sort_by(|a, b| a.speed_kmh.total_cmp(&b.speed_kmh));
        for s in &mut out[first..] {
            s.spans_m.sort_by(f64::total_cmp);
            s.admissible_m.sort_by(f64::total_cmp);
        }
    }
    out
}

/// The chart entry of one span line at achievable σ `x`.
fn entry(input: &ChartInput, line: &[&Row], x: f64) -> Result<ChartEntry, SimError> {
    let first = line[0];
    let mut e = ChartEntry {
        achievable_sigma_m: x,
        span_m: first.case.span_m,
        set: first.case.set.clone(),
        speeds_kmh: line.iter().map(|r| r.case.speed_kmh).collect(),
        reach: Reach::NoSpeed,
        v_max_kmh: None,
        bracket_kmh: None,
        crossing_kmh: None,
        sigma_star_m: None,
        active_limit: None,
        sag_ok: sag_ok(first, input.max_sag()),
        supports_per_km: first.layout.supports_per_km(),
        static_sag_m: first.outcome.static_sag_m,
        evaluations: 0,
        trials: Vec::new(),
        termination: None,
        note: String::new(),
        root: None,
    };
    let (lo, hi) = (line[0].case.speed_kmh, line[line.len() - 1].case.speed_kmh);
    let x_mm = x * 1e3;
    match line.iter().position(|r| !meets(r, x)) {
        Some(0) => {
            e.reach = Reach::NoSpeed;
            e.sigma_star_m = sigma_star(first);
            e.active_limit = first.outcome.active_limit.clone();
            e.note = format!(
                "σ* < {x_mm} mm already at the lowest evaluated speed {lo} km/h: v_max lies below \
                 it (add lower speeds)"
            );
            if let Some(r) = line.iter().find(|r| meets(r, x)) {
                e.note.push_str(&format!(
                    "; σ* ≥ {x_mm} mm again at {} km/h (a resonance)",
                    r.case.speed_kmh
                ));
            }
        }
        None => {
            let top = line[line.len() - 1];
            e.reach = Reach::EverySpeed;
            e.sigma_star_m = sigma_star(top);
            e.active_limit = top.outcome.active_limit.clone();
            e.note = format!(
                "σ* ≥ {x_mm} mm at every evaluated speed up to {hi} km/h: v_max lies above it \
                 (add higher speeds)"
            );
        }
        Some(k) => {
            root(input, line[k - 1], line[k], x, &mut e)?;
            if let Some(r) = line[k + 1..].iter().find(|r| meets(r, x)) {
                e.note.push_str(&format!(
                    "; σ* ≥ {x_mm} mm again at {} km/h above the crossing (a resonance): \
                     v_max is the first crossing",
                    r.case.speed_kmh
                ));
            }
        }
    }
    if !e.sag_ok {
        e.active_limit = Some(SAG_LIMIT.into());
        e.note = format!(
            "static sag {:.2} mm above {SAG_LIMIT} = {:.2} mm: not admissible at any speed ({})",
            e.static_sag_m * 1e3,
            input.max_sag().unwrap_or(0.0) * 1e3,
            e.note
        );
    }
    Ok(e)
}

/// σ*(v) − X along one span line [m], every evaluation kept.
struct Crossing<'a> {
    input: &'a ChartInput<'a>,
    template: Case,
    known: Vec<&'a Row>,
    x: f64,
    rows: Mutex<Vec<Row>>,
    failed: Mutex<Option<SimError>>,
}

impl Crossing<'_> {
    fn row(&self, v: f64) -> Result<Row, SimError> {
        if let Some(r) = self.known.iter().find(|r| r.case.speed_kmh == v) {
            return Ok((*r).clone());
        }
        let case = self.template.with("speed_kmh", v);
        let (s, layout) = layout_study(self.input.base, self.input.spans, &case)?;
        let outcome = evaluate_with(&s, self.input.parts).map_err(super::in_layout(&case))?;
        let r = Row {
            case,
            layout,
            outcome,
        };
        self.rows.lock().expect("rows").push(r.clone());
        Ok(r)
    }
}

/// The cost function argmin owns: a reference to the crossing.
struct Probe<'a>(&'a Crossing<'a>);

impl CostFunction for Probe<'_> {
    type Param = f64;
    type Output = f64;
    fn cost(&self, v: &f64) -> Result<f64, Error> {
        let c = self.0;
        match c.row(*v) {
            Ok(r) => Ok(sigma_star(&r).unwrap_or(0.0) - c.x),
            Err(e) => {
                let msg = e.to_string();
                *c.failed.lock().expect("failed") = Some(e);
                Err(Error::msg(msg))
            }
        }
    }
}

/// The root of σ*(v) − X between the evaluated speeds of `below` (σ* ≥ X) and `above` (σ* < X).
fn root(
    input: &ChartInput,
    below: &Row,
    above: &Row,
    x: f64,
    e: &mut ChartEntry,
) -> Result<(), SimError> {
    let (a, b) = (below.case.speed_kmh, above.case.speed_kmh);
    let mut template = below.case.clone();
    template.origin = "spans.achievable_sigma_mm".into();
    template.span_key = None;
    let problem = Crossing {
        input,
        template,
        known: vec![below, above],
        x,
        rows: Mutex::new(Vec::new()),
        failed: Mutex::new(None),
    };
    let run = Executor::new(Probe(&problem), BrentRoot::new(a, b, ROOT_TOL_KMH))
        .configure(|s| s.max_iters(ROOT_MAX_ITERATIONS))
        .run();
    if let Some(err) = problem.failed.lock().expect("failed").take() {
        return Err(err);
    }
    let res = run.map_err(|err| {
        SimError::Numerical(format!(
            "spans.achievable_sigma_mm: argmin's root search: {err}"
        ))
    })?;
    let termination = res
        .state()
        .get_termination_reason()
        .map(|r| r.text().to_string());
    drop(res);
    let rows = problem.rows.into_inner().expect("rows");
    // v_max: the highest speed evaluated with σ* ≥ X below the lowest one evaluated with σ* < X
    // (within the root search's tolerance of the crossing; argmin's best point, the smallest
    // |σ* − X|, may lie on the failing side)
    let mut all: Vec<&Row> = rows.iter().collect();
    all.push(below);
    all.push(above);
    let fail = all
        .iter()
        .filter(|r| !meets(r, x))
        .map(|r| r.case.speed_kmh)
        .fold(f64::INFINITY, f64::min);
    let at = (*all
        .iter()
        .filter(|r| meets(r, x) && r.case.speed_kmh < fail)
        .max_by(|p, q| p.case.speed_kmh.total_cmp(&q.case.speed_kmh))
        .expect("the lower bracket end meets X"))
    .clone();
    let v = at.case.speed_kmh;
    e.reach = Reach::Root;
    e.v_max_kmh = Some(v);
    e.bracket_kmh = Some([a, b]);
    e.crossing_kmh = Some([v, fail]);
    e.sigma_star_m = sigma_star(&at);
    e.active_limit = at.outcome.active_limit.clone();
    e.evaluations = rows.len();
    e.trials = rows
        .iter()
        .map(|r| (r.case.speed_kmh, sigma_star(r)))
        .collect();
    e.termination = termination;
    e.note = format!(
        "σ* = {} mm at v_max = {:.1} km/h (root between {a} and {b} km/h, {} layouts)",
        e.sigma_star_m
            .map_or("–".into(), |s| format!("{:.3}", s * 1e3)),
        v,
        e.evaluations
    );
    e.root = Some(at);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::layout::{Layout, Nominal, Outcome};

    fn row(span: f64, speed: f64, sigma_mm: Option<f64>, sag_mm: f64, origin: &str) -> Row {
        Row {
            case: Case {
                span_m: span,
                speed_kmh: speed,
                set: Vec::new(),
                fixed_counts: None,
                origin: origin.into(),
                span_key: None,
            },
            layout: Layout {
                span_m: span,
                regular_spans: 1,
                window_spans: 1,
                n_supports: 3,
                n_flanges: 1,
                section_m: span,
                window_m: (0.0, span),
                x_start_m: 0.0,
            },
            outcome: Outcome {
                nominal: Nominal {
                    max: 0.0,
                    min: 0.0,
                    mean: 0.0,
                    std: 0.0,
                },
                nominal_contact_loss: false,
                static_sag_m: sag_mm * 1e-3,
                sigma_star_mm: sigma_mm,
                tolerance_mm: sigma_mm.map(|s| 3.0 * s),
                active_limit: sigma_mm.map(|_| "limits.p_loss_max".into()),
                no_answer: None,
                direct_samples: 0,
                elapsed_s: 0.0,
            },
        }
    }

    // What: the grouping of the table into span lines. Goal: grid points and cases of one span
    // form one line sorted by speed, each speed once; a refinement row (fixed counts) is left
    // out; the count of possible root searches follows the lines with two speeds or more.
    #[test]
    fn cases_join_the_grid_line_of_their_span() {
        let mut fixed = row(8.5, 130.0, Some(9.0), 3.0, "spans.optimise");
        fixed.case.fixed_counts = Some((40, 24));
        let rows = vec![
            row(8.0, 130.0, Some(11.0), 3.7, "spans.span_m"),
            row(9.0, 130.0, Some(16.0), 6.0, "spans.span_m"),
            row(8.0, 150.0, Some(6.0), 3.7, "spans.cases[0]"),
            row(8.0, 90.0, Some(31.0), 3.7, "spans.cases[1]"),
            row(8.0, 130.0, Some(11.0), 3.7, "spans.cases[2]"),
            fixed,
        ];
        let l = lines(&rows);
        assert_eq!(l.len(), 2);
        let speeds: Vec<f64> = l[0].iter().map(|r| r.case.speed_kmh).collect();
        assert_eq!(speeds, vec![90.0, 130.0, 150.0]);
        assert_eq!(l[1].len(), 1);
        let cases: Vec<Case> = rows.iter().map(|r| r.case.clone()).collect();
        assert_eq!(possible_searches(&cases, 2), 2);
    }

    // What: the admissible spans per speed. Goal: σ* ≥ X and the sag within its limit; a
    // layout without an admissible σ is never admissible.
    #[test]
    fn admissible_spans_need_sigma_and_sag() {
        let rows = vec![
            row(7.0, 130.0, Some(7.6), 2.1, "spans.span_m"),
            row(8.0, 130.0, Some(11.6), 3.7, "spans.span_m"),
            row(9.0, 130.0, Some(16.8), 6.0, "spans.span_m"),
            row(10.0, 130.0, None, 8.0, "spans.span_m"),
        ];
        let mut base = Study::default();
        base.limits.max_static_sag_mm = Some(5.0);
        let spans = SpansSettings::default();
        let parts = SharedParts::new();
        let input = ChartInput {
            base: &base,
            spans: &spans,
            achievable: &[0.010],
            parts: &parts,
        };
        let a = admissible(&input, &rows);
        assert_eq!(a.len(), 1);
        assert_eq!(a[0].spans_m, vec![7.0, 8.0, 9.0, 10.0]);
        assert_eq!(a[0].admissible_m, vec![8.0]);
    }
}
