//! The exact affine surrogate of the contact force in the support offsets, and the Monte
//! Carlo of installation errors built on it. Pure: no files, no terminal.

pub mod affine;
pub mod directional;
pub mod montecarlo;
pub mod rare;
mod rows;
pub mod section_rows;

pub use affine::{AffineSurrogate, SampleMethod, SampleResult};
pub use directional::{AffineMoments, Levels, Touches, WindowMoments};
pub use montecarlo::{CaseResult, Method, run_case};
pub use section_rows::AffineRows;
