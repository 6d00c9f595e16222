//! The exact affine surrogate of the contact force in the support offsets, and the Monte
//! Carlo of installation errors built on it. Pure: no files, no terminal.

pub mod affine;
pub mod directional;
pub mod installed;
pub mod montecarlo;
pub mod rare;
mod rows;
pub mod section_rows;
pub mod tangent;

pub use affine::{AffineSurrogate, SampleMethod, SampleResult};
pub use directional::{AffineMoments, Levels, Touches, WindowMoments};
pub use montecarlo::{CaseResult, Method, run_case};
pub use section_rows::AffineRows;

/// A short section for unit tests: six 8 m spans (7 supports, 5 free), start at x = 0, window
/// 8–40 m, otherwise the defaults (a surrogate builds in milliseconds).
#[cfg(test)]
pub(crate) fn short_test_settings() -> crate::sim::ModelSettings {
    let mut m = crate::sim::ModelSettings::default();
    m.section.spans_m = Some(vec![8.0; 6]);
    m.run.x_start_m = Some(0.0);
    m.window.start_m = Some(8.0);
    m.window.end_m = Some(40.0);
    m
}
