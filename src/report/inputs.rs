//! A results folder for the report: the files `montecarlo`, `tolerance` and `spans` wrote
//! there, as `app` read them, parsed into the typed result files. Each file is optional on its
//! own, but a file that is there must be complete and well-formed: an error names the file and
//! what is wrong with it. No file is touched here.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;

use super::table::Table;
use crate::results::montecarlo::{McSummary, SAMPLES, SUMMARY};
use crate::results::spans::{LAYOUTS, SPANS, SpansReport};
use crate::results::tolerance::{CURVES, THRESHOLDS, TOLERANCE, ToleranceFile};
use crate::study::Study;
use crate::tolerance::Method;

/// The files of the simulated section and the study beside the results.
const NOMINAL_FORCE: &str = "nominal_force.csv";
const SENSITIVITY: &str = "sensitivity.csv";
const PROFILES: &str = "profiles.csv";
const EXAMPLES: &str = "example_offsets.csv";
const STUDY: &str = "study.resolved.toml";

/// Every file the report reads, by name in the folder.
pub(crate) const FILES: &[&str] = &[
    SUMMARY,
    SAMPLES,
    TOLERANCE,
    THRESHOLDS,
    CURVES,
    SPANS,
    LAYOUTS,
    NOMINAL_FORCE,
    SENSITIVITY,
    PROFILES,
    EXAMPLES,
    STUDY,
];

/// A file of the results folder that cannot be used.
#[derive(Debug, thiserror::Error)]
#[error("{}: {why}", path.display())]
pub struct InputError {
    /// The file.
    pub path: PathBuf,
    /// What is wrong.
    pub why: String,
}

impl InputError {
    /// `path` cannot be used, because `why`.
    pub(crate) fn new(path: &Path, why: impl Into<String>) -> Self {
        Self {
            path: path.to_path_buf(),
            why: why.into(),
        }
    }
}

/// The files of [`FILES`] that a results folder holds, as read.
pub(crate) struct Folder {
    /// The folder (its files are named by their path in errors).
    pub(crate) dir: PathBuf,
    /// Name → content of each file that is there.
    pub(crate) files: BTreeMap<&'static str, Vec<u8>>,
}

impl Folder {
    fn path(&self, name: &str) -> PathBuf {
        self.dir.join(name)
    }

    fn text(&self, name: &str) -> Result<Option<&str>, InputError> {
        self.files
            .get(name)
            .map(|b| {
                std::str::from_utf8(b)
                    .map_err(|e| InputError::new(&self.path(name), format!("not UTF-8 text: {e}")))
            })
            .transpose()
    }

    fn table(&self, name: &str) -> Result<Option<Table>, InputError> {
        self.text(name)?
            .map(|t| Table::parse(&self.path(name), t))
            .transpose()
    }

    /// The JSON file `name` as `T`: fields `T` does not know are ignored; a missing field or a
    /// value of the wrong kind is an error naming the file and the field.
    fn json<T: DeserializeOwned>(&self, name: &str) -> Result<Option<T>, InputError> {
        self.files
            .get(name)
            .map(|b| {
                serde_json::from_slice(b).map_err(|e| {
                    let why = match e.classify() {
                        serde_json::error::Category::Data => {
                            format!("not as this ocrtol version writes it: {e}")
                        }
                        _ => format!("not valid JSON: {e}"),
                    };
                    InputError::new(&self.path(name), why)
                })
            })
            .transpose()
    }

    /// A file that needs its partner: both or neither.
    fn pair<A, B>(
        &self,
        a: Option<A>,
        b: Option<B>,
        (na, nb): (&str, &str),
    ) -> Result<Option<(A, B)>, InputError> {
        let missing = |n: &str, of: &str| {
            Err(InputError::new(
                &self.path(n),
                format!("missing (it belongs to {of})"),
            ))
        };
        match (a, b) {
            (Some(a), Some(b)) => Ok(Some((a, b))),
            (None, None) => Ok(None),
            (Some(_), None) => missing(nb, na),
            (None, Some(_)) => missing(na, nb),
        }
    }
}

/// summary.json and samples.csv of `montecarlo`.
pub(crate) struct MonteCarlo {
    /// summary.json.
    pub(crate) summary: McSummary,
    /// samples.csv.
    pub(crate) samples: Table,
}

/// tolerance.json, and thresholds.csv / curves.csv where the exact method wrote them.
pub(crate) struct Tolerance {
    /// tolerance.json.
    pub(crate) file: ToleranceFile,
    /// thresholds.csv.
    pub(crate) thresholds: Option<Table>,
    /// curves.csv.
    pub(crate) curves: Option<Table>,
}

/// Everything the report can use from one folder.
pub(crate) struct Results {
    /// `study.resolved.toml`.
    pub(crate) study_toml: Option<String>,
    /// `study.resolved.toml` read as a study (every key explicit, its `[derived]` table kept).
    pub(crate) study: Option<Study>,
    /// Of `montecarlo`.
    pub(crate) mc: Option<MonteCarlo>,
    /// Of `tolerance`.
    pub(crate) tol: Option<Tolerance>,
    /// spans.json of `spans` (its layouts.csv must be there too; the page reads the JSON).
    pub(crate) spans: Option<SpansReport>,
    /// `nominal_force.csv`.
    pub(crate) nominal_force: Option<Table>,
    /// `sensitivity.csv`.
    pub(crate) sensitivity: Option<Table>,
    /// `profiles.csv` and `example_offsets.csv`.
    pub(crate) profiles: Option<(Table, Table)>,
}

impl Results {
    /// The results of `folder`: at least one of summary.json, tolerance.json and spans.json
    /// must be there, and all from the same physics.
    pub(crate) fn parse(f: &Folder) -> Result<Self, InputError> {
        let mc = monte_carlo(f)?;
        let tol = tolerance(f)?;
        let spans = spans(f)?;
        if mc.is_none() && tol.is_none() && spans.is_none() {
            return Err(InputError::new(
                &f.dir,
                "no results: none of summary.json (montecarlo), tolerance.json (tolerance) or \
                 spans.json (spans) is there",
            ));
        }
        same_physics(f, mc.as_ref(), tol.as_ref())?;
        Ok(Self {
            nominal_force: nominal_force(f)?,
            study_toml: f.text(STUDY)?.map(str::to_string),
            study: study(f)?,
            sensitivity: f.table(SENSITIVITY)?,
            profiles: f.pair(f.table(PROFILES)?, f.table(EXAMPLES)?, (PROFILES, EXAMPLES))?,
            mc,
            tol,
            spans,
        })
    }
}

/// study.resolved.toml as the study it resolves.
fn study(f: &Folder) -> Result<Option<Study>, InputError> {
    f.text(STUDY)?
        .map(|t| {
            Study::from_toml(t).map_err(|e| {
                InputError::new(
                    &f.path(STUDY),
                    format!("not a study as this ocrtol version writes it: {e}"),
                )
            })
        })
        .transpose()
}

/// summary.json and samples.csv: both or neither, a finished run, every sample's row.
fn monte_carlo(f: &Folder) -> Result<Option<MonteCarlo>, InputError> {
    let pair = f.pair(
        f.json::<McSummary>(SUMMARY)?,
        f.table(SAMPLES)?,
        (SUMMARY, SAMPLES),
    )?;
    let Some((summary, samples)) = pair else {
        return Ok(None);
    };
    if !summary.complete {
        return Err(InputError::new(
            &f.path(SUMMARY),
            "the run did not finish (complete = false)",
        ));
    }
    let want: usize = summary.cases.iter().map(|c| c.samples).sum();
    if samples.rows.len() != want {
        return Err(InputError::new(
            &f.path(SAMPLES),
            format!(
                "{} rows, summary.json's cases hold {want} samples (file cut short?)",
                samples.rows.len()
            ),
        ));
    }
    Ok(Some(MonteCarlo { summary, samples }))
}

/// tolerance.json, and for the exact method its thresholds.csv (a row per sample) and
/// curves.csv.
fn tolerance(f: &Folder) -> Result<Option<Tolerance>, InputError> {
    let Some(file) = f.json::<ToleranceFile>(TOLERANCE)? else {
        return Ok(None);
    };
    let (thresholds, curves) = (f.table(THRESHOLDS)?, f.table(CURVES)?);
    if file.design.method == Method::Exact {
        for (t, name) in [(&thresholds, THRESHOLDS), (&curves, CURVES)] {
            if t.is_none() {
                return Err(InputError::new(
                    &f.path(name),
                    "missing (the exact method of tolerance.json writes it)",
                ));
            }
        }
        let n = file.design.samples;
        if let Some(t) = &thresholds
            && t.rows.len() != n
        {
            return Err(InputError::new(
                &f.path(THRESHOLDS),
                format!(
                    "{} rows, tolerance.json has {n} samples (file cut short?)",
                    t.rows.len()
                ),
            ));
        }
    }
    Ok(Some(Tolerance {
        file,
        thresholds,
        curves,
    }))
}

/// spans.json, with its layouts.csv beside it.
fn spans(f: &Folder) -> Result<Option<SpansReport>, InputError> {
    let spans = f.json::<SpansReport>(SPANS)?;
    if spans.is_some() && !f.files.contains_key(LAYOUTS) {
        return Err(InputError::new(
            &f.path(LAYOUTS),
            "missing (it belongs to spans.json)",
        ));
    }
    Ok(spans)
}

/// One section: the Monte Carlo and the tolerance of a folder from the same physics.
fn same_physics(
    f: &Folder,
    mc: Option<&MonteCarlo>,
    tol: Option<&Tolerance>,
) -> Result<(), InputError> {
    let hash_mc = mc.and_then(|m| m.summary.header.model_hash.as_deref());
    let hash_tol = tol.and_then(|t| t.file.header.model_hash.as_deref());
    if let (Some(ha), Some(hb)) = (hash_mc, hash_tol)
        && ha != hb
    {
        return Err(InputError::new(
            &f.dir,
            format!(
                "{SUMMARY} and {TOLERANCE} come from studies with different physics (model_hash \
                 {ha} vs {hb}): rerun one of them, or give them different --out folders"
            ),
        ));
    }
    Ok(())
}

/// nominal_force.csv, which runs past the window's end.
fn nominal_force(f: &Folder) -> Result<Option<Table>, InputError> {
    let nominal_force = f.table(NOMINAL_FORCE)?;
    if let Some(nf) = &nominal_force {
        let w = nf.flags(&["in_window"])?;
        if !w.iter().any(|&v| v) || w.last().is_some_and(|&v| v) {
            return Err(InputError::new(
                &f.path(NOMINAL_FORCE),
                "does not run past the window's end (file cut short?)",
            ));
        }
    }
    Ok(nominal_force)
}
