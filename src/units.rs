//! Millimetres at the edge: serde adapters that write a length held in metres as millimetres
//! (a field `sigma_star: f64` [m] with `#[serde(rename = "sigma_star_mm", with = "mm")]`) and
//! read it back. Everything inside the crate is SI; result files and tables are in mm.

/// A length [m] written and read as mm.
pub mod mm {
    use serde::{Deserialize, Deserializer, Serializer};

    /// Writes `v` [m] as mm.
    pub fn serialize<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_f64(v * 1e3)
    }

    /// Reads mm as metres.
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        Ok(f64::deserialize(d)? * 1e-3)
    }
}

/// An optional length [m] written and read as mm (null when absent).
pub mod mm_opt {
    use serde::{Deserialize, Deserializer, Serializer};

    /// Writes `v` [m] as mm, or null.
    pub fn serialize<S: Serializer>(v: &Option<f64>, s: S) -> Result<S::Ok, S::Error> {
        match v {
            Some(v) => s.serialize_some(&(v * 1e3)),
            None => s.serialize_none(),
        }
    }

    /// Reads mm (or null) as metres.
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<f64>, D::Error> {
        Ok(Option::<f64>::deserialize(d)?.map(|v| v * 1e-3))
    }
}
