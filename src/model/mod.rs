//! The physical model: rail (Timoshenko beam FE on support springs, flange masses),
//! pantograph, contact. Pure: no files, no terminal.

pub mod assembly;
pub mod band;
pub mod beam;
pub mod modal;
pub mod pantograph;
pub mod section;
pub mod settings;

pub use assembly::{ContactShape, RailModel};
pub use pantograph::Pantograph;
pub use section::{Mesh, Section, SectionSettings};
pub use settings::{
    ContactSettings, DampingSettings, FlangeSettings, PantographSettings, RailSettings,
};

/// Errors of the model layer: bad input, named by its study-file key.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    /// A setting is out of its legal range.
    #[error("{key} = {value}: {why}")]
    Invalid {
        /// Study-file key, e.g. `section.spans_m[3]`.
        key: String,
        /// The offending value as written.
        value: String,
        /// What the legal range is.
        why: String,
    },
    /// A matrix that must be positive definite is not (e.g. a floating rail).
    #[error(
        "the {what} matrix is singular or not positive definite: check supports and stiffnesses"
    )]
    Singular {
        /// Which matrix.
        what: &'static str,
    },
}

pub(crate) fn invalid(key: &str, value: impl std::fmt::Display, why: &str) -> ModelError {
    ModelError::Invalid {
        key: key.to_string(),
        value: value.to_string(),
        why: why.to_string(),
    }
}

/// Checks `v` is finite and > 0, naming `key` otherwise.
pub(crate) fn check_positive(key: &str, v: f64) -> Result<(), ModelError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(invalid(key, v, "must be a finite number > 0"))
    }
}

/// Checks `v` is finite and ≥ 0, naming `key` otherwise.
pub(crate) fn check_non_negative(key: &str, v: f64) -> Result<(), ModelError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(invalid(key, v, "must be a finite number ≥ 0"))
    }
}
