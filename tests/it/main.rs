//! The one integration-test crate of ocrtol (`cargo test --release`); each module is named after
//! what it proves, each test after the textbook or paper case it reproduces or the bug it pins.
//! docs/verification.md says what each checks against what; `scripts/validate` runs the
//! paper-scale versions behind `#[ignore]`.

mod common;

mod asbuilt;
mod cli;
mod docs;
mod errors;
mod files;
mod layers;
mod other_errors;
mod physics;
mod rare;
mod regression;
mod spans;
mod surrogate;
mod survey_fit;
mod tolerance;
