//! ocrtol: tolerance design of rigid overhead conductor rails.
//!
//! Layers, lowest first; a module imports only modules of its own level or below, and never in
//! a circle (`LAYERS` in `tests/it/layers.rs` enforces this order; docs/architecture.md draws the
//! graph): [`progress`] (the observer), [`units`] (mm at the file edge) < [`model`] (rail FE,
//! pantograph, section) < [`sim`] (time integration, contact, indicators) < [`study`] (study
//! files and their settings) < [`stats`] (sample streams, summaries) < [`surrogate`] (affine
//! map, Monte Carlo, rare events) < [`tolerance`] (the one tolerance engine) < [`plan`]
//! (as-built plans), [`layout`] (span studies) < [`results`] (typed result files) < [`report`]
//! (figures, report page, terminal tables) < [`cli`] (clap) < [`app`] (one file per command:
//! files and terminal) < the binary (`main.rs`).
//! The layers below `results` are pure: no files, no terminal; clap appears there only as
//! `derive(clap::ValueEnum)` on the method enums the command line offers.

pub mod app;
pub mod cli;
pub mod errors;
pub mod layout;
pub mod model;
pub mod plan;
pub mod progress;
pub mod report;
pub mod results;
pub mod sim;
pub mod stats;
pub mod study;
pub mod surrogate;
pub mod tolerance;
pub mod units;
