//! The full banded finite-element rail, stepped with one factorisation of the effective
//! matrix per run. The moving contact is a rank-one coupling handled outside the factor
//! (Sherman–Morrison): per step one multi-RHS solve for the lanes and one for the load shape.

use super::lanes::RailLanes;
use super::newmark::Coeffs;
use crate::model::band::{BandLdlt, SymBand};
use crate::model::{ContactShape, ModelError, RailModel};

/// Shared, immutable data of the banded solver (one per study).
#[derive(Debug, Clone)]
pub struct BandedData {
    m: SymBand,
    k: SymBand,
    k_factor: BandLdlt,
    m_factor: BandLdlt,
    a_factor: BandLdlt,
    rayleigh: (f64, f64),
    c: Coeffs,
}

impl BandedData {
    /// Factorises K and the effective matrix a₀M + (1+α)(a₁C + K).
    pub fn new(rail: &RailModel, c: Coeffs) -> Result<Self, ModelError> {
        let (ra, rb) = rail.rayleigh;
        let op = 1.0 + c.alpha;
        // a0 M + op a1 (ra M + rb K) + op K
        let a = rail
            .m
            .combine(c.a0 + op * c.a1 * ra, &rail.k, op * (c.a1 * rb + 1.0));
        Ok(Self {
            m: rail.m.clone(),
            k: rail.k.clone(),
            k_factor: rail.k.ldlt().ok_or(ModelError::Singular {
                what: "rail stiffness",
            })?,
            m_factor: rail.m.ldlt().ok_or(ModelError::Singular { what: "mass" })?,
            a_factor: a.ldlt().ok_or(ModelError::Singular { what: "effective" })?,
            rayleigh: rail.rayleigh,
            c,
        })
    }
}

/// Lanes of the banded rail.
pub(crate) struct BandedLanes<'a> {
    d: &'a BandedData,
    r: usize,
    n: usize,
    u: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
    y: Vec<f64>,
    t1: Vec<f64>,
    t2: Vec<f64>,
    rhs2: Vec<f64>,
    w: Vec<f64>,
    prev: Option<ContactShape>,
}

impl<'a> BandedLanes<'a> {
    pub(crate) fn new(d: &'a BandedData, lanes: usize) -> Self {
        let n = d.m.n();
        let z = vec![0.0; n * lanes];
        Self {
            d,
            r: lanes,
            n,
            u: z.clone(),
            v: z.clone(),
            a: z.clone(),
            y: z.clone(),
            t1: z.clone(),
            t2: z.clone(),
            rhs2: z,
            w: vec![0.0; n],
            prev: None,
        }
    }

    fn shape_solve(&mut self, cs: &ContactShape, factor_k: bool) {
        self.w.iter_mut().for_each(|x| *x = 0.0);
        for k in 0..4 {
            self.w[cs.dof + k] = cs.n[k];
        }
        if factor_k {
            self.d.k_factor.solve_in_place(&mut self.w);
        } else {
            self.d.a_factor.solve_in_place(&mut self.w);
        }
    }
}

impl RailLanes for BandedLanes<'_> {
    fn lanes(&self) -> usize {
        self.r
    }
    fn state_len(&self) -> usize {
        3 * self.n
    }
    fn save(&self, out: &mut Vec<f64>) {
        out.extend_from_slice(&self.u);
        out.extend_from_slice(&self.v);
        out.extend_from_slice(&self.a);
    }
    fn load(&mut self, src: &[f64]) {
        let m = self.n * self.r;
        self.u.copy_from_slice(&src[..m]);
        self.v.copy_from_slice(&src[m..2 * m]);
        self.a.copy_from_slice(&src[2 * m..3 * m]);
    }
    fn set_rest(&mut self) {
        for x in [&mut self.u, &mut self.v, &mut self.a] {
            x.iter_mut().for_each(|x| *x = 0.0);
        }
    }
    fn static_compliance(&self, cs: &ContactShape) -> f64 {
        let mut w = vec![0.0; self.n];
        for k in 0..4 {
            w[cs.dof + k] = cs.n[k];
        }
        self.d.k_factor.solve_in_place(&mut w);
        cs.interpolate(&w)
    }
    fn set_static(&mut self, cs: &ContactShape, f: &[f64]) {
        self.set_rest();
        self.shape_solve(cs, true);
        let r = self.r;
        for i in 0..self.n {
            for l in 0..r {
                self.u[i * r + l] = f[l] * self.w[i];
            }
        }
    }
    fn set_moving(
        &mut self,
        lo: &ContactShape,
        f_lo: &[f64],
        hi: &ContactShape,
        f_hi: &[f64],
        dt: f64,
    ) {
        let n = self.n;
        let unit = |cs: &ContactShape| {
            let mut b = vec![0.0; n];
            for k in 0..4 {
                b[cs.dof + k] = cs.n[k];
            }
            b
        };
        let (b_lo, b_hi) = (unit(lo), unit(hi));
        let (mut k_lo, mut k_hi, mut m_lo, mut m_hi) = (b_lo.clone(), b_hi.clone(), b_lo, b_hi);
        self.d.k_factor.solve_in_place(&mut k_lo);
        self.d.k_factor.solve_in_place(&mut k_hi);
        self.d.m_factor.solve_in_place(&mut m_lo);
        self.d.m_factor.solve_in_place(&mut m_hi);
        let (ra, rb) = self.d.rayleigh;
        let r = self.r;
        for i in 0..n {
            for l in 0..r {
                // u = f K⁻¹b(x); v = Δu / Δt; a = −M⁻¹C v = −α v − β M⁻¹ K v, K v = Δ(f b) / Δt
                let v = (f_hi[l] * k_hi[i] - f_lo[l] * k_lo[i]) / dt;
                let mkv = (f_hi[l] * m_hi[i] - f_lo[l] * m_lo[i]) / dt;
                self.v[i * r + l] = v;
                self.a[i * r + l] = -ra * v - rb * mkv;
            }
        }
    }
    fn begin(&mut self, cs: &ContactShape) {
        self.prev = Some(*cs);
    }
    fn predict(&mut self, cs: &ContactShape, f_prev: &[f64], d0: &mut [f64]) -> f64 {
        let c = self.d.c;
        let (ra, rb) = self.d.rayleigh;
        let op = 1.0 + c.alpha;
        for idx in 0..self.n * self.r {
            let (u, v, a) = (self.u[idx], self.v[idx], self.a[idx]);
            let x = op * (c.a1 * u + c.a4 * v + c.a5 * a) + c.alpha * v;
            self.t1[idx] = c.a0 * u + c.a2 * v + c.a3 * a + ra * x;
            self.t2[idx] = rb * x + c.alpha * u;
        }
        self.d.m.mul_multi(&self.t1, self.r, &mut self.y);
        self.d.k.mul_multi(&self.t2, self.r, &mut self.rhs2);
        self.y.iter_mut().zip(&self.rhs2).for_each(|(a, b)| *a += b);
        if c.alpha != 0.0
            && let Some(p) = self.prev
        {
            for k in 0..4 {
                for l in 0..self.r {
                    self.y[(p.dof + k) * self.r + l] -= c.alpha * f_prev[l] * p.n[k];
                }
            }
        }
        self.d.a_factor.solve_multi_in_place(&mut self.y, self.r);
        self.shape_solve(cs, false);
        for (l, d) in d0.iter_mut().enumerate() {
            *d = (0..4)
                .map(|k| cs.n[k] * self.y[(cs.dof + k) * self.r + l])
                .sum();
        }
        op * cs.interpolate(&self.w)
    }
    fn correct(&mut self, cs: &ContactShape, f: &[f64]) {
        let c = self.d.c;
        let op = 1.0 + c.alpha;
        let r = self.r;
        for i in 0..self.n {
            let wi = op * self.w[i];
            for l in 0..r {
                let idx = i * r + l;
                let un = self.y[idx] + f[l] * wi;
                let (an, vn) = c.update(un - self.u[idx], self.v[idx], self.a[idx]);
                self.u[idx] = un;
                self.v[idx] = vn;
                self.a[idx] = an;
            }
        }
        self.prev = Some(*cs);
    }
    fn residual(&self, _cs: &ContactShape) -> f64 {
        0.0
    }
}
