//! Atomic file writing: write `name.partial`, then rename, so an interrupted run never leaves a
//! file that looks finished.

use std::io::Write;
use std::path::{Path, PathBuf};

/// Writes `bytes` to `path` through a temporary file in the same folder.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let tmp = partial_name(path);
    {
        let mut f = std::fs::File::create(&tmp)?;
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

/// Creates `dir` (and parents) and checks that a file can be written in it.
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
    let probe = dir.join(".ocrtol-write-test");
    std::fs::write(&probe, b"")?;
    std::fs::remove_file(&probe)
}
