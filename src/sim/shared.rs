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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::{ModelSettings, Simulator};

    #[test]
    fn a_model_built_from_shared_parts_equals_one_built_alone() {
        let s = ModelSettings::default();
        let parts = SharedParts::new();
        let alone = Simulator::new(&s).unwrap();
        let first = Simulator::with_shared(&s, &parts).unwrap();
        let elements = parts.elements.len();
        // a second model takes everything from the parts: nothing new is built
        let second = Simulator::with_shared(&s, &parts).unwrap();
        assert_eq!(parts.elements.len(), elements);
        assert_eq!(parts.filters(), 1);
        // the paper section's elements take only a few distinct lengths (12 measured, lengths
        // that differ in their last bits counting as distinct)
        let total = alone.rail.mesh.elements();
        assert!(
            elements >= 1 && 10 * elements < total,
            "{elements} distinct of {total} elements"
        );
        let zero = vec![0.0; alone.supports()];
        let f = alone.simulate_offsets(&zero).force;
        for sim in [&first, &second] {
            assert_eq!(sim.u_static, alone.u_static);
            assert_eq!(sim.filter, alone.filter);
            assert_eq!(sim.simulate_offsets(&zero).force, f);
        }
    }
}
