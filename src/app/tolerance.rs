//! `ocrtol tolerance`: reads the study, runs the tolerance engine ([`crate::tolerance::design`])
//! on its run, writes tolerance.json, thresholds.csv, curves.csv and the section files.

use std::path::PathBuf;
use std::time::Instant;

use super::bars::Bars;
use super::run::{Run, RunSpec};
use super::{AppError, io_fail, write_json};
use crate::report::files::write_atomic;
use crate::results::tolerance::{
    CURVES, FRONTIER, THRESHOLDS, TOLERANCE, ToleranceFile, curves_csv, frontier_csv,
    thresholds_csv, tolerance_units,
};
use crate::study::Study;
use crate::surrogate::AffineSurrogate;
use crate::tolerance::allocation::allocate;
use crate::tolerance::expected::expected_failures;
use crate::tolerance::frontier::{NEEDS_LONG_WAVE, frontier};
use crate::tolerance::multifidelity::{MfDesign, MfRun, mf_design};
use crate::tolerance::{Criteria, DesignSettings, Method, design};

/// Options of the command line that override the study.
#[derive(Debug, Clone)]
pub struct TolOptions {
    /// Samples (default: the study's `errors.samples`).
    pub samples: Option<usize>,
    /// `--method` (None: exact, or multifidelity with stiffness or position errors).
    pub method: Option<Method>,
    /// Output folder.
    pub out: Option<PathBuf>,
    /// Show progress bars on stderr.
    pub progress: bool,
    /// Write the report once the result is in (not `--no-report`).
    pub report: bool,
    /// Replace the finished result of a different study in the output folder.
    pub force: bool,
    /// σ* along every long-wave ratio (`--frontier`).
    pub frontier: bool,
}

/// Memory a tolerance run takes per sample [bytes], measured (docs/performance.md): the
/// per-sample thresholds, moments and indicators of the samples and of the confirmation run.
pub const TOL_BYTES_PER_SAMPLE: u64 = 400;

/// Runs the tolerance design; writes study.resolved.toml, thresholds.csv, curves.csv and
/// tolerance.json (last: a folder holds a finished run exactly when it holds tolerance.json).
pub fn tolerance(study: &Study, o: &TolOptions) -> Result<(ToleranceFile, PathBuf), AppError> {
    let t0 = Instant::now();
    let bars = Bars::new(o.progress);
    let method = resolve_method(study, o)?;
    let spec = RunSpec {
        command: "tolerance",
        result: TOLERANCE,
        what: "this tolerance run",
        bytes_per_sample: TOL_BYTES_PER_SAMPLE,
        samples: o.samples,
        out: o.out.clone(),
        force: o.force,
        resume: false,
        keep: None,
        report: o.report,
        identity: vec![(
            "method",
            serde_json::to_value(method).expect("method serialises"),
        )],
    };
    if o.frontier && study.errors.long_wave.is_none() {
        return Err(AppError::BadInput(NEEDS_LONG_WAVE.into()));
    }
    let run = Run::new(study, &spec, &bars)?;
    let sur = run.surrogate(&bars);
    let ctx = run.context(&sur);
    let d = design(&ctx, &DesignSettings::tolerance(method), &bars)?;
    let multifidelity = match &run.assembly {
        Some(a) => Some(assembly_design(
            &run,
            &ctx,
            a,
            method,
            (d.sigma_star, &d.active_limit),
            &bars,
        )?),
        None => None,
    };
    let frontier = if o.frontier {
        frontier(&ctx, &bars)
    } else {
        None
    };
    let allocation = match &run.study.errors.allocation {
        Some(a) => Some(
            allocate(&ctx, a.max_ratio, &bars)
                .map_err(|e| AppError::BadInput(format!("errors.allocation: {e}")))?,
        ),
        None => None,
    };
    let expected_failures = run.study.errors.survey_fit.as_ref().map(|f| {
        let sigma = run.study.errors.sigma_mm[0];
        expected_failures(&ctx, sigma, f.surveys, &f.resampled, &bars)
    });
    let file = ToleranceFile {
        header: run.header(tolerance_units()),
        design: d,
        frontier,
        allocation,
        expected_failures,
        multifidelity,
        elapsed_s: t0.elapsed().as_secs_f64(),
        phases_s: bars.phases(),
    };
    write(&run, &sur, &file)?;
    Ok((file, run.dir()))
}

/// The method of a run: `--method`, by default exact, or multifidelity with stiffness or
/// position errors; refuses a method that does not fit the study's errors (exit 2).
fn resolve_method(study: &Study, o: &TolOptions) -> Result<Method, AppError> {
    let assembly = study.errors.has_assembly_errors();
    let method = o.method.unwrap_or(if assembly {
        Method::Multifidelity
    } else {
        Method::Exact
    });
    if assembly && !method.is_assembly() {
        return Err(AppError::BadInput(format!(
            "--method {}: the study has stiffness or position errors, which change the system \
             matrices, so the affine map is not the simulation: use --method multifidelity \
             (their default) or --method direct",
            method.as_str()
        )));
    }
    if !assembly && method.is_assembly() {
        return Err(AppError::BadInput(format!(
            "--method {}: judges stiffness or position errors ([errors.support_stiffness], \
             [errors.support_position], [errors.flange_position] at a level > 0), and the study \
             has none: use --method exact (the default) or search",
            method.as_str()
        )));
    }
    if assembly && o.frontier {
        return Err(AppError::BadInput(
            "--frontier: not built for stiffness or position errors (it runs the exact method \
             along long-wave ratios)"
                .into(),
        ));
    }
    Ok(method)
}

/// The σ* of the heights given the study's stiffness and position errors: multi-fidelity, or
/// every sample simulated directly (`--method direct`).
fn assembly_design(
    run: &Run,
    ctx: &crate::tolerance::Context,
    errors: &crate::errors::assembly::AssemblyErrors,
    method: Method,
    heights_alone: (f64, &str),
    obs: &dyn crate::progress::Observe,
) -> Result<MfDesign, AppError> {
    let m = run.study.errors.multifidelity_or_default();
    let samples = run.study.errors.samples;
    let settings = match method {
        Method::Direct => MfRun {
            direct_min: samples,
            direct_max: samples,
            table: false,
            direct_only: true,
        },
        _ => MfRun {
            direct_min: m.direct_min,
            direct_max: m.direct_max,
            table: m.table,
            direct_only: false,
        },
    };
    let d = mf_design(ctx, errors, settings, heights_alone, obs)?;
    if d.scan.sigma_star == 0.0 {
        let need = (crate::stats::normal::inv_phi(ctx.limits.confidence)
            / d.scan.criteria.iter().map(|c| c.limit).fold(1.0, f64::min))
        .ceil();
        return Err(crate::tolerance::ToleranceError::NominalFails {
            limit: d.scan.active_limit.clone(),
            why: format!(
                "with {} direct simulations the multi-fidelity bound is not within the limit even \
                 at σ → 0 (its floor z/n: the low-fidelity model is trusted no further than n \
                 direct samples can check); raise errors.multifidelity.direct_max (and \
                 direct_min) to at least {need}",
                d.direct
            ),
        }
        .into());
    }
    Ok(d)
}

/// Writes the run's files and moves them into the output folder, tolerance.json last.
fn write(run: &Run, sur: &AffineSurrogate, file: &ToleranceFile) -> Result<(), AppError> {
    let work = &run.folder.work;
    super::section_files::write_section_files(work, &run.sim, sur)?;
    let criteria = Criteria::new(&run.study.limits);
    let d = &file.design;
    if let Some(thr) = &d.thresholds {
        let p = work.join(THRESHOLDS);
        write_atomic(&p, thresholds_csv(thr, &criteria).as_bytes()).map_err(io_fail(&p))?;
    }
    if let (Some(c), Some(f)) = (&d.curves, &d.fits) {
        let p = work.join(CURVES);
        let text = curves_csv(c, &criteria, d.samples as u64, f);
        write_atomic(&p, text.as_bytes()).map_err(io_fail(&p))?;
    }
    if let Some(f) = &file.frontier {
        let p = work.join(FRONTIER);
        write_atomic(&p, frontier_csv(f).as_bytes()).map_err(io_fail(&p))?;
    }
    write_json(&work.join(TOLERANCE), file)?;
    run.folder
        .finish(TOLERANCE, &[THRESHOLDS, CURVES, FRONTIER])
}

/// `ocrtol tolerance`: runs, prints the answer (table or JSON), writes the report.
pub fn command(a: &crate::cli::ToleranceArgs, quiet: bool) -> Result<(), AppError> {
    super::set_threads(a.run.threads)?;
    let s = super::load_study_warned(&a.study)?;
    let opts = TolOptions {
        force: a.run.force,
        samples: a.samples,
        method: a.method,
        out: a.run.out.clone(),
        progress: !a.run.json && !quiet,
        report: !a.run.no_report,
        frontier: a.frontier,
    };
    let (r, dir) = tolerance(&s, &opts)?;
    if a.run.json {
        super::print_json(&r);
    } else if !quiet {
        print!("{}", crate::report::text::tolerance::tolerance_table(&r));
        println!("wrote {}", dir.display());
    }
    super::say_report(&a.run, quiet, &dir)
}
