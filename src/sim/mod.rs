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
pub use system::{ModelSettings, Simulator};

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
}
