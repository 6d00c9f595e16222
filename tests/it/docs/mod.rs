//! docs
mod reference_complete;
