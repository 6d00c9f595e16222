//! The simulator: static equilibrium, start procedure, implicit time integration of the
//! rail–pantograph interaction through a moving penalty contact, and window indicators.
//! Pure: no files, no terminal.

mod banded;
pub mod filter;
pub mod indicators;
mod lanes;
mod modal;
pub mod newmark;
mod pantograph;
pub mod run;
mod sag;
pub mod settings;
pub mod shared;
pub mod system;
pub mod verify;

pub use indicators::Indicators;
pub use run::{ContactLaw, Snapshot, Trace};
pub use settings::{
    InitialVelocity, Integrator, RunSettings, Solver, StartProcedure, StopAt, WindowSettings,
};
pub use shared::SharedParts;
pub use system::{ModelSettings, RunExtent, Simulator, Start, run_extent, start};

/// Errors of the simulation layer.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    /// Bad model input.
    #[error(transparent)]
    Model(#[from] crate::model::ModelError),
    /// Bad run input (offsets, …), named by key or line.
    #[error("{key} = {value}: {why}")]
    Invalid {
        /// What is wrong (key or line).
        key: String,
        /// The offending value.
        value: String,
        /// The legal range.
        why: String,
    },
    /// A numerical method failed on valid input (e.g. argmin's minimiser): exit code 1.
    #[error("{0}")]
    Numerical(String),
    /// A layout of a span study could not be built or run: which one, and why.
    #[error("layout {layout}: {source}")]
    Layout {
        /// The layout's parameters and where it comes from, e.g.
        /// `span_m = 40 m, speed_kmh = 130 km/h (spans.span_m)`.
        layout: String,
        /// Why.
        source: Box<SimError>,
    },
}

impl SimError {
    /// Whether a numerical method failed (not the input).
    pub fn is_numerical(&self) -> bool {
        match self {
            SimError::Numerical(_) => true,
            SimError::Layout { source, .. } => source.is_numerical(),
            _ => false,
        }
    }
}
