//! Millimetres at the edge: serde adapters that write a length held in metres as millimetres
//! (a field `sigma_star: f64` [m] with `#[serde(rename = "sigma_star_mm", with = "mm")]`) and
//! read it back. Everything inside the crate is SI; result files and tables are in mm.
//! Reading gives back the metres whose mm are the number read (a plain `× 1e-3` is off by an
//! ulp for about one value in ten), so a file read and written again is the same file.

/// The length [m] whose mm (`m × 1e3`, as written) are exactly `mm`, where one lies within an
/// ulp of `mm / 1e3`; else the nearest to it.
fn metres(mm: f64) -> f64 {
    unscaled(mm, 1e3)
}

/// The number `v` whose `v × factor` (as written) is exactly `written`, where one lies within an
/// ulp of `written / factor`; else the nearest to it. Reads back a value written scaled at the
/// edge (m as mm, N/m as N/mm).
pub(crate) fn unscaled(written: f64, factor: f64) -> f64 {
    let v = written / factor;
    [v, v.next_up(), v.next_down()]
        .into_iter()
        .find(|c| c * factor == written)
        .unwrap_or(v)
}

/// A length [m] written and read as mm.
pub mod mm {
    use serde::{Deserialize, Deserializer, Serializer};

    use super::metres;

    /// Writes `v` [m] as mm.
    pub fn serialize<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_f64(v * 1e3)
    }

    /// Reads mm as metres.
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        Ok(metres(f64::deserialize(d)?))
    }
}

/// An optional length [m] written and read as mm (null when absent).
pub mod mm_opt {
    use serde::{Deserialize, Deserializer, Serializer};

    use super::metres;

    /// Writes `v` [m] as mm, or null.
    pub fn serialize<S: Serializer>(v: &Option<f64>, s: S) -> Result<S::Ok, S::Error> {
        match v {
            Some(v) => s.serialize_some(&(v * 1e3)),
            None => s.serialize_none(),
        }
    }

    /// Reads mm (or null) as metres.
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<f64>, D::Error> {
        Ok(Option::<f64>::deserialize(d)?.map(metres))
    }
}

/// `v` to at most `decimals` decimals, trailing zeros (and a bare point) dropped, never `-0`:
/// `trimmed(10.0, 3)` is "10", `trimmed(3.5, 3)` "3.5", `trimmed(7.2504, 3)` "7.25".
pub fn trimmed(v: f64, decimals: usize) -> String {
    let s = format!("{v:.decimals$}");
    // only a fraction's zeros are trailing (100 with no decimals stays 100)
    let s = if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        &s
    };
    if s == "-0" || s.is_empty() {
        "0".into()
    } else {
        s.into()
    }
}

/// `v` as an error message or table echoes it: the shortest text that reads back as `v`, in
/// plain digits from 1e-5 to below 1e6 and in scientific form beyond (`1e308`, not 309 digits;
/// `2.5e-7`), `NaN`, `inf`, `-inf`.
pub fn short(v: f64) -> String {
    let a = v.abs();
    if !v.is_finite() || a == 0.0 || (1e-5..1e6).contains(&a) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

#[cfg(test)]
mod tests {
    /// Trailing zeros of the fraction only, no bare point, no "-0".
    #[test]
    fn trimmed_drops_only_a_fractions_zeros() {
        use super::trimmed;
        assert_eq!(trimmed(10.0, 3), "10");
        assert_eq!(trimmed(100.0, 0), "100");
        assert_eq!(trimmed(3.5, 3), "3.5");
        assert_eq!(trimmed(7.2504, 3), "7.25");
        assert_eq!(trimmed(-0.0001, 3), "0");
        assert_eq!(trimmed(0.0002, 12), "0.0002");
    }

    /// Every length written as mm reads back as metres that write the same mm.
    #[test]
    fn mm_read_and_written_again_is_the_same_number() {
        let mut s: u64 = 0x9e37_79b9_7f4a_7c15;
        for _ in 0..100_000 {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            let m = (s >> 11) as f64 / (1u64 << 53) as f64 * 0.05;
            let written = m * 1e3;
            let back = super::metres(written);
            assert_eq!(back * 1e3, written, "{m} m");
            assert!((back - m).abs() <= f64::EPSILON * m, "{m} m read as {back}");
        }
        assert_eq!(super::metres(0.0), 0.0);
        // the same for the coefficients of a quadratic in σ written per mm (× 1e-3, × 1e-6)
        for _ in 0..100_000 {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            let c = (s >> 11) as f64 / (1u64 << 53) as f64 * 1e6;
            for f in [1e-3, 1e-6] {
                assert_eq!(super::unscaled(c * f, f) * f, c * f, "{c} × {f}");
            }
        }
        assert_eq!(super::metres(3.0), 0.003);
    }

    // What: the short echo of numbers in messages (issue 20: 1e308 was echoed as 309 digits).
    // Goal: plain digits in [1e-5, 1e6), scientific beyond, each reading back as the number.
    #[test]
    fn short_numbers_read_back_and_stay_short() {
        for (v, t) in [
            (1e308, "1e308"),
            (1e-308, "1e-308"),
            (-1.0, "-1"),
            (0.0, "0"),
            (8.5, "8.5"),
            (2.35e-3, "0.00235"),
            (4.2468e-6, "4.2468e-6"),
            (400e3, "400000"),
            (1e-5, "0.00001"),
            (1e6, "1e6"),
            (6.9e10, "6.9e10"),
            (f64::NAN, "NaN"),
            (f64::NEG_INFINITY, "-inf"),
        ] {
            assert_eq!(super::short(v), t);
            if v.is_finite() {
                assert_eq!(t.parse::<f64>().unwrap(), v);
            }
        }
    }
}
