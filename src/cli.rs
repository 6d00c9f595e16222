//! Command line (clap derive).

use std::path::PathBuf;

use clap::{Parser, Subcommand, ValueEnum};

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

/// Monte Carlo method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Method {
    /// Affine surrogate; direct simulation only for samples predicted to lose contact.
    Surrogate,
    /// Direct nonlinear simulation of every sample (for validation).
    Direct,
}

/// How `tolerance` finds σ*.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum TolMethod {
    /// Exact per-sample thresholds of the affine map (default).
    Exact,
    /// Root search over σ, one Monte Carlo per trial σ (verification).
    Search,
}

/// Subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Simulate one section (nominal, or with the support offsets of a file).
    Simulate {
        /// Study file (TOML).
        study: PathBuf,
        /// Support height offsets [mm]: one line per support (end supports 0), or a CSV with a
        /// `support,offset_mm` or `x_m,offset_mm` header, as `asbuilt` reads.
        #[arg(long)]
        offsets_mm: Option<PathBuf>,
        /// Write the time series (CSV) and figures (SVG) to this folder.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Print exactly one JSON object on stdout instead of the table.
        #[arg(long)]
        json: bool,
        /// Replace the folder's study.resolved.toml even when it records a different study
        /// that another command's result in the folder belongs to.
        #[arg(long)]
        force: bool,
    },
    /// The largest admissible σ of the support height errors and the ± tolerance to specify.
    Tolerance {
        /// Study file (TOML).
        study: PathBuf,
        /// Samples (default: the study's `errors.samples`).
        #[arg(long)]
        samples: Option<usize>,
        /// Exact thresholds (default) or root search.
        #[arg(long, value_enum, default_value_t = TolMethod::Exact)]
        method: TolMethod,
        /// Output folder (default: reports/<study name>/).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Print the answer as one JSON object on stdout.
        #[arg(long)]
        json: bool,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Replace the finished result of a different study in the output folder.
        #[arg(long)]
        force: bool,
        /// Do not write the figures and report.html at the end.
        #[arg(long)]
        no_report: bool,
    },
    /// Monte Carlo of support height errors for every σ of the study.
    Montecarlo {
        /// Study file (TOML).
        study: PathBuf,
        /// Samples per σ (default: the study's `errors.samples`).
        #[arg(long)]
        samples: Option<usize>,
        /// Comma-separated σ values [mm] (default: the study's `errors.sigma_mm`).
        #[arg(long, value_delimiter = ',', allow_hyphen_values = true, value_parser = number)]
        sigma_mm: Option<Vec<f64>>,
        /// Surrogate (default) or direct simulation of every sample.
        #[arg(long, value_enum, default_value_t = Method::Surrogate)]
        method: Method,
        /// Output folder (default: reports/<study name>/).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Also write inputs.csv: the offset of every support [mm] of every sample.
        #[arg(long)]
        inputs: bool,
        /// Print the summary as one JSON object on stdout.
        #[arg(long)]
        json: bool,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Replace the finished result of a different study in the output folder.
        #[arg(long)]
        force: bool,
        /// Continue an interrupted run of the same resolved study from its finished σ cases
        /// (with --force: start afresh when it cannot).
        #[arg(long)]
        resume: bool,
        /// Also estimate P(contact loss) (and of the max / min force limits) per σ by
        /// importance sampling on the affine map (normal errors only).
        #[arg(long)]
        rare_events: bool,
        /// Importance-sampling draws per σ and limit (with --rare-events).
        #[arg(long, default_value_t = 10_000, requires = "rare_events")]
        is_samples: usize,
        /// Do not write the figures and report.html at the end.
        #[arg(long)]
        no_report: bool,
    },
    /// As-built check of a surveyed section against the study's `[limits]` and, with --plan,
    /// the fewest support corrections that make it pass (checked by direct simulation).
    Asbuilt {
        /// Study file (TOML).
        study: PathBuf,
        /// Surveyed offsets from nominal [mm]: one line per support, or a CSV with a
        /// `support,offset_mm` or `x_m,offset_mm` header, as `simulate --offsets-mm` reads.
        #[arg(long)]
        offsets_mm: PathBuf,
        /// Plan the corrections that make the section pass (clarabel SOCP).
        #[arg(long)]
        plan: bool,
        /// Margin kept from every limit [N] (default: 5 % of each limit; contact: 5 % of the
        /// nominal mean force; at least 1 mN).
        #[arg(long, allow_hyphen_values = true, value_parser = number)]
        margin: Option<f64>,
        /// Largest correction of one support [mm].
        #[arg(long, default_value_t = 30.0, allow_hyphen_values = true, value_parser = number)]
        max_adjust_mm: f64,
        /// Correct at most this many supports.
        #[arg(long, allow_hyphen_values = true)]
        max_supports: Option<usize>,
        /// Write verdict.json, plan.csv and the force curves (SVG) to this folder.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Print exactly one JSON object on stdout instead of the tables.
        #[arg(long)]
        json: bool,
        /// Replace the finished result of a different study or survey in the output folder.
        #[arg(long)]
        force: bool,
    },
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
    Spans {
        /// Study file (TOML) with a `[spans]` table.
        study: PathBuf,
        /// Samples per layout (default: the study's `errors.samples`).
        #[arg(long)]
        samples: Option<usize>,
        /// Output folder (default: reports/<study name>/).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Print the answer as one JSON object on stdout.
        #[arg(long)]
        json: bool,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Replace the finished result of a different study in the output folder.
        #[arg(long)]
        force: bool,
        /// Do not write the figures and report.html at the end.
        #[arg(long)]
        no_report: bool,
    },
}

/// A number with spaces around it allowed (`--sigma-mm "1, 3.5"`).
fn number(s: &str) -> Result<f64, String> {
    s.trim()
        .parse::<f64>()
        .map_err(|_| format!("{s:?} is not a number"))
}
