//! ocrtol: tolerance design of rigid overhead conductor rails.
//!
//! Layers, lowest first; a module imports only modules of its own level or below, and never in
//! a circle (`tests/it/layers.rs` enforces this order; docs/architecture.md draws the graph):
//! [`model`] (rail FE, pantograph, section) < [`sim`] (time integration, contact, indicators) <
//! [`study`] (study files and their settings) < [`stats`] (sample streams, summaries) <
//! [`surrogate`] (affine map, Monte Carlo, rare events) < [`tolerance`] (σ*) <
//! [`plan`] (as-built plans), [`layout`] (span studies) < [`report`] (result files, figures) <
//! [`app`] (one function per command), [`cli`] (clap) < the binary (`main.rs`).
//! The layers below `report` are pure: no files, no terminal, no clap.

pub mod app;
pub mod cli;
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
