//! `ocrtol spans`: what-if span layouts and speeds (σ* per layout) and the argmin-refined
//! optimum. Results in a folder: spans.json, layouts.csv, candidates.csv, study.resolved.toml.

use std::path::{Path, PathBuf};
use std::time::Instant;

use super::run::{RunSpec, prepare, take_folder};
use super::tolerance::TOL_BYTES_PER_SAMPLE;
use super::{AppError, io_fail};
use crate::layout;
use crate::report::files::write_atomic;
use crate::report::text::spans::spans_table;
use crate::results::spans::{
    BestReport, CANDIDATES, ChartEntryReport, LAYOUTS, LayoutReport, SPANS, SpansReport,
    SpeedSpansReport, candidates_csv, layouts_csv, spans_units,
};
use crate::study::Study;
use crate::study::spans::SpansSettings;

/// Options of the command line that override the study.
#[derive(Debug, Clone)]
pub struct SpansOptions {
    /// Samples per layout (default: the study's `errors.samples`).
    pub samples: Option<usize>,
    /// Output folder.
    pub out: Option<PathBuf>,
    /// Show progress bars on stderr.
    pub progress: bool,
    /// Write the report once the result is in (not `--no-report`).
    pub report: bool,
    /// Replace the finished result of a different study in the output folder.
    pub force: bool,
    /// Folder to write every evaluated layout's study file into.
    pub write_layouts: Option<PathBuf>,
}

/// Runs the span study; writes study.resolved.toml, layouts.csv, candidates.csv and spans.json
/// (last: a folder holds a finished run exactly when it holds spans.json).
pub fn spans(study: &Study, o: &SpansOptions) -> Result<(SpansReport, PathBuf), AppError> {
    let t0 = Instant::now();
    let spec = RunSpec {
        command: "spans",
        result: SPANS,
        what: "this span study",
        // layouts run in parallel, one per worker thread, each with its own samples
        bytes_per_sample: TOL_BYTES_PER_SAMPLE.saturating_mul(rayon::current_num_threads() as u64),
        samples: o.samples,
        out: o.out.clone(),
        force: o.force,
        resume: false,
        keep: None,
        report: o.report,
        identity: Vec::new(),
    };
    let study = prepare(study, &spec)?;
    if study.errors.has_assembly_errors() {
        return Err(AppError::BadInput(
            "errors.support_stiffness / support_position / flange_position: spans judges the \
             support heights by the exact method and does not take errors that change the system \
             matrices; run `ocrtol tolerance` per layout for them, or set their levels to 0"
                .into(),
        ));
    }
    // the layouts' keys up front (their models are built by the run itself)
    layout::check_keys(&study)?;
    if let Some(to) = &o.write_layouts {
        // before any work: a bad folder costs no run
        crate::report::files::ensure_writable_dir(to)
            .map_err(|e| AppError::BadInput(format!("--write-layouts {}: {e}", to.display())))?;
    }
    let (rd, study_hash) = take_folder(&study, None, &spec)?;
    super::write_resolved_study(&rd.work, &study, None)?;
    let dir = rd.dir.clone();
    let bars = super::bars::Bars::new(o.progress);
    let r = layout::run(&study, &bars)?;
    let phase = |n: &str| bars.seconds(n);
    let spans = study.spans.clone().unwrap_or_default();
    let report = SpansReport {
        header: super::run::header(&study, &study_hash, None, spans_units()),
        seed: study.errors.seed,
        samples: study.errors.samples,
        indicators: match study.limits.indicators {
            crate::study::JudgedIndicators::Raw => "raw",
            crate::study::JudgedIndicators::Filtered => "filtered",
        }
        .into(),
        error_model: crate::model::Section::new(&study.section)
            .ok()
            .and_then(|s| crate::errors::ErrorModel::new(&study.errors, &s).ok())
            .map_or_else(|| "see each layout".into(), |m| m.describe()),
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
        design_chart: r
            .chart
            .iter()
            .flat_map(|c| c.entries.iter().map(ChartEntryReport::from))
            .collect(),
        admissible_spans: r
            .chart
            .iter()
            .flat_map(|c| c.admissible.iter().map(SpeedSpansReport::from))
            .collect(),
        chart_evaluations: r.chart.as_ref().map_or(0, |c| c.evaluations),
        layouts_s: phase("layouts"),
        refinement_s: phase("refinement"),
        chart_s: phase("chart"),
        elapsed_s: t0.elapsed().as_secs_f64(),
    };
    super::finite::check(SPANS, &report)?;
    let p = rd.work.join(LAYOUTS);
    write_atomic(&p, layouts_csv(&r).as_bytes()).map_err(io_fail(&p))?;
    let p = rd.work.join(CANDIDATES);
    write_atomic(&p, candidates_csv(&r).as_bytes()).map_err(io_fail(&p))?;
    super::write_json(&rd.work.join(SPANS), &report)?;
    rd.finish(SPANS, &[LAYOUTS, CANDIDATES])?;
    if let Some(to) = &o.write_layouts {
        let n = write_layouts(to, &study, &spans, &r)?;
        if o.progress {
            eprintln!("wrote {n} layout studies to {}", to.display());
        }
    }
    Ok((report, dir))
}

/// Writes every layout of `r` as a study file into `to` (created if missing); returns the count.
fn write_layouts(
    to: &Path,
    study: &Study,
    spans: &SpansSettings,
    r: &layout::SpanStudy,
) -> Result<usize, AppError> {
    let files =
        layout::export::layout_files(study, spans, r).map_err(crate::sim::SimError::from)?;
    for f in &files {
        let p = to.join(&f.file);
        let text = format!(
            "# {}\n# Written by: {}\n{}",
            f.what,
            super::command_line(),
            f.study.to_toml()
        );
        write_atomic(&p, text.as_bytes()).map_err(io_fail(&p))?;
    }
    Ok(files.len())
}

/// `ocrtol spans`: runs, prints the answer (table or JSON), writes the report.
pub fn command(a: &crate::cli::SpansArgs, quiet: bool) -> Result<(), AppError> {
    super::set_threads(a.run.threads)?;
    let s = super::load_study_warned(&a.study)?;
    let opts = SpansOptions {
        force: a.run.force,
        samples: a.samples,
        out: a.run.out.clone(),
        progress: !a.run.json && !quiet,
        report: !a.run.no_report,
        write_layouts: a.write_layouts.clone(),
    };
    let (r, dir) = spans(&s, &opts)?;
    if a.run.json {
        super::print_json(&r);
    } else if !quiet {
        print!("{}", spans_table(&r));
        println!("wrote {}", dir.display());
    }
    super::say_report(&a.run, quiet, &dir)
}
