//! What a run does on SIGINT or SIGTERM (Ctrl-C, `kill`): it says what is kept and how to go on,
//! releases the folder's lock and exits with code 130. The run folder taken by the process
//! registers itself here ([`register`]); the final move of a result into the folder holds
//! [`swapping`], so a signal that arrives during the move waits until the move is done and the
//! folder holds the whole new result.

use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard};

/// Exit code of an interrupted run (128 + SIGINT, the shell's convention).
pub const INTERRUPTED: i32 = 130;

/// Describes what a resumable temporary folder holds ("3 of 4 σ cases"), None when nothing.
pub(crate) type Describe = std::sync::Arc<dyn Fn(&Path) -> Option<String> + Send + Sync>;

/// The run folder a process has taken.
pub(crate) struct Active {
    /// The results folder.
    pub dir: PathBuf,
    /// Its temporary folder.
    pub work: PathBuf,
    /// Its lock file.
    pub lock: PathBuf,
    /// The command, as typed.
    pub command: &'static str,
    /// For a command that can resume: what its temporary folder holds.
    pub describe: Option<Describe>,
    /// The result has been moved in.
    pub finished: bool,
}

static ACTIVE: Mutex<Option<Active>> = Mutex::new(None);

fn active() -> MutexGuard<'static, Option<Active>> {
    ACTIVE.lock().unwrap_or_else(|e| e.into_inner())
}

/// Installs the handler (once per process; a second call is ignored).
pub fn install() {
    let _ = ctrlc::set_handler(on_signal);
}

/// Registers the folder a run has taken (replacing any earlier one).
pub(crate) fn register(a: Active) {
    *active() = Some(a);
}

/// Forgets the registered folder (the run has released it).
pub(crate) fn clear() {
    *active() = None;
}

/// Held while a result is moved into its folder: a signal waits for it.
pub(crate) fn swapping() -> MutexGuard<'static, Option<Active>> {
    active()
}

/// What the interrupted run leaves, in words.
fn leaves(a: &Active) -> String {
    let dir = a.dir.display();
    if a.finished {
        return format!(
            "interrupted after the result was written to {dir}, while its report was being \
             written: run `ocrtol report {dir}` to write it"
        );
    }
    let kept = a.describe.as_ref().and_then(|d| d(&a.work));
    match kept {
        Some(what) => format!(
            "interrupted: {what} kept in {}; what {dir} held before is unchanged. Rerun the \
             same `ocrtol {}` command with --resume to continue",
            a.work.display(),
            a.command
        ),
        None => format!(
            "interrupted: nothing in {dir} was changed (an earlier result there is kept); this \
             run's partial work is removed",
        ),
    }
}

/// Removes the temporary files (`*.partial`) the report was writing in `dir`.
fn remove_partial_files(dir: &Path) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        if e.file_name().to_string_lossy().ends_with(".partial") {
            let _ = std::fs::remove_file(e.path());
        }
    }
}

fn on_signal() {
    let guard = active();
    match &*guard {
        Some(a) => {
            eprintln!("\n{}", leaves(a));
            if a.finished {
                remove_partial_files(&a.dir);
            } else if a.describe.as_ref().and_then(|d| d(&a.work)).is_none() {
                let _ = std::fs::remove_dir_all(&a.work);
            }
            let _ = std::fs::remove_file(&a.lock);
        }
        None => eprintln!("\ninterrupted"),
    }
    std::process::exit(INTERRUPTED);
}
