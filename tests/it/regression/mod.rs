//! regression
mod every_key_extreme_value;
mod input_files_size_bounded;
mod ramp_start_not_contact_loss;
mod raw_window_ignores_touch_after_window;
mod snapshot_pantograph_layout;
mod static_start_transient;
