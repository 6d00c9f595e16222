//! Reading an offsets file (`simulate --offsets-mm`, `asbuilt --offsets-mm`): the text, read
//! with a bound on its size, and [`crate::study::offsets`]'s parse with the file named in
//! every error.

use std::io::Read;
use std::path::Path;

use super::{AppError, offset_mm};
use crate::study::offsets::{METRES_SUSPECT_MM, SupportOffsets, looks_like_metres, parse_offsets};

/// Largest offsets file read [bytes]: 16 MiB, thousands of times a survey of a long section.
pub const MAX_OFFSETS_FILE_BYTES: u64 = 16 << 20;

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
    let name = path.display().to_string();
    let cannot =
        |e: std::io::Error| AppError::BadInput(format!("cannot read offsets file {name}: {e}"));
    let file = std::fs::File::open(path).map_err(cannot)?;
    let size = file.metadata().map_err(cannot)?.len();
    if size > MAX_OFFSETS_FILE_BYTES {
        return Err(too_large(&name, Some(size)));
    }
    match read_at_most(file, MAX_OFFSETS_FILE_BYTES).map_err(cannot)? {
        Some(text) => Ok(OffsetsFile { path: name, text }),
        None => Err(too_large(&name, None)),
    }
}

/// The refusal of a file larger than the bound: `size` [bytes] if known.
fn too_large(name: &str, size: Option<u64>) -> AppError {
    let what = size.map_or("holds".to_string(), |s| format!("is {s} bytes,"));
    AppError::BadInput(format!(
        "offsets file {name} {what} more than the {} MiB ({MAX_OFFSETS_FILE_BYTES} bytes) an \
         offsets file may have",
        MAX_OFFSETS_FILE_BYTES >> 20
    ))
}

/// The UTF-8 text of `r` if it holds at most `bound` bytes, None if it holds more; reads at
/// most `bound` + 1 bytes.
pub(crate) fn read_at_most(r: impl Read, bound: u64) -> std::io::Result<Option<String>> {
    let mut bytes = Vec::new();
    r.take(bound.saturating_add(1)).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > bound {
        return Ok(None);
    }
    String::from_utf8(bytes)
        .map(Some)
        .map_err(|e| std::io::Error::new(std::io::ErrorKind::InvalidData, e))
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reading_stops_after_the_bound() {
        // an endless stream (as /dev/zero is): refused after bound + 1 bytes
        let endless = std::io::repeat(b'0');
        assert_eq!(read_at_most(endless, 1000).unwrap(), None);
        assert_eq!(
            read_at_most(&b"0\n1\n"[..], 4).unwrap().as_deref(),
            Some("0\n1\n")
        );
        assert_eq!(read_at_most(&b"0\n1\n"[..], 3).unwrap(), None);
        assert!(read_at_most(&b"\xff\n"[..], 4).is_err());
    }
}
