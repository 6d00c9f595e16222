//! Output files: CSV time series, SVG figures (plotters), JSON summaries, and the report page.
//! Files are written to a temporary name and renamed when complete.

pub mod figures;
pub mod files;
pub mod html;
pub mod inputs;
pub mod rare_figure;
pub(crate) mod style;
pub mod text;
