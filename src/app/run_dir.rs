//! The output folder of a run: a lock against a second run writing it at once, the refusal to
//! replace the finished result of a different study, and a temporary folder beside the results
//! (`DIR/.partial-<command>/`) that is moved in only when the run has finished, so an earlier
//! result stays intact when a run fails or is killed.

use std::io::Write as _;
use std::path::{Path, PathBuf};

use super::{AppError, swap};
use crate::report::files::ensure_writable_dir;

/// Name of the lock file in a results folder.
pub const LOCK: &str = ".lock";

/// Memory a run may take by design [bytes]: runs that would take more are refused up front.
pub const MEMORY_BUDGET: u64 = 4 << 30;

/// The lock of a results folder, removed when dropped.
#[derive(Debug)]
pub struct Lock {
    path: PathBuf,
}

impl Drop for Lock {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

/// Whether process `pid` is running (Linux: `/proc/<pid>` exists; elsewhere assumed so).
fn pid_alive(pid: u32) -> bool {
    if cfg!(target_os = "linux") {
        Path::new("/proc").join(pid.to_string()).exists()
    } else {
        true
    }
}

/// Takes the lock of `dir` (`dir/.lock`, created with create_new, holding this process's pid).
/// A lock whose pid is no longer running, or that stays empty for 5 s, is stale: it is taken
/// over with a note on stderr. A live one is "folder in use" (exit code 2).
pub fn lock(dir: &Path) -> Result<Lock, AppError> {
    let path = dir.join(LOCK);
    for _ in 0..50 {
        match std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&path)
        {
            Ok(mut f) => {
                writeln!(f, "{}", std::process::id()).map_err(super::io_fail(&path))?;
                return Ok(Lock { path });
            }
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => match holder(&path) {
                Holder::Live(pid) => return Err(in_use(dir, &path, pid)),
                Holder::Starting => std::thread::sleep(std::time::Duration::from_millis(200)),
                Holder::Stale(why) => take_over(&path, &why)?,
            },
            Err(e) => {
                return Err(AppError::BadInput(format!(
                    "output folder {}: cannot create the lock file {}: {e}",
                    dir.display(),
                    path.display()
                )));
            }
        }
    }
    Err(AppError::Failed(format!(
        "cannot take the lock {} (it keeps reappearing)",
        path.display()
    )))
}

/// Who holds an existing lock file.
enum Holder {
    /// A running process.
    Live(u32),
    /// A run that has just created it and not yet written its pid (empty, under 5 s old).
    Starting,
    /// Nobody: why.
    Stale(String),
}

fn holder(path: &Path) -> Holder {
    let text = std::fs::read_to_string(path).unwrap_or_default();
    let age = std::fs::metadata(path)
        .and_then(|m| m.modified())
        .ok()
        .and_then(|t| t.elapsed().ok())
        .map_or(f64::INFINITY, |a| a.as_secs_f64());
    match text.trim().parse::<u32>() {
        Ok(pid) if pid_alive(pid) => Holder::Live(pid),
        Ok(pid) => Holder::Stale(format!("pid {pid} is not running")),
        Err(_) if age < 5.0 => Holder::Starting,
        Err(_) if text.trim().is_empty() => Holder::Stale("it is empty".into()),
        Err(_) => Holder::Stale("it holds no pid".into()),
    }
}

fn in_use(dir: &Path, path: &Path, pid: u32) -> AppError {
    AppError::BadInput(format!(
        "output folder {}: folder in use by another ocrtol run (pid {pid}, lock file {}); wait \
         for it to end or choose another --out (remove the lock file only if no ocrtol run uses \
         the folder)",
        dir.display(),
        path.display()
    ))
}

/// Removes the stale lock `path` (stale because `why`), saying so on stderr.
fn take_over(path: &Path, why: &str) -> Result<(), AppError> {
    match std::fs::remove_file(path) {
        Ok(()) => {
            eprintln!(
                "note: the lock {} was stale ({why}): taken over",
                path.display()
            );
            Ok(())
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(AppError::Failed(format!(
            "cannot remove the stale lock {}: {e}",
            path.display()
        ))),
    }
}

/// The temporary folder a command works in: `dir/.partial-<command>`.
pub fn work_dir(dir: &Path, command: &str) -> PathBuf {
    dir.join(format!(".partial-{command}"))
}

/// What identifies a result of a command: (JSON key, value) pairs that two runs must share to
/// count as the same resolved study (e.g. `study_hash` and `method`).
pub type Identity = Vec<(&'static str, serde_json::Value)>;

/// Describes how `stored` differs from `want` (None when it does not).
pub fn differs(stored: &serde_json::Value, want: &Identity) -> Option<String> {
    let diffs: Vec<String> = want
        .iter()
        .filter(|(k, v)| stored.get(*k) != Some(v))
        .map(|(k, v)| {
            let there = stored.get(*k).map_or("none".to_string(), |s| s.to_string());
            format!("{k} {there} there, {v} for this run")
        })
        .collect();
    (!diffs.is_empty()).then(|| diffs.join("; "))
}

/// What a failed or interrupted run keeps of its temporary folder: the folder is kept while it
/// holds `file` (what `--resume` continues from), and `describe` says what that is.
#[derive(Clone)]
pub(crate) struct Keep {
    /// The file the temporary folder is kept by.
    pub file: &'static str,
    /// What the kept folder holds, in words ("3 of 4 σ cases").
    pub describe: super::interrupt::Describe,
}

/// A results folder taken by a run: locked, checked, with its temporary folder.
///
/// When dropped without [`finish`](Self::finish) (the run failed), the temporary folder is
/// removed, unless it holds the file set by [`keep`](Self::keep) (what `montecarlo --resume`
/// continues from). A killed run leaves it as it was.
pub struct RunDir {
    /// The results folder.
    pub dir: PathBuf,
    /// The temporary folder the run writes to.
    pub work: PathBuf,
    keep: Option<Keep>,
    /// The JSON files of the finished results of the study this run replaces (with `--force`):
    /// withdrawn before its move, their files removed after it ([`swap::swap_in`]).
    replaces: Vec<&'static str>,
    /// Write the report once the result is in.
    report: bool,
    _lock: Lock,
}

impl std::fmt::Debug for RunDir {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RunDir")
            .field("dir", &self.dir)
            .field("work", &self.work)
            .finish_non_exhaustive()
    }
}

impl Drop for RunDir {
    fn drop(&mut self) {
        // After `finish` the folder is gone already; the lock is released after this (fields
        // drop after `drop`), so no other run sees the folder half removed.
        super::interrupt::clear();
        if let Some(k) = &self.keep
            && self.work.join(k.file).exists()
        {
            return;
        }
        // a move that failed part-way: kept for the next command to complete
        if self.work.join(swap::JOURNAL).exists() {
            return;
        }
        let _ = std::fs::remove_dir_all(&self.work);
    }
}

/// The finished-result file of each command that writes `study.resolved.toml`.
pub(crate) const RESULTS: [(&str, &str); 6] = [
    ("montecarlo", "summary.json"),
    ("tolerance", "tolerance.json"),
    ("spans", "spans.json"),
    ("simulate", "indicators.json"),
    ("asbuilt", "verdict.json"),
    ("errors-fit", "errors_fit.json"),
];

/// The finished results in `dir`: (command, its JSON file) of each that is there.
pub(crate) fn finished(dir: &Path) -> Vec<(&'static str, &'static str)> {
    RESULTS
        .iter()
        .copied()
        .filter(|(_, f)| dir.join(f).exists())
        .collect()
}

/// The JSON file `path` parsed (None when it cannot be read or parsed).
fn read_json(path: &Path) -> Option<serde_json::Value> {
    serde_json::from_slice(&std::fs::read(path).ok()?).ok()
}

/// The study's TOML recorded in `dir/study.resolved.toml` (without the header comment and the
/// `[derived]` table: what [`super::study_hash`] hashes); None when there is no such file.
pub fn recorded_study(dir: &Path) -> Option<String> {
    let text = std::fs::read_to_string(dir.join("study.resolved.toml")).ok()?;
    let mut body = text.as_str();
    while body.starts_with('#') {
        body = body.split_once('\n').map_or("", |(_, rest)| rest);
    }
    let body = body
        .find(crate::results::resolved::DERIVED_MARK)
        .map_or(body, |i| &body[..i]);
    Some(body.to_string())
}

/// Checks a `command` run of the resolved study `body` (its TOML, as study.resolved.toml
/// records it) against the study recorded in `dir`, before any work: when they differ and a
/// finished result of any command is in `dir`, the run would mix studies in one folder, so it
/// is refused (exit code 2) naming the keys that differ, unless `force`. Returns the finished
/// results of the other study that a forced run replaces (removed after its swap).
fn check_record(
    dir: &Path,
    command: &str,
    body: &str,
    force: bool,
) -> Result<Vec<&'static str>, AppError> {
    let finished = finished(dir);
    let Some(there) = recorded_study(dir) else {
        return check_hashes(dir, command, &finished, body, force);
    };
    if there == body || finished.is_empty() {
        return Ok(Vec::new());
    }
    if force {
        return Ok(finished.iter().map(|(_, f)| *f).collect());
    }
    let diff = crate::results::resolved::study_diff(&there, body);
    let shown: Vec<&str> = diff.iter().take(6).map(String::as_str).collect();
    let more = diff.len().saturating_sub(shown.len());
    Err(AppError::BadInput(format!(
        "output folder {}: it holds results of a different study ({}), recorded in its \
         study.resolved.toml; this `{command}` run differs in {}{}. Nothing was changed. To \
         keep them, write this run elsewhere with --out; to replace them (they are removed), \
         add --force",
        dir.display(),
        finished
            .iter()
            .map(|(c, f)| made_by(dir, c, f))
            .collect::<Vec<_>>()
            .join(", "),
        shown.join("; "),
        if more > 0 {
            format!(" and {more} more key(s)")
        } else {
            String::new()
        }
    )))
}

/// Without a study record: refuses (exit code 2, unless `force`) when a finished result in
/// `dir` carries a `study_hash` other than this run's; returns the results a forced run
/// replaces.
fn check_hashes(
    dir: &Path,
    command: &str,
    finished: &[(&str, &'static str)],
    body: &str,
    force: bool,
) -> Result<Vec<&'static str>, AppError> {
    let hash = crate::results::resolved::fnv_hex(body);
    let other: Vec<(&str, &'static str)> = finished
        .iter()
        .copied()
        .filter(|(_, f)| {
            read_json(&dir.join(f)).and_then(|v| v.get("study_hash").cloned())
                != Some(hash.clone().into())
        })
        .collect();
    if other.is_empty() {
        return Ok(Vec::new());
    }
    if force {
        return Ok(finished.iter().map(|(_, f)| *f).collect());
    }
    Err(AppError::BadInput(format!(
        "output folder {}: it holds results of a different study ({}) and no study.resolved.toml \
         to compare with; this `{command}` run has study_hash {hash}. Nothing was changed. To \
         keep them, write this run elsewhere with --out; to replace them, add --force",
        dir.display(),
        other
            .iter()
            .map(|(c, f)| made_by(dir, c, f))
            .collect::<Vec<_>>()
            .join(", ")
    )))
}

/// "summary.json of `montecarlo` (made by `ocrtol montecarlo …`)": a finished result in words.
fn made_by(dir: &Path, command: &str, json: &str) -> String {
    let line = read_json(&dir.join(json))
        .and_then(|v| v.get("command_line")?.as_str().map(str::to_string));
    match line {
        Some(l) => format!("{json} of `{command}`, made by `{l}`"),
        None => format!("{json} of `{command}`"),
    }
}

/// Refuses (exit code 2) to replace the finished `json` of `command` in `dir` when its
/// `identity` differs (e.g. another method or survey), unless `force`.
fn check_own(
    dir: &Path,
    command: &str,
    json: &str,
    identity: &Identity,
    force: bool,
) -> Result<(), AppError> {
    let finished = dir.join(json);
    if force || !finished.exists() {
        return Ok(());
    }
    let what = match read_json(&finished) {
        None => Some(("cannot be read".to_string(), String::new())),
        Some(v) => differs(&v, identity).map(|d| {
            let field = |k: &str| v.get(k).and_then(|s| s.as_str()).unwrap_or("?").to_string();
            let made = format!(
                " (study {}, made by `{}`)",
                field("study"),
                field("command_line")
            );
            (d, made)
        }),
    };
    match what {
        None => Ok(()),
        Some((why, made)) => Err(AppError::BadInput(format!(
            "output folder {}: it holds the finished `{command}` result of a different \
             study{made} in {json}: {why}. Nothing was changed. To keep it, write this run \
             elsewhere with --out; to replace it, add --force",
            dir.display(),
        ))),
    }
}

/// What a run asks of the folder it takes.
pub(crate) struct Want<'a> {
    /// The command.
    pub command: &'static str,
    /// Its finished result (moved in last).
    pub json: &'static str,
    /// The resolved study's TOML (None: not checked against the folder's record).
    pub study: Option<&'a str>,
    /// What else must match the finished result to replace it.
    pub identity: &'a Identity,
    /// `--force`.
    pub force: bool,
    /// Keep the temporary folder's content (`--resume`).
    pub resume: bool,
    /// What a failed or interrupted run keeps.
    pub keep: Option<Keep>,
    /// Write the report of the folder once the result is in (still holding the lock).
    pub report: bool,
}

/// Creates and locks `dir` for `want`, before any work: completes a move of an earlier run's
/// result that a kill interrupted, then refuses (exit code 2, unless `force`) a run of a
/// different study than the one the folder's results belong to, a run whose finished result
/// would replace one of a different identity, and a fresh run into a folder holding an
/// interrupted run that `--resume` could continue. The temporary folder is emptied unless
/// `resume`.
pub(crate) fn take(dir: &Path, want: Want<'_>) -> Result<RunDir, AppError> {
    let work = work_dir(dir, want.command);
    if let Some(k) = want.keep.as_ref().filter(|_| want.resume && !want.force)
        && !work.join(k.file).exists()
    {
        // before the folder is created: a mistyped --out leaves nothing behind
        return Err(AppError::BadInput(format!(
            "--resume: there is no interrupted `{}` run to resume ({} is missing). Run without \
             --resume, or add --force to start afresh",
            want.command,
            work.join(k.file).display()
        )));
    }
    ensure_writable_dir(dir)
        .map_err(|e| AppError::BadInput(format!("output folder {}: {e}", dir.display())))?;
    let lock = lock(dir)?;
    swap::recover(dir)?;
    let replaces = match want.study {
        Some(body) => check_record(dir, want.command, body, want.force)?,
        None => Vec::new(),
    };
    check_own(dir, want.command, want.json, want.identity, want.force)?;
    if want.resume {
        check_real_dir(&work)?;
    } else {
        check_not_resumable(&work, want.command, want.keep.as_ref(), want.force)?;
        reset(&work)?;
    }
    super::interrupt::register(super::interrupt::Active {
        dir: dir.to_path_buf(),
        work: work.clone(),
        lock: lock.path.clone(),
        command: want.command,
        describe: want.keep.as_ref().map(|k| k.describe.clone()),
        finished: false,
    });
    Ok(RunDir {
        dir: dir.to_path_buf(),
        work,
        keep: want.keep,
        replaces,
        report: want.report,
        _lock: lock,
    })
}

/// Refuses (exit code 2) a fresh run that would discard an interrupted run `--resume` could
/// continue, unless `force`.
fn check_not_resumable(
    work: &Path,
    command: &str,
    keep: Option<&Keep>,
    force: bool,
) -> Result<(), AppError> {
    let Some(k) = keep else { return Ok(()) };
    if force || !work.join(k.file).exists() {
        return Ok(());
    }
    let what = (k.describe)(work).unwrap_or_else(|| "an interrupted run".into());
    Err(AppError::BadInput(format!(
        "{} holds {what} of an interrupted `{command}` run: rerun with --resume to continue \
         it, or add --force to discard it and start afresh. Nothing was changed",
        work.display()
    )))
}

/// Refuses a temporary folder that is not a real folder (a symlink): a run writes only inside
/// its output folder.
fn check_real_dir(work: &Path) -> Result<(), AppError> {
    match std::fs::symlink_metadata(work) {
        Ok(m) if m.file_type().is_symlink() || !m.is_dir() => Err(AppError::BadInput(format!(
            "{} is not a folder (a symlink or a file); ocrtol does not write through it. \
             Remove it, or run without --resume",
            work.display()
        ))),
        _ => Ok(()),
    }
}

/// Empties (creates) a temporary folder. A symlink there is removed, never followed.
pub fn reset(work: &Path) -> Result<(), AppError> {
    let removed = match std::fs::symlink_metadata(work) {
        Ok(m) if m.is_dir() => std::fs::remove_dir_all(work),
        Ok(_) => std::fs::remove_file(work),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(e),
    };
    removed.map_err(|e| {
        AppError::Failed(format!(
            "cannot remove the temporary folder {}: {e}",
            work.display()
        ))
    })?;
    std::fs::create_dir(work).map_err(|e| {
        AppError::Failed(format!(
            "cannot create the temporary folder {}: {e}",
            work.display()
        ))
    })
}

impl RunDir {
    /// Moves the finished files of the temporary folder into the results folder, `json` last,
    /// then removes what the new result replaces ([`super::swap`]); with `report`, writes the
    /// report of the folder, all while the folder is locked. A signal arriving during the move
    /// waits until it is done.
    pub fn finish(&self, json: &str, stale: &[&str]) -> Result<(), AppError> {
        {
            let mut guard = super::interrupt::swapping();
            let replaced = (!self.replaces.is_empty()).then_some(self.replaces.as_slice());
            swap::swap_in(&self.work, &self.dir, json, stale, replaced)?;
            if let Some(a) = guard.as_mut() {
                a.finished = true;
            }
        }
        if self.report {
            super::report::report(&self.dir).map_err(|e| {
                AppError::Failed(format!(
                    "the result is in {dir}, but its report could not be written: {e}; `ocrtol \
                     report {dir}` writes it",
                    dir = self.dir.display()
                ))
            })?;
        }
        Ok(())
    }
}

/// Refuses up front (exit code 2) a run whose per-sample memory would exceed
/// [`MEMORY_BUDGET`]: `samples` as given by `key` (`--samples` or `errors.samples`), each
/// taking `bytes_per_sample` [B] (all copies held at once counted in).
pub fn check_memory(
    what: &str,
    key: &str,
    samples: usize,
    bytes_per_sample: u64,
) -> Result<(), AppError> {
    let need = (samples as u64).saturating_mul(bytes_per_sample);
    if need > MEMORY_BUDGET {
        return Err(AppError::BadInput(format!(
            "{key} = {samples}: {what} would take about {:.1} GiB of memory ({bytes_per_sample} \
             bytes per sample), above the budget of {} GiB; use at most {} samples",
            need as f64 / f64::from(1u32 << 30),
            MEMORY_BUDGET >> 30,
            MEMORY_BUDGET / bytes_per_sample
        )));
    }
    Ok(())
}

/// The key that set the sample count: the option when given, else the study's.
pub fn samples_key(option: Option<usize>) -> &'static str {
    if option.is_some() {
        "--samples"
    } else {
        "errors.samples"
    }
}

#[cfg(test)]
mod tests {
    //! Source: review of issue 11 (a failed run left `DIR/.partial-<command>/` behind; a failed
    //! `montecarlo` must keep what `--resume` continues from).
    //! Setup: a folder taken, a file written to its temporary folder, the run dropped without
    //! `finish` (a failure), once plain, once keeping on `progress.json` with and without it.
    //! Goal: the temporary folder is removed, except when it holds the file to keep it by;
    //! the lock is released in every case.
    use super::*;

    fn fresh(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("ocrtol-rundir-{}-{tag}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        d
    }

    #[test]
    fn failed_run_removes_its_temporary_folder_unless_it_holds_the_kept_file() {
        for (tag, keep, progress, kept) in [
            ("plain", false, true, false),
            ("keep-absent", true, false, false),
            ("keep-present", true, true, true),
        ] {
            let d = fresh(tag);
            let keep = keep.then(|| Keep {
                file: "progress.json",
                describe: std::sync::Arc::new(|_: &Path| Some("cases".to_string())),
            });
            let want = Want {
                command: "montecarlo",
                json: "summary.json",
                study: None,
                identity: &Vec::new(),
                force: false,
                resume: false,
                keep,
                report: false,
            };
            let rd = take(&d, want).unwrap();
            let work = rd.work.clone();
            std::fs::write(work.join("samples.in-progress.csv"), "x").unwrap();
            if progress {
                std::fs::write(work.join("progress.json"), "{}").unwrap();
            }
            drop(rd);
            assert_eq!(work.exists(), kept, "{tag}");
            assert!(!d.join(LOCK).exists(), "{tag}: lock left");
            std::fs::remove_dir_all(&d).unwrap();
        }
    }
}
