//! `ocrtol montecarlo`: every σ of the study with N samples each, results in a folder.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::Serialize;

use super::section_files::{write_examples, write_section_files};
use super::{AppError, progress_bar, remove_stale, write_resolved_study};
use crate::report::files::{ensure_writable_dir, write_atomic};
use crate::sim::{Indicators, Simulator};
use crate::study::{ErrorSettings, Study};
use crate::surrogate::montecarlo::{CaseSummary, sample_offsets, summarize};
use crate::surrogate::{AffineSurrogate, CaseResult, Method, run_case};

/// Options of the command line that override the study.
#[derive(Debug, Clone)]
pub struct McOptions {
    /// Samples per σ.
    pub samples: Option<usize>,
    /// σ values [mm].
    pub sigma_mm: Option<Vec<f64>>,
    /// Surrogate or direct.
    pub method: Method,
    /// Output folder.
    pub out: Option<PathBuf>,
    /// Show a progress bar on stderr.
    pub progress: bool,
    /// Also write inputs.csv (the offsets of every sample).
    pub inputs: bool,
}

/// summary.json (and the `--json` output).
#[derive(Debug, Clone, Serialize)]
pub struct McSummary {
    /// Version of this file's layout.
    pub format_version: u32,
    /// Fingerprint of the study's physics (see README, "Reading the report").
    pub model_hash: String,
    /// Study name.
    pub study: String,
    /// ocrtol version that produced it.
    pub tool_version: String,
    /// Command line that produced it.
    pub command_line: String,
    /// Field name → unit of every number in this file.
    pub units: super::Units,
    /// Distribution of the standardised offsets (`normal`, `truncated-normal`, `uniform`).
    pub distribution: crate::study::Distribution,
    /// Truncation bound / uniform half-width in units of σ (unused by `normal`).
    pub truncation_sigmas: f64,
    /// Master seed.
    pub seed: u64,
    /// Method.
    pub method: Method,
    /// Whether every case finished (false in a file written while the run was going).
    pub complete: bool,
    /// Indicators of the nominal section (σ = 0).
    pub nominal: Indicators,
    /// Surrogate build: lanes and wall time [s].
    pub surrogate: SurrogateInfo,
    /// One entry per σ.
    pub cases: Vec<CaseSummary>,
    /// Wall time of the whole run [s].
    pub elapsed_s: f64,
}

/// Facts about the surrogate.
#[derive(Debug, Clone, Serialize)]
pub struct SurrogateInfo {
    /// Supports with offsets (sensitivity lanes).
    pub free_supports: usize,
    /// Wall time of the nominal + sensitivity run [s].
    pub build_s: f64,
    /// Rail modes of the modal solver.
    pub modes: Option<usize>,
}

fn check_options(study: &Study, o: &McOptions) -> Result<Study, AppError> {
    let mut s = super::with_samples(study, o.samples)?;
    if let Some(list) = &o.sigma_mm {
        for &v in list {
            if !(v.is_finite() && v >= 0.0) {
                return Err(AppError::BadInput(format!(
                    "--sigma-mm = {v}: every σ must be a finite number ≥ 0 mm"
                )));
            }
        }
        if list.is_empty() {
            return Err(AppError::BadInput("--sigma-mm: give at least one σ".into()));
        }
        s.errors.sigma_mm = list.clone();
    }
    s.validate()?;
    Ok(s)
}

/// Header of samples.csv: one row per σ and sample, units in the names.
pub const SAMPLES_HEADER: &str = "sigma_mm,sample,max_n,min_n,mean_n,std_n,filtered_max_n,\
filtered_min_n,filtered_mean_n,filtered_std_n,stat_max_n,stat_min_n,contact_loss,loss_any,\
loss_time_fraction,first_loss_x_m,method";

fn samples_csv(cases: &[CaseResult]) -> String {
    let mut s = String::from(SAMPLES_HEADER);
    s.push('\n');
    for c in cases {
        for (i, r) in c.samples.iter().enumerate() {
            let d = &r.indicators;
            let _ = writeln!(
                s,
                "{},{},{:.9},{:.9},{:.9},{:.9},{:.9},{:.9},{:.9},{:.9},{:.9},{:.9},{},{},{:.9},{},{}",
                c.sigma_mm,
                i,
                d.max,
                d.min,
                d.mean,
                d.std,
                d.filtered_max,
                d.filtered_min,
                d.filtered_mean,
                d.filtered_std,
                d.stat_max,
                d.stat_min,
                d.contact_loss,
                d.loss_any,
                d.loss_time_fraction,
                d.first_loss_x_m
                    .map_or(String::new(), |x| format!("{x:.6}")),
                r.method.as_str()
            );
        }
    }
    s
}

/// inputs.csv: per σ and sample, the offset of every support [mm] as applied (supports counted
/// from 0; the two end supports are 0), in the rows of samples.csv.
fn inputs_csv(sur: &AffineSurrogate, errors: &ErrorSettings, sigmas: &[f64], n: usize) -> String {
    let supports = sur.full_offsets(&vec![0.0; sur.free_supports()]).len();
    let width = format!("{}", supports.saturating_sub(1)).len().max(2);
    let mut s = String::from("sigma_mm,sample");
    for k in 0..supports {
        let _ = write!(s, ",d{k:0width$}_mm");
    }
    s.push('\n');
    for &sigma in sigmas {
        for i in 0..n {
            let d = sample_offsets(errors, sur.free_supports(), i, sigma);
            let _ = write!(s, "{sigma},{i}");
            for v in sur.full_offsets(&d) {
                let _ = write!(s, ",{}", super::offset_mm(v));
            }
            s.push('\n');
        }
    }
    s
}

/// File names of the results: final, and while the run is going.
const SAMPLES: &str = "samples.csv";
const SUMMARY: &str = "summary.json";
const SAMPLES_RUNNING: &str = "samples.in-progress.csv";
const SUMMARY_RUNNING: &str = "summary.in-progress.json";
const INPUTS: &str = "inputs.csv";

/// Units of summary.json's fields.
fn summary_units() -> super::Units {
    let mut u = super::units(super::INDICATOR_UNITS);
    u.extend(super::units(&[
        ("format_version", "-"),
        ("seed", "-"),
        ("truncation_sigmas", "σ"),
        ("free_supports", "-"),
        ("build_s", "s"),
        ("modes", "-"),
        ("sigma_mm", "mm"),
        ("offset_std_mm", "mm"),
        ("samples", "-"),
        ("direct_samples", "-"),
        ("range", "N"),
        ("sd", "N"),
        ("p01", "N"),
        ("p05", "N"),
        ("p50", "N"),
        ("p95", "N"),
        ("p99", "N"),
        ("p_loss", "-"),
        ("p_loss_ci", "-"),
        ("p_loss_any", "-"),
        ("frac_std_below_nominal", "-"),
        ("elapsed_s", "s"),
    ]));
    u
}

fn write_results(
    dir: &Path,
    cases: &[CaseResult],
    summary: &McSummary,
    names: (&str, &str),
) -> Result<(), AppError> {
    let fail = |p: &Path, e: std::io::Error| {
        AppError::Failed(format!("cannot write {}: {e}", p.display()))
    };
    let p = dir.join(names.0);
    write_atomic(&p, samples_csv(cases).as_bytes()).map_err(|e| fail(&p, e))?;
    let p = dir.join(names.1);
    let json = serde_json::to_string_pretty(summary).expect("summary serialises");
    write_atomic(&p, json.as_bytes()).map_err(|e| fail(&p, e))
}

/// Runs the Monte Carlo; writes study.resolved.toml, samples.csv and summary.json to the output
/// folder. Results of an earlier run there are removed first. While the run goes, the finished
/// cases are kept in samples.in-progress.csv and summary.in-progress.json (`complete: false`),
/// so an interrupted run keeps them and never leaves a file with a final name that is not final.
pub fn montecarlo(study: &Study, o: &McOptions) -> Result<(McSummary, PathBuf), AppError> {
    let t0 = Instant::now();
    let study = check_options(study, o)?;
    let sim = Simulator::new(&study.model())?;
    let dir = o.out.clone().unwrap_or_else(|| super::default_out(&study));
    ensure_writable_dir(&dir)
        .map_err(|e| AppError::BadInput(format!("output folder {}: {e}", dir.display())))?;
    remove_stale(
        &dir,
        &[SAMPLES, SUMMARY, SAMPLES_RUNNING, SUMMARY_RUNNING, INPUTS],
    )?;
    write_resolved_study(&dir, &study, Some(&sim))?;

    let nominal_trace = sim.simulate_offsets(&vec![0.0; sim.supports()]);
    let nominal = sim.indicators(&nominal_trace.force);
    let sur = AffineSurrogate::build(&sim);
    let n = study.errors.samples;
    let total = (n * study.errors.sigma_mm.len()) as u64;
    let bar = progress_bar(total, "samples", o.progress);
    let mut summary = McSummary {
        format_version: 1,
        model_hash: super::model_hash(&study),
        study: study.name.clone(),
        tool_version: super::TOOL_VERSION.to_string(),
        command_line: super::command_line(),
        units: summary_units(),
        distribution: study.errors.distribution,
        truncation_sigmas: study.errors.truncation_sigmas,
        seed: study.errors.seed,
        method: o.method,
        complete: false,
        nominal,
        surrogate: SurrogateInfo {
            free_supports: sur.free_supports(),
            build_s: sur.build_s,
            modes: sim.modes(),
        },
        cases: Vec::new(),
        elapsed_s: 0.0,
    };
    let mut cases = Vec::new();
    for &sigma in &study.errors.sigma_mm {
        bar.set_message(format!("σ = {sigma} mm"));
        let case = run_case(&sur, &study.errors, sigma, n, o.method, &|k| {
            bar.inc(k as u64)
        });
        summary.cases.push(summarize(&case, nominal.std));
        cases.push(case);
        summary.elapsed_s = t0.elapsed().as_secs_f64();
        write_results(&dir, &cases, &summary, (SAMPLES_RUNNING, SUMMARY_RUNNING))?;
    }
    bar.finish_and_clear();
    summary.complete = true;
    summary.elapsed_s = t0.elapsed().as_secs_f64();
    write_section_files(&dir, &sim, &sur)?;
    write_examples(&dir, &sim, &sur, &study.errors, &study.errors.sigma_mm)?;
    if o.inputs {
        let p = dir.join(INPUTS);
        let text = inputs_csv(&sur, &study.errors, &study.errors.sigma_mm, n);
        write_atomic(&p, text.as_bytes()).map_err(super::io_fail(&p))?;
    }
    write_results(&dir, &cases, &summary, (SAMPLES, SUMMARY))?;
    remove_stale(&dir, &[SAMPLES_RUNNING, SUMMARY_RUNNING])?;
    Ok((summary, dir))
}

/// Human-readable table of a summary.
pub fn summary_table(s: &McSummary) -> String {
    let mut t = format!(
        "study {}: nominal window std {:.3} N, max {:.2} N, min {:.2} N\n",
        s.study, s.nominal.std, s.nominal.max, s.nominal.min
    );
    if s.cases.iter().any(|c| c.offset_std_mm != c.sigma_mm) {
        let _ = writeln!(
            t,
            "offsets {} (±{} σ): their standard deviation is the column offset std, not σ",
            serde_json::to_value(s.distribution)
                .ok()
                .and_then(|v| v.as_str().map(str::to_string))
                .unwrap_or_default(),
            s.truncation_sigmas
        );
    }
    let row = |t: &mut String, c: [&str; 11]| {
        let _ = writeln!(
            t,
            "{:>9} {:>10} {:>8} {:>7} {:>11} {:>11} {:>11} {:>9} {:>19} {:>10} {:>8}",
            c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7], c[8], c[9], c[10]
        );
    };
    row(
        &mut t,
        [
            "σ [mm]",
            "offset std",
            "samples",
            "direct",
            "std mean",
            "max p95",
            "min p05",
            "p_loss",
            "95 % CI",
            "p_loss_any",
            "time",
        ],
    );
    row(
        &mut t,
        [
            "", "[mm]", "", "", "[N]", "[N]", "[N]", "[-]", "[-]", "[-]", "[s]",
        ],
    );
    for c in &s.cases {
        row(
            &mut t,
            [
                &format!("{}", c.sigma_mm),
                &format!("{:.4}", c.offset_std_mm),
                &format!("{}", c.samples),
                &format!("{}", c.direct_samples),
                &format!("{:.3}", c.std.mean),
                &format!("{:.2}", c.max.p95),
                &format!("{:.2}", c.min.p05),
                &format!("{:.4}", c.p_loss),
                &format!("[{:.4}, {:.4}]", c.p_loss_ci.0, c.p_loss_ci.1),
                &format!("{:.4}", c.p_loss_any),
                &format!("{:.2}", c.elapsed_s),
            ],
        );
    }
    let _ = writeln!(
        t,
        "total {:.1} s (surrogate build {:.2} s)",
        s.elapsed_s, s.surrogate.build_s
    );
    t
}
