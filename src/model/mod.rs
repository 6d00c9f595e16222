//! The physical model: rail (Timoshenko beam FE on support springs, flange masses),
//! pantograph, contact. Pure: no files, no terminal.

pub mod assembly;
pub mod band;
pub mod beam;
pub mod library;
pub mod modal;
pub mod pantograph;
pub mod section;
pub mod settings;

pub use assembly::{ContactShape, RailModel};
pub use library::ElementLibrary;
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
    /// A computed rail mode is not an eigenpair of (K, M) to the required accuracy.
    #[error(
        "rail mode {mode} at {freq_hz:.4} Hz: relative residual ‖Kφ − ω²Mφ‖/‖Kφ‖ = {residual:.3e} \
         exceeds {limit:.1e}; the modal basis is not accurate enough (check the rail's stiffness \
         and mass settings, or use run.solver = \"banded\")"
    )]
    ModeResidual {
        /// Mode number, from 1 in increasing frequency.
        mode: usize,
        /// Its eigenfrequency [Hz].
        freq_hz: f64,
        /// ‖Kφ − ω²Mφ‖₂ / ‖Kφ‖₂ [-].
        residual: f64,
        /// The bound it exceeds [-].
        limit: f64,
    },
    /// The modal solver converged to an eigenvalue outside the Sturm interval of the mode.
    #[error(
        "rail mode {mode}: the eigen solver converged to {freq_hz:.4} Hz, outside the interval \
         [{lo_hz:.4}, {hi_hz:.4}) Hz that the Sturm counts give for it"
    )]
    ModeOutsideSlice {
        /// Mode number, from 1 in increasing frequency.
        mode: usize,
        /// The frequency found [Hz].
        freq_hz: f64,
        /// Lower end of the interval [Hz].
        lo_hz: f64,
        /// Upper end of the interval [Hz].
        hi_hz: f64,
    },
}

/// A value as an error message echoes it: numbers in short form ([`crate::units::short`]:
/// `1e308`, not 309 digits), text as it is.
pub trait Shown {
    /// The echo.
    fn shown(&self) -> String;
}

impl Shown for f64 {
    fn shown(&self) -> String {
        crate::units::short(*self)
    }
}

impl Shown for str {
    fn shown(&self) -> String {
        self.to_string()
    }
}

impl Shown for String {
    fn shown(&self) -> String {
        self.clone()
    }
}

impl<T: Shown + ?Sized> Shown for &T {
    fn shown(&self) -> String {
        (**self).shown()
    }
}

macro_rules! shown_integers {
    ($($t:ty),*) => {$(
        impl Shown for $t {
            fn shown(&self) -> String {
                self.to_string()
            }
        }
    )*};
}
shown_integers!(i32, i64, u32, u64, usize);

pub(crate) fn invalid(key: &str, value: impl Shown, why: &str) -> ModelError {
    ModelError::Invalid {
        key: key.to_string(),
        value: value.shown(),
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
