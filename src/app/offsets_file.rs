//! Reading an offsets file (`simulate --offsets-mm`, `asbuilt --offsets-mm`): the text, read
//! with a bound on its size, and [`crate::study::offsets`]'s parse with the file named in
//! every error.

use std::path::Path;

use super::input_file::{MAX_OFFSETS_FILE_BYTES, read_capped};
use super::{AppError, offset_mm};
use crate::study::offsets::{METRES_SUSPECT_MM, SupportOffsets, looks_like_metres, parse_offsets};

/// An offsets file's text, as read from its path.
#[derive(Debug, Clone)]
pub struct OffsetsFile {
    /// The file as named on the command line.
    pub path: String,
    text: String,
}

/// Reads an offsets file, refusing one larger than [`MAX_OFFSETS_FILE_BYTES`] before reading
/// more than that (a regular file by its size, anything else, e.g. a device, while reading).
pub fn read_offsets_file(path: &Path) -> Result<OffsetsFile, AppError> {
    let text = read_capped(path, "offsets file", MAX_OFFSETS_FILE_BYTES)?;
    Ok(OffsetsFile {
        path: path.display().to_string(),
        text,
    })
}

impl OffsetsFile {
    /// The offsets of a section with supports at `support_x` [m]; errors name the file. A
    /// survey that looks like metres ([`looks_like_metres`]) gets a warning on stderr (also
    /// with `--quiet`), and the run continues.
    pub(crate) fn parse(&self, support_x: &[f64]) -> Result<SupportOffsets, AppError> {
        let offsets = parse_offsets(&self.text, support_x)
            .map_err(|e| AppError::BadInput(format!("offsets file {}: {e}", self.path)))?;
        if let Some(largest) = looks_like_metres(&offsets.offsets_m) {
            eprintln!("{}", metres_warning(&self.path, largest));
        }
        Ok(offsets)
    }
}

/// The warning about a survey that looks like metres, its largest |offset| `largest` [m].
fn metres_warning(path: &str, largest: f64) -> String {
    format!(
        "warning: every offset is below {METRES_SUSPECT_MM} mm in magnitude; offsets are in mm, \
         these look like metres (offsets file {path}: the largest is {} mm)",
        offset_mm(largest)
    )
}
