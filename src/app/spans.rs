//! `ocrtol spans`: what-if span layouts and speeds (σ* per layout) and the argmin-refined
//! optimum. Results in a folder: spans.json, layouts.csv, candidates.csv, study.resolved.toml.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

use serde::Serialize;

use super::{AppError, io_fail};
use crate::layout::{self, Candidate, Row, Source, SpanStudy};
use crate::report::files::write_atomic;
use crate::study::Study;
use crate::study::spans::{Objective, OptMethod};

/// Options of the command line that override the study.
#[derive(Debug, Clone)]
pub struct SpansOptions {
    /// Samples per layout (default: the study's `errors.samples`).
    pub samples: Option<usize>,
    /// Output folder.
    pub out: Option<PathBuf>,
    /// Show progress bars on stderr.
    pub progress: bool,
    /// Replace the finished result of a different study in the output folder.
    pub force: bool,
}

/// Units of spans.json's fields (field name → unit).
fn spans_units() -> super::Units {
    super::units(&[
        ("format_version", "-"),
        ("seed", "-"),
        ("samples", "-"),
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
#[derive(Debug, Clone, Serialize)]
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
#[derive(Debug, Clone, Serialize)]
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

/// spans.json (and the `--json` output).
#[derive(Debug, Clone, Serialize)]
pub struct SpansReport {
    /// Version of this file's layout.
    pub format_version: u32,
    /// Fingerprint of the whole resolved study (see docs/reference/result-files.md, "Run-folder safety").
    pub study_hash: String,
    /// Study name.
    pub study: String,
    /// ocrtol version that produced it.
    pub tool_version: String,
    /// Command line that produced it.
    pub command_line: String,
    /// Field name → unit of every number in this file.
    pub units: super::Units,
    /// Master seed of the samples (the same samples for every layout).
    pub seed: u64,
    /// Samples per layout.
    pub samples: usize,
    /// Indicators judged by the std and force limits: raw or filtered.
    pub indicators: String,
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
    /// Wall time of the layouts, of the refinement and in total [s].
    pub layouts_s: f64,
    /// See `layouts_s`.
    pub refinement_s: f64,
    /// See `layouts_s`.
    pub elapsed_s: f64,
}

const SPANS: &str = "spans.json";
const LAYOUTS: &str = "layouts.csv";
const CANDIDATES: &str = "candidates.csv";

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
    let mut s = format!("{},{}", r.case.span_m, r.case.speed_kmh);
    for k in keys {
        let _ = write!(s, ",{}", opt(r.case.get(k)));
    }
    let _ = write!(
        s,
        ",{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
        l.n_supports,
        l.regular_spans,
        l.window_spans,
        l.section_m,
        l.window_m.0,
        l.window_m.1,
        o.nominal.mean,
        o.nominal.std,
        o.nominal.max,
        o.nominal.min,
        opt(o.sigma_star_mm),
        opt(o.tolerance_mm),
        o.active_limit.as_deref().unwrap_or(""),
        quote(o.no_answer.as_deref().unwrap_or("")),
        o.direct_samples,
        o.nominal_contact_loss,
    );
    s
}

fn header_cells(keys: &[String]) -> String {
    let mut s = String::from("span_m,speed_kmh");
    for k in keys {
        let _ = write!(s, ",{}", quote(k));
    }
    s.push_str(
        ",n_supports,regular_spans,window_spans,section_m,window_start_m,window_end_m,\
         nominal_mean_n,nominal_std_n,nominal_max_n,nominal_min_n,sigma_star_mm,tolerance_mm,\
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
pub fn candidates_csv(c: &[Candidate]) -> String {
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
            c.cost,
            c.row.case.fixed_counts.is_some(),
            row_cells(&c.row, &keys)
        );
    }
    s
}

/// Runs the span study; writes study.resolved.toml, layouts.csv, candidates.csv and spans.json
/// (last: a folder holds a finished run exactly when it holds spans.json).
pub fn spans(study: &Study, o: &SpansOptions) -> Result<(SpansReport, PathBuf), AppError> {
    let t0 = Instant::now();
    let study = super::with_samples(study, o.samples)?;
    // Layouts run in parallel, one per worker thread, each with its own samples.
    super::run_dir::check_memory(
        "this span study",
        super::run_dir::samples_key(o.samples),
        study.errors.samples,
        super::tolerance::TOL_BYTES_PER_SAMPLE.saturating_mul(rayon::current_num_threads() as u64),
    )?;
    // the layouts' keys up front (their models are built by the run itself)
    layout::check_keys(&study)?;
    let dir = o.out.clone().unwrap_or_else(|| super::default_out(&study));
    let study_hash = super::study_hash(&study, None);
    let identity: super::run_dir::Identity = vec![("study_hash", study_hash.clone().into())];
    let rd = super::run_dir::take(&dir, "spans", SPANS, &identity, o.force, false)?;
    super::write_resolved_study(&rd.work, &study, None)?;

    let bars = super::bars::Bars::new(o.progress);
    let r = layout::run(&study, &bars)?;
    let phase = |n: &str| bars.seconds(n);
    let spans = study.spans.clone().unwrap_or_default();
    let report = SpansReport {
        format_version: 1,
        study_hash,
        study: study.name.clone(),
        tool_version: super::TOOL_VERSION.into(),
        command_line: super::command_line(),
        units: spans_units(),
        seed: study.errors.seed,
        samples: study.errors.samples,
        indicators: match study.limits.indicators {
            crate::study::JudgedIndicators::Raw => "raw",
            crate::study::JudgedIndicators::Filtered => "filtered",
        }
        .into(),
        regular_length_m: spans.regular_length_m,
        window_length_m: spans.window_length_m,
        layouts: r.layouts.iter().map(LayoutReport::from).collect(),
        distinct_layouts: r.distinct_layouts,
        shared_elements: r.shared_elements,
        shared_filters: r.shared_filters,
        best: r.optimum.as_ref().map(|b| BestReport {
            parameter: b.parameter.clone(),
            objective: b.objective,
            method: b.method,
            range: b.range,
            grid_best: b.grid_best,
            bracket: b.bracket,
            fixed_counts: b.fixed_counts,
            at_grid_edge: b.at_grid_edge,
            value: b.best_value,
            source: b.best_source,
            evaluations: b.evaluations,
            termination: b.termination.clone(),
            layout: LayoutReport::from(&b.best),
            note: b.note.clone(),
        }),
        layouts_s: phase("layouts"),
        refinement_s: phase("refinement"),
        elapsed_s: t0.elapsed().as_secs_f64(),
    };
    super::finite::check(SPANS, &report)?;
    let p = rd.work.join(LAYOUTS);
    write_atomic(&p, layouts_csv(&r).as_bytes()).map_err(io_fail(&p))?;
    let p = rd.work.join(CANDIDATES);
    write_atomic(&p, candidates_csv(&r.candidates).as_bytes()).map_err(io_fail(&p))?;
    super::write_json(&rd.work.join(SPANS), &report)?;
    rd.finish(SPANS, &[LAYOUTS, CANDIDATES])?;
    Ok((report, dir))
}

fn cell(v: Option<f64>, digits: usize) -> String {
    v.map_or("–".into(), |x| format!("{x:.digits$}"))
}

/// Human-readable answer.
pub fn spans_table(r: &SpansReport) -> String {
    let mut t = format!(
        "study {}: {} ({} distinct), {} each (seed {}), {} indicators\n",
        r.study,
        super::count(r.layouts.len() as u64, "layout"),
        r.distinct_layouts,
        super::count(r.samples as u64, "sample"),
        r.seed,
        r.indicators
    );
    let keys: Vec<String> = {
        let mut k: Vec<String> = Vec::new();
        for l in &r.layouts {
            for p in l.parameters.keys() {
                if !k.contains(p) {
                    k.push(p.clone());
                }
            }
        }
        k
    };
    let mut head = format!(
        "{:>6} {:>7} {:>8} {:>8}",
        "span", "speed", "supports", "section"
    );
    let mut units = format!("{:>6} {:>7} {:>8} {:>8}", "[m]", "[km/h]", "[-]", "[m]");
    for k in &keys {
        let w = k.len().max(10);
        let _ = write!(head, " {k:>w$}");
        let _ = write!(units, " {:>w$}", "");
    }
    let _ = write!(
        head,
        " {:>8} {:>8} {:>8} {:>8} {:>8}  active limit",
        "nom.std", "nom.max", "nom.min", "σ*", "T"
    );
    let _ = write!(
        units,
        " {:>8} {:>8} {:>8} {:>8} {:>8}",
        "[N]", "[N]", "[N]", "[mm]", "[±mm]"
    );
    let _ = writeln!(t, "{head}");
    let _ = writeln!(t, "{units}");
    let line = |l: &LayoutReport| {
        let mut s = format!(
            "{:>6.2} {:>7.1} {:>8} {:>8.1}",
            l.span_m, l.speed_kmh, l.n_supports, l.section_m
        );
        for k in &keys {
            let w = k.len().max(10);
            let _ = write!(
                s,
                " {:>w$}",
                l.parameters.get(k).map_or("–".into(), |v| format!("{v}"))
            );
        }
        let _ = write!(
            s,
            " {:>8.3} {:>8.2} {:>8.2} {:>8} {:>8}  {}",
            l.nominal.std,
            l.nominal.max,
            l.nominal.min,
            cell(l.sigma_star_mm, 3),
            cell(l.tolerance_mm, 2),
            match (&l.active_limit, &l.no_answer) {
                (Some(a), _) => a.clone(),
                (None, Some(w)) => format!("none: {w}"),
                _ => String::new(),
            }
        );
        s
    };
    for l in &r.layouts {
        let _ = writeln!(t, "{}", line(l));
    }
    if let Some(b) = &r.best {
        let _ = writeln!(
            t,
            "optimum of {} over {} in [{}, {}] ({}): best grid point {} = {}, {}",
            b.objective.as_str(),
            b.parameter,
            b.range[0],
            b.range[1],
            match b.method {
                OptMethod::Brent => "argmin Brent",
                OptMethod::GoldenSection => "argmin golden-section search",
            },
            b.parameter,
            r.layouts[b.grid_best].span_m_or(&b.parameter),
            if b.evaluations == 0 && b.termination.is_some() {
                "no bracket (a grid neighbour is missing on one side)".to_string()
            } else {
                format!(
                    "bracket [{}, {}]{}",
                    b.bracket[0],
                    b.bracket[1],
                    b.fixed_counts.map_or(String::new(), |(n, w)| format!(
                        ", {n} regular spans and a {w}-span window held fixed"
                    ))
                )
            }
        );
        let _ = writeln!(t, "{}", line(&b.layout));
        let _ = writeln!(
            t,
            "best {} = {} ({}, {} refinement evaluations{}); every candidate is in candidates.csv",
            b.parameter,
            b.value,
            match b.source {
                Source::Grid => "the grid point itself",
                Source::Refinement => "found by the refinement",
            },
            b.evaluations,
            b.termination
                .as_deref()
                .map_or(String::new(), |s| if b.evaluations == 0 {
                    format!("; refinement {s}")
                } else {
                    format!(", argmin: {s}")
                })
        );
        if b.at_grid_edge {
            let at_range_end =
                [b.range[0], b.range[1]].contains(&r.layouts[b.grid_best].span_m_or(&b.parameter));
            let _ = writeln!(
                t,
                "warning: the best grid point lies at an end of the {}: the objective still improves towards it, so the optimum may lie beyond; widen the {}",
                if at_range_end { "range" } else { "grid" },
                if at_range_end {
                    "range and the grid"
                } else {
                    "grid"
                }
            );
        }
        let _ = writeln!(t, "note: {}", b.note);
    }
    let per = r.layouts_s / r.distinct_layouts.max(1) as f64;
    let _ = writeln!(
        t,
        "time: layouts {:.1} s ({:.1} s per layout, in parallel), refinement {:.1} s, total {:.1} s",
        r.layouts_s, per, r.refinement_s, r.elapsed_s
    );
    let _ = writeln!(
        t,
        "built once for all layouts: {} distinct element matrices, {} filter{}",
        r.shared_elements,
        r.shared_filters,
        if r.shared_filters == 1 { "" } else { "s" }
    );
    t
}

impl LayoutReport {
    fn span_m_or(&self, p: &str) -> f64 {
        match p {
            "span_m" => self.span_m,
            "speed_kmh" => self.speed_kmh,
            k => self.parameters.get(k).copied().unwrap_or(f64::NAN),
        }
    }
}

/// `ocrtol spans`: runs, prints the answer (table or JSON), writes the report.
pub fn command(a: &crate::cli::SpansArgs, quiet: bool) -> Result<(), AppError> {
    super::set_threads(a.run.threads)?;
    let s = super::load_study(&a.study)?;
    let opts = SpansOptions {
        force: a.run.force,
        samples: a.samples,
        out: a.run.out.clone(),
        progress: !a.run.json && !quiet,
    };
    let (r, dir) = spans(&s, &opts)?;
    if a.run.json {
        super::print_json(&r);
    } else if !quiet {
        print!("{}", spans_table(&r));
        println!("wrote {}", dir.display());
    }
    super::report_unless(&a.run, quiet, &dir)
}
