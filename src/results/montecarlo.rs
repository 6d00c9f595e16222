//! summary.json (the Monte Carlo of every σ), samples.csv, inputs.csv and the files of a running
//! or interrupted Monte Carlo (what `--resume` continues from).

use crate::errors::ErrorModel;
use std::fmt::Write as _;
use std::io::Write;

use serde::{Deserialize, Serialize};

use super::csv_format::{count, flag, force_n, length_m, length_mm, probability};
use super::{INDICATOR_UNITS, ResultHeader, Units, offset_mm, units};
use crate::sim::Indicators;
use crate::surrogate::montecarlo::{CaseSummary, sample_offsets};
use crate::surrogate::{AffineSurrogate, CaseResult, Method, SampleMethod, SampleResult};

/// summary.json (and the `--json` output).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct McSummary {
    /// What produced it.
    #[serde(flatten)]
    pub header: ResultHeader,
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
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SurrogateInfo {
    /// Supports with offsets (sensitivity lanes).
    pub free_supports: usize,
    /// Wall time of the nominal + sensitivity run [s].
    pub build_s: f64,
    /// Rail modes of the modal solver.
    pub modes: Option<usize>,
}

/// Header of samples.csv: one row per σ and sample, units in the names.
pub const SAMPLES_HEADER: &str = "sigma_mm,sample,max_n,min_n,mean_n,std_n,filtered_max_n,\
filtered_min_n,filtered_mean_n,filtered_std_n,stat_max_n,stat_min_n,contact_loss,loss_any,\
loss_time_fraction,first_loss_x_m,method";

/// Appends the rows of one case to samples.csv (number formats of `csv_format`).
pub fn write_sample_rows(w: &mut impl Write, c: &CaseResult) -> std::io::Result<()> {
    let sigma = length_mm(c.sigma_mm);
    for (i, r) in c.samples.iter().enumerate() {
        let d = &r.indicators;
        let forces = [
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
        ]
        .map(force_n)
        .join(",");
        writeln!(
            w,
            "{sigma},{},{forces},{},{},{},{},{}",
            count(i),
            flag(d.contact_loss),
            flag(d.loss_any),
            probability(d.loss_time_fraction),
            d.first_loss_x_m.map_or(String::new(), length_m),
            r.method.as_str()
        )?;
    }
    Ok(())
}

/// Appends one case's indicators to the resume file, exactly (shortest round-trip decimals):
/// one line per sample, `method` then the fields of [`Indicators`] in order.
pub fn write_exact_rows(w: &mut impl Write, c: &CaseResult) -> std::io::Result<()> {
    for r in &c.samples {
        let d = &r.indicators;
        writeln!(
            w,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            r.method.as_str(),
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
            d.loss_time_fraction,
            d.loss_any,
            d.first_loss_x_m.map_or(String::new(), |x| x.to_string()),
        )?;
    }
    Ok(())
}

/// Reads one line of the resume file back.
pub fn parse_exact_row(line: &str) -> Option<SampleResult> {
    let f: Vec<&str> = line.split(',').collect();
    if f.len() != 15 {
        return None;
    }
    let x = |i: usize| f[i].parse::<f64>().ok();
    let b = |i: usize| f[i].parse::<bool>().ok();
    Some(SampleResult {
        method: match f[0] {
            "surrogate" => SampleMethod::Surrogate,
            "direct" => SampleMethod::Direct,
            _ => return None,
        },
        indicators: Indicators {
            max: x(1)?,
            min: x(2)?,
            mean: x(3)?,
            std: x(4)?,
            filtered_max: x(5)?,
            filtered_min: x(6)?,
            filtered_mean: x(7)?,
            filtered_std: x(8)?,
            stat_max: x(9)?,
            stat_min: x(10)?,
            contact_loss: b(11)?,
            loss_time_fraction: x(12)?,
            loss_any: b(13)?,
            first_loss_x_m: if f[14].is_empty() { None } else { Some(x(14)?) },
        },
    })
}

/// inputs.csv: per σ and sample, the offset of every support [mm] as applied (supports counted
/// from 0; the two end supports are 0), in the rows of samples.csv.
pub fn write_inputs_csv(
    w: &mut impl Write,
    sur: &AffineSurrogate,
    model: &ErrorModel,
    sigmas: &[f64],
    n: usize,
) -> std::io::Result<()> {
    let supports = sur.full_offsets(&vec![0.0; sur.free_supports()]).len();
    let width = format!("{}", supports.saturating_sub(1)).len().max(2);
    let mut s = String::from("sigma_mm,sample");
    for k in 0..supports {
        let _ = write!(s, ",d{k:0width$}_mm");
    }
    writeln!(w, "{s}")?;
    for &sigma in sigmas {
        for i in 0..n {
            let d = sample_offsets(model, i, sigma);
            let mut s = format!("{},{}", length_mm(sigma), count(i));
            for v in sur.full_offsets(&d) {
                let _ = write!(s, ",{}", offset_mm(v));
            }
            writeln!(w, "{s}")?;
        }
    }
    Ok(())
}

/// File names of the results: final, and while the run is going.
pub const SAMPLES: &str = "samples.csv";
pub const SUMMARY: &str = "summary.json";
pub const SAMPLES_RUNNING: &str = "samples.in-progress.csv";
pub const SUMMARY_RUNNING: &str = "summary.in-progress.json";
pub const INPUTS: &str = "inputs.csv";

/// Units of summary.json's fields.
pub fn summary_units() -> Units {
    let mut u = units(INDICATOR_UNITS);
    u.extend(units(&[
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

/// The units of the rare-event fields (`--rare-events` only).
pub fn rare_units() -> Units {
    units(&[
        ("p_loss_is", "-"),
        ("p_loss_bounds", "-"),
        ("p_max_is", "-"),
        ("p_max_bounds", "-"),
        ("p_min_is", "-"),
        ("p_min_bounds", "-"),
        ("is_samples", "-"),
        ("is_touch_before_range", "-"),
        ("is_s", "s"),
    ])
}

/// Where an interrupted run stands: written to the temporary folder after every finished σ
/// case (after the rows of that case are on disk), read by `--resume`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct McProgress {
    /// The resolved study and method of the run.
    pub study_hash: String,
    /// The method, as the run's identity records it.
    pub method: serde_json::Value,
    /// One entry per finished case, in the order of the study's σ list.
    pub cases: Vec<ProgressCase>,
}

/// One finished case of an interrupted run.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ProgressCase {
    /// σ [mm].
    pub sigma_mm: f64,
    /// Wall time of the case [s].
    pub elapsed_s: f64,
    /// Lengths of samples.in-progress.csv and the exact file once this case was written.
    pub samples_bytes: u64,
    /// See `samples_bytes`.
    pub exact_bytes: u64,
}

/// Temporary files of a running Monte Carlo (in the temporary folder).
pub const PROGRESS: &str = "progress.json";
pub const EXACT_RUNNING: &str = "indicators.in-progress.csv";
