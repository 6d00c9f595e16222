//! The CSV tables of a results folder (our own files: no quoting), read back by column name.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use super::inputs::InputError;

/// A CSV table: header names and rows of fields.
pub(crate) struct Table {
    path: PathBuf,
    cols: HashMap<String, usize>,
    /// Header names in order.
    pub(crate) header: Vec<String>,
    /// Rows of fields.
    pub(crate) rows: Vec<Vec<String>>,
}

impl Table {
    /// Parses `text`, the content of `path` (named in errors). Every row has the header's
    /// number of fields, and there is at least one.
    pub(crate) fn parse(path: &Path, text: &str) -> Result<Self, InputError> {
        let mut lines = text.lines();
        let header: Vec<String> = lines
            .next()
            .ok_or_else(|| InputError::new(path, "empty file"))?
            .split(',')
            .map(str::to_string)
            .collect();
        let mut rows = Vec::new();
        for (i, l) in lines.enumerate() {
            let f: Vec<String> = l.split(',').map(str::to_string).collect();
            if f.len() != header.len() {
                return Err(InputError::new(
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
            return Err(InputError::new(path, "no data rows"));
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

    /// The file it was read from.
    pub(crate) fn path(&self) -> &Path {
        &self.path
    }

    /// Index of the first of `names` present.
    pub(crate) fn col(&self, names: &[&str]) -> Result<usize, InputError> {
        names
            .iter()
            .find_map(|n| self.cols.get(*n).copied())
            .ok_or_else(|| InputError::new(&self.path, format!("no column {}", names.join(" or "))))
    }

    /// Column `names` as numbers (`inf` reads as ∞; an empty field as NaN).
    pub(crate) fn numbers(&self, names: &[&str]) -> Result<Vec<f64>, InputError> {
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
                    InputError::new(
                        &self.path,
                        format!("line {}, column {}: {f:?} is not a number", i + 2, names[0]),
                    )
                })
            })
            .collect()
    }

    /// Column `names` as flags (`true` / `false`).
    pub(crate) fn flags(&self, names: &[&str]) -> Result<Vec<bool>, InputError> {
        let c = self.col(names)?;
        self.rows
            .iter()
            .enumerate()
            .map(|(i, r)| {
                r[c].parse::<bool>().map_err(|_| {
                    InputError::new(
                        &self.path,
                        format!(
                            "line {}, column {}: {:?} is not true or false",
                            i + 2,
                            names[0],
                            r[c]
                        ),
                    )
                })
            })
            .collect()
    }
}
