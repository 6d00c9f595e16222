//! Orchestration: the only module that touches both files and physics. Reads study and offset
//! files, runs the pure layers, writes results.

pub mod asbuilt;
mod bars;
pub mod check;
pub mod errors_fit;
pub mod input_file;
pub mod interrupt;
pub mod montecarlo;
mod montecarlo_mf;
pub mod offsets_file;
pub mod report;
mod run;
pub mod run_dir;
mod section_files;
pub mod simulate;
pub mod spans;
mod swap;
pub mod tolerance;

use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::report::files::write_atomic;
pub(crate) use crate::results::{INDICATOR_UNITS, finite, offset_mm, units};
use crate::sim::{SimError, Simulator};
use crate::study::{Study, StudyError};
use crate::tolerance::ToleranceError;

pub use offsets_file::{OffsetsFile, read_offsets_file};

/// Errors at the edge of the tool, one variant per kind of failure, the lower layers' errors
/// kept as sources. The exit code is chosen from the variant in one place,
/// [`exit_code`](Self::exit_code): 2 for bad input, 3 for a question without answer, 1
/// otherwise.
#[derive(Debug, thiserror::Error)]
pub enum AppError {
    /// The user's input is wrong (study file, offsets file, options, output folder).
    #[error("{0}")]
    BadInput(String),
    /// A key of the study file is wrong (found while building the model or the layouts);
    /// [`in_file`](Self::in_file) names the file.
    #[error("{0}")]
    Study(#[source] StudyError),
    /// The model could not be built (a study key: exit 2) or the run failed numerically
    /// (exit 1).
    #[error("{0}")]
    Sim(#[source] SimError),
    /// No admissible σ (the tolerance engine's outcome).
    #[error("{0}")]
    NoAnswer(#[source] ToleranceError),
    /// No plan of corrections meets the limits.
    #[error("no plan: {0}")]
    NoPlan(String),
    /// A result holds a number that is not finite.
    #[error("{0}")]
    NonFinite(#[source] finite::NonFinite),
    /// A file could not be written.
    #[error("cannot write {}: {source}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// Something else failed while running.
    #[error("{0}")]
    Failed(String),
    /// An error about a key of the study file `path`.
    #[error("{}: {source}", path.display())]
    InFile {
        /// The study file.
        path: PathBuf,
        /// The error.
        #[source]
        source: Box<AppError>,
    },
    /// A run that failed after finishing work it kept for `--resume`.
    #[error("{source}. {note}")]
    Resumable {
        /// Why it failed.
        #[source]
        source: Box<AppError>,
        /// What was kept and how to continue.
        note: String,
    },
}

impl AppError {
    /// Process exit code: 2 for bad input, 3 for no answer, 1 otherwise.
    pub fn exit_code(&self) -> i32 {
        match self {
            AppError::BadInput(_) | AppError::Study(_) => 2,
            AppError::Sim(e) if !e.is_numerical() => 2,
            AppError::NoAnswer(_) | AppError::NoPlan(_) => 3,
            AppError::InFile { source, .. } | AppError::Resumable { source, .. } => {
                source.exit_code()
            }
            AppError::Sim(_) | AppError::NonFinite(_) | AppError::Write { .. } => 1,
            AppError::Failed(_) => 1,
        }
    }

    /// Names the study file `path` in an error about one of its keys.
    pub fn in_file(self, path: &Path) -> Self {
        match self {
            AppError::Study(_) => AppError::InFile {
                path: path.into(),
                source: Box::new(self),
            },
            AppError::Sim(ref e) if !e.is_numerical() => AppError::InFile {
                path: path.into(),
                source: Box::new(self),
            },
            e => e,
        }
    }
}

impl From<StudyError> for AppError {
    fn from(e: StudyError) -> Self {
        AppError::Study(e)
    }
}

impl From<ToleranceError> for AppError {
    fn from(e: ToleranceError) -> Self {
        AppError::NoAnswer(e)
    }
}

impl From<finite::NonFinite> for AppError {
    fn from(e: finite::NonFinite) -> Self {
        AppError::NonFinite(e)
    }
}

impl From<SimError> for AppError {
    fn from(e: SimError) -> Self {
        AppError::Sim(e)
    }
}

/// Reads, parses and validates a study file.
pub fn load_study(path: &Path) -> Result<Study, AppError> {
    let text = input_file::read_capped(path, "study file", input_file::MAX_STUDY_FILE_BYTES)?;
    let study = Study::from_toml(&text)
        .map_err(|e| AppError::BadInput(format!("{}: {e}", path.display())))?;
    study
        .validate()
        .map_err(|e| AppError::BadInput(format!("{}: {e}", path.display())))?;
    Ok(study)
}

/// [`load_study`] for a run: its plausibility warnings ([`Study::warnings`]) go to stderr
/// ("warning: FILE: …"), with `--quiet` too, and the run goes on.
pub(crate) fn load_study_warned(path: &Path) -> Result<Study, AppError> {
    let study = load_study(path)?;
    for w in study.warnings() {
        eprintln!("warning: {}: {w}", path.display());
    }
    Ok(study)
}

pub(crate) fn io_fail(path: &Path) -> impl Fn(std::io::Error) -> AppError + '_ {
    move |source| AppError::Write {
        path: path.into(),
        source,
    }
}

/// The study with `--samples` applied (≥ 1), validated.
pub(crate) fn with_samples(study: &Study, samples: Option<usize>) -> Result<Study, AppError> {
    let mut s = study.clone();
    if let Some(n) = samples {
        if n == 0 {
            return Err(AppError::BadInput(
                "--samples = 0: must be at least 1".into(),
            ));
        }
        s.errors.samples = n;
    }
    s.validate()?;
    Ok(s)
}

pub(crate) use crate::results::resolved::{TOOL_VERSION, model_hash, study_hash};

/// The command line of this process as one string (arguments with spaces, quotes or shell
/// characters in single quotes), recorded in every result folder.
pub fn command_line() -> String {
    std::env::args()
        .map(|a| {
            let plain = !a.is_empty()
                && a.chars().all(|c| {
                    c.is_ascii_alphanumeric() || "-_./=,:+@%".contains(c) || !c.is_ascii()
                });
            if plain {
                a
            } else {
                format!("'{}'", a.replace('\'', "'\\''"))
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// Writes study.resolved.toml into `dir` ([`resolved_text`](crate::results::resolved::resolved_text)).
pub(crate) fn write_resolved_study(
    dir: &Path,
    study: &Study,
    sim: Option<&Simulator>,
) -> Result<(), AppError> {
    let p = dir.join("study.resolved.toml");
    let text = crate::results::resolved::resolved_text(study, sim, &command_line());
    write_atomic(&p, text.as_bytes()).map_err(io_fail(&p))
}

/// Writes `value` as pretty JSON to `path` (atomically) after checking that it holds no NaN or
/// infinite number (exit code 1 naming the field otherwise).
pub(crate) fn write_json<T: Serialize>(path: &Path, value: &T) -> Result<(), AppError> {
    let name = path
        .file_name()
        .map_or(String::new(), |n| n.to_string_lossy().into_owned());
    finite::check(&name, value)?;
    let json = serde_json::to_string_pretty(value)
        .map_err(|e| AppError::Failed(format!("cannot serialise {name}: {e}")))?;
    write_atomic(path, json.as_bytes()).map_err(io_fail(path))
}

/// Removes `names` from `dir` where present (results of an earlier run).
pub(crate) fn remove_stale(dir: &Path, names: &[&str]) -> Result<(), AppError> {
    for n in names {
        let p = dir.join(n);
        match std::fs::remove_file(&p) {
            Ok(()) => {}
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => {
                return Err(AppError::Failed(format!(
                    "cannot remove the earlier result {}: {e}",
                    p.display()
                )));
            }
        }
    }
    Ok(())
}

/// Default output folder of a study: `reports/<name>/`.
pub fn default_out(study: &Study) -> PathBuf {
    PathBuf::from("reports").join(&study.name)
}

/// Prints `value` as one JSON object on stdout.
pub(crate) fn print_json<T: Serialize>(value: &T) {
    println!(
        "{}",
        serde_json::to_string(value).expect("result serialises")
    );
}

/// Sets the worker threads of the run (`--threads`, 1 to [`crate::cli::max_threads`] as the
/// command line checks them).
fn set_threads(threads: Option<usize>) -> Result<(), AppError> {
    if let Some(t) = threads {
        rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build_global()
            .map_err(|e| AppError::Failed(e.to_string()))?;
    }
    Ok(())
}

/// Says where the report is (the run wrote it before releasing the folder), unless
/// `--no-report`.
fn say_report(a: &crate::cli::RunArgs, quiet: bool, dir: &Path) -> Result<(), AppError> {
    if !(a.no_report || a.json || quiet) {
        println!("report: {}", dir.join(report::PAGE).display());
    }
    Ok(())
}
