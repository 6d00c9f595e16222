//! The move of a finished result from its temporary folder `DIR/.partial-<command>/` into the
//! results folder DIR, such that the folder never shows a mixed or incomplete result:
//!
//! 1. what the move removes is written to a journal in the temporary folder, [`JOURNAL`]: the
//!    files of the earlier result the new one does not have and, with `--force` over another
//!    study, every result file of that study;
//! 2. with `--force` over another study, that study's JSON files (the command's own included)
//!    are withdrawn first, so from then on the folder holds no finished result of it;
//! 3. every file is renamed over its namesake in DIR, the command's JSON file last;
//! 4. the journal's names are removed, then the journal and the temporary folder.
//!
//! A kill at any point leaves a temporary folder holding the JSON file or the journal; the
//! next command on DIR (any run, or `report`) completes steps 2–4 first ([`recover`]).

use std::path::Path;

use super::AppError;
use super::run_dir::{RESULTS, work_dir};

/// The journal of a move: what to remove before and after its renames.
pub const JOURNAL: &str = ".remove-after-move";

/// The files a command or the report writes into a results folder besides those the report
/// reads ([`crate::report::inputs::FILES`]): with `--force` over another study, those of them
/// that the new result does not have are that study's and are removed. Nothing else in the
/// folder (a user's notes, a survey, a study file) is touched.
const OUTPUTS: [&str; 21] = [
    "report.html",
    "inputs.csv",
    "candidates.csv",
    "indicators.json",
    "contact_force.csv",
    "offsets_mm.txt",
    "verdict.json",
    "plan.csv",
    "contact_force.svg",
    "corrected_force.svg",
    "nominal_force.svg",
    "p_loss_rare.svg",
    "profiles.svg",
    "sensitivity.svg",
    "spans_length.svg",
    "spans_speed.svg",
    "static_profile.svg",
    "std_quantiles.svg",
    "surveyed_force.svg",
    "thresholds_cdf.svg",
    "study.resolved.toml",
];

/// Whether `name` is a file ocrtol writes into a results folder.
fn is_output(name: &str) -> bool {
    let figure = |prefix: &str| name.starts_with(prefix) && name.ends_with(".svg");
    crate::report::inputs::FILES.contains(&name)
        || OUTPUTS.contains(&name)
        || figure("histogram_")
        || figure("exceedance_")
}

/// Test hook: with the environment variable `OCRTOL_FAULT_AT_STEP=k`, the process aborts just
/// before the k-th step (a rename or a removal, 1 = the first) of the moves into a results
/// folder, as a kill there would. The tests kill a run at every step of its move in turn.
fn fault_point() {
    static STEP: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let k = STEP.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
    let at = std::env::var("OCRTOL_FAULT_AT_STEP").ok();
    if at.and_then(|v| v.parse::<usize>().ok()) == Some(k) {
        std::process::abort();
    }
}

fn failed(what: String) -> AppError {
    AppError::Failed(what)
}

/// Removes `names` from `dir` where present, one step of the move each.
fn remove_all(dir: &Path, names: &[String]) -> Result<(), AppError> {
    for n in names {
        fault_point();
        // a folder of that name is not ocrtol's: left alone
        if std::fs::symlink_metadata(dir.join(n)).is_ok_and(|m| m.is_dir()) {
            continue;
        }
        super::remove_stale(dir, &[n.as_str()])?;
    }
    Ok(())
}

/// The files of `work` to move, `json` last (hidden names such as the journal are not moved).
fn to_move(work: &Path, json: &str) -> Result<Vec<String>, AppError> {
    let mut names: Vec<String> = std::fs::read_dir(work)
        .map_err(|e| failed(format!("cannot list {}: {e}", work.display())))?
        .filter_map(|e| e.ok().map(|e| e.file_name().to_string_lossy().into_owned()))
        .filter(|n| n != json && !n.starts_with('.'))
        .collect();
    names.sort();
    if work.join(json).exists() {
        names.push(json.to_string());
    }
    Ok(names)
}

/// The files ocrtol writes ([`is_output`]) that are in `dir` but not among `kept`.
fn other_results(dir: &Path, kept: &[String]) -> Result<Vec<String>, AppError> {
    let mut out: Vec<String> = std::fs::read_dir(dir)
        .map_err(|e| failed(format!("cannot list {}: {e}", dir.display())))?
        .filter_map(|e| e.ok())
        .filter(|e| e.file_type().is_ok_and(|t| t.is_file() || t.is_symlink()))
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| is_output(n) && !kept.contains(n))
        .collect();
    out.sort();
    Ok(out)
}

/// What a move removes: `withdraw` before the renames (the finished results of a study that
/// `--force` replaces, the command's own JSON file included), `remove` after them.
#[derive(Debug, Default)]
struct Journal {
    withdraw: Vec<String>,
    remove: Vec<String>,
}

fn write_journal(work: &Path, j: &Journal) -> Result<(), AppError> {
    let p = work.join(JOURNAL);
    let lines = |kind: &str, names: &[String]| -> String {
        names.iter().map(|n| format!("{kind} {n}\n")).collect()
    };
    let text = lines("withdraw", &j.withdraw) + &lines("remove", &j.remove);
    crate::report::files::write_atomic(&p, text.as_bytes()).map_err(super::io_fail(&p))
}

/// The journal in `work` (None without one); only plain file names are taken.
fn read_journal(work: &Path) -> Option<Journal> {
    let text = std::fs::read_to_string(work.join(JOURNAL)).ok()?;
    let plain = |n: &str| !n.is_empty() && !n.contains('/') && !n.starts_with('.');
    let mut j = Journal::default();
    for line in text.lines() {
        match line.split_once(' ') {
            Some(("withdraw", n)) if plain(n) => j.withdraw.push(n.to_string()),
            Some(("remove", n)) if plain(n) => j.remove.push(n.to_string()),
            _ => {}
        }
    }
    Some(j)
}

/// Renames each of `names` from `work` over its namesake in `dir`, in order.
fn rename_all(work: &Path, dir: &Path, names: &[String]) -> Result<(), AppError> {
    for n in names {
        fault_point();
        let (from, to) = (work.join(n), dir.join(n));
        std::fs::rename(&from, &to).map_err(|e| {
            failed(format!(
                "cannot move {} to {}: {e}",
                from.display(),
                to.display()
            ))
        })?;
    }
    Ok(())
}

/// Step 4: removes `remove` from `dir`, then the journal and `work`.
fn clean_up(work: &Path, dir: &Path, remove: &[String]) -> Result<(), AppError> {
    remove_all(dir, remove)?;
    remove_all(work, &[JOURNAL.to_string()])?;
    std::fs::remove_dir(work).map_err(|e| {
        failed(format!(
            "cannot remove the temporary folder {}: {e}",
            work.display()
        ))
    })
}

/// Moves the finished result in `work` (its JSON file `json`) into `dir` (steps 1–4 above).
/// `stale`: the command's files an earlier run may have left that this one did not write;
/// `replaced`: with `--force` over another study, the JSON files of its finished results.
pub fn swap_in(
    work: &Path,
    dir: &Path,
    json: &str,
    stale: &[&str],
    replaced: Option<&[&'static str]>,
) -> Result<(), AppError> {
    let moving = to_move(work, json)?;
    let mut j = Journal {
        withdraw: Vec::new(),
        remove: stale
            .iter()
            .map(|s| s.to_string())
            .filter(|n| !moving.contains(n))
            .collect(),
    };
    if let Some(jsons) = replaced {
        j.withdraw = jsons.iter().map(|s| s.to_string()).collect();
        j.remove.extend(other_results(dir, &moving)?);
        j.remove.sort();
        j.remove.dedup();
    }
    if !(j.withdraw.is_empty() && j.remove.is_empty()) {
        write_journal(work, &j)?;
    }
    remove_all(dir, &j.withdraw)?;
    rename_all(work, dir, &moving)?;
    clean_up(work, dir, &j.remove)
}

/// The finished results in `dir` of a study other than the one the temporary folder `work`
/// records (None when the records agree or there is none in `work`).
fn replaced_by(dir: &Path, work: &Path) -> Option<Vec<&'static str>> {
    let new = super::run_dir::recorded_study(work)?;
    let old = super::run_dir::recorded_study(dir);
    if old.as_deref() == Some(new.as_str()) {
        return None;
    }
    let finished: Vec<&'static str> = super::run_dir::finished(dir)
        .into_iter()
        .map(|(_, f)| f)
        .collect();
    (!finished.is_empty()).then_some(finished)
}

/// Completes every move a kill interrupted in `dir`: a temporary folder that holds its
/// command's JSON file (written only once the run is done) or a journal is finished as
/// [`swap_in`] would have (withdraw, move, remove), with a note on stderr. Called with the
/// folder locked.
pub fn recover(dir: &Path) -> Result<(), AppError> {
    for (command, json) in RESULTS {
        let work = work_dir(dir, command);
        let is_dir = std::fs::symlink_metadata(&work).is_ok_and(|m| m.is_dir());
        let journal = if is_dir { read_journal(&work) } else { None };
        let unmoved = is_dir && work.join(json).exists();
        if journal.is_none() && !unmoved {
            continue;
        }
        match journal {
            Some(j) => {
                if unmoved {
                    // the withdrawal may not have been done; once the JSON file is in, it was
                    remove_all(dir, &j.withdraw)?;
                }
                rename_all(&work, dir, &to_move(&work, json)?)?;
                clean_up(&work, dir, &j.remove)?;
            }
            // killed before its journal was written: the move as the run would have made it
            None => swap_in(&work, dir, json, &[], replaced_by(dir, &work).as_deref())?,
        }
        eprintln!(
            "note: completed the move of the `{command}` result that an interrupted run left in \
             {} into {}",
            work.display(),
            dir.display()
        );
    }
    Ok(())
}
