//! Issue 22's error models δ = σ·A·z on the paper section: their limits reproduce the
//! independent model exactly, and their σ* is confirmed by a computation that builds A itself.

mod allocation_brute_force;
mod limits_reproduce_independent;
mod paper_models_confirmed;
mod refused;
