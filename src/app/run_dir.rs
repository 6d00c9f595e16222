//! The output folder of a run: a lock against a second run writing it at once, the refusal to
//! replace the finished result of a different study, and a temporary folder beside the results
//! (`DIR/.partial-<command>/`) that is moved in only when the run has finished, so an earlier
//! result stays intact when a run fails or is killed.

use std::io::Write as _;
use std::path::{Path, PathBuf};

use super::AppError;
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
/// A lock whose pid is no longer running is stale and taken over; a live one is "folder in
/// use" (exit code 2).
pub fn lock(dir: &Path) -> Result<Lock, AppError> {
    let path = dir.join(LOCK);
    for _ in 0..5 {
        match std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&path)
        {
            Ok(mut f) => {
                writeln!(f, "{}", std::process::id()).map_err(super::io_fail(&path))?;
                return Ok(Lock { path });
            }
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                let text = std::fs::read_to_string(&path).unwrap_or_default();
                let young = std::fs::metadata(&path)
                    .and_then(|m| m.modified())
                    .ok()
                    .and_then(|t| t.elapsed().ok())
                    .is_some_and(|a| a.as_secs_f64() < 5.0);
                let in_use = match text.trim().parse::<u32>() {
                    Ok(pid) => pid_alive(pid).then(|| format!("pid {pid}")),
                    // Being written by a run that has just created it.
                    Err(_) if young => Some("pid not yet written".into()),
                    Err(_) => None,
                };
                if let Some(who) = in_use {
                    return Err(AppError::BadInput(format!(
                        "output folder {}: folder in use by another ocrtol run ({who}, lock file \
                         {}); wait for it to end or choose another --out (remove the lock file \
                         only if no ocrtol run uses the folder)",
                        dir.display(),
                        path.display()
                    )));
                }
                // Stale: its process is gone. Take it over.
                match std::fs::remove_file(&path) {
                    Ok(()) => {}
                    Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
                    Err(e) => {
                        return Err(AppError::Failed(format!(
                            "cannot remove the stale lock {}: {e}",
                            path.display()
                        )));
                    }
                }
            }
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

/// A results folder taken by a run: locked, checked, with its temporary folder.
///
/// When dropped without [`finish`](Self::finish) (the run failed), the temporary folder is
/// removed, unless it holds the file set by [`keep_when_holding`](Self::keep_when_holding)
/// (what `montecarlo --resume` continues from). A killed run leaves it as it was.
#[derive(Debug)]
pub struct RunDir {
    /// The results folder.
    pub dir: PathBuf,
    /// The temporary folder the run writes to.
    pub work: PathBuf,
    keep_with: Option<&'static str>,
    _lock: Lock,
}

impl Drop for RunDir {
    fn drop(&mut self) {
        // After `finish` the folder is gone already; the lock is released after this (fields
        // drop after `drop`), so no other run sees the folder half removed.
        if self.keep_with.is_some_and(|f| self.work.join(f).exists()) {
            return;
        }
        let _ = std::fs::remove_dir_all(&self.work);
    }
}

/// The finished-result file of each command that writes `study.resolved.toml`.
const RESULTS: [(&str, &str); 5] = [
    ("montecarlo", "summary.json"),
    ("tolerance", "tolerance.json"),
    ("spans", "spans.json"),
    ("simulate", "indicators.json"),
    ("asbuilt", "verdict.json"),
];

/// The `study_hash` of the study recorded in `dir/study.resolved.toml` (its TOML without the
/// header comment and the `[derived]` table, as [`super::study_hash`] hashes it); None when
/// there is no such file.
pub fn recorded_study_hash(dir: &Path) -> Option<String> {
    let text = std::fs::read_to_string(dir.join("study.resolved.toml")).ok()?;
    let mut body = text.as_str();
    while body.starts_with('#') {
        body = body.split_once('\n').map_or("", |(_, rest)| rest);
    }
    let body = body
        .find(crate::results::resolved::DERIVED_MARK)
        .map_or(body, |i| &body[..i]);
    Some(crate::results::resolved::fnv_hex(body))
}

/// Refuses (exit code 2) a `command` run of the resolved study `hash` that would replace the
/// study record `dir/study.resolved.toml` of a different resolved study while another
/// command's finished result in `dir` belongs to it (its report, and a rerun from the record,
/// would then show the wrong study), unless `force`.
pub fn check_record(dir: &Path, command: &str, hash: &str, force: bool) -> Result<(), AppError> {
    if force {
        return Ok(());
    }
    let Some(there) = recorded_study_hash(dir) else {
        return Ok(());
    };
    let others: Vec<String> = RESULTS
        .iter()
        .filter(|(c, f)| *c != command && dir.join(f).exists())
        .map(|(c, f)| format!("{f} ({c})"))
        .collect();
    if there == hash || others.is_empty() {
        return Ok(());
    }
    Err(AppError::BadInput(format!(
        "output folder {}: its study.resolved.toml records a different resolved study \
         (study_hash {there} there, {hash} for this `{command}` run), the study of {} in it; \
         this run would replace that record, and `ocrtol report` would show the wrong study. \
         Nothing was changed. To keep it, write this run elsewhere with --out; to replace the \
         record anyway, add --force",
        dir.display(),
        others.join(", ")
    )))
}

/// Creates and locks `dir` for `command`, whose finished result is `json` (its last file).
/// When `dir/json` holds the finished result of a different resolved study (its `identity`
/// differs), refuses with exit code 2 unless `force`. The temporary folder is emptied unless
/// `keep_work` (resume).
pub fn take(
    dir: &Path,
    command: &str,
    json: &str,
    identity: &Identity,
    force: bool,
    keep_work: bool,
) -> Result<RunDir, AppError> {
    ensure_writable_dir(dir)
        .map_err(|e| AppError::BadInput(format!("output folder {}: {e}", dir.display())))?;
    let lock = lock(dir)?;
    let finished = dir.join(json);
    if !force && finished.exists() {
        let what = match std::fs::read(&finished)
            .ok()
            .and_then(|b| serde_json::from_slice::<serde_json::Value>(&b).ok())
        {
            None => Some(("cannot be read".to_string(), String::new())),
            Some(v) => differs(&v, identity).map(|d| {
                (
                    d,
                    format!(
                        " (study {}, made by `{}`)",
                        v.get("study").and_then(|s| s.as_str()).unwrap_or("?"),
                        v.get("command_line")
                            .and_then(|s| s.as_str())
                            .unwrap_or("?")
                    ),
                )
            }),
        };
        if let Some((why, made)) = what {
            return Err(AppError::BadInput(format!(
                "output folder {}: it holds the finished `{command}` result of a different \
                 study{made} in {json}: {why}. Nothing was changed. To keep it, write this run \
                 elsewhere with --out; to replace it, add --force",
                dir.display(),
            )));
        }
    }
    let work = work_dir(dir, command);
    if !keep_work {
        reset(&work)?;
    }
    Ok(RunDir {
        dir: dir.to_path_buf(),
        work,
        keep_with: None,
        _lock: lock,
    })
}

/// Empties (creates) a temporary folder.
pub fn reset(work: &Path) -> Result<(), AppError> {
    match std::fs::remove_dir_all(work) {
        Ok(()) => {}
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
        Err(e) => {
            return Err(AppError::Failed(format!(
                "cannot remove the temporary folder {}: {e}",
                work.display()
            )));
        }
    }
    std::fs::create_dir_all(work).map_err(|e| {
        AppError::Failed(format!(
            "cannot create the temporary folder {}: {e}",
            work.display()
        ))
    })
}

impl RunDir {
    /// Keeps the temporary folder when the run fails while it holds `file`.
    pub fn keep_when_holding(mut self, file: &'static str) -> Self {
        self.keep_with = Some(file);
        self
    }

    /// Moves the finished files of the temporary folder into the results folder: first the
    /// earlier `json` of this command and its files in `stale` that this run did not write are
    /// removed, then every file is renamed in, `json` last; the temporary folder is removed.
    pub fn finish(&self, json: &str, stale: &[&str]) -> Result<(), AppError> {
        let mv = |name: &std::ffi::OsStr| -> Result<(), AppError> {
            let from = self.work.join(name);
            let to = self.dir.join(name);
            std::fs::rename(&from, &to).map_err(|e| {
                AppError::Failed(format!(
                    "cannot move {} to {}: {e}",
                    from.display(),
                    to.display()
                ))
            })
        };
        let mut names: Vec<std::ffi::OsString> = std::fs::read_dir(&self.work)
            .map_err(|e| AppError::Failed(format!("cannot list {}: {e}", self.work.display())))?
            .filter_map(|e| e.ok().map(|e| e.file_name()))
            .filter(|n| n != json)
            .collect();
        names.sort();
        let written = |n: &str| n == json || names.iter().any(|m| m == n);
        let old: Vec<&str> = std::iter::once(json)
            .chain(stale.iter().copied().filter(|n| !written(n)))
            .collect();
        super::remove_stale(&self.dir, &old)?;
        for n in &names {
            mv(n)?;
        }
        mv(std::ffi::OsStr::new(json))?;
        std::fs::remove_dir(&self.work).map_err(|e| {
            AppError::Failed(format!(
                "cannot remove the temporary folder {}: {e}",
                self.work.display()
            ))
        })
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
            let mut rd = take(&d, "montecarlo", "summary.json", &Vec::new(), false, false).unwrap();
            if keep {
                rd = rd.keep_when_holding("progress.json");
            }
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
