//! Reading a results folder for the report: whatever `montecarlo`, `tolerance` and `spans` wrote
//! there. Each file is optional on its own, but a file that is there must be complete and
//! well-formed: an error names the file and what is wrong with it.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use serde_json::Value;

/// A file of the results folder that cannot be used.
#[derive(Debug, thiserror::Error)]
#[error("{}: {why}", path.display())]
pub struct InputError {
    /// The file.
    pub path: PathBuf,
    /// What is wrong.
    pub why: String,
}

fn bad(path: &Path, why: impl Into<String>) -> InputError {
    InputError {
        path: path.to_path_buf(),
        why: why.into(),
    }
}

/// A CSV table of our own files (no quoting): header names and rows of fields.
pub struct Table {
    path: PathBuf,
    cols: HashMap<String, usize>,
    /// Header names in order.
    pub header: Vec<String>,
    /// Rows of fields.
    pub rows: Vec<Vec<String>>,
}

impl Table {
    fn parse(path: &Path, text: &str) -> Result<Self, InputError> {
        let mut lines = text.lines();
        let header: Vec<String> = lines
            .next()
            .ok_or_else(|| bad(path, "empty file"))?
            .split(',')
            .map(str::to_string)
            .collect();
        let mut rows = Vec::new();
        for (i, l) in lines.enumerate() {
            let f: Vec<String> = l.split(',').map(str::to_string).collect();
            if f.len() != header.len() {
                return Err(bad(
                    path,
                    format!(
                        "line {}: {} fields, the header has {} (file cut short or edited?)",
                        i + 2,
                        f.len(),
                        header.len()
                    ),
                ));
            }
            rows.push(f);
        }
        if rows.is_empty() {
            return Err(bad(path, "no data rows"));
        }
        let cols = header
            .iter()
            .enumerate()
            .map(|(i, h)| (h.clone(), i))
            .collect();
        Ok(Self {
            path: path.to_path_buf(),
            cols,
            header,
            rows,
        })
    }

    /// Index of the first of `names` present.
    pub fn col(&self, names: &[&str]) -> Result<usize, InputError> {
        names
            .iter()
            .find_map(|n| self.cols.get(*n).copied())
            .ok_or_else(|| bad(&self.path, format!("no column {}", names.join(" or "))))
    }

    /// Column `names` as numbers (`inf` reads as ∞; an empty field as NaN).
    pub fn numbers(&self, names: &[&str]) -> Result<Vec<f64>, InputError> {
        let c = self.col(names)?;
        self.rows
            .iter()
            .enumerate()
            .map(|(i, r)| {
                let f = &r[c];
                if f.is_empty() {
                    return Ok(f64::NAN);
                }
                f.parse::<f64>().map_err(|_| {
                    bad(
                        &self.path,
                        format!("line {}, column {}: {f:?} is not a number", i + 2, names[0]),
                    )
                })
            })
            .collect()
    }

    /// Column `names` as text.
    pub fn text(&self, names: &[&str]) -> Result<Vec<String>, InputError> {
        let c = self.col(names)?;
        Ok(self.rows.iter().map(|r| r[c].clone()).collect())
    }
}

/// A JSON results file.
pub struct Json {
    path: PathBuf,
    /// The parsed document.
    pub v: Value,
}

impl Json {
    /// The value at a '/'-separated path (e.g. `confirmation/seed`).
    pub fn get(&self, key: &str) -> Result<&Value, InputError> {
        self.v
            .pointer(&format!("/{key}"))
            .ok_or_else(|| bad(&self.path, format!("no key {key}")))
    }
    /// A number at `key`.
    pub fn num(&self, key: &str) -> Result<f64, InputError> {
        self.get(key)?
            .as_f64()
            .ok_or_else(|| bad(&self.path, format!("{key} is not a number")))
    }
    /// A string at `key`.
    pub fn str(&self, key: &str) -> Result<&str, InputError> {
        self.get(key)?
            .as_str()
            .ok_or_else(|| bad(&self.path, format!("{key} is not a string")))
    }
    /// An array at `key`.
    pub fn arr(&self, key: &str) -> Result<&Vec<Value>, InputError> {
        self.get(key)?
            .as_array()
            .ok_or_else(|| bad(&self.path, format!("{key} is not a list")))
    }
}

/// Everything the report can use from one folder.
pub struct Results {
    /// The folder.
    pub dir: PathBuf,
    /// `study.resolved.toml`.
    pub study_toml: Option<String>,
    /// `summary.json` and `samples.csv` of `montecarlo`.
    pub mc: Option<(Json, Table)>,
    /// `tolerance.json`, and `thresholds.csv` / `curves.csv` where the exact method wrote them.
    pub tol: Option<(Json, Option<Table>, Option<Table>)>,
    /// `spans.json` of `spans` (its `layouts.csv` must be there too; the page reads the JSON).
    pub spans: Option<Json>,
    /// `nominal_force.csv`.
    pub nominal_force: Option<Table>,
    /// `sensitivity.csv`.
    pub sensitivity: Option<Table>,
    /// `profiles.csv` and `example_offsets.csv`.
    pub profiles: Option<(Table, Table)>,
}

fn read(path: &Path) -> Result<Option<String>, InputError> {
    match std::fs::read_to_string(path) {
        Ok(t) => Ok(Some(t)),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(bad(path, e.to_string())),
    }
}

fn table(dir: &Path, name: &str) -> Result<Option<Table>, InputError> {
    let p = dir.join(name);
    read(&p)?.map(|t| Table::parse(&p, &t)).transpose()
}

fn json(dir: &Path, name: &str) -> Result<Option<Json>, InputError> {
    let p = dir.join(name);
    read(&p)?
        .map(|t| {
            serde_json::from_str(&t)
                .map(|v| Json { path: p.clone(), v })
                .map_err(|e| bad(&p, format!("not valid JSON: {e}")))
        })
        .transpose()
}

/// A file that needs its partner: both or neither.
fn pair<A, B>(
    dir: &Path,
    a: Option<A>,
    b: Option<B>,
    (na, nb): (&str, &str),
) -> Result<Option<(A, B)>, InputError> {
    match (a, b) {
        (Some(a), Some(b)) => Ok(Some((a, b))),
        (None, None) => Ok(None),
        (Some(_), None) => Err(bad(&dir.join(nb), format!("missing (it belongs to {na})"))),
        (None, Some(_)) => Err(bad(&dir.join(na), format!("missing (it belongs to {nb})"))),
    }
}

impl Results {
    /// Reads `dir`. At least one of summary.json, tolerance.json and spans.json must be there.
    pub fn read(dir: &Path) -> Result<Self, InputError> {
        if dir.exists() && !dir.is_dir() {
            return Err(bad(dir, "is a file, not a folder"));
        }
        if !dir.is_dir() {
            return Err(bad(dir, "no such folder"));
        }
        let mc = pair(
            dir,
            json(dir, "summary.json")?,
            table(dir, "samples.csv")?,
            ("summary.json", "samples.csv"),
        )?;
        let tol = json(dir, "tolerance.json")?
            .map(|j| -> Result<_, InputError> {
                let (thr, curves) = (table(dir, "thresholds.csv")?, table(dir, "curves.csv")?);
                if j.str("method")? == "exact" {
                    for (t, name) in [(&thr, "thresholds.csv"), (&curves, "curves.csv")] {
                        if t.is_none() {
                            return Err(bad(
                                &dir.join(name),
                                "missing (the exact method of tolerance.json writes it)",
                            ));
                        }
                    }
                    let n = j.num("samples")? as usize;
                    if let Some(t) = &thr
                        && t.rows.len() != n
                    {
                        return Err(bad(
                            &dir.join("thresholds.csv"),
                            format!(
                                "{} rows, tolerance.json has {n} samples (file cut short?)",
                                t.rows.len()
                            ),
                        ));
                    }
                }
                Ok((j, thr, curves))
            })
            .transpose()?;
        let spans = json(dir, "spans.json")?;
        if spans.is_some() && !dir.join("layouts.csv").is_file() {
            return Err(bad(
                &dir.join("layouts.csv"),
                "missing (it belongs to spans.json)",
            ));
        }
        if mc.is_none() && tol.is_none() && spans.is_none() {
            return Err(bad(
                dir,
                "no results: none of summary.json (montecarlo), tolerance.json (tolerance) or \
                 spans.json (spans) is there",
            ));
        }
        if let Some((j, samples)) = &mc {
            if j.get("complete")?.as_bool() != Some(true) {
                return Err(bad(
                    &dir.join("summary.json"),
                    "the run did not finish (complete = false)",
                ));
            }
            let want: f64 = j
                .arr("cases")?
                .iter()
                .map(|c| c.get("samples").and_then(|v| v.as_f64()).unwrap_or(0.0))
                .sum();
            if samples.rows.len() as f64 != want {
                return Err(bad(
                    &dir.join("samples.csv"),
                    format!(
                        "{} rows, summary.json's cases hold {want} samples (file cut short?)",
                        samples.rows.len()
                    ),
                ));
            }
        }
        // one section: every result file of the folder from the same physics
        let hashes: Vec<(&str, String)> = [
            ("summary.json", mc.as_ref().map(|m| &m.0)),
            ("tolerance.json", tol.as_ref().map(|t| &t.0)),
        ]
        .into_iter()
        .filter_map(|(n, j)| Some((n, j?.str("model_hash").ok()?.to_string())))
        .collect();
        if let [(a, ha), (b, hb)] = hashes.as_slice()
            && ha != hb
        {
            return Err(bad(
                dir,
                format!(
                    "{a} and {b} come from studies with different physics (model_hash {ha} vs \
                     {hb}): rerun one of them, or give them different --out folders"
                ),
            ));
        }
        let nominal_force = table(dir, "nominal_force.csv")?;
        if let Some(nf) = &nominal_force {
            let w = nf.numbers(&["in_window"])?;
            if !w.iter().any(|&v| v > 0.5) || w.last().is_some_and(|&v| v > 0.5) {
                return Err(bad(
                    &dir.join("nominal_force.csv"),
                    "does not run past the window's end (file cut short?)",
                ));
            }
        }
        Ok(Self {
            dir: dir.to_path_buf(),
            study_toml: read(&dir.join("study.resolved.toml"))?,
            mc,
            tol,
            spans,
            nominal_force,
            sensitivity: table(dir, "sensitivity.csv")?,
            profiles: pair(
                dir,
                table(dir, "profiles.csv")?,
                table(dir, "example_offsets.csv")?,
                ("profiles.csv", "example_offsets.csv"),
            )?,
        })
    }
}
