//! One number format per kind of value, for every CSV file ocrtol writes (the choices and why
//! are in docs/reference/result-files.md, "CSV numbers"). A writer takes the value in the unit
//! its column names; the functions only format.

/// A force [N] (and a force per length [N/mm]): 9 decimals, so that the statistics of a
/// column reproduce those of the JSON files to 1e-8 N.
pub(crate) fn force_n(v: f64) -> String {
    format!("{:.9}", v + 0.0)
}

/// A position or length [m]: 6 decimals (1 µm).
pub(crate) fn length_m(v: f64) -> String {
    format!("{:.6}", v + 0.0)
}

/// A height, offset or σ [mm]: up to 12 decimals (1e-15 m), trailing zeros cut, so that an
/// offset written reads back as the one applied, and a σ as the study gives it (`3.5`).
/// `inf` for +∞: only where the column's documentation says so.
pub(crate) fn length_mm(v: f64) -> String {
    if v == f64::INFINITY {
        return "inf".into();
    }
    crate::units::trimmed(v, 12)
}

/// A time [s]: 6 decimals (1 µs).
pub(crate) fn time_s(v: f64) -> String {
    format!("{:.6}", v + 0.0)
}

/// A probability or fraction [-]: scientific, 7 significant digits (`1.000000e-3`), the same
/// relative precision for a limit of 1e-6 as for 0.5.
pub(crate) fn probability(v: f64) -> String {
    format!("{:.6e}", v + 0.0)
}

/// A count or index [-].
pub(crate) fn count(n: usize) -> String {
    n.to_string()
}

/// A flag: `true` or `false`.
pub(crate) fn flag(b: bool) -> String {
    b.to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_kind_has_its_format() {
        assert_eq!(force_n(105.25), "105.250000000");
        assert_eq!(force_n(-0.0), "0.000000000");
        assert_eq!(length_m(81.0), "81.000000");
        assert_eq!(length_mm(3.5), "3.5");
        assert_eq!(length_mm(25.0), "25");
        assert_eq!(length_mm(-0.0), "0");
        assert_eq!(length_mm(0.1 + 0.2), "0.3");
        assert_eq!(length_mm(f64::INFINITY), "inf");
        assert_eq!(time_s(0.5), "0.500000");
        assert_eq!(probability(0.001), "1.000000e-3");
        assert_eq!(probability(0.0), "0.000000e0");
        assert_eq!(count(7), "7");
        assert_eq!(flag(true), "true");
    }

    #[test]
    fn numbers_read_back() {
        for v in [1.234_567_890_123e-3, 0.5, 1e-9] {
            let p: f64 = probability(v).parse().unwrap();
            assert!((p / v - 1.0).abs() < 1e-6, "{v}");
        }
        let mm: f64 = length_mm(12.345_678_901_234_5).parse().unwrap();
        assert!((mm - 12.345_678_901_234_5).abs() < 1e-12);
    }
}
