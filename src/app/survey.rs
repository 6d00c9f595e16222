//! Surveyed support offsets for `ocrtol asbuilt`: one number [mm] per line, one line per
//! support (the format `simulate --offsets-mm` reads), or a CSV with a header `support,offset_mm`
//! or `x_m,offset_mm`. Every error names the file and the line.

use std::path::Path;

use super::AppError;

/// How far a CSV `x_m` may lie from its support [m].
pub const X_MATCH_M: f64 = 0.1;
/// Largest |offset| accepted [mm], as for `simulate`.
pub const MAX_OFFSET_MM: f64 = 1000.0;

/// The surveyed offsets of every support.
#[derive(Debug, Clone, PartialEq)]
pub struct Survey {
    /// Offset of each support from its nominal height [m], support 0 first.
    pub offsets_m: Vec<f64>,
    /// Line of the file each support's value came from (1-based).
    pub lines: Vec<usize>,
}

/// Reads and checks a survey of a section with supports at `support_x` [m].
pub fn read_survey(path: &Path, support_x: &[f64]) -> Result<Survey, AppError> {
    let text = std::fs::read_to_string(path).map_err(|e| {
        AppError::BadInput(format!("cannot read survey file {}: {e}", path.display()))
    })?;
    parse_survey(&text, support_x)
        .map_err(|e| AppError::BadInput(format!("survey file {}: {e}", path.display())))
}

/// [`read_survey`] of a file's text; errors start with the line.
pub fn parse_survey(text: &str, support_x: &[f64]) -> Result<Survey, String> {
    let n = support_x.len();
    let rows: Vec<(usize, &str)> = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.split('#').next().unwrap_or("").trim()))
        .filter(|(_, l)| !l.is_empty())
        .collect();
    let Some(&(first_line, first)) = rows.first() else {
        return Err(format!("no offsets: need one per support ({n})"));
    };
    let mut off: Vec<Option<(f64, usize)>> = vec![None; n];
    if first.contains(',') {
        let cols: Vec<String> = first.split(',').map(|c| c.trim().to_lowercase()).collect();
        let key = cols.first().map(String::as_str);
        if cols.len() != 2 || !matches!(key, Some("support" | "x_m")) || cols[1] != "offset_mm" {
            return Err(format!(
                "line {first_line}: CSV header {first:?}: must be `support,offset_mm` or \
                 `x_m,offset_mm`"
            ));
        }
        let by_x = key == Some("x_m");
        for &(line, row) in &rows[1..] {
            let f: Vec<&str> = row.split(',').map(str::trim).collect();
            if f.len() != 2 {
                return Err(format!(
                    "line {line}: {row:?}: need 2 fields ({})",
                    cols.join(",")
                ));
            }
            let s = if by_x {
                let x: f64 = f[0]
                    .parse()
                    .map_err(|_| format!("line {line}: x_m {:?} is not a number (m)", f[0]))?;
                let (s, dist) = support_x
                    .iter()
                    .enumerate()
                    .map(|(s, &xs)| (s, (xs - x).abs()))
                    .min_by(|a, b| a.1.total_cmp(&b.1))
                    .expect("a section has supports");
                if dist.is_nan() || dist > X_MATCH_M {
                    return Err(format!(
                        "line {line}: x_m = {x} m is not within {X_MATCH_M} m of a support (nearest: \
                         support {s} at {:.3} m)",
                        support_x[s]
                    ));
                }
                s
            } else {
                let s: usize = f[0].parse().map_err(|_| {
                    format!(
                        "line {line}: support {:?} is not a support index (0 to {})",
                        f[0],
                        n - 1
                    )
                })?;
                if s >= n {
                    return Err(format!(
                        "line {line}: support {s}: the section has supports 0 to {}",
                        n - 1
                    ));
                }
                s
            };
            let v = number(line, f[1])?;
            if let Some((_, l)) = off[s] {
                return Err(format!(
                    "line {line}: support {s} is already given on line {l}"
                ));
            }
            off[s] = Some((v, line));
        }
        let missing: Vec<String> = (0..n)
            .filter(|&s| off[s].is_none())
            .map(|s| s.to_string())
            .collect();
        if !missing.is_empty() {
            return Err(format!(
                "supports {} (counted from 0) have no line: need every support 0 to {}",
                missing.join(", "),
                n - 1
            ));
        }
    } else {
        if rows.len() != n {
            let at = rows.get(n).map_or(String::new(), |(l, _)| {
                format!(" (line {l} is offset number {})", n + 1)
            });
            let last = rows.last().map_or(0, |r| r.0);
            return Err(format!(
                "{} offsets (the last on line {last}): need one per support, {n}{at}",
                rows.len()
            ));
        }
        for (s, &(line, row)) in rows.iter().enumerate() {
            off[s] = Some((number(line, row)?, line));
        }
    }
    let (offsets_m, lines): (Vec<f64>, Vec<usize>) = off
        .into_iter()
        .map(|o| o.expect("every support given"))
        .map(|(v, l)| (v * 1e-3, l))
        .unzip();
    for s in [0, n - 1] {
        if offsets_m[s] != 0.0 {
            return Err(format!(
                "line {}: end support {s} has offset {} mm: the end supports are fixed, must be 0",
                lines[s],
                offsets_m[s] * 1e3
            ));
        }
    }
    Ok(Survey { offsets_m, lines })
}

fn number(line: usize, t: &str) -> Result<f64, String> {
    let v: f64 = t
        .parse()
        .map_err(|_| format!("line {line}: {t:?} is not a number (offset in mm)"))?;
    if !v.is_finite() {
        return Err(format!(
            "line {line}: offset {t:?} must be a finite number of mm"
        ));
    }
    if v.abs() > MAX_OFFSET_MM {
        return Err(format!(
            "line {line}: offset {t} mm must be within ±{MAX_OFFSET_MM} mm (a support height \
             error, not a survey datum)"
        ));
    }
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    const X: [f64; 4] = [0.0, 8.0, 16.0, 24.0];

    #[test]
    fn plain_and_csv_formats_give_the_same_offsets() {
        let a = parse_survey("0\n# comment\n1.5\n-2\n0\n", &X).unwrap();
        assert_eq!(a.offsets_m, vec![0.0, 1.5e-3, -2e-3, 0.0]);
        assert_eq!(a.lines, vec![1, 3, 4, 5]);
        let b = parse_survey("support,offset_mm\n2,-2\n0,0\n1,1.5\n3,0\n", &X).unwrap();
        assert_eq!(b.offsets_m, a.offsets_m);
        let c = parse_survey("x_m,offset_mm\n8.02,1.5\n0,0\n24,0\n15.95,-2\n", &X).unwrap();
        assert_eq!(c.offsets_m, a.offsets_m);
    }

    #[test]
    fn errors_name_the_line() {
        let e = |t: &str| parse_survey(t, &X).unwrap_err();
        assert!(
            e("0\n1\nNaN\n0\n").starts_with("line 3: offset \"NaN\""),
            "{}",
            e("0\n1\nNaN\n0\n")
        );
        assert!(
            e("0\n1\n2\n").starts_with("3 offsets (the last on line 3): need one per support, 4")
        );
        assert!(e("0\n1\n2\n0\n5\n").contains("line 5 is offset number 5"));
        assert!(e("0\n1\n2\n3\n").starts_with("line 4: end support 3 has offset 3 mm"));
        assert!(e("0\n1e300\n2\n0\n").starts_with("line 2: offset 1e300 mm must be within"));
        assert!(e("support,offset_mm\n0,0\n1,1\n3,0\n").contains("supports 2 (counted from 0)"));
        assert!(e("x_m,offset_mm\n3,1\n").starts_with("line 2: x_m = 3 m is not within 0.1 m"));
        assert!(
            e("support,offset_mm\n1,1\n1,2\n")
                .starts_with("line 3: support 1 is already given on line 2")
        );
        assert!(e("a,b\n").starts_with("line 1: CSV header"));
    }
}
