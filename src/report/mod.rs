//! Output files: CSV time series, SVG figures (plotters), JSON summaries, and the report page
//! of a results folder (read back typed). Files are written to a temporary name and renamed
//! when complete.

pub(crate) mod design_chart;
pub mod figures;
pub mod files;
pub mod frontier_figure;
pub mod html;
pub(crate) mod inputs;
pub mod mf_figure;
pub(crate) mod page;
pub mod rare_figure;
pub(crate) mod style;
pub(crate) mod table;
pub mod text;
