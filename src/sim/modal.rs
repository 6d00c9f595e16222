//! The rail in modal coordinates (modes below a cut-off, mass-normalised), with Rayleigh
//! damping (diagonal in modal coordinates) and the residual static flexibility of the
//! discarded modes added at the contact point. Per step and lane the cost is O(modes).

use super::lanes::RailLanes;
use super::newmark::Coeffs;
use crate::model::ContactShape;
use crate::model::modal::ModalBasis;

/// Shared, immutable data of the modal solver (one per study).
#[derive(Debug, Clone)]
pub struct ModalData {
    /// The modal basis.
    pub basis: ModalBasis,
    /// Per mode: history coefficients (h_u, h_v, h_a) and 1/A.
    h: Vec<[f64; 4]>,
    /// Per mode: modal damping α_R + β_R ω² [1/s].
    damp: Vec<f64>,
    c: Coeffs,
}

impl ModalData {
    /// Per-mode integration constants for Rayleigh damping (α_R, β_R).
    pub fn new(basis: ModalBasis, rayleigh: (f64, f64), c: Coeffs) -> Self {
        let damp: Vec<f64> = basis
            .omega2
            .iter()
            .map(|&w2| rayleigh.0 + rayleigh.1 * w2)
            .collect();
        let h = basis
            .omega2
            .iter()
            .map(|&w2| {
                let damp = rayleigh.0 + rayleigh.1 * w2;
                let (hu, hv, ha) = c.history(1.0, damp, w2);
                [hu, hv, ha, 1.0 / c.effective(1.0, damp, w2)]
            })
            .collect();
        Self { basis, h, damp, c }
    }

    fn shape_into(&self, cs: &ContactShape, out: &mut [f64]) {
        let m = self.basis.modes;
        out.iter_mut().for_each(|x| *x = 0.0);
        for k in 0..4 {
            let row = &self.basis.phi[(cs.dof + k) * m..(cs.dof + k + 1) * m];
            let nk = cs.n[k];
            for (o, p) in out.iter_mut().zip(row) {
                *o += nk * p;
            }
        }
    }

    fn residual_at(&self, cs: &ContactShape) -> f64 {
        let mut s = 0.0;
        for i in 0..4 {
            for j in 0..4 {
                s += cs.n[i] * cs.n[j] * self.basis.residual.get(cs.dof + i, cs.dof + j);
            }
        }
        s
    }
}

/// Lanes of the modal rail.
pub(crate) struct ModalLanes<'a> {
    d: &'a ModalData,
    r: usize,
    q: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
    y: Vec<f64>,
    phi_new: Vec<f64>,
    phi_prev: Vec<f64>,
}

impl<'a> ModalLanes<'a> {
    pub(crate) fn new(d: &'a ModalData, lanes: usize) -> Self {
        let m = d.basis.modes;
        let z = vec![0.0; m * lanes];
        Self {
            d,
            r: lanes,
            q: z.clone(),
            v: z.clone(),
            a: z.clone(),
            y: z,
            phi_new: vec![0.0; m],
            phi_prev: vec![0.0; m],
        }
    }
}

impl RailLanes for ModalLanes<'_> {
    fn lanes(&self) -> usize {
        self.r
    }
    fn state_len(&self) -> usize {
        3 * self.d.basis.modes
    }
    fn save(&self, out: &mut Vec<f64>) {
        out.extend_from_slice(&self.q);
        out.extend_from_slice(&self.v);
        out.extend_from_slice(&self.a);
    }
    fn load(&mut self, src: &[f64]) {
        let m = self.q.len();
        self.q.copy_from_slice(&src[..m]);
        self.v.copy_from_slice(&src[m..2 * m]);
        self.a.copy_from_slice(&src[2 * m..3 * m]);
    }
    fn set_rest(&mut self) {
        for x in [&mut self.q, &mut self.v, &mut self.a] {
            x.iter_mut().for_each(|x| *x = 0.0);
        }
    }
    fn static_compliance(&self, cs: &ContactShape) -> f64 {
        let mut phi = vec![0.0; self.d.basis.modes];
        self.d.shape_into(cs, &mut phi);
        let s: f64 = phi
            .iter()
            .zip(&self.d.basis.omega2)
            .map(|(p, w2)| p * p / w2)
            .sum();
        s + self.d.residual_at(cs)
    }
    fn set_static(&mut self, cs: &ContactShape, f: &[f64]) {
        self.set_rest();
        let mut phi = vec![0.0; self.d.basis.modes];
        self.d.shape_into(cs, &mut phi);
        let r = self.r;
        for (j, (p, w2)) in phi.iter().zip(&self.d.basis.omega2).enumerate() {
            for l in 0..r {
                self.q[j * r + l] = f[l] * p / w2;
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
        let m = self.d.basis.modes;
        let (mut p_lo, mut p_hi) = (vec![0.0; m], vec![0.0; m]);
        self.d.shape_into(lo, &mut p_lo);
        self.d.shape_into(hi, &mut p_hi);
        let r = self.r;
        for j in 0..m {
            let w2 = self.d.basis.omega2[j];
            for l in 0..r {
                // q_j = f φ_j(x) / ω_j² in the static state
                let v = (f_hi[l] * p_hi[j] - f_lo[l] * p_lo[j]) / (w2 * dt);
                self.v[j * r + l] = v;
                self.a[j * r + l] = -self.d.damp[j] * v;
            }
        }
    }
    fn begin(&mut self, cs: &ContactShape) {
        let mut phi = std::mem::take(&mut self.phi_prev);
        self.d.shape_into(cs, &mut phi);
        self.phi_prev = phi;
    }
    fn predict(&mut self, cs: &ContactShape, f_prev: &[f64], d0: &mut [f64]) -> f64 {
        let mut phi = std::mem::take(&mut self.phi_new);
        self.d.shape_into(cs, &mut phi);
        let alpha = self.d.c.alpha;
        let r = self.r;
        let mut comp = 0.0;
        if r == 1 {
            let fp = alpha * f_prev[0];
            let mut dsum = 0.0;
            for (((((h, &pj), &pp), y), q), (v, a)) in self
                .d
                .h
                .iter()
                .zip(&phi)
                .zip(&self.phi_prev)
                .zip(self.y.iter_mut())
                .zip(&self.q)
                .zip(self.v.iter().zip(&self.a))
            {
                let [hu, hv, ha, ia] = *h;
                comp += pj * pj * ia;
                let yy = (hu * q + hv * v + ha * a - pp * fp) * ia;
                *y = yy;
                dsum += pj * yy;
            }
            d0[0] = dsum;
        } else {
            d0.iter_mut().for_each(|x| *x = 0.0);
            for j in 0..self.d.basis.modes {
                let [hu, hv, ha, ia] = self.d.h[j];
                let pj = phi[j];
                let pp = alpha * self.phi_prev[j];
                comp += pj * pj * ia;
                let span = j * r..(j + 1) * r;
                let (q, v, a) = (
                    &self.q[span.clone()],
                    &self.v[span.clone()],
                    &self.a[span.clone()],
                );
                let y = &mut self.y[span];
                for l in 0..r {
                    let yy = (hu * q[l] + hv * v[l] + ha * a[l] - pp * f_prev[l]) * ia;
                    y[l] = yy;
                    d0[l] += pj * yy;
                }
            }
        }
        self.phi_new = phi;
        (1.0 + alpha) * comp
    }
    fn correct(&mut self, _cs: &ContactShape, f: &[f64]) {
        let c = self.d.c;
        let op = 1.0 + c.alpha;
        let r = self.r;
        if r == 1 {
            // one lane: zipped iterators, no per-mode slicing (the simulate hot path)
            let f0 = f[0];
            for ((((h, &pj), &y), q), (v, a)) in self
                .d
                .h
                .iter()
                .zip(&self.phi_new)
                .zip(&self.y)
                .zip(self.q.iter_mut())
                .zip(self.v.iter_mut().zip(self.a.iter_mut()))
            {
                let qn = y + f0 * (op * pj * h[3]); // same rounding as the lane path
                let (an, vn) = c.update(qn - *q, *v, *a);
                *q = qn;
                *v = vn;
                *a = an;
            }
            std::mem::swap(&mut self.phi_prev, &mut self.phi_new);
            return;
        }
        for j in 0..self.d.basis.modes {
            let g = op * self.phi_new[j] * self.d.h[j][3];
            let span = j * r..(j + 1) * r;
            let y = &self.y[span.clone()];
            let q = &mut self.q[span.clone()];
            let v = &mut self.v[span.clone()];
            let a = &mut self.a[span];
            for l in 0..r {
                let qn = y[l] + f[l] * g;
                let (an, vn) = c.update(qn - q[l], v[l], a[l]);
                q[l] = qn;
                v[l] = vn;
                a[l] = an;
            }
        }
        std::mem::swap(&mut self.phi_prev, &mut self.phi_new);
    }
    fn residual(&self, cs: &ContactShape) -> f64 {
        self.d.residual_at(cs)
    }
}
