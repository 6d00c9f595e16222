//! Orchestration: the only module that touches both files and physics. Reads study and offset
//! files, runs the pure layers, writes results.

pub mod asbuilt;
mod bars;
pub mod check;
pub mod montecarlo;
pub mod offsets_file;
pub mod report;
mod run;
pub mod run_dir;
mod section_files;
pub mod simulate;
pub mod spans;
pub mod tolerance;

use std::path::{Path, PathBuf};

use serde::Serialize;

pub(crate) use self::bars::progress_bar;
use crate::report::files::write_atomic;
pub(crate) use crate::report::text::count;
pub(crate) use crate::results::{INDICATOR_UNITS, finite, offset_mm, units};
use crate::sim::{SimError, Simulator};
use crate::study::{Study, StudyError};
use crate::tolerance::ToleranceError;

pub use offsets_file::{OffsetsFile, read_offsets_file};

/// Errors at the edge of the tool. `BadInput` maps to exit code 2.
#[derive(Debug, thiserror::Error)]
pub enum AppError {
    /// The user's input is wrong (study file, offsets file, options, output folder).
    #[error("{0}")]
    BadInput(String),
    /// A key of the study file is wrong (found while building the model or the layouts);
    /// [`in_file`](Self::in_file) names the file. Maps to exit code 2.
    #[error("{0}")]
    Study(String),
    /// Something failed while running (e.g. a disk filled up).
    #[error("{0}")]
    Failed(String),
    /// The question has no answer (e.g. no σ ≥ 0 meets a limit). Maps to exit code 3.
    #[error("{0}")]
    NoAnswer(String),
}

impl AppError {
    /// Process exit code: 2 for bad input, 3 for no answer, 1 otherwise.
    pub fn exit_code(&self) -> i32 {
        match self {
            AppError::BadInput(_) | AppError::Study(_) => 2,
            AppError::NoAnswer(_) => 3,
            AppError::Failed(_) => 1,
        }
    }
}

impl AppError {
    /// Names the study file `path` in an error about one of its keys.
    pub fn in_file(self, path: &Path) -> Self {
        match self {
            AppError::Study(m) => AppError::BadInput(format!("{}: {m}", path.display())),
            e => e,
        }
    }
}

impl From<StudyError> for AppError {
    fn from(e: StudyError) -> Self {
        AppError::Study(e.to_string())
    }
}

impl From<ToleranceError> for AppError {
    fn from(e: ToleranceError) -> Self {
        AppError::NoAnswer(e.to_string())
    }
}

impl From<finite::NonFinite> for AppError {
    fn from(e: finite::NonFinite) -> Self {
        AppError::Failed(e.to_string())
    }
}

impl From<SimError> for AppError {
    fn from(e: SimError) -> Self {
        if e.is_numerical() {
            AppError::Failed(e.to_string())
        } else {
            AppError::Study(e.to_string())
        }
    }
}

/// Reads, parses and validates a study file.
pub fn load_study(path: &Path) -> Result<Study, AppError> {
    let text = std::fs::read_to_string(path).map_err(|e| {
        AppError::BadInput(format!("cannot read study file {}: {e}", path.display()))
    })?;
    let study = Study::from_toml(&text)
        .map_err(|e| AppError::BadInput(format!("{}: {e}", path.display())))?;
    study
        .validate()
        .map_err(|e| AppError::BadInput(format!("{}: {e}", path.display())))?;
    Ok(study)
}

pub(crate) fn io_fail(path: &Path) -> impl Fn(std::io::Error) -> AppError + '_ {
    move |e| AppError::Failed(format!("cannot write {}: {e}", path.display()))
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

/// Sets the worker threads of the run (`--threads`).
fn set_threads(threads: Option<usize>) -> Result<(), AppError> {
    if let Some(t) = threads {
        if t == 0 {
            return Err(AppError::BadInput(
                "--threads = 0: must be at least 1".into(),
            ));
        }
        rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build_global()
            .map_err(|e| AppError::Failed(e.to_string()))?;
    }
    Ok(())
}

/// The report at the end of a command that writes results, unless `--no-report`.
fn report_unless(a: &crate::cli::RunArgs, quiet: bool, dir: &Path) -> Result<(), AppError> {
    if !a.no_report {
        let rep = report::report(dir)?;
        if !(a.json || quiet) {
            println!("report: {}", rep.page.display());
        }
    }
    Ok(())
}
