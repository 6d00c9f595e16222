//! Command line (clap derive).

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};

use crate::tolerance;

/// Tolerance design of rigid overhead conductor rails.
#[derive(Debug, Parser)]
#[command(name = "ocrtol", version, about)]
pub struct Cli {
    /// What to run.
    #[command(subcommand)]
    pub command: Command,
    /// No progress bars and no tables (files are still written, errors still printed).
    #[arg(long, short, global = true)]
    pub quiet: bool,
}

/// The options every batch command (tolerance, montecarlo, spans) shares.
#[derive(Debug, Clone, Args)]
pub struct RunArgs {
    /// Output folder (default: reports/<study name>/).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print the answer as one JSON object on stdout.
    #[arg(long)]
    pub json: bool,
    /// Worker threads, 1 to 256 or the machine's cores if more (default: all cores).
    #[arg(long, value_parser = threads)]
    pub threads: Option<usize>,
    /// Replace the finished result of a different study in the output folder.
    #[arg(long)]
    pub force: bool,
    /// Do not write the figures and report.html at the end.
    #[arg(long)]
    pub no_report: bool,
}

/// `ocrtol simulate`.
#[derive(Debug, Clone, Args)]
pub struct SimulateArgs {
    /// Study file (TOML).
    pub study: PathBuf,
    /// Support height offsets [mm]: one line per support (end supports 0), or a CSV with a
    /// `support,offset_mm` or `x_m,offset_mm` header, as `asbuilt` reads.
    #[arg(long)]
    pub offsets_mm: Option<PathBuf>,
    /// Write the time series (CSV) and figures (SVG) to this folder.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print exactly one JSON object on stdout instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Replace the folder's study.resolved.toml even when it records a different study
    /// that another command's result in the folder belongs to.
    #[arg(long)]
    pub force: bool,
}

/// `ocrtol tolerance`.
#[derive(Debug, Clone, Args)]
pub struct ToleranceArgs {
    /// Study file (TOML).
    pub study: PathBuf,
    /// Samples (default: the study's `errors.samples`).
    #[arg(long)]
    pub samples: Option<usize>,
    /// Exact thresholds (default) or root search; with stiffness or position errors
    /// multifidelity (their default) or direct.
    #[arg(long, value_enum)]
    pub method: Option<tolerance::Method>,
    /// Also σ* along each ratio of `[errors.long_wave] frontier_ratios` (frontier.csv, the
    /// report's frontier figure).
    #[arg(long)]
    pub frontier: bool,
    /// Output, threads, report.
    #[command(flatten)]
    pub run: RunArgs,
}

/// How `ocrtol montecarlo` evaluates its samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum McMethod {
    /// The exact affine map; direct simulation only for samples that lose contact (default).
    Surrogate,
    /// Every sample simulated directly (for validation; with stiffness or position errors the
    /// plain reference of multifidelity).
    Direct,
    /// Multi-fidelity Monte Carlo: the default with stiffness or position errors.
    Multifidelity,
}

/// `ocrtol montecarlo`.
#[derive(Debug, Clone, Args)]
pub struct MontecarloArgs {
    /// Study file (TOML).
    pub study: PathBuf,
    /// Samples per σ (default: the study's `errors.samples`).
    #[arg(long)]
    pub samples: Option<usize>,
    /// Comma-separated σ values [mm] (default: the study's `errors.sigma_mm`).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, value_parser = number)]
    pub sigma_mm: Option<Vec<f64>>,
    /// Surrogate (default) or direct simulation of every sample; with stiffness or position
    /// errors multifidelity (their default) or direct.
    #[arg(long, value_enum)]
    pub method: Option<McMethod>,
    /// Also write inputs.csv: the offset of every support [mm] of every sample.
    #[arg(long)]
    pub inputs: bool,
    /// Continue an interrupted run of the same resolved study from its finished σ cases
    /// (with --force: start afresh when it cannot).
    #[arg(long)]
    pub resume: bool,
    /// Also estimate P(contact loss) (and of the max / min force limits) per σ by
    /// importance sampling on the affine map (normal errors only).
    #[arg(long)]
    pub rare_events: bool,
    /// Importance-sampling draws per σ and limit, 1 to 1 000 000 (with --rare-events).
    #[arg(long, default_value_t = 10_000, requires = "rare_events", value_parser = is_samples)]
    pub is_samples: usize,
    /// Output, threads, report.
    #[command(flatten)]
    pub run: RunArgs,
}

/// `ocrtol asbuilt`.
#[derive(Debug, Clone, Args)]
pub struct AsbuiltArgs {
    /// Study file (TOML).
    pub study: PathBuf,
    /// Surveyed offsets from nominal [mm]: one line per support (as `simulate` reads), or a
    /// CSV with a `support,offset_mm` or `x_m,offset_mm` header.
    #[arg(long)]
    pub offsets_mm: PathBuf,
    /// Plan the corrections that make the section pass (clarabel SOCP).
    #[arg(long)]
    pub plan: bool,
    /// Margin kept from every limit [N] (default: 5 % of each limit; contact: 5 % of the
    /// nominal mean force; at least 1 mN).
    #[arg(long, allow_hyphen_values = true, value_parser = number)]
    pub margin: Option<f64>,
    /// Largest correction of one support [mm].
    #[arg(long, default_value_t = 30.0, allow_hyphen_values = true, value_parser = number)]
    pub max_adjust_mm: f64,
    /// Correct at most this many supports.
    #[arg(long, allow_hyphen_values = true)]
    pub max_supports: Option<usize>,
    /// Write verdict.json, plan.csv and the force curves (SVG) to this folder.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print exactly one JSON object on stdout instead of the tables.
    #[arg(long)]
    pub json: bool,
    /// Replace the finished result of a different study or survey in the output folder.
    #[arg(long)]
    pub force: bool,
}

/// `ocrtol errors-fit`.
#[derive(Debug, Clone, Args)]
pub struct ErrorsFitArgs {
    /// Study file (TOML): the section the surveys are of.
    pub study: PathBuf,
    /// Surveyed offsets [mm] of installed sections, one file per section, in the
    /// `--offsets-mm` format of `asbuilt` (end supports 0).
    pub surveys: Vec<PathBuf>,
    /// Survey resolution [mm]: offsets are rounded to multiples of it (treated as known
    /// uniform noise of variance q²/12).
    #[arg(long, default_value_t = 1.0, allow_hyphen_values = true, value_parser = number)]
    pub resolution_mm: f64,
    /// Parametric bootstrap replicates of the 95 % intervals (at least 20).
    #[arg(long, default_value_t = 200)]
    pub bootstrap: usize,
    /// Resampled fits written to `[errors.survey_fit] resampled` (1 to --bootstrap).
    #[arg(long, default_value_t = 5)]
    pub resampled: usize,
    /// Master seed of the bootstrap (default: the study's `errors.seed`).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Write errors_fit.json, qq.csv and errors.toml to this folder.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print exactly one JSON object on stdout instead of the summary.
    #[arg(long)]
    pub json: bool,
    /// Worker threads, 1 to 256 or the machine's cores if more (default: all cores).
    #[arg(long, value_parser = threads)]
    pub threads: Option<usize>,
    /// Replace the finished result of a different study or survey set in the output folder.
    #[arg(long)]
    pub force: bool,
}

/// `ocrtol spans`.
#[derive(Debug, Clone, Args)]
pub struct SpansArgs {
    /// Study file (TOML) with a `[spans]` table.
    pub study: PathBuf,
    /// Samples per layout (default: the study's `errors.samples`).
    #[arg(long)]
    pub samples: Option<usize>,
    /// Also write every evaluated layout (grid points, cases, design-chart roots) as a complete
    /// study file into this folder, named after its parameters (e.g. span-8m-130kmh.toml).
    #[arg(long, value_name = "DIR")]
    pub write_layouts: Option<PathBuf>,
    /// Output, threads, report.
    #[command(flatten)]
    pub run: RunArgs,
}

/// Subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Simulate one section (nominal, or with the support offsets of a file).
    Simulate(SimulateArgs),
    /// The largest admissible σ of the support height errors and the ± tolerance to specify.
    Tolerance(ToleranceArgs),
    /// Monte Carlo of support height errors for every σ of the study.
    Montecarlo(MontecarloArgs),
    /// As-built check of a surveyed section against the study's `[limits]` and, with --plan,
    /// the fewest support corrections that make it pass (checked by direct simulation).
    Asbuilt(AsbuiltArgs),
    /// Figures (SVG) and a self-contained report.html from the result files in a folder.
    Report {
        /// Results folder written by montecarlo, tolerance and/or spans.
        dir: PathBuf,
        /// Open report.html in the desktop's browser afterwards (xdg-open).
        #[arg(long)]
        open: bool,
    },
    /// Validate a study without running it: the resolved study with its derived values, the
    /// number of time steps and an estimated run time of each command.
    Check {
        /// Study file (TOML).
        study: PathBuf,
    },
    /// Print a shell completion script on stdout (e.g. `ocrtol completions bash >
    /// ~/.local/share/bash-completion/completions/ocrtol`).
    Completions {
        /// Shell to complete for.
        shell: clap_complete::Shell,
    },
    /// What-if span layouts and speeds: σ* of every layout of the study's `[spans]` table and
    /// the argmin-refined optimum.
    Spans(SpansArgs),
    /// Short-wave σ, long-wave std and correlation length fitted to surveys of installed
    /// sections (maximum likelihood, bootstrap intervals, Q–Q check) and the `[errors]` block
    /// to paste into a study.
    ErrorsFit(ErrorsFitArgs),
}

impl Command {
    /// The study file the command reads (errors about its keys name it).
    pub fn study(&self) -> Option<&std::path::Path> {
        match self {
            Command::Simulate(a) => Some(&a.study),
            Command::Tolerance(a) => Some(&a.study),
            Command::Montecarlo(a) => Some(&a.study),
            Command::Spans(a) => Some(&a.study),
            Command::Asbuilt(a) => Some(&a.study),
            Command::ErrorsFit(a) => Some(&a.study),
            Command::Check { study } => Some(study),
            Command::Report { .. } | Command::Completions { .. } => None,
        }
    }
}

/// A number with spaces around it allowed (`--sigma-mm "1, 3.5"`).
fn number(s: &str) -> Result<f64, String> {
    s.trim()
        .parse::<f64>()
        .map_err(|_| format!("{s:?} is not a number"))
}

/// The most `--threads` on a machine with fewer cores: the results are the same for any count,
/// and past the cores more threads only cost (on the 2-core development machine a 200-sample
/// `montecarlo` took 2.0 s with 2 or 256 threads, 9 to 14 s with 1024).
pub const MAX_THREADS: usize = 256;

/// The most `--threads`: [`MAX_THREADS`], or the machine's cores where it has more.
pub fn max_threads() -> usize {
    std::thread::available_parallelism()
        .map_or(1, std::num::NonZeroUsize::get)
        .max(MAX_THREADS)
}

/// The most `--is-samples`: 100 times the default, so a standard error 10 times smaller. A draw
/// costs 50 to 90 µs per σ and limit on one core of the paper study (10⁶ draws: 90 s) and holds
/// 16 bytes until the estimate; 10⁹ draws, as tried, would take a day per σ and 16 GB.
pub const MAX_IS_SAMPLES: usize = 1_000_000;

/// `--threads`: a count from 1 to [`max_threads`].
fn threads(s: &str) -> Result<usize, String> {
    count_within(
        s,
        max_threads(),
        "the results are the same for any count; threads beyond the cores only slow the run",
    )
}

/// `--is-samples`: a count from 1 to [`MAX_IS_SAMPLES`].
fn is_samples(s: &str) -> Result<usize, String> {
    count_within(
        s,
        MAX_IS_SAMPLES,
        "10⁶ draws already take about a minute per σ and limit on one core",
    )
}

/// A whole number from 1 to `max`; the error gives the range and `why` it ends there.
fn count_within(s: &str, max: usize, why: &str) -> Result<usize, String> {
    let n: usize = s
        .trim()
        .parse()
        .map_err(|_| format!("{s:?} is not a whole number from 1 to {max}"))?;
    if !(1..=max).contains(&n) {
        return Err(format!("{n} is not within 1 to {max} ({why})"));
    }
    Ok(n)
}
