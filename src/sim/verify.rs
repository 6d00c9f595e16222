//! Building blocks of the verification tests that need one subsystem alone: the rail without
//! pantograph (a constant force moving over the rail, free vibration), stepped with the same
//! banded rail code as the simulator, and the pantograph without the FE rail (on a rigid rail of
//! prescribed height, free vibration), stepped with the simulator's pantograph code
//! (`PanLanes` predict/correct) and its contact law. Test support only: nothing in the
//! production path calls them.

use super::banded::{BandedData, BandedLanes};
use super::lanes::RailLanes;
use super::newmark::Coeffs;
use super::pantograph::{PanLanes, PanStep};
use super::run::{ContactLaw, LaneInputs};
use super::system::Simulator;
use crate::model::ContactShape;
use crate::model::pantograph::mul3;
use crate::model::{ModelError, Pantograph, RailModel};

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

/// Records 0..=steps of a pantograph run on a rigid rail.
#[derive(Debug, Clone, PartialEq)]
pub struct RigidRailTrace {
    /// Contact force [N] (positive when the head pushes the rail up).
    pub force: Vec<f64>,
    /// Pantograph displacements z₁ (head), z₂, z₃ (frame) [m], the simulator's coordinates.
    pub z: Vec<[f64; 3]>,
}

/// One step of one pantograph lane against a rigid rail whose height at the new step is `w`:
/// the free prediction, the contact law of `run.rs` with the head compliance alone (a rigid rail
/// adds none: F = k_p max(0, g₀)/(1 + k_p c), or without max for [`ContactLaw::Bilateral`]), the
/// correction. Returns the new contact force.
fn rigid_step(
    pan: &mut PanLanes,
    kp: f64,
    law: ContactLaw,
    u: f64,
    pre: f64,
    f_prev: f64,
    w: f64,
) -> f64 {
    let p0 = pan.predict(0, u, u, f_prev, pre);
    let g0 = p0 - w;
    let c = pan.compliance();
    let f = match law {
        ContactLaw::Penalty if g0 <= 0.0 => 0.0,
        _ => kp * g0 / (1.0 + kp * c),
    };
    pan.correct(0, f);
    f
}

/// The simulator's pantograph `p` (one lane) with its full uplift, stepped with `c` at step `dt`
/// [s] against a rigid rail of prescribed height `rail(t)` [m] through the penalty contact of
/// stiffness `kp` [N/m] (the physical, unilateral law). Starts like `static-contact`: static
/// equilibrium of pantograph and contact at rail height `rail(0)`, at rest. Records 0..=steps.
pub fn pantograph_on_rigid_rail(
    p: &Pantograph,
    c: Coeffs,
    kp: f64,
    dt: f64,
    steps: usize,
    rail: impl Fn(f64) -> f64,
) -> RigidRailTrace {
    let step = PanStep::new(p, c);
    let mut pan = PanLanes::new(&step, 1);
    let (u, pre) = (p.uplift, p.uplift);
    let (p0, cp) = pan.static_head(u, pre);
    let g0 = p0 - rail(0.0);
    let mut f = if g0 > 0.0 {
        kp * g0 / (1.0 + kp * cp)
    } else {
        0.0
    };
    pan.set_static(0, u, pre, f);
    let zs = |pan: &PanLanes| [pan.z[0], pan.z[1], pan.z[2]];
    let mut out = RigidRailTrace {
        force: Vec::with_capacity(steps + 1),
        z: Vec::with_capacity(steps + 1),
    };
    out.force.push(f);
    out.z.push(zs(&pan));
    for n in 1..=steps {
        f = rigid_step(
            &mut pan,
            kp,
            ContactLaw::Penalty,
            u,
            pre,
            f,
            rail(dt * n as f64),
        );
        out.force.push(f);
        out.z.push(zs(&pan));
    }
    out
}

/// Free vibration of the simulator's pantograph `p` (one lane), stepped with `c`, from
/// displacement `z0` [m] at rest with the consistent acceleration M a = −(K + k_p e₁e₁ᵀ) z0.
/// No uplift and no stage preload (the static state is then z = 0); the head is tied to a rigid
/// rail at height 0 by the bilateral contact spring `kp` [N/m] (0: the free pantograph), solved
/// inside each step as in `run.rs`. Records 0..=steps.
pub fn pantograph_free_vibration(
    p: &Pantograph,
    c: Coeffs,
    kp: f64,
    z0: [f64; 3],
    steps: usize,
) -> RigidRailTrace {
    let step = PanStep::new(p, c);
    let mut pan = PanLanes::new(&step, 1);
    let mut f = kp * z0[0];
    let kz = mul3(&p.k, &z0);
    let a0 = mul3(&step.inv_m, &[-kz[0] - f, -kz[1], -kz[2]]);
    pan.z.copy_from_slice(&z0);
    pan.v.fill(0.0);
    pan.a.copy_from_slice(&a0);
    let zs = |pan: &PanLanes| [pan.z[0], pan.z[1], pan.z[2]];
    let mut out = RigidRailTrace {
        force: Vec::with_capacity(steps + 1),
        z: Vec::with_capacity(steps + 1),
    };
    out.force.push(f);
    out.z.push(zs(&pan));
    for _ in 0..steps {
        f = rigid_step(&mut pan, kp, ContactLaw::Bilateral, 0.0, 0.0, f, 0.0);
        out.force.push(f);
        out.z.push(zs(&pan));
    }
    out
}

/// A rigid rail for the verification tests: no deflection, no dynamics, no compliance. Run
/// through the production time loop, the contact point sees only the prescribed static profile.
struct RigidLanes {
    r: usize,
}

impl RailLanes for RigidLanes {
    fn lanes(&self) -> usize {
        self.r
    }
    fn state_len(&self) -> usize {
        0
    }
    fn save(&self, _: &mut Vec<f64>) {}
    fn load(&mut self, _: &[f64]) {}
    fn set_rest(&mut self) {}
    fn static_compliance(&self, _: &ContactShape) -> f64 {
        0.0
    }
    fn set_static(&mut self, _: &ContactShape, _: &[f64]) {}
    fn set_moving(&mut self, _: &ContactShape, _: &[f64], _: &ContactShape, _: &[f64], _: f64) {}
    fn begin(&mut self, _: &ContactShape) {}
    fn predict(&mut self, _: &ContactShape, _: &[f64], d0: &mut [f64]) -> f64 {
        d0.iter_mut().for_each(|d| *d = 0.0);
        0.0
    }
    fn correct(&mut self, _: &ContactShape, _: &[f64]) {}
    fn residual(&self, _: &ContactShape) -> f64 {
        0.0
    }
}

/// Contact force [N] at every record of `sim`'s production time loop (start procedure, contact
/// law, pantograph stepping of `src/sim/run.rs`) with the rail replaced by a rigid one whose
/// height is the nodal profile `profile` ([w, θ] per node [m, rad], interpolated with the
/// element shape functions as the rail's static profile is).
pub fn rigid_rail_force(sim: &Simulator, profile: &[f64]) -> Vec<f64> {
    assert_eq!(profile.len(), sim.rail.ndof(), "one value per rail DOF");
    sim.run_with(
        RigidLanes { r: 1 },
        &LaneInputs {
            profile,
            uplift: &[1.0],
            law: ContactLaw::Penalty,
            from: None,
            snapshot_every: 0,
            last: sim.steps,
        },
        None,
    )
    .0
    .force
}
