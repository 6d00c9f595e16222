//! Reading a file the user names on the command line (the study file, an offsets file): UTF-8
//! text of at most a cap of bytes. A file larger than the cap is refused (exit code 2, naming
//! the file and the cap) after reading at most cap + 1 bytes, so a device (`/dev/zero`), a FIFO
//! or a huge file ends at once instead of filling the memory.

use std::io::Read;
use std::path::Path;

use super::AppError;

/// Largest study file read [bytes]: 1 MiB, a few hundred times the bundled studies (≤ 3 kB).
pub const MAX_STUDY_FILE_BYTES: u64 = 1 << 20;

/// Largest offsets file read [bytes]: 1 MiB. A survey of a 2 km section (≈ 300 supports) as a
/// commented `x_m,offset_mm` CSV takes under 10 kB.
pub const MAX_OFFSETS_FILE_BYTES: u64 = 1 << 20;

/// The text of the file at `path`, `what` it is (e.g. "offsets file") naming it in every error;
/// refused when it holds more than `cap` bytes (a regular file by its size before reading).
pub(crate) fn read_capped(path: &Path, what: &str, cap: u64) -> Result<String, AppError> {
    let name = path.display();
    let cannot = |e: std::io::Error| AppError::BadInput(format!("cannot read {what} {name}: {e}"));
    let file = std::fs::File::open(path).map_err(cannot)?;
    let size = file.metadata().map_err(cannot)?.len();
    let held = match size {
        s if s > cap => format!("is {s} bytes,"),
        _ => match read_at_most(file, cap).map_err(cannot)? {
            Some(text) => return Ok(text),
            None => "holds".to_string(),
        },
    };
    Err(AppError::BadInput(format!(
        "{what} {name} {held} more than the {} MiB ({cap} bytes) that {what}s may have",
        cap >> 20
    )))
}

/// The UTF-8 text of `r` if it holds at most `bound` bytes, None if it holds more; reads at
/// most `bound` + 1 bytes. UTF-16 text (a byte order mark FF FE or FE FF) is refused as such.
pub(crate) fn read_at_most(r: impl Read, bound: u64) -> std::io::Result<Option<String>> {
    let mut bytes = Vec::new();
    r.take(bound.saturating_add(1)).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > bound {
        return Ok(None);
    }
    let invalid = |why: String| std::io::Error::new(std::io::ErrorKind::InvalidData, why);
    if bytes.starts_with(&[0xff, 0xfe]) || bytes.starts_with(&[0xfe, 0xff]) {
        return Err(invalid(
            "UTF-16 text (e.g. Excel's \"Unicode Text\"): save it as UTF-8 (Excel: \"CSV UTF-8\")"
                .into(),
        ));
    }
    String::from_utf8(bytes)
        .map(Some)
        .map_err(|e| invalid(format!("not UTF-8 text: {e}")))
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

    #[test]
    fn utf16_is_named_as_such() {
        // Source: issue 20 row 9 (Excel exports); "Unicode Text" is UTF-16 LE with FF FE.
        let e = read_at_most(&b"\xff\xfe0\x00\n\x00"[..], 100).unwrap_err();
        assert!(e.to_string().starts_with("UTF-16 text"), "{e}");
        let e = read_at_most(&b"\xef\xbb\xbf0\n\xc3"[..], 100).unwrap_err();
        assert!(e.to_string().starts_with("not UTF-8 text"), "{e}");
    }
}
