//! surrogate
mod equals_direct;
mod first_touch_equals_direct;
mod lanes_equal_single_runs;
mod run_in_loss_scope;
