//! Support offsets files, as `simulate --offsets-mm` and `asbuilt --offsets-mm` read them. Two
//! forms: one number [mm] per line, one line per support from support 0; or a CSV with the
//! header `support,offset_mm` or `x_m,offset_mm` (an `x_m` matching its support within
//! [`X_MATCH_M`]) whose rows give every support once, in any order. Blank lines and `#` comments
//! are skipped; each value is finite and within ±1000 mm; the end supports are 0. A leading
//! UTF-8 byte order mark is skipped; lines may end in LF, CRLF or CR.
//!
//! Pure: the file's text and the support positions in, offsets in metres out. Every error names
//! the line (counted from 1), the support (counted from 0) and the value.

use crate::sim::system::MAX_OFFSET_M;

/// The UTF-8 byte order mark that some programs write at the start of a text file.
const BOM: char = '\u{feff}';

/// How far a CSV `x_m` may lie from its support [m].
pub const X_MATCH_M: f64 = 0.1;

/// The offsets of every support, as a file gives them.
#[derive(Debug, Clone, PartialEq)]
pub struct SupportOffsets {
    /// Offset of each support from its nominal height [m], support 0 first.
    pub offsets_m: Vec<f64>,
    /// Line of the file each support's value stands on (1-based), support 0 first.
    pub lines: Vec<usize>,
}

/// What is wrong with an offsets file (lines counted from 1, supports from 0).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OffsetsError {
    /// The section itself cannot take offsets.
    #[error("a section needs at least 2 supports, this one has {supports}")]
    TooFewSupports {
        /// Supports of the section.
        supports: usize,
    },
    /// Nothing but blank lines and comments.
    #[error("no offsets: need one per support, {supports}")]
    Empty {
        /// Supports of the section.
        supports: usize,
    },
    /// An offset that does not parse.
    #[error("line {line} (support {support}): {text:?} is not a number (offset in mm)")]
    NotANumber {
        /// Line of the value.
        line: usize,
        /// Support it is for.
        support: usize,
        /// The value as written.
        text: String,
    },
    /// NaN or infinite.
    #[error("line {line} (support {support}): offset {text:?} must be a finite number of mm")]
    NotFinite {
        /// Line of the value.
        line: usize,
        /// Support it is for.
        support: usize,
        /// The value as written.
        text: String,
    },
    /// Beyond ±1000 mm.
    #[error(
        "line {line}: offset of support {support} (counted from 0) = {text} mm: must be within \
         ±{max_mm} mm (a support height error, not a survey datum)",
        max_mm = MAX_OFFSET_M * 1e3
    )]
    OutOfRange {
        /// Line of the value.
        line: usize,
        /// Support it is for.
        support: usize,
        /// The value as written [mm].
        text: String,
    },
    /// An end support with an offset other than 0.
    #[error(
        "line {line}: offset of end support {support} (counted from 0) = {mm} mm: the end \
         supports are fixed, must be 0"
    )]
    EndNotZero {
        /// Line of the value.
        line: usize,
        /// The end support (0 or the last).
        support: usize,
        /// Its offset [mm].
        mm: f64,
    },
    /// Fewer values than supports (one number per line).
    #[error(
        "last offset on line {last_line}: {count} values: need one per support, {supports} \
         (supports 0 to {last})"
    )]
    TooFew {
        /// Values in the file.
        count: usize,
        /// Line of the last value.
        last_line: usize,
        /// Supports of the section.
        supports: usize,
        /// The last support.
        last: usize,
    },
    /// More values than supports (one number per line): `line` holds the first one too many.
    #[error(
        "line {line} (support {supports}): {count} values: need one per support, {supports} \
         (supports 0 to {last})"
    )]
    TooMany {
        /// Line of the first value too many.
        line: usize,
        /// Values in the file.
        count: usize,
        /// Supports of the section.
        supports: usize,
        /// The last support.
        last: usize,
    },
    /// A first line with a comma that is not one of the two headers.
    #[error("line {line}: CSV header {text:?}: must be `support,offset_mm` or `x_m,offset_mm`")]
    BadHeader {
        /// Line of the header.
        line: usize,
        /// The header as written.
        text: String,
    },
    /// A CSV row without exactly two fields.
    #[error("line {line}: {text:?}: need 2 fields ({header})")]
    BadRow {
        /// Line of the row.
        line: usize,
        /// The row as written.
        text: String,
        /// The header's columns.
        header: &'static str,
    },
    /// A `support` field that is not a whole number.
    #[error("line {line}: support {text:?} is not a support index (0 to {last})")]
    NotASupport {
        /// Line of the row.
        line: usize,
        /// The field as written.
        text: String,
        /// The last support.
        last: usize,
    },
    /// A `support` beyond the last one.
    #[error("line {line}: support {support}: the section has supports 0 to {last}")]
    NoSuchSupport {
        /// Line of the row.
        line: usize,
        /// The support as written.
        support: usize,
        /// The last support.
        last: usize,
    },
    /// An `x_m` field that does not parse.
    #[error("line {line}: x_m {text:?} is not a number (m)")]
    NotAPosition {
        /// Line of the row.
        line: usize,
        /// The field as written.
        text: String,
    },
    /// An `x_m` farther than [`X_MATCH_M`] from every support.
    #[error(
        "line {line}: x_m = {x_m} m is not within {X_MATCH_M} m of a support (nearest: support \
         {nearest} at {nearest_x_m:.3} m)"
    )]
    NoSupportAt {
        /// Line of the row.
        line: usize,
        /// The position [m].
        x_m: f64,
        /// The nearest support.
        nearest: usize,
        /// Its position [m].
        nearest_x_m: f64,
    },
    /// A support given twice.
    #[error("line {line}: support {support} is already given on line {first}")]
    Repeated {
        /// Line of the second row.
        line: usize,
        /// The support.
        support: usize,
        /// Line of the first row.
        first: usize,
    },
    /// Supports without a row (CSV).
    #[error(
        "supports {} (counted from 0) have no line: need every support 0 to {last}",
        list(.missing)
    )]
    Missing {
        /// The supports without a row.
        missing: Vec<usize>,
        /// The last support.
        last: usize,
    },
}

/// Parses an offsets file's `text` for a section with supports at `support_x` [m]: exactly one
/// offset per support, the end supports 0. Keeps O(supports) values whatever the text's length.
pub fn parse_offsets(text: &str, support_x: &[f64]) -> Result<SupportOffsets, OffsetsError> {
    let n = support_x.len();
    if n < 2 {
        return Err(OffsetsError::TooFewSupports { supports: n });
    }
    let mut rows = rows(text).peekable();
    let Some(&first) = rows.peek() else {
        return Err(OffsetsError::Empty { supports: n });
    };
    let mm = if first.text.contains(',') {
        rows.next();
        parse_csv(&first, rows, support_x)?
    } else {
        parse_plain(rows, n)?
    };
    check_ends(&mm)?;
    let (offsets_m, lines) = mm.into_iter().map(|(v, l)| (v * 1e-3, l)).unzip();
    Ok(SupportOffsets { offsets_m, lines })
}

/// Below this magnitude [mm] every offset of a survey looks like a survey written in metres.
pub const METRES_SUSPECT_MM: f64 = 0.5;

/// The largest |offset| [m] of `offsets_m` [m] when every offset is below
/// [`METRES_SUSPECT_MM`] in magnitude and not every one is 0: a survey that was most likely
/// written in metres (docs/assumptions.md); None otherwise.
pub fn looks_like_metres(offsets_m: &[f64]) -> Option<f64> {
    let largest = offsets_m.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    (largest > 0.0 && largest < METRES_SUSPECT_MM * 1e-3).then_some(largest)
}

/// A line of the file that holds something: its number (from 1) and its text without comment.
#[derive(Debug, Clone, Copy)]
struct Row<'a> {
    line: usize,
    text: &'a str,
}

/// The rows of `text`: a leading byte order mark (an Excel "CSV UTF-8" export) skipped, lines
/// ended by LF, CRLF or a lone CR (classic Mac).
fn rows(text: &str) -> impl Iterator<Item = Row<'_>> {
    let text = text.strip_prefix(BOM).unwrap_or(text);
    text.split('\n')
        .flat_map(|l| l.strip_suffix('\r').unwrap_or(l).split('\r'))
        .enumerate()
        .map(|(i, l)| Row {
            line: i + 1,
            text: l.split('#').next().unwrap_or("").trim(),
        })
        .filter(|r| !r.text.is_empty())
}

/// One number per line: the k-th value is support k's. Every value is checked before the count.
fn parse_plain<'a>(
    rows: impl Iterator<Item = Row<'a>>,
    n: usize,
) -> Result<Vec<(f64, usize)>, OffsetsError> {
    let mut mm = Vec::with_capacity(n);
    let (mut count, mut last_line, mut first_too_many) = (0, 0, None);
    for (s, r) in rows.enumerate() {
        let v = offset_mm(r.line, s, r.text)?;
        if s < n {
            mm.push((v, r.line));
        } else if s == n {
            first_too_many = Some(r.line);
        }
        (count, last_line) = (s + 1, r.line);
    }
    let last = n - 1;
    if let Some(line) = first_too_many {
        return Err(OffsetsError::TooMany {
            line,
            count,
            supports: n,
            last,
        });
    }
    if count < n {
        return Err(OffsetsError::TooFew {
            count,
            last_line,
            supports: n,
            last,
        });
    }
    Ok(mm)
}

/// The CSV form: `header`, then one `rows` row per support in any order.
fn parse_csv<'a>(
    header: &Row,
    rows: impl Iterator<Item = Row<'a>>,
    support_x: &[f64],
) -> Result<Vec<(f64, usize)>, OffsetsError> {
    let by_x = csv_by_x(header)?;
    let mut given: Vec<Option<(f64, usize)>> = vec![None; support_x.len()];
    for r in rows {
        let (key, value) = fields(&r, by_x)?;
        let s = if by_x {
            support_at(r.line, key, support_x)?
        } else {
            support_index(r.line, key, support_x.len())?
        };
        if let Some((_, first)) = given[s] {
            return Err(OffsetsError::Repeated {
                line: r.line,
                support: s,
                first,
            });
        }
        given[s] = Some((offset_mm(r.line, s, value)?, r.line));
    }
    every_support(given)
}

/// Whether the CSV header is `x_m,offset_mm` (true) or `support,offset_mm` (false).
fn csv_by_x(header: &Row) -> Result<bool, OffsetsError> {
    let cols: Vec<String> = header
        .text
        .split(',')
        .map(|c| c.trim().to_lowercase())
        .collect();
    match cols.iter().map(String::as_str).collect::<Vec<_>>()[..] {
        ["support", "offset_mm"] => Ok(false),
        ["x_m", "offset_mm"] => Ok(true),
        _ => Err(OffsetsError::BadHeader {
            line: header.line,
            text: shown(header.text),
        }),
    }
}

/// The two fields of a CSV row.
fn fields<'a>(r: &Row<'a>, by_x: bool) -> Result<(&'a str, &'a str), OffsetsError> {
    let f: Vec<&str> = r.text.split(',').map(str::trim).collect();
    match f[..] {
        [key, value] => Ok((key, value)),
        _ => Err(OffsetsError::BadRow {
            line: r.line,
            text: shown(r.text),
            header: if by_x {
                "x_m,offset_mm"
            } else {
                "support,offset_mm"
            },
        }),
    }
}

/// The support a `support` field names.
fn support_index(line: usize, text: &str, n: usize) -> Result<usize, OffsetsError> {
    let last = n - 1;
    let s: usize = text.parse().map_err(|_| OffsetsError::NotASupport {
        line,
        text: shown(text),
        last,
    })?;
    if s > last {
        return Err(OffsetsError::NoSuchSupport {
            line,
            support: s,
            last,
        });
    }
    Ok(s)
}

/// The support within [`X_MATCH_M`] of an `x_m` field.
fn support_at(line: usize, text: &str, support_x: &[f64]) -> Result<usize, OffsetsError> {
    let x: f64 = text.parse().map_err(|_| OffsetsError::NotAPosition {
        line,
        text: shown(text),
    })?;
    let (s, dist) = support_x
        .iter()
        .enumerate()
        .map(|(s, &xs)| (s, (xs - x).abs()))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .expect("a section has supports");
    if dist.is_nan() || dist > X_MATCH_M {
        return Err(OffsetsError::NoSupportAt {
            line,
            x_m: x,
            nearest: s,
            nearest_x_m: support_x[s],
        });
    }
    Ok(s)
}

/// Every support's (value, line), or the supports without one.
fn every_support(given: Vec<Option<(f64, usize)>>) -> Result<Vec<(f64, usize)>, OffsetsError> {
    let missing: Vec<usize> = (0..given.len()).filter(|&s| given[s].is_none()).collect();
    if !missing.is_empty() {
        return Err(OffsetsError::Missing {
            missing,
            last: given.len() - 1,
        });
    }
    Ok(given.into_iter().flatten().collect())
}

/// An offset [mm] of `support` as written on `line`: a finite number within ±1000 mm.
fn offset_mm(line: usize, support: usize, text: &str) -> Result<f64, OffsetsError> {
    let owned = || shown(text);
    let v: f64 = text.parse().map_err(|_| OffsetsError::NotANumber {
        line,
        support,
        text: owned(),
    })?;
    if !v.is_finite() {
        return Err(OffsetsError::NotFinite {
            line,
            support,
            text: owned(),
        });
    }
    if v.abs() > MAX_OFFSET_M * 1e3 {
        return Err(OffsetsError::OutOfRange {
            line,
            support,
            text: owned(),
        });
    }
    Ok(v)
}

/// The end supports' offsets must be 0.
fn check_ends(mm: &[(f64, usize)]) -> Result<(), OffsetsError> {
    for s in [0, mm.len() - 1] {
        let (v, line) = mm[s];
        if v != 0.0 {
            return Err(OffsetsError::EndNotZero {
                line,
                support: s,
                mm: v,
            });
        }
    }
    Ok(())
}

/// A value as written, for a message: its first [`SHOWN_CHARS`] characters and "…" if longer.
fn shown(text: &str) -> String {
    match text.char_indices().nth(SHOWN_CHARS) {
        Some((end, _)) => format!("{}…", &text[..end]),
        None => text.to_string(),
    }
}

/// The most characters of a value a message repeats.
const SHOWN_CHARS: usize = 40;

fn list(s: &[usize]) -> String {
    s.iter()
        .map(usize::to_string)
        .collect::<Vec<_>>()
        .join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    const X: [f64; 4] = [0.0, 8.0, 16.0, 24.0];

    fn e(t: &str) -> String {
        parse_offsets(t, &X).unwrap_err().to_string()
    }

    #[test]
    fn plain_and_csv_forms_give_the_same_offsets() {
        let a = parse_offsets("0\n# comment\n1.5\n-2 # mm\n\n0\n", &X).unwrap();
        assert_eq!(a.offsets_m, vec![0.0, 1.5e-3, -2e-3, 0.0]);
        assert_eq!(a.lines, vec![1, 3, 4, 6]);
        let b = parse_offsets("support,offset_mm\n2,-2\n0,0\n1,1.5\n3,0\n", &X).unwrap();
        assert_eq!(b.offsets_m, a.offsets_m);
        assert_eq!(b.lines, vec![3, 4, 2, 5]);
        let c = parse_offsets(
            "# survey\nX_m, Offset_mm\n8.02,1.5\n0,0\n24,0\n15.95,-2\n",
            &X,
        );
        let c = c.unwrap();
        assert_eq!(c.offsets_m, a.offsets_m);
        assert_eq!(c.lines, vec![4, 3, 6, 5]);
    }

    #[test]
    fn a_byte_order_mark_and_crlf_or_cr_line_ends_read_as_plain_lines() {
        // Source: issue 20 row 9 (an Excel export: `"\u{feff}0" is not a number`).
        let plain = parse_offsets("# s\n0\n\n1.5\n-2\n0\n", &X).unwrap();
        for t in [
            "\u{feff}# s\r\n0\r\n\r\n1.5\r\n-2\r\n0\r\n",
            "\u{feff}# s\r0\r\r1.5\r-2\r0",
        ] {
            assert_eq!(parse_offsets(t, &X).unwrap(), plain, "{t:?}");
        }
        let csv = "\u{feff}support,offset_mm\r\n0,0\r\n1,1.5\r\n2,-2\r\n3,0\r\n";
        assert_eq!(parse_offsets(csv, &X).unwrap().offsets_m, plain.offsets_m);
        let x = "\u{feff}x_m,offset_mm\r\n0,0\r\n8,1.5\r\n16,-2\r\n24,0\r\n";
        assert_eq!(parse_offsets(x, &X).unwrap().offsets_m, plain.offsets_m);
        // line numbers count CRLF once
        assert_eq!(
            e("0\r\n1\r\nx\r\n0\r\n"),
            "line 3 (support 2): \"x\" is not a number (offset in mm)"
        );
        // a byte order mark is skipped only at the start
        assert!(e("0\n\u{feff}1\n2\n0\n").starts_with("line 2 (support 1)"));
    }

    #[test]
    fn a_survey_below_half_a_millimetre_looks_like_metres() {
        // Source: issue 20 row 7 (a survey in metres passed without a word).
        let m = |t: &str| looks_like_metres(&parse_offsets(t, &X).unwrap().offsets_m);
        let near =
            |got: Option<f64>, want: f64| got.is_some_and(|g| (g * 1e3 - want).abs() < 1e-12);
        assert!(near(m("0\n0.012\n-0.004\n0\n"), 0.012));
        assert!(near(m("0\n-0.4999\n0\n0\n"), 0.4999));
        assert_eq!(m("0\n0.5\n0\n0\n"), None);
        assert_eq!(m("0\n-0.5\n0.1\n0\n"), None);
        assert_eq!(m("0\n12\n-4\n0\n"), None);
        // the nominal section (every offset 0) is a survey of its own
        assert_eq!(m("0\n0\n0\n0\n"), None);
    }

    #[test]
    fn value_errors_name_the_line_the_support_and_the_value() {
        assert_eq!(
            e("0\n1\nNaN\n0\n"),
            "line 3 (support 2): offset \"NaN\" must be a finite number of mm"
        );
        assert_eq!(
            e("0\n\n1.5mm\n0\n0\n"),
            "line 3 (support 1): \"1.5mm\" is not a number (offset in mm)"
        );
        assert!(
            e("0\n1e300\n2\n0\n").starts_with(
                "line 2: offset of support 1 (counted from 0) = 1e300 mm: must be within ±1000 mm"
            ),
            "{}",
            e("0\n1e300\n2\n0\n")
        );
        assert!(e("0\n-1000.5\n2\n0\n").contains("= -1000.5 mm"));
        assert!(parse_offsets("0\n-1000\n1000\n0\n", &X).is_ok());
        assert_eq!(
            e("0\n1\n2\n3.0\n"),
            "line 4: offset of end support 3 (counted from 0) = 3 mm: the end supports are \
             fixed, must be 0"
        );
        assert!(e("0.5\n1\n2\n0\n").starts_with("line 1: offset of end support 0"));
    }

    #[test]
    fn count_errors_name_the_last_line_or_the_first_too_many() {
        assert_eq!(
            e("0\n1\n\n2\n"),
            "last offset on line 4: 3 values: need one per support, 4 (supports 0 to 3)"
        );
        assert_eq!(
            e("0\n1\n2\n0\n# more\n5\n"),
            "line 6 (support 4): 5 values: need one per support, 4 (supports 0 to 3)"
        );
        assert_eq!(e("# nothing\n\n"), "no offsets: need one per support, 4");
        // a bad value is named before the count
        assert!(e("0\n1\nx\n").starts_with("line 3 (support 2): \"x\""));
    }

    #[test]
    fn csv_errors_name_the_line() {
        assert_eq!(
            e("support,offset_mm\n0,0\n1,1\n3,0\n"),
            "supports 2 (counted from 0) have no line: need every support 0 to 3"
        );
        assert_eq!(
            e("x_m,offset_mm\n3,1\n"),
            "line 2: x_m = 3 m is not within 0.1 m of a support (nearest: support 0 at 0.000 m)"
        );
        assert!(e("x_m,offset_mm\nNaN,1\n").starts_with("line 2: x_m = NaN m is not within"));
        assert!(e("x_m,offset_mm\nabc,1\n").starts_with("line 2: x_m \"abc\" is not a number"));
        assert_eq!(
            e("support,offset_mm\n1,1\n1,2\n"),
            "line 3: support 1 is already given on line 2"
        );
        assert_eq!(
            e("x_m,offset_mm\n8,1\n8.05,2\n"),
            "line 3: support 1 is already given on line 2"
        );
        assert!(e("a,b\n").starts_with("line 1: CSV header \"a,b\""));
        assert!(e("support,offset_mm,x\n").starts_with("line 1: CSV header"));
        assert!(e("support,offset_mm\n1\n").starts_with("line 2: \"1\": need 2 fields"));
        assert!(e("support,offset_mm\n1,2,3\n").contains("(support,offset_mm)"));
        assert!(e("support,offset_mm\n-1,2\n").starts_with("line 2: support \"-1\" is not"));
        assert_eq!(
            e("support,offset_mm\n4,2\n"),
            "line 2: support 4: the section has supports 0 to 3"
        );
        assert!(e("support,offset_mm\n1,inf\n").starts_with("line 2 (support 1): offset \"inf\""));
        assert!(e("support,offset_mm\n0,0\n1,0\n2,0\n3,1\n").starts_with("line 5: offset of end"));
    }

    #[test]
    fn a_long_value_is_cut_in_the_message() {
        let long = format!("0\n{}\n0\n0\n", "é".repeat(100));
        let m = e(&long);
        assert!(m.starts_with("line 2 (support 1): \""), "{m}");
        assert!(m.contains(&format!("{}…\"", "é".repeat(40))), "{m}");
        assert!(!m.contains(&"é".repeat(41)), "{m}");
    }

    #[test]
    fn a_section_without_two_supports_is_refused() {
        assert_eq!(
            parse_offsets("0\n", &[0.0]).unwrap_err(),
            OffsetsError::TooFewSupports { supports: 1 }
        );
        assert!(parse_offsets("support,offset_mm\n0,0\n", &[]).is_err());
    }
}
