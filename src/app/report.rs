//! `ocrtol report DIR`: figures (SVG) and `report.html` from the result files in DIR. It reads
//! what `montecarlo`, `tolerance` and `spans` wrote, has `report` parse and render it (no
//! physics), and writes the page. Everything is rendered in memory first and then written file
//! by file (each atomically), so a bad input leaves the folder as it was.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::{AppError, io_fail};
use crate::report::files::write_atomic;
use crate::report::inputs::{FILES, Folder, InputError, Results};
use crate::report::page::{ReportError, page};

/// The page `report` writes.
pub const PAGE: &str = "report.html";

/// What `report` wrote.
#[derive(Debug, Clone)]
pub struct ReportOutcome {
    /// The page.
    pub page: PathBuf,
    /// The SVG files.
    pub figures: Vec<String>,
}

fn bad(e: InputError) -> AppError {
    AppError::BadInput(format!("results folder: {e}"))
}

fn failed(e: ReportError) -> AppError {
    match e {
        ReportError::Input(e) => bad(e),
        e @ ReportError::Figure { .. } => AppError::Failed(e.to_string()),
    }
}

/// The files of `dir` that the report reads (each that is there).
fn read_folder(dir: &Path) -> Result<Folder, AppError> {
    if dir.exists() && !dir.is_dir() {
        return Err(bad(InputError::new(dir, "is a file, not a folder")));
    }
    if !dir.is_dir() {
        return Err(bad(InputError::new(dir, "no such folder")));
    }
    let mut files = BTreeMap::new();
    for &name in FILES {
        let p = dir.join(name);
        match std::fs::read(&p) {
            Ok(bytes) => {
                files.insert(name, bytes);
            }
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => return Err(bad(InputError::new(&p, e.to_string()))),
        }
    }
    Ok(Folder {
        dir: dir.to_path_buf(),
        files,
    })
}

/// Runs the report on `dir`: reads its results, renders the page and writes it with its
/// figures.
pub fn report(dir: &Path) -> Result<ReportOutcome, AppError> {
    let results = Results::parse(&read_folder(dir)?).map_err(bad)?;
    let page = page(&results, dir).map_err(failed)?;
    let html = page.render();
    let mut written = Vec::new();
    for f in &page.figures {
        let p = dir.join(&f.file);
        write_atomic(&p, f.svg.as_bytes()).map_err(io_fail(&p))?;
        written.push(f.file.clone());
    }
    let p = dir.join(PAGE);
    write_atomic(&p, html.as_bytes()).map_err(io_fail(&p))?;
    Ok(ReportOutcome {
        page: p,
        figures: written,
    })
}

/// `ocrtol report`: writes the report of `dir`, says where, and opens it when asked.
pub fn command(dir: &Path, open: bool, quiet: bool) -> Result<(), AppError> {
    // locked against a run writing the folder; a result whose move a kill interrupted is
    // completed first
    let _lock = match dir.is_dir() {
        true => {
            let lock = super::run_dir::lock(dir)?;
            super::swap::recover(dir)?;
            Some(lock)
        }
        false => None,
    };
    let rep = report(dir)?;
    if !quiet {
        println!(
            "wrote {} and {} figures in {}",
            rep.page.display(),
            rep.figures.len(),
            dir.display()
        );
    }
    if open {
        let status = std::process::Command::new("xdg-open")
            .arg(&rep.page)
            .status();
        if !status.is_ok_and(|s| s.success()) {
            eprintln!(
                "could not open a browser (xdg-open); open {} by hand",
                rep.page.display()
            );
        }
    }
    Ok(())
}
