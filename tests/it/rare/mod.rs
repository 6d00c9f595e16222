//! rare
mod paper_study;
mod single_support_closed_form;
mod tolerance_crossing;
