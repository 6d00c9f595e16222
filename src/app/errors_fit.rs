//! `ocrtol errors-fit`: the short-wave σ, long-wave std and correlation length fitted to
//! surveys of installed sections (`crate::errors::fit`), with their 95 % intervals, a Q–Q check
//! and the `[errors]` block to paste into a study. Results (with `--out DIR`): qq.csv,
//! errors.toml, study.resolved.toml, errors_fit.json (last).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use super::run::{RunSpec, take_folder};
use super::{AppError, io_fail, read_offsets_file};
use crate::errors::fit::{FitSettings, MIN_BOOTSTRAP, fit_surveys};
use crate::model::Section;
use crate::report::files::write_atomic;
use crate::results::errors_fit::*;
use crate::results::resolved::fnv_hex;
use crate::study::Study;

/// Options of `ocrtol errors-fit`.
#[derive(Debug, Clone)]
pub struct ErrorsFitOptions {
    /// The survey files.
    pub surveys: Vec<PathBuf>,
    /// How to fit.
    pub settings: FitSettings,
    /// Results folder (None: no files).
    pub out: Option<PathBuf>,
    /// Replace a different study's result in `out`.
    pub force: bool,
}

/// Refuses bad options naming the flag (exit code 2), before anything is read.
fn check_options(o: &ErrorsFitOptions) -> Result<(), AppError> {
    let s = &o.settings;
    if o.surveys.is_empty() {
        return Err(AppError::BadInput(
            "errors-fit needs at least one SURVEY file (the offsets of one installed section \
             each, in the --offsets-mm format)"
                .into(),
        ));
    }
    if !(s.resolution_m.is_finite() && s.resolution_m > 0.0) {
        return Err(AppError::BadInput(format!(
            "--resolution-mm = {}: must be a finite number of mm > 0 (the survey's rounding step)",
            s.resolution_m * 1e3
        )));
    }
    if s.bootstrap < MIN_BOOTSTRAP {
        return Err(AppError::BadInput(format!(
            "--bootstrap = {}: must be at least {MIN_BOOTSTRAP} for a 95 % interval",
            s.bootstrap
        )));
    }
    if s.resampled == 0 || s.resampled > s.bootstrap {
        return Err(AppError::BadInput(format!(
            "--resampled = {}: must be from 1 to --bootstrap ({})",
            s.resampled, s.bootstrap
        )));
    }
    Ok(())
}

/// The interior offsets [m] of every survey, each parsed on the section's supports `x`.
fn read_surveys(paths: &[PathBuf], x: &[f64]) -> Result<Vec<Vec<f64>>, AppError> {
    paths
        .iter()
        .map(|p| {
            let s = read_offsets_file(p)?.parse(x)?;
            Ok(s.offsets_m[1..s.offsets_m.len() - 1].to_vec())
        })
        .collect()
}

/// Fingerprint of the surveys' offsets and the fit's options.
fn survey_hash(d: &[Vec<f64>], s: &FitSettings) -> String {
    let mut text = format!(
        "{:e} {} {} {}\n",
        s.resolution_m, s.bootstrap, s.resampled, s.seed
    );
    for v in d.iter().flatten() {
        let _ = writeln!(text, "{v:e}");
    }
    fnv_hex(&text)
}

/// Fits the surveys; with `out`, takes the folder before the fit and writes the results.
pub fn errors_fit(study: &Study, o: &ErrorsFitOptions) -> Result<ErrorsFitReport, AppError> {
    let t0 = Instant::now();
    check_options(o)?;
    let section = Section::new(&study.section).map_err(|e| AppError::BadInput(e.to_string()))?;
    let x = &section.support_x;
    let surveys = read_surveys(&o.surveys, x)?;
    let interior = &x[1..x.len() - 1];
    let hash = survey_hash(&surveys, &o.settings);
    let (rd, study_hash) = match &o.out {
        Some(dir) => {
            let start = crate::sim::start(&study.model())?;
            let spec = RunSpec {
                command: "errors-fit",
                result: ERRORS_FIT,
                what: "this errors-fit run",
                bytes_per_sample: 0,
                samples: None,
                out: Some(dir.clone()),
                force: o.force,
                resume: false,
                identity: vec![("survey_hash", hash.clone().into())],
                keep: None,
                report: false,
            };
            let (rd, h) = take_folder(study, Some(start), &spec)?;
            let mut resolved = study.clone();
            resolved.run.x_start_m = Some(start.x_start);
            resolved.run.run_in_m = Some(start.run_in);
            super::write_resolved_study(&rd.work, &resolved, None)?;
            (Some(rd), h)
        }
        None => (None, super::study_hash(study, None)),
    };
    let fit = fit_surveys(interior, &surveys, &o.settings)
        .map_err(|e| AppError::BadInput(e.to_string()))?;
    let header = super::run::header(study, &study_hash, None, errors_fit_units());
    let names = o.surveys.iter().map(|p| p.display().to_string()).collect();
    let mut report = ErrorsFitReport::new(header, names, hash, &fit, &o.settings);
    report.elapsed_s = t0.elapsed().as_secs_f64();
    super::finite::check("the errors-fit result", &report)?;
    if let Some(rd) = &rd {
        write_text(&rd.work.join(QQ_CSV), &qq_csv(&fit.qq.points))?;
        write_text(&rd.work.join(ERRORS_TOML), &paste_block(&report))?;
        super::write_json(&rd.work.join(ERRORS_FIT), &report)?;
        rd.finish(ERRORS_FIT, &[])?;
    }
    Ok(report)
}

fn write_text(path: &Path, text: &str) -> Result<(), AppError> {
    write_atomic(path, text.as_bytes()).map_err(io_fail(path))
}

/// "4.12 mm [3.01, 5.20]".
fn with_interval(e: &Estimate, unit: &str, decimals: usize) -> String {
    format!(
        "{:.d$} {unit}  [{:.d$}, {:.d$}]",
        e.estimate,
        e.interval[0],
        e.interval[1],
        d = decimals
    )
}

/// The terminal summary.
pub fn summary_text(r: &ErrorsFitReport) -> String {
    let mut s = format!(
        "errors-fit: {} surveys of {} interior supports, resolution {} mm (rounding noise \
         q²/12), {} bootstrap replicates\n",
        r.surveys.len(),
        r.interior_supports,
        r.resolution_mm,
        r.bootstrap
    );
    let rows = [
        ("short-wave σ", with_interval(&r.sigma_mm, "mm", 2)),
        (
            "long-wave std",
            with_interval(&r.long_wave_sigma_mm, "mm", 2),
        ),
        (
            "correlation length ℓ",
            with_interval(&r.correlation_length_m, "m", 1),
        ),
        (
            "absolute std √(σ²+σ_l²)",
            with_interval(&r.absolute_std_mm, "mm", 2),
        ),
    ];
    s.push_str("                           estimate   95 % interval (percentile bootstrap)\n");
    for (name, v) in rows {
        let _ = writeln!(s, "  {name:<24} {v}");
    }
    let _ = writeln!(s, "  long-wave ratio σ_l/σ      {:.3}", r.sigma_ratio);
    let _ = writeln!(
        s,
        "  log-likelihood             {:.2} (offsets in m)",
        r.log_likelihood
    );
    let _ = writeln!(
        s,
        "  Q–Q of whitened residuals  correlation {:.4}, largest |deviation| {:.3} ({} points)",
        r.qq.correlation, r.qq.max_deviation, r.qq.points
    );
    if r.length_at_bound {
        s.push_str(
            "  note: ℓ sits at a bound of its guard range (0.5 m … 10 km): the surveys do not \
             determine it\n",
        );
    }
    let _ = write!(
        s,
        "\nPaste into the study (keep its other [errors] keys):\n\n{}",
        paste_block(r)
    );
    s
}

/// `ocrtol errors-fit`: fits, prints the summary (or JSON), writes the folder with `--out`.
pub fn command(a: &crate::cli::ErrorsFitArgs, quiet: bool) -> Result<(), AppError> {
    let study = super::load_study_warned(&a.study)?;
    super::set_threads(a.threads)?;
    let opts = ErrorsFitOptions {
        surveys: a.surveys.clone(),
        settings: FitSettings {
            resolution_m: a.resolution_mm * 1e-3,
            bootstrap: a.bootstrap,
            resampled: a.resampled,
            seed: a.seed.unwrap_or(study.errors.seed),
        },
        out: a.out.clone(),
        force: a.force,
    };
    let r = errors_fit(&study, &opts)?;
    if a.json {
        super::print_json(&r);
    } else if !quiet {
        print!("{}", summary_text(&r));
        if let Some(d) = &a.out {
            println!("wrote {}", d.display());
        }
    }
    Ok(())
}
