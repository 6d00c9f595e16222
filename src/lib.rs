//! ocrtol: tolerance design of rigid overhead conductor rails.
//!
//! Layers, each pure except the last: [`model`] (rail FE, pantograph, section) →
//! [`sim`] (time integration, contact, indicators) → `stats` / `surrogate` (Monte Carlo) →
//! [`study`] (study files) → `app` and `report` (files and terminal, used by the binary).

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
