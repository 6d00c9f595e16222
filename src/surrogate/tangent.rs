//! The low-fidelity model of errors that change the system matrices: the affine map in the
//! heights plus the tangent of the force record in each parameter θ_p at the nominal section,
//! F_LF(t) = F_nom(t) + Σ_p T_p(t)·θ_p + σ·G(t)·w. It is exact to first order in (θ, σ); its
//! error against direct simulation is the second-order remainder (tested: it falls by ≈ 4
//! when θ halves). T_p is a central difference of two bilateral runs of the installed section
//! at θ_p = ±h ([`STEP_STIFFNESS`], [`STEP_POSITION_M`]), built once per study.

use faer::linalg::matmul::matmul;
use faer::{Accum, MatMut, MatRef, Par};
use rayon::prelude::*;

use super::affine::AffineSurrogate;
use super::directional::{AffineMoments, Levels, Touches, along_series};
use crate::errors::assembly::{AssemblyErrors, Param};
use crate::model::ElementLibrary;
use crate::progress::Observe;
use crate::sim::run::LaneInputs;
use crate::sim::{ContactLaw, SimError, Simulator};

/// Finite-difference step of a relative stiffness error [-].
pub const STEP_STIFFNESS: f64 = 1e-3;

/// Finite-difference step of a position error [m].
pub const STEP_POSITION_M: f64 = 1e-3;

/// Samples whose low-fidelity series are formed at once (two records × batch matrices).
const BATCH: usize = 32;

/// The tangents T_p of the force record, one per parameter θ_p.
pub struct TangentModel<'a> {
    sur: &'a AffineSurrogate<'a>,
    params: Vec<Param>,
    /// T, layout `[record][p]` [N per unit θ_p].
    t: Vec<f64>,
    /// Wall time of the build [s].
    pub build_s: f64,
}

/// The bilateral force record of the installed section of `theta` at nominal heights.
fn record(
    sim: &Simulator,
    errors: &AssemblyErrors,
    theta: &[f64],
    lib: &ElementLibrary,
) -> Result<Vec<f64>, SimError> {
    let installed = sim.installed(&errors.section(theta), lib)?;
    let profile = installed.static_rail(&vec![0.0; installed.supports()]);
    let (trace, _) = installed.run_lanes(&LaneInputs {
        profile: &profile,
        uplift: &[1.0],
        law: ContactLaw::Bilateral,
        from: None,
        snapshot_every: 0,
        last: installed.steps,
    });
    Ok(trace.force)
}

impl<'a> TangentModel<'a> {
    /// Builds the tangents of `errors`' parameters on `sur`'s section: two bilateral runs per
    /// parameter, in parallel, reporting the phase "tangents" (one item per parameter).
    pub fn build(
        sur: &'a AffineSurrogate<'a>,
        errors: &AssemblyErrors,
        obs: &dyn Observe,
    ) -> Result<Self, SimError> {
        let t0 = std::time::Instant::now();
        let params = errors.params().to_vec();
        let np = params.len();
        let lib = ElementLibrary::new();
        obs.start("tangents", np);
        let cols: Vec<Vec<f64>> = params
            .par_iter()
            .enumerate()
            .map(|(p, kind)| {
                let h = match kind {
                    Param::Stiffness(_) => STEP_STIFFNESS,
                    _ => STEP_POSITION_M,
                };
                let mut theta = vec![0.0; np];
                theta[p] = h;
                let plus = record(sur.sim, errors, &theta, &lib)?;
                theta[p] = -h;
                let minus = record(sur.sim, errors, &theta, &lib)?;
                obs.inc(1);
                Ok(plus
                    .iter()
                    .zip(&minus)
                    .map(|(a, b)| (a - b) / (2.0 * h))
                    .collect())
            })
            .collect::<Result<_, SimError>>()?;
        obs.finish();
        let records = sur.records;
        let mut t = vec![0.0; records * np];
        for (p, c) in cols.iter().enumerate() {
            for r in 0..records {
                t[r * np + p] = c[r];
            }
        }
        Ok(Self {
            sur,
            params,
            t,
            build_s: t0.elapsed().as_secs_f64(),
        })
    }

    /// The parameters, in the order of θ.
    pub fn params(&self) -> &[Param] {
        &self.params
    }

    /// The low-fidelity force record at σ = 0 of parameters `theta`: F_nom + T·θ [N].
    pub fn shifted_nominal(&self, theta: &[f64]) -> Vec<f64> {
        let np = self.params.len();
        (0..self.sur.records)
            .map(|r| {
                let row = &self.t[r * np..(r + 1) * np];
                self.sur.f_nom[r] + row.iter().zip(theta).map(|(a, b)| a * b).sum::<f64>()
            })
            .collect()
    }

    /// First touches and raw window moments along σ of the low-fidelity series of every sample
    /// (a = F_nom + T·θ_b, h = G·w_b), `thetas[b]` of length P and `ws[b]` of length nk.
    pub fn directions(
        &self,
        thetas: &[Vec<f64>],
        ws: &[Vec<f64>],
        levels: Levels,
    ) -> Vec<(Touches, AffineMoments)> {
        thetas
            .par_chunks(BATCH)
            .zip(ws.par_chunks(BATCH))
            .flat_map_iter(|(th, w)| self.batch(th, w, levels))
            .collect()
    }

    fn batch(
        &self,
        thetas: &[Vec<f64>],
        ws: &[Vec<f64>],
        levels: Levels,
    ) -> Vec<(Touches, AffineMoments)> {
        let (records, nb) = (self.sur.records, thetas.len());
        let a = product(&self.t, self.params.len(), records, thetas);
        let h = product(&self.sur.g, self.sur.free.len(), records, ws);
        let sim = self.sur.sim;
        (0..nb)
            .map(|b| {
                let mut ab = a[b * records..(b + 1) * records].to_vec();
                ab.iter_mut()
                    .zip(&self.sur.f_nom)
                    .for_each(|(x, f)| *x += f);
                along_series(
                    &ab,
                    &h[b * records..(b + 1) * records],
                    sim.window_steps.clone(),
                    sim.law_from(),
                    self.sur.relevant,
                    levels,
                )
            })
            .collect()
    }
}

/// M·[x₁ … x_B] for M laid out `[record][k]` (records × k), one column-major record series
/// per vector: the result's column b is `out[b·records..(b+1)·records]`.
fn product(m: &[f64], k: usize, records: usize, xs: &[Vec<f64>]) -> Vec<f64> {
    let nb = xs.len();
    let mut out = vec![0.0; records * nb];
    if k == 0 {
        return out;
    }
    let x: Vec<f64> = xs.iter().flatten().copied().collect();
    let mt = MatRef::from_column_major_slice(m, k, records).transpose();
    let xm = MatRef::from_column_major_slice(&x, k, nb);
    matmul(
        MatMut::from_column_major_slice_mut(&mut out, records, nb),
        Accum::Replace,
        mt,
        xm,
        1.0,
        Par::Seq,
    );
    out
}
