//! Building blocks of the verification tests that need the rail alone, without pantograph:
//! a constant force moving over the rail, and free vibration. They step the same banded rail
//! code as the simulator.

use super::banded::{BandedData, BandedLanes};
use super::lanes::RailLanes;
use super::newmark::Coeffs;
use crate::model::{ModelError, RailModel};

/// Deflection history of DOF `probe` under a constant downward force `force` [N] moving at
/// `speed` [m/s] from x = 0, rail initially at rest (gravity not applied). Records 0..=steps.
pub fn moving_force(
    rail: &RailModel,
    c: Coeffs,
    force: f64,
    speed: f64,
    dt: f64,
    steps: usize,
    probe: usize,
) -> Result<Vec<f64>, ModelError> {
    let data = BandedData::new(rail, c)?;
    let mut lanes = BandedLanes::new(&data, 1);
    lanes.set_rest();
    let len = rail.section.length();
    let mut out = vec![0.0];
    let mut hint = 0;
    let mut cs = rail.contact_shape(0.0, hint);
    lanes.begin(&cs);
    let mut d0 = [0.0];
    let f = [-force];
    let mut u = Vec::new();
    for n in 1..=steps {
        let x = speed * dt * n as f64;
        // Off the beam the force is zero: keep the last element with zero load.
        let on = x <= len;
        cs = rail.contact_shape(x.min(len), hint);
        hint = cs.element;
        lanes.predict(&cs, &f, &mut d0);
        lanes.correct(&cs, if on { &f } else { &[0.0] });
        u.clear();
        lanes.save(&mut u);
        out.push(u[probe]);
    }
    Ok(out)
}

/// Total mechanical energy ½vᵀMv + ½uᵀKu [J] of the free vibration from displacement `u0`
/// at rest, at every record 0..=steps (the time step is the one `c` was made for).
pub fn free_vibration_energy(
    rail: &RailModel,
    c: Coeffs,
    u0: &[f64],
    steps: usize,
) -> Result<Vec<f64>, ModelError> {
    let data = BandedData::new(rail, c)?;
    let mut lanes = BandedLanes::new(&data, 1);
    let n = rail.ndof();
    let mut st = vec![0.0; 3 * n];
    st[..n].copy_from_slice(u0);
    // consistent initial acceleration: M a = −K u
    let mut ku = vec![0.0; n];
    rail.k.mul_vec(u0, &mut ku);
    let mf = rail.m.ldlt().ok_or(ModelError::Singular { what: "mass" })?;
    ku.iter_mut().for_each(|v| *v = -*v);
    mf.solve_in_place(&mut ku);
    st[2 * n..].copy_from_slice(&ku);
    lanes.load(&st);
    let cs = rail.contact_shape(0.0, 0);
    lanes.begin(&cs);
    let energy = |s: &[f64]| 0.5 * rail.m.quad(&s[n..2 * n]) + 0.5 * rail.k.quad(&s[..n]);
    let mut out = vec![energy(&st)];
    let mut d0 = [0.0];
    for _ in 0..steps {
        lanes.predict(&cs, &[0.0], &mut d0);
        lanes.correct(&cs, &[0.0]);
        st.clear();
        lanes.save(&mut st);
        out.push(energy(&st));
    }
    Ok(out)
}
