//! Output files: CSV time series, SVG figures (plotters), JSON summaries. Files are written to
//! a temporary name and renamed when complete.

pub mod files;
pub mod plots;
