//! The pantograph's three DOFs per lane, stepped with the same Newmark/HHT constants as the rail.
//!
//! Coordinates z are measured from the configuration in which the head is at the nominal contact
//! height and the pantograph pushes with exactly its design uplift F0 (docs/model.md: "the static push
//! at the nominal height is exactly F0"). The head–middle and middle–frame springs therefore carry
//! a constant preload F0 in these coordinates: +F0 on the head, −F0 on the frame.

use super::newmark::Coeffs;
use crate::model::Pantograph;
use crate::model::pantograph::{inv3, mul3};

/// Precomputed step matrices of the pantograph.
#[derive(Debug, Clone)]
pub(crate) struct PanStep {
    pub p: Pantograph,
    pub c: Coeffs,
    pub inv_a: [f64; 9],
    pub inv_k: [f64; 9],
    pub inv_m: [f64; 9],
}

impl PanStep {
    pub fn new(p: &Pantograph, c: Coeffs) -> Self {
        let op = 1.0 + c.alpha;
        let a: [f64; 9] = std::array::from_fn(|i| c.a0 * p.m[i] + op * (c.a1 * p.c[i] + p.k[i]));
        Self {
            p: p.clone(),
            c,
            inv_a: inv3(&a).expect("pantograph effective matrix is SPD"),
            inv_k: inv3(&p.k).expect("pantograph stiffness is SPD"),
            inv_m: inv3(&p.m).expect("pantograph masses are positive"),
        }
    }
}

/// Pantograph states of all lanes: `z[3 * lane + i]`.
pub(crate) struct PanLanes<'a> {
    s: &'a PanStep,
    pub z: Vec<f64>,
    pub v: Vec<f64>,
    pub a: Vec<f64>,
    y: Vec<f64>,
}

impl<'a> PanLanes<'a> {
    pub fn new(s: &'a PanStep, lanes: usize) -> Self {
        let z = vec![0.0; 3 * lanes];
        Self {
            s,
            z: z.clone(),
            v: z.clone(),
            a: z.clone(),
            y: z,
        }
    }

    /// Static equilibrium under uplift `u`, preload `pre` and contact force `f` of one lane.
    pub fn set_static(&mut self, lane: usize, u: f64, pre: f64, f: f64) {
        let z = mul3(&self.s.inv_k, &[pre - f, 0.0, u - pre]);
        self.z[3 * lane..3 * lane + 3].copy_from_slice(&z);
        self.v[3 * lane..3 * lane + 3].fill(0.0);
        self.a[3 * lane..3 * lane + 3].fill(0.0);
    }

    /// Velocity of the moving-load state of lane `lane`, keeping the static displacement: the
    /// contact force changes at `fdot` [N/s], so ż = K⁻¹(−ḟ, 0, 0); and the consistent
    /// acceleration M a = −C ż (the static forces balance).
    pub fn set_moving(&mut self, lane: usize, fdot: f64) {
        let v = mul3(&self.s.inv_k, &[-fdot, 0.0, 0.0]);
        let cv = mul3(&self.s.p.c, &v);
        let a = mul3(&self.s.inv_m, &[-cv[0], -cv[1], -cv[2]]);
        self.v[3 * lane..3 * lane + 3].copy_from_slice(&v);
        self.a[3 * lane..3 * lane + 3].copy_from_slice(&a);
    }

    /// Head at height `h`, stage springs at their rest length (preload `pre` released), at rest,
    /// no uplift nor contact force (ramp start).
    pub fn set_touching(&mut self, lane: usize, h: f64, pre: f64) {
        let k = &self.s.p.k;
        // k[0] = k₁, k[4] = k₁ + k₂, k[5] = −k₂.
        let (k1, k2) = (k[0], -k[5]);
        let z = [h, h - pre / k1, h - pre / k1 - pre / k2];
        let kz = mul3(k, &z);
        let acc = mul3(&self.s.inv_m, &[pre - kz[0], -kz[1], -pre - kz[2]]);
        self.z[3 * lane..3 * lane + 3].copy_from_slice(&z);
        self.v[3 * lane..3 * lane + 3].fill(0.0);
        self.a[3 * lane..3 * lane + 3].copy_from_slice(&acc);
    }

    /// Head height with uplift `u`, preload `pre` and no contact, at static equilibrium, and the
    /// static head compliance to the contact force [m/N].
    pub fn static_head(&self, u: f64, pre: f64) -> (f64, f64) {
        (
            self.s.inv_k[0] * pre + self.s.inv_k[2] * (u - pre),
            self.s.inv_k[0],
        )
    }

    /// Free prediction of lane `l` with uplift `u1` (new) and `u0`, contact force `f0` (previous)
    /// and stage preload `pre` (constant). Returns the free head height; `compliance()` gives the
    /// head's compliance.
    pub fn predict(&mut self, l: usize, u1: f64, u0: f64, f0: f64, pre: f64) -> f64 {
        let c = self.s.c;
        let p = &self.s.p;
        let op = 1.0 + c.alpha;
        let i = 3 * l;
        let (z, v, a) = (&self.z[i..i + 3], &self.v[i..i + 3], &self.a[i..i + 3]);
        let t1: [f64; 3] = std::array::from_fn(|k| c.a0 * z[k] + c.a2 * v[k] + c.a3 * a[k]);
        let t2: [f64; 3] = std::array::from_fn(|k| {
            op * (c.a1 * z[k] + c.a4 * v[k] + c.a5 * a[k]) + c.alpha * v[k]
        });
        let mt1 = mul3(&p.m, &t1);
        let ct2 = mul3(&p.c, &t2);
        let kz = mul3(&p.k, &[z[0], z[1], z[2]]);
        let mut rhs: [f64; 3] = std::array::from_fn(|k| mt1[k] + ct2[k] + c.alpha * kz[k]);
        rhs[2] += op * u1 - c.alpha * u0 - pre;
        rhs[0] += c.alpha * f0 + pre;
        let y = mul3(&self.s.inv_a, &rhs);
        self.y[i..i + 3].copy_from_slice(&y);
        y[0]
    }

    /// Compliance of the head to the new contact force (1+α)(A⁻¹)₁₁ [m/N].
    pub fn compliance(&self) -> f64 {
        (1.0 + self.s.c.alpha) * self.s.inv_a[0]
    }

    /// Completes lane `l` with the new contact force `f`; returns the new head height.
    pub fn correct(&mut self, l: usize, f: f64) -> f64 {
        let c = self.s.c;
        let op = 1.0 + c.alpha;
        let i = 3 * l;
        for k in 0..3 {
            let zn = self.y[i + k] - op * f * self.s.inv_a[3 * k];
            let (an, vn) = c.update(zn - self.z[i + k], self.v[i + k], self.a[i + k]);
            self.z[i + k] = zn;
            self.v[i + k] = vn;
            self.a[i + k] = an;
        }
        self.z[i]
    }
}
