//! errors_fit.json (the fit of the error model to surveys), qq.csv (its Q–Q points) and
//! errors.toml (the `[errors]` block to paste into a study), as `ocrtol errors-fit --out`
//! writes them.

use std::fmt::Write as _;

use serde::{Deserialize, Serialize};

use super::{ResultHeader, Units, units};
use crate::errors::fit::{FitSettings, Interval, Params, QqPoint, SurveyFit};
use crate::study::FittedErrors;

/// The finished result of `errors-fit --out`: written last.
pub const ERRORS_FIT: &str = "errors_fit.json";
/// The Q–Q points.
pub const QQ_CSV: &str = "qq.csv";
/// The `[errors]` block to paste into a study.
pub const ERRORS_TOML: &str = "errors.toml";

/// Units of errors_fit.json's fields.
pub fn errors_fit_units() -> Units {
    units(&[
        ("format_version", "-"),
        ("resolution_mm", "mm"),
        ("bootstrap", "-"),
        ("seed", "-"),
        ("interior_supports", "-"),
        ("estimate", "the unit of the field it is in"),
        ("interval", "the unit of the field it is in"),
        ("sigma_mm", "mm"),
        ("long_wave_sigma_mm", "mm"),
        ("correlation_length_m", "m"),
        ("absolute_std_mm", "mm"),
        ("sigma_ratio", "-"),
        ("log_likelihood", "- (offsets in m)"),
        ("correlation", "-"),
        ("max_deviation", "-"),
        ("points", "-"),
        ("evaluations", "-"),
        ("elapsed_s", "s"),
    ])
}

/// An estimate with its 95 % interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Estimate {
    /// The maximum-likelihood estimate.
    pub estimate: f64,
    /// The 95 % percentile-bootstrap interval [lo, hi].
    pub interval: [f64; 2],
}

impl Estimate {
    fn scaled(estimate: f64, interval: Interval, scale: f64) -> Self {
        Estimate {
            estimate: estimate * scale,
            interval: [interval[0] * scale, interval[1] * scale],
        }
    }
}

/// The Q–Q check's figures.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct QqSummary {
    /// Pearson correlation of the Q–Q points.
    pub correlation: f64,
    /// Largest |whitened residual − normal quantile|.
    pub max_deviation: f64,
    /// Points (every interior support of every survey).
    pub points: usize,
}

/// errors_fit.json.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ErrorsFitReport {
    /// Layout version, producer, study fingerprints, units.
    #[serde(flatten)]
    pub header: ResultHeader,
    /// The survey files, as named on the command line.
    pub surveys: Vec<String>,
    /// Fingerprint of the surveys' offsets and the fit's options.
    pub survey_hash: String,
    /// Survey resolution q [mm].
    pub resolution_mm: f64,
    /// Bootstrap replicates.
    pub bootstrap: usize,
    /// Master seed of the bootstrap.
    pub seed: u64,
    /// Interior supports per survey.
    pub interior_supports: usize,
    /// Short-wave σ [mm].
    pub sigma_mm: Estimate,
    /// Long-wave std σ_l [mm].
    pub long_wave_sigma_mm: Estimate,
    /// Long-wave correlation length ℓ [m].
    pub correlation_length_m: Estimate,
    /// √(σ² + σ_l²) [mm].
    pub absolute_std_mm: Estimate,
    /// σ_l / σ at the estimate (`errors.long_wave.sigma_ratio`).
    pub sigma_ratio: f64,
    /// Log-likelihood at the estimate (offsets in m).
    pub log_likelihood: f64,
    /// Whether ℓ̂ sits at a guard bound (0.5 m or 10 km): the surveys do not fix ℓ.
    pub length_at_bound: bool,
    /// The Q–Q check.
    pub qq: QqSummary,
    /// The first bootstrap refits (`[errors.survey_fit] resampled`).
    pub resampled: Vec<FittedErrors>,
    /// Likelihood evaluations of the estimate.
    pub evaluations: u64,
    /// Wall time [s].
    pub elapsed_s: f64,
}

/// The fitted errors of `p` in the study's units.
pub fn fitted(p: &Params) -> FittedErrors {
    FittedErrors {
        sigma_mm: p.sigma_m * 1e3,
        long_wave_sigma_mm: p.long_wave_sigma_m * 1e3,
        correlation_length_m: p.correlation_length_m,
    }
}

impl ErrorsFitReport {
    /// The report of fit `f` (the header, surveys and options given).
    pub fn new(
        header: ResultHeader,
        surveys: Vec<String>,
        survey_hash: String,
        f: &SurveyFit,
        s: &FitSettings,
    ) -> Self {
        let e = &f.estimate;
        ErrorsFitReport {
            header,
            interior_supports: f.qq.points.len() / surveys.len().max(1),
            surveys,
            survey_hash,
            resolution_mm: s.resolution_m * 1e3,
            bootstrap: s.bootstrap,
            seed: s.seed,
            sigma_mm: Estimate::scaled(e.sigma_m, f.sigma_interval_m, 1e3),
            long_wave_sigma_mm: Estimate::scaled(e.long_wave_sigma_m, f.long_wave_interval_m, 1e3),
            correlation_length_m: Estimate::scaled(
                e.correlation_length_m,
                f.length_interval_m,
                1.0,
            ),
            absolute_std_mm: Estimate::scaled(e.absolute_std_m(), f.absolute_interval_m, 1e3),
            sigma_ratio: e.long_wave_sigma_m / e.sigma_m,
            log_likelihood: f.log_likelihood,
            length_at_bound: f.length_at_bound,
            qq: QqSummary {
                correlation: f.qq.correlation,
                max_deviation: f.qq.max_deviation,
                points: f.qq.points.len(),
            },
            resampled: f.resampled.iter().map(fitted).collect(),
            evaluations: f.evaluations,
            elapsed_s: 0.0,
        }
    }
}

/// qq.csv: `rank,normal_quantile,residual` (both standard scores, 6 decimals), sorted.
pub fn qq_csv(points: &[QqPoint]) -> String {
    let mut s = String::from("rank,normal_quantile,residual\n");
    for (i, p) in points.iter().enumerate() {
        let _ = writeln!(s, "{},{:.6},{:.6}", i + 1, p.normal, p.residual);
    }
    s
}

/// `v` rounded to `decimals` decimals for the paste block (`v` itself where that rounds a
/// positive value to 0, which the study would refuse).
fn rounded(v: f64, decimals: i32) -> f64 {
    let k = 10f64.powi(decimals);
    let r = (v * k).round() / k;
    if r == 0.0 { v } else { r }
}

/// One fitted set as a TOML inline table (mm to 3 decimals, ℓ to 0.1 m).
fn inline(f: &FittedErrors) -> String {
    format!(
        "{{ sigma_mm = {:?}, long_wave_sigma_mm = {:?}, correlation_length_m = {:?} }}",
        rounded(f.sigma_mm, 3),
        rounded(f.long_wave_sigma_mm, 3),
        rounded(f.correlation_length_m, 1)
    )
}

/// errors.toml: the `[errors]` block to paste into a study (replacing its `sigma_mm`, keeping
/// its other `[errors]` keys): σ̂, the long-wave part and the resampled fits.
pub fn paste_block(r: &ErrorsFitReport) -> String {
    let mut s = format!(
        "# ocrtol errors-fit of {} surveys: σ = {:.3} mm [{:.3}, {:.3}], long-wave std = {:.3} mm \
         [{:.3}, {:.3}], ℓ = {:.1} m [{:.1}, {:.1}] (95 % bootstrap intervals)\n",
        r.surveys.len(),
        r.sigma_mm.estimate,
        r.sigma_mm.interval[0],
        r.sigma_mm.interval[1],
        r.long_wave_sigma_mm.estimate,
        r.long_wave_sigma_mm.interval[0],
        r.long_wave_sigma_mm.interval[1],
        r.correlation_length_m.estimate,
        r.correlation_length_m.interval[0],
        r.correlation_length_m.interval[1],
    );
    let _ = write!(
        s,
        "[errors]\nsigma_mm = [{:?}]\n\n[errors.long_wave]\nsigma_ratio = {:?}\n\
         correlation_length_m = {:?}\n\n[errors.survey_fit]\nsurveys = {}\nresampled = [\n",
        rounded(r.sigma_mm.estimate, 3),
        rounded(r.sigma_ratio, 4),
        rounded(r.correlation_length_m.estimate, 1),
        r.surveys.len(),
    );
    for f in &r.resampled {
        let _ = writeln!(s, "    {},", inline(f));
    }
    s.push_str("]\n");
    s
}
