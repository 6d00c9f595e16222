//! What does not change between the models of a span study and is built once for all of them:
//! the element matrices (per distinct element) and the low-pass filter (per order, cut-off and
//! sample rate). A model built with shared parts equals one built alone, bit for bit.

use std::collections::HashMap;
use std::sync::Mutex;

use super::filter::{Iir, butter_lowpass};
use crate::model::ElementLibrary;

/// Parts shared between simulators (thread-safe: layouts are built in parallel).
#[derive(Debug, Default)]
pub struct SharedParts {
    /// Element matrices.
    pub elements: ElementLibrary,
    filters: Mutex<HashMap<(usize, u64, u64), Iir>>,
}

impl SharedParts {
    /// Nothing built yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// The Butterworth low-pass of `order`, cut-off `cutoff_hz` [Hz] at `rate_hz` [Hz], designed
    /// on first use.
    pub fn filter(&self, order: usize, cutoff_hz: f64, rate_hz: f64) -> Result<Iir, String> {
        let key = (order, cutoff_hz.to_bits(), rate_hz.to_bits());
        if let Some(f) = self.filters.lock().expect("filters").get(&key) {
            return Ok(f.clone());
        }
        let f = butter_lowpass(order, cutoff_hz, rate_hz)?;
        self.filters.lock().expect("filters").insert(key, f.clone());
        Ok(f)
    }

    /// Distinct filters designed.
    pub fn filters(&self) -> usize {
        self.filters.lock().expect("filters").len()
    }
}
