//! Statistics: seeded sampling of installation errors, and summaries of Monte Carlo samples.
//! Pure: no files, no terminal.

pub mod control_variate;
pub mod normal;
pub mod sampling;
pub mod summary;
