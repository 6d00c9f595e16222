//! Element matrices shared between models: a span study builds many sections of one rail, whose
//! elements take only a few distinct lengths, so each element's stiffness, mass, gravity load and
//! shear parameter are computed once per (beam properties, length, load) and reused, bit for bit.

use std::collections::HashMap;
use std::sync::{Arc, Mutex};

use super::beam::{self, BeamProps};

/// The matrices of one Timoshenko element (DOFs w₁, θ₁, w₂, θ₂).
#[derive(Debug, Clone, PartialEq)]
pub struct ElementMatrices {
    /// Stiffness, row-major 4×4 [N/m, N, N m].
    pub k: [f64; 16],
    /// Consistent mass, row-major 4×4 [kg, kg m, kg m²].
    pub m: [f64; 16],
    /// Consistent nodal load of the uniform load q [N, N m].
    pub load: [f64; 4],
    /// Shear parameter φ [-].
    pub phi: f64,
}

impl ElementMatrices {
    /// Computes the matrices of an element of length `l` [m] under the uniform load `q` [N/m].
    pub fn new(p: &BeamProps, l: f64, q: f64) -> Self {
        Self {
            k: beam::stiffness(p, l),
            m: beam::mass(p, l),
            load: beam::uniform_load(p, l, q),
            phi: beam::phi(p, l),
        }
    }
}

type Key = [u64; 6];

/// A thread-safe store of element matrices keyed by the exact bits of (EI, κGA, ρA, ρI, length,
/// load): equal inputs give the matrices computed the first time, so a model assembled from the
/// library equals one assembled without it bit for bit.
#[derive(Debug, Default)]
pub struct ElementLibrary {
    map: Mutex<HashMap<Key, Arc<ElementMatrices>>>,
}

impl ElementLibrary {
    /// An empty library.
    pub fn new() -> Self {
        Self::default()
    }

    /// The matrices of an element of length `l` [m] under the uniform load `q` [N/m].
    pub fn get(&self, p: &BeamProps, l: f64, q: f64) -> Arc<ElementMatrices> {
        let key = [
            p.ei.to_bits(),
            p.kga.to_bits(),
            p.rho_a.to_bits(),
            p.rho_i.to_bits(),
            l.to_bits(),
            q.to_bits(),
        ];
        if let Some(e) = self.map.lock().expect("element library").get(&key) {
            return Arc::clone(e);
        }
        // computed outside the lock; a concurrent insert of the same key computes equal bits
        let e = Arc::new(ElementMatrices::new(p, l, q));
        Arc::clone(
            self.map
                .lock()
                .expect("element library")
                .entry(key)
                .or_insert(e),
        )
    }

    /// Distinct elements stored.
    pub fn len(&self) -> usize {
        self.map.lock().expect("element library").len()
    }

    /// Whether nothing is stored.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn props() -> BeamProps {
        BeamProps {
            ei: 1.0e6,
            kga: 5.0e8,
            rho_a: 8.2,
            rho_i: 1e-3,
        }
    }

    #[test]
    fn equal_inputs_are_computed_once_and_equal_a_fresh_computation() {
        let lib = ElementLibrary::new();
        let a = lib.get(&props(), 0.25, -80.0);
        let b = lib.get(&props(), 0.25, -80.0);
        assert!(Arc::ptr_eq(&a, &b));
        assert_eq!(*a, ElementMatrices::new(&props(), 0.25, -80.0));
        // another length, another load, other properties: new entries
        lib.get(&props(), 0.2, -80.0);
        lib.get(&props(), 0.25, -81.0);
        let mut p = props();
        p.ei *= 2.0;
        lib.get(&p, 0.25, -80.0);
        assert_eq!(lib.len(), 4);
    }
}
