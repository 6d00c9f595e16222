//! File writing that never follows a symlink at the path it writes and never leaves a file that
//! looks finished: a new file is created with `create_new` (which refuses any existing entry,
//! a symlink included, dangling or not), a result is written to `name.partial` and renamed over
//! `name` (a rename replaces a symlink itself, not its target).

use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Writes `bytes` to `path` through a temporary file in the same folder.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let tmp = partial_name(path);
    {
        let mut f = create_fresh(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
    }
    std::fs::rename(&tmp, path)
}

/// The temporary name used while `path` is being written.
pub fn partial_name(path: &Path) -> PathBuf {
    let mut name = path.file_name().unwrap_or_default().to_os_string();
    name.push(".partial");
    path.with_file_name(name)
}

/// Creates `path` as a new, empty file: an earlier file or symlink at `path` itself is removed
/// first (the link, never its target), then the file is created with `create_new`, which fails
/// rather than follow a symlink that appeared in between. A folder at `path` is an error.
pub fn create_fresh(path: &Path) -> std::io::Result<File> {
    match std::fs::symlink_metadata(path) {
        Ok(m) if m.is_dir() => {
            return Err(std::io::Error::new(
                std::io::ErrorKind::IsADirectory,
                format!("{} is a folder, not a file", path.display()),
            ));
        }
        Ok(_) => std::fs::remove_file(path)?,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
        Err(e) => return Err(e),
    }
    OpenOptions::new().write(true).create_new(true).open(path)
}

/// Opens the existing regular file `path` for appending; a symlink at `path` is refused.
pub fn open_append(path: &Path) -> std::io::Result<File> {
    if std::fs::symlink_metadata(path)?.file_type().is_symlink() {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            format!(
                "{} is a symlink; ocrtol does not write through one",
                path.display()
            ),
        ));
    }
    OpenOptions::new().append(true).open(path)
}

/// Creates `dir` (and parents) and checks that a file can be written in it, by creating a new
/// probe file of a name no other entry has (never opening an existing entry) and removing it.
/// A file where the folder or one of its parents should be is named: "… is a file, not a
/// folder".
pub fn ensure_writable_dir(dir: &Path) -> std::io::Result<()> {
    for p in dir.ancestors() {
        if p.exists() && !p.is_dir() {
            let what = if p == dir {
                "is a file, not a folder".to_string()
            } else {
                format!("{} is a file, not a folder", p.display())
            };
            return Err(std::io::Error::new(std::io::ErrorKind::NotADirectory, what));
        }
    }
    std::fs::create_dir_all(dir)?;
    for k in 0..100 {
        let probe = dir.join(format!(".ocrtol-write-test-{}-{k}", std::process::id()));
        match OpenOptions::new().write(true).create_new(true).open(&probe) {
            Ok(f) => {
                drop(f);
                return std::fs::remove_file(&probe);
            }
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {}
            Err(e) => return Err(e),
        }
    }
    Err(std::io::Error::new(
        std::io::ErrorKind::AlreadyExists,
        "every write-probe name is taken (.ocrtol-write-test-*); remove those entries",
    ))
}
