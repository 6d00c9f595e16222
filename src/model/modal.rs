//! Modal basis of the rail (supports included): the eigenpairs K φ = ω² M φ below a cut-off
//! frequency, plus the banded part of the residual flexibility K⁻¹ − Φ Ω⁻² Φᵀ that restores the
//! quasi-static contribution of the discarded modes at the contact point.
//!
//! Spectrum slicing: Sturm counts (banded LDLᵀ inertia, eight shifts per sweep) give the exact
//! number of modes below the cut-off and slice the λ = ω² axis until every eigenvalue sits
//! alone in an interval far narrower than its distance to the others (or, for eigenvalues
//! closer than 1e-6 relative, with its cluster). Each isolated eigenpair is then found by
//! inverse iteration shifted to its interval's midpoint, then to just below its Rayleigh
//! quotient, eight modes at a time in SIMD lanes; a cluster by block inverse iteration with a
//! Rayleigh–Ritz step (small dense symmetric eigenproblem, nalgebra), which keeps nearly
//! degenerate modes M-orthonormal. Every mode's residual ‖Kφ − ω²Mφ‖ / ‖Kφ‖ is checked.

mod slicing;

#[cfg(test)]
mod reference;

use nalgebra::{DMatrix, SymmetricEigen};
use rayon::prelude::*;

use super::ModelError;
use super::band::{LanesLdlt, SymBand};
use slicing::Slice;

/// Mass-normalised eigenpairs of the rail below a cut-off.
#[derive(Debug, Clone)]
pub struct ModalBasis {
    /// Number of DOFs of the rail.
    pub ndof: usize,
    /// Number of modes kept.
    pub modes: usize,
    /// Squared circular eigenfrequencies ω² [rad²/s²], increasing.
    pub omega2: Vec<f64>,
    /// Mode shapes, row-major `phi[dof * modes + j]`, with φⱼᵀ M φⱼ = 1 [1/√kg].
    pub phi: Vec<f64>,
    /// Band entries of the residual flexibility K⁻¹ − Φ Ω⁻² Φᵀ [m/N].
    pub residual: SymBand,
    /// Relative residual ‖Kφⱼ − ω²ⱼMφⱼ‖₂ / ‖Kφⱼ‖₂ of each mode [-], at most its
    /// [`mode_residual_limit`].
    pub eigen_residual: Vec<f64>,
    /// Estimate of the largest eigenvalue of (K, M) [rad²/s²] ([`lambda_max_estimate`]).
    pub lambda_max: f64,
}

/// Smallest bound of the relative residual ‖Kφ − ω²Mφ‖₂ / ‖Kφ‖₂ of a mode [-] (issue 6); the
/// bound of mode j is the larger of this and [`ROUNDING_FACTOR`] ε λ_max/λⱼ
/// ([`mode_residual_limit`]). Rounding alone gives ~1e-16 λ_max/λ: about 1e-11 for the paper
/// rail's first mode (λ_max/λ₁ ≈ 3e6).
pub const MAX_MODE_RESIDUAL: f64 = 1e-8;

/// Multiple of the rounding level ε λ_max/λⱼ a mode's relative residual may reach [-] (issue
/// 20). An eigenpair computed in floating point is exact for (K + δK, M + δM) with
/// ‖δK‖ ~ ε‖K‖ at best, so its relative residual cannot be below ~ε λ_max/λⱼ, the condition
/// of mode j: it grows with finer elements (λ_max ∝ 1/h²) and longer spans (smaller λ₁).
/// Measured (docs/assumptions.md, assumption on the modal basis): among the modes whose
/// residual exceeds 1e-9, the largest residual / (ε λ_max/λⱼ) is 36 (a flange without rotary
/// inertia, mode 33 at 8.2 Hz: 1.05e-8), 23 with 40 m spans and 10 on the paper rail, so 1000
/// leaves a margin of 28; a wrong eigenvalue (1e-6 relative) still fails the chain test of this
/// module by a factor of 100.
pub const ROUNDING_FACTOR: f64 = 1000.0;

/// Largest bound of a mode's relative residual, however ill-conditioned the mode [-]: 100× the
/// issue-6 bound. The first mode of 100 m spans reaches 6.7e-7 (ε λ_max/λ₁ = 1.6e-5).
pub const MAX_SCALED_RESIDUAL: f64 = 1e-6;

/// The bound of the relative residual of a mode with ω² = `omega2` in a pencil whose largest
/// eigenvalue is about `lambda_max` [-]: [`ROUNDING_FACTOR`] ε λ_max/ω², within
/// [`MAX_MODE_RESIDUAL`] … [`MAX_SCALED_RESIDUAL`].
pub fn mode_residual_limit(lambda_max: f64, omega2: f64) -> f64 {
    (ROUNDING_FACTOR * f64::EPSILON * lambda_max / omega2)
        .clamp(MAX_MODE_RESIDUAL, MAX_SCALED_RESIDUAL)
}

/// Estimate of the largest eigenvalue of (K, M) [rad²/s²]: the largest row sum of |D K D|
/// with D = diag(M)^(−1/2), Gershgorin's bound of the diagonally scaled K (within a small
/// factor of λ_max for a consistent mass, whose scaled diagonal is 1). Cheap: one pass over
/// the band.
pub fn lambda_max_estimate(k: &SymBand, m: &SymBand) -> f64 {
    let n = k.n();
    let d: Vec<f64> = (0..n).map(|i| 1.0 / m.get(i, i).sqrt()).collect();
    (0..n)
        .map(|i| {
            let lo = i.saturating_sub(k.kd());
            let hi = (i + k.kd()).min(n - 1);
            (lo..=hi)
                .map(|j| (k.get(i, j) * d[i] * d[j]).abs())
                .sum::<f64>()
        })
        .fold(0.0, f64::max)
}

/// Most entries (modes × DOFs) of a modal basis: 30 million, 33× the paper rail's 255 × 3 622.
/// The build holds Φ, KΦ and MΦ and their scratch, about 36 bytes per entry (measured: 0.68 GB
/// at 1 090 modes × 17 400 DOFs, 40 m spans), so about 1.1 GB at the budget. Checked from the
/// Sturm count, before any mode is solved: a 8 km section (1 000 supports, 5 588 modes × 80 000
/// DOFs) took 14 GB and 2 min before (issue 20).
pub const MAX_MODAL_ENTRIES: usize = 30_000_000;

/// Modes solved together in SIMD lanes.
const LANES: usize = 8;

/// Inverse iterations shifted to the slice midpoint. Each reduces every other mode's share by
/// at least [`slicing::SEPARATION`] = 0.01, so three leave at most 1e-6 times the start
/// vector's imbalance: enough for the Rayleigh quotient to land within ~1e-12 of λ.
const MID_ITERATIONS: usize = 3;

/// Offset of the second shift below the Rayleigh quotient, as a fraction of the slice width
/// [-]. A shift within rounding of λ makes K − σM nearly singular, and the unpivoted LDLᵀ then
/// loses accuracy: on the Euler–Bernoulli beam of `tests/simply_supported_eigenfrequencies.rs`
/// the fifth mode's residual is 2.5e-8 at σ = λ, 1.5e-13 at σ = λ(1 − 1e-3). Offsetting by
/// 5 % of the width keeps the ratio to every other mode below 0.05 · 2 · SEPARATION = 1e-3.
const RQ_OFFSET: f64 = 0.05;

/// Inverse iterations at the offset Rayleigh quotient: each gains a factor 1e-3 or more, so
/// three take the stage-one imbalance (≲ 1e-4) below rounding.
const RQ_ITERATIONS: usize = 3;

/// Block inverse iterations for a cluster, shifted one cluster width below it: the cluster's
/// share grows by at least ~25 per iteration against the rest (SEPARATION-separated), so 12
/// reach ~1e-16.
const CLUSTER_ITERATIONS: usize = 12;

/// Computed eigenpairs, shapes row-major in `x[i * stride + col]`.
struct Block {
    /// Mode index (from 0, increasing frequency) of each column used.
    index: Vec<usize>,
    /// ω² [rad²/s²] of each column used.
    omega2: Vec<f64>,
    /// M-normalised shapes; columns beyond `index.len()` are unused.
    x: Vec<f64>,
    /// Row length of `x`.
    stride: usize,
    /// Whether the columns are one cluster (Rayleigh–Ritz'd together), not single modes.
    cluster: bool,
}

/// Eigenpairs of (K, M) with ω < 2π `cutoff_hz`, at most `max_modes`, increasing. Fails if K
/// is not positive definite, or if a mode's residual exceeds its [`mode_residual_limit`].
pub fn modal_basis(
    k: &SymBand,
    m: &SymBand,
    cutoff_hz: f64,
    max_modes: usize,
) -> Result<ModalBasis, ModelError> {
    let n = k.n();
    let lam_c = (2.0 * std::f64::consts::PI * cutoff_hz).powi(2);
    let kf = k.ldlt().ok_or(ModelError::Singular {
        what: "rail stiffness",
    })?;
    if kf.negative_pivots() > 0 {
        return Err(ModelError::Singular {
            what: "rail stiffness",
        });
    }
    let (lam_c, below_cut) = slicing::counts(k, m, &[lam_c])?[0];
    let total = below_cut.min(max_modes);
    check_modal_budget(total, n, cutoff_hz)?;
    let slices = slicing::isolate(k, m, total, lam_c, n)?;
    let blocks = solve_slices(k, m, &slices)?;
    let mut omega2 = vec![0.0; total];
    let mut group = vec![0; total];
    for b in &blocks {
        for (col, &j) in b.index.iter().enumerate().filter(|(_, j)| **j < total) {
            omega2[j] = b.omega2[col];
            group[j] = if b.cluster { b.index[0] } else { j };
        }
    }
    // Row by row (Φ is row-major): each block writes a few neighbouring entries of the row.
    let mut phi = vec![0.0; n * total];
    for (i, row) in phi.chunks_exact_mut(total.max(1)).enumerate().take(n) {
        for b in &blocks {
            let src = &b.x[i * b.stride..(i + 1) * b.stride];
            for (col, &j) in b.index.iter().enumerate().filter(|(_, j)| **j < total) {
                row[j] = src[col];
            }
        }
    }
    let (mut kphi, mut mphi) = (vec![0.0; n * total], vec![0.0; n * total]);
    orthonormalise_neighbours(k, m, &mut phi, &mut omega2, &group, &mut kphi, &mut mphi);
    let eigen_residual = residuals_into(k, m, &phi, &omega2, &mut kphi, &mut mphi);
    let mut basis = ModalBasis {
        ndof: n,
        modes: total,
        omega2,
        phi,
        residual: SymBand::zeros(n, k.kd()),
        eigen_residual,
        lambda_max: lambda_max_estimate(k, m),
    };
    check_mode_residuals(&basis.omega2, &basis.eigen_residual, basis.lambda_max)?;
    basis.residual = residual_flexibility(&kf.selected_inverse(), &basis.phi, &basis.omega2);
    Ok(basis)
}

/// Refuses a basis of `modes` × `n` DOFs beyond [`MAX_MODAL_ENTRIES`], naming the cut-off.
fn check_modal_budget(modes: usize, n: usize, cutoff_hz: f64) -> Result<(), ModelError> {
    let entries = modes as f64 * n as f64;
    if entries <= MAX_MODAL_ENTRIES as f64 {
        return Ok(());
    }
    Err(super::invalid(
        "run.modal_cutoff_hz",
        format!("{} Hz", crate::units::short(cutoff_hz)),
        &format!(
            "{modes} rail modes below the cut-off × {n} degrees of freedom = {} entries of the \
             modal basis exceed the budget of {MAX_MODAL_ENTRIES} (about {:.1} GB, 36 bytes per \
             entry); lower modal_cutoff_hz, shorten the section or use run.solver = \"banded\" \
             (docs/reference/study-file.md, size budgets)",
            modes as u128 * n as u128,
            entries * 36.0 / 1e9
        ),
    ))
}

/// Modes on each side that [`orthonormalise_neighbours`] couples. A mode computed alone carries
/// ~ε‖K‖ / |λ_a − λ_c| of mode c (rounding of K, ‖K‖/λ₁ ≈ 3e6 on the paper rail): ~1e-10 for
/// neighbours 3e-3 apart, below 2e-11 beyond eight neighbours (relative gaps above 2e-2).
const NEIGHBOURS: usize = 8;

/// Rayleigh–Ritz over each mode's [`NEIGHBOURS`] on either side, to first order: the modes
/// become M-orthonormal and K-orthogonal to rounding of the correction (~1e-20) without losing
/// accuracy. With G = ΦᵀMΦ and H = ΦᵀKΦ (only |a − c| ≤ NEIGHBOURS), mode a gains
/// y_ca φ_c, y_ca = (H_ac − λ_a G_ac) / (λ_a − λ_c), y_ac = −G_ac − y_ca, and is rescaled by
/// 1 − (G_aa − 1)/2; λ_a becomes H_aa / G_aa. Pairs of one `group` (a cluster, already
/// Rayleigh–Ritz'd as a block) are skipped.
fn orthonormalise_neighbours(
    k: &SymBand,
    m: &SymBand,
    phi: &mut [f64],
    omega2: &mut [f64],
    group: &[usize],
    kphi: &mut [f64],
    mphi: &mut [f64],
) {
    let r = omega2.len();
    if r == 0 {
        return;
    }
    let n = phi.len() / r;
    let w = NEIGHBOURS.min(r - 1);
    k.mul_multi(phi, r, kphi);
    m.mul_multi(phi, r, mphi);
    // Diagonal-major (contiguous in a, so the loops vectorise): g[d * r + a] = φ_aᵀ M φ_(a+d),
    // likewise h with K, for d = 0..=w.
    let (mut g, mut h) = (vec![0.0; r * (w + 1)], vec![0.0; r * (w + 1)]);
    for i in 0..n {
        let row = i * r..(i + 1) * r;
        let (p, kp, mp) = (&phi[row.clone()], &kphi[row.clone()], &mphi[row]);
        for d in 0..=w {
            let pa = &p[..r - d];
            let gd = g[d * r..(d + 1) * r - d].iter_mut();
            gd.zip(pa.iter().zip(&mp[d..]))
                .for_each(|(s, (x, y))| *s += x * y);
            let hd = h[d * r..(d + 1) * r - d].iter_mut();
            hd.zip(pa.iter().zip(&kp[d..]))
                .for_each(|(s, (x, y))| *s += x * y);
        }
    }
    for a in 0..r {
        omega2[a] = h[a] / g[a];
    }
    // y[o * r + a] (o = c − a + w): share of φ_c in the new φ_a.
    let mut y = vec![0.0; r * (2 * w + 1)];
    for a in 0..r {
        y[w * r + a] = 1.0 - 0.5 * (g[a] - 1.0);
    }
    for d in 1..=w {
        for a in 0..r - d {
            let c = a + d;
            if group[a] == group[c] {
                continue;
            }
            let (gac, hac) = (g[d * r + a], h[d * r + a]);
            let yca = (hac - omega2[a] * gac) / (omega2[a] - omega2[c]);
            y[(w + d) * r + a] = yca;
            y[(w - d) * r + c] = -gac - yca;
        }
    }
    let mut new = vec![0.0; r];
    for p in phi.chunks_exact_mut(r) {
        new.iter_mut()
            .zip(p.iter().zip(&y[w * r..(w + 1) * r]))
            .for_each(|(v, (x, f))| *v = x * f);
        for d in 1..=w {
            // Shares of the modes d above (o = w + d) and d below (o = w − d).
            let (up, down) = (
                &y[(w + d) * r..(w + d + 1) * r],
                &y[(w - d) * r..(w - d + 1) * r],
            );
            let lower = new[..r - d].iter_mut();
            lower
                .zip(p[d..].iter().zip(up))
                .for_each(|(v, (x, f))| *v += x * f);
            let upper = new[d..].iter_mut();
            upper
                .zip(p.iter().zip(&down[d..]))
                .for_each(|(v, (x, f))| *v += x * f);
        }
        p.copy_from_slice(&new);
    }
}

/// Relative residuals of the modes `phi` (row-major, `omega2.len()` columns), with scratch
/// `kx`, `mx` of the same size as `phi`.
fn residuals_into(
    k: &SymBand,
    m: &SymBand,
    phi: &[f64],
    omega2: &[f64],
    kx: &mut [f64],
    mx: &mut [f64],
) -> Vec<f64> {
    let r = omega2.len();
    if r == 0 {
        return Vec::new();
    }
    k.mul_multi(phi, r, kx);
    m.mul_multi(phi, r, mx);
    let (mut num, mut den) = (vec![0.0; r], vec![0.0; r]);
    for (kr, mr) in kx.chunks_exact(r).zip(mx.chunks_exact(r)) {
        for j in 0..r {
            let e = kr[j] - omega2[j] * mr[j];
            num[j] += e * e;
            den[j] += kr[j] * kr[j];
        }
    }
    num.iter().zip(&den).map(|(a, b)| (a / b).sqrt()).collect()
}

/// Band of K⁻¹ − Φ Ω⁻² Φᵀ [m/N] from the band of K⁻¹ (`k_inv`) and the modes.
fn residual_flexibility(k_inv: &SymBand, phi: &[f64], omega2: &[f64]) -> SymBand {
    let (n, modes) = (k_inv.n(), omega2.len());
    let inv: Vec<f64> = omega2.iter().map(|w| 1.0 / w).collect();
    let mut residual = k_inv.clone();
    let mut scaled = vec![0.0; modes];
    for i in 0..n {
        let ri = &phi[i * modes..(i + 1) * modes];
        scaled
            .iter_mut()
            .zip(ri.iter().zip(&inv))
            .for_each(|(s, (p, v))| *s = p * v);
        for d in 0..=k_inv.kd().min(i) {
            let rj = &phi[(i - d) * modes..(i - d + 1) * modes];
            let s: f64 = scaled.iter().zip(rj).map(|(a, b)| a * b).sum();
            residual.add(i, i - d, -s);
        }
    }
    residual
}

/// Relative residual ‖Kφⱼ − ω²ⱼMφⱼ‖₂ / ‖Kφⱼ‖₂ [-] of every mode of `basis`, recomputed from
/// its shapes and eigenvalues.
pub fn mode_residuals(k: &SymBand, m: &SymBand, basis: &ModalBasis) -> Vec<f64> {
    let len = basis.phi.len();
    let (mut kx, mut mx) = (vec![0.0; len], vec![0.0; len]);
    residuals_into(k, m, &basis.phi, &basis.omega2, &mut kx, &mut mx)
}

/// The residual check of issues 6 and 20: the first mode (from 1) whose relative residual
/// `residual[j]` exceeds its [`mode_residual_limit`] (in a pencil whose largest eigenvalue is
/// about `lambda_max`) fails the build, with its frequency.
pub fn check_mode_residuals(
    omega2: &[f64],
    residual: &[f64],
    lambda_max: f64,
) -> Result<(), ModelError> {
    let limit = |j: usize| mode_residual_limit(lambda_max, omega2[j]);
    // A NaN residual fails too.
    match (0..residual.len()).find(|&j| residual[j].is_nan() || residual[j] > limit(j)) {
        None => Ok(()),
        Some(j) => Err(ModelError::ModeResidual {
            mode: j + 1,
            freq_hz: omega2[j].sqrt() / std::f64::consts::TAU,
            residual: residual[j],
            limit: limit(j),
        }),
    }
}

/// Entry `i` of the start vector of mode `j`: a deterministic pseudo-random number in
/// [−1, 1) (SplitMix64 hash of (i, j)), so every mode has a share (not a sine: that costs a
/// fifth of the solve).
fn start(i: usize, j: usize) -> f64 {
    let mut h = (i as u64 ^ ((j as u64) << 32)).wrapping_add(0x9E37_79B9_7F4A_7C15);
    h = (h ^ (h >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    h = (h ^ (h >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    h ^= h >> 31;
    (h >> 11) as f64 * (2.0 / (1u64 << 53) as f64) - 1.0
}

/// The modes of all slices: isolated ones eight at a time (in parallel over groups of eight),
/// clusters one block each. Each mode must lie in its slice.
fn solve_slices(k: &SymBand, m: &SymBand, slices: &[Slice]) -> Result<Vec<Block>, ModelError> {
    let singles: Vec<Slice> = slices.iter().filter(|s| s.count() == 1).copied().collect();
    let mut blocks: Vec<Block> = singles
        .par_chunks(LANES)
        .map(|chunk| single_modes(k, m, chunk))
        .collect::<Result<_, ModelError>>()?;
    for s in slices.iter().filter(|s| s.count() > 1) {
        blocks.push(cluster_modes(k, m, s)?);
    }
    Ok(blocks)
}

/// Refactors `f` as K − σ_w M for the eight lanes, nudging by ±1e-10 relative a shift that
/// hits an exactly zero pivot.
fn factor_lanes(
    k: &SymBand,
    m: &SymBand,
    sigma: &[f64; LANES],
    f: &mut LanesLdlt<LANES>,
) -> Result<(), ModelError> {
    let mut s = *sigma;
    for nudge in [1e-10, -1e-10, 0.0] {
        let ok = f.factor(k, m, &s);
        if ok.iter().all(|&o| o) {
            return Ok(());
        }
        for w in 0..LANES {
            if !ok[w] {
                s[w] = sigma[w] * (1.0 + nudge);
            }
        }
    }
    Err(ModelError::Singular {
        what: "shifted rail",
    })
}

/// Work vectors of the eight lanes, interleaved (`[i * LANES + w]`).
struct LaneWork {
    /// The iterates.
    x: Vec<f64>,
    /// K x.
    kx: Vec<f64>,
    /// M x.
    mx: Vec<f64>,
    /// The factors of the current shifts.
    f: LanesLdlt<LANES>,
}

impl LaneWork {
    /// One inverse iteration on every lane: x ← (K − σ_w M)⁻¹ M x, rescaled to a largest entry
    /// of 1 (scale only, against overflow).
    fn inverse_step(&mut self, m: &SymBand) {
        m.mul_lanes::<LANES>(&self.x, &mut self.mx);
        std::mem::swap(&mut self.x, &mut self.mx);
        self.f.solve_in_place(&mut self.x);
        let mut big = [0.0f64; LANES];
        for row in self.x.chunks_exact(LANES) {
            for w in 0..LANES {
                big[w] = big[w].max(row[w].abs());
            }
        }
        let inv = big.map(|b| 1.0 / b);
        for row in self.x.chunks_exact_mut(LANES) {
            for w in 0..LANES {
                row[w] *= inv[w];
            }
        }
    }

    /// Rayleigh quotients xᵀKx / xᵀMx and xᵀMx of the lanes.
    fn quotients(&mut self, k: &SymBand, m: &SymBand) -> ([f64; LANES], [f64; LANES]) {
        k.mul_lanes::<LANES>(&self.x, &mut self.kx);
        m.mul_lanes::<LANES>(&self.x, &mut self.mx);
        let (mut xkx, mut xmx) = ([0.0; LANES], [0.0; LANES]);
        let rows = self.kx.chunks_exact(LANES).zip(self.mx.chunks_exact(LANES));
        for (xr, (kr, mr)) in self.x.chunks_exact(LANES).zip(rows) {
            for w in 0..LANES {
                xkx[w] += xr[w] * kr[w];
                xmx[w] += xr[w] * mr[w];
            }
        }
        (std::array::from_fn(|w| xkx[w] / xmx[w]), xmx)
    }
}

/// The eigenpairs of up to eight single-eigenvalue slices, one per SIMD lane: inverse
/// iteration at the slice midpoints, then just below the Rayleigh quotients.
fn single_modes(k: &SymBand, m: &SymBand, chunk: &[Slice]) -> Result<Block, ModelError> {
    let n = k.n();
    // Spare lanes repeat the last slice; their results are dropped.
    let slice = |w: usize| chunk[w.min(chunk.len() - 1)];
    let mut x = vec![0.0; n * LANES];
    for (i, row) in x.chunks_exact_mut(LANES).enumerate() {
        for (w, v) in row.iter_mut().enumerate() {
            *v = start(i, slice(w).below_lo);
        }
    }
    let mut lw = LaneWork {
        x,
        kx: vec![0.0; n * LANES],
        mx: vec![0.0; n * LANES],
        f: LanesLdlt::new(n),
    };
    factor_lanes(k, m, &std::array::from_fn(|w| slice(w).mid()), &mut lw.f)?;
    for _ in 0..MID_ITERATIONS {
        lw.inverse_step(m);
    }
    let (q, _) = lw.quotients(k, m);
    // The quotient lies in the slice unless the start vector missed the mode; then the
    // midpoint, already a good shift, stays.
    let sigma = std::array::from_fn(|w| {
        let s = slice(w);
        if (s.lo..s.hi).contains(&q[w]) {
            q[w] - RQ_OFFSET * s.width()
        } else {
            s.mid()
        }
    });
    factor_lanes(k, m, &sigma, &mut lw.f)?;
    for _ in 0..RQ_ITERATIONS {
        lw.inverse_step(m);
    }
    let (lam, xmx) = lw.quotients(k, m);
    for (w, s) in chunk.iter().enumerate() {
        check_in_slice(s, lam[w])?;
    }
    let scale = xmx.map(|v| 1.0 / v.sqrt());
    for row in lw.x.chunks_exact_mut(LANES) {
        for w in 0..LANES {
            row[w] *= scale[w];
        }
    }
    let c = chunk.len();
    Ok(Block {
        index: chunk.iter().map(|s| s.below_lo).collect(),
        omega2: lam[..c].to_vec(),
        x: lw.x,
        stride: LANES,
        cluster: false,
    })
}

/// The eigenpairs of a cluster slice: block inverse iteration shifted one cluster width below
/// it, with a Rayleigh–Ritz step after each solve (keeps the block M-orthonormal and
/// separates the nearly equal eigenvalues).
fn cluster_modes(k: &SymBand, m: &SymBand, s: &Slice) -> Result<Block, ModelError> {
    let (n, c) = (k.n(), s.count());
    let sigma = s.lo - s.width();
    let f = [0.0, 1e-10, -1e-10]
        .iter()
        .find_map(|e| k.ldlt_shifted(m, sigma * (1.0 + e)))
        .ok_or(ModelError::Singular {
            what: "shifted rail",
        })?;
    let mut x = vec![0.0; n * c];
    for (i, row) in x.chunks_exact_mut(c).enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = start(i, s.below_lo + j);
        }
    }
    let mut mx = vec![0.0; n * c];
    let mut theta = Vec::new();
    for _ in 0..CLUSTER_ITERATIONS {
        m.mul_multi(&x, c, &mut mx);
        std::mem::swap(&mut x, &mut mx);
        f.solve_multi_in_place(&mut x, c);
        theta = rayleigh_ritz(k, m, &mut x, c)?;
    }
    for &lam in &theta {
        check_in_slice(s, lam)?;
    }
    Ok(Block {
        index: (s.below_lo..s.below_hi).collect(),
        omega2: theta,
        x,
        stride: c,
        cluster: true,
    })
}

/// Rayleigh–Ritz on the span of the `c` row-major columns of `x`: replaces them by the
/// M-orthonormal Ritz vectors and returns the Ritz values, increasing.
fn rayleigh_ritz(
    k: &SymBand,
    m: &SymBand,
    x: &mut [f64],
    c: usize,
) -> Result<Vec<f64>, ModelError> {
    let n = k.n();
    let (mut kx, mut mx) = (vec![0.0; n * c], vec![0.0; n * c]);
    k.mul_multi(x, c, &mut kx);
    m.mul_multi(x, c, &mut mx);
    let gram = |ax: &[f64]| {
        let mut g = DMatrix::<f64>::zeros(c, c);
        for (xr, ar) in x.chunks_exact(c).zip(ax.chunks_exact(c)) {
            for a in 0..c {
                for b in 0..c {
                    g[(a, b)] += xr[a] * ar[b];
                }
            }
        }
        (&g + g.transpose()) * 0.5
    };
    let (h, g) = (gram(&kx), gram(&mx));
    let singular = ModelError::Singular {
        what: "cluster basis",
    };
    // G = L Lᵀ; the standard problem L⁻¹ H L⁻ᵀ y = θ y; Ritz vectors X L⁻ᵀ y.
    let l_inv = g
        .cholesky()
        .ok_or(singular.clone())?
        .l()
        .try_inverse()
        .ok_or(singular)?;
    let c_std = &l_inv * h * l_inv.transpose();
    let eig = SymmetricEigen::new((&c_std + c_std.transpose()) * 0.5);
    let mut order: Vec<usize> = (0..c).collect();
    order.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
    let y = l_inv.transpose() * eig.eigenvectors;
    let mut row = vec![0.0; c];
    for xr in x.chunks_exact_mut(c) {
        for (b, &col) in order.iter().enumerate() {
            row[b] = (0..c).map(|a| xr[a] * y[(a, col)]).sum();
        }
        xr.copy_from_slice(&row);
    }
    Ok(order.iter().map(|&j| eig.eigenvalues[j]).collect())
}

/// Fails if the eigenvalue `lam` [rad²/s²] found for slice `s` lies outside it by more than
/// its width plus rounding: the iteration then converged to another mode (the nearest other
/// one is at least 50 widths away, see [`slicing::SEPARATION`]).
fn check_in_slice(s: &Slice, lam: f64) -> Result<(), ModelError> {
    let margin = s.width() + 8.0 * f64::EPSILON * s.hi;
    if lam >= s.lo - margin && lam <= s.hi + margin {
        Ok(())
    } else {
        let hz = |l: f64| l.max(0.0).sqrt() / std::f64::consts::TAU;
        Err(ModelError::ModeOutsideSlice {
            mode: s.below_lo + 1,
            freq_hz: hz(lam),
            lo_hz: hz(s.lo),
            hi_hz: hz(s.hi),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{
        DampingSettings, FlangeSettings, RailModel, RailSettings, Section, SectionSettings,
    };

    /// The paper rail (default settings: 362 m, 50 supports, 3622 DOFs).
    fn paper_rail() -> RailModel {
        let sec = Section::new(&SectionSettings::default()).unwrap();
        RailModel::new(
            &sec,
            &RailSettings::default(),
            &FlangeSettings::default(),
            &DampingSettings::default(),
        )
        .unwrap()
    }

    /// Largest |ΦᵀMΦ − I| entry.
    fn orthonormality_error(m: &SymBand, b: &ModalBasis) -> f64 {
        let (n, r) = (b.ndof, b.modes);
        let mut mphi = vec![0.0; n * r];
        m.mul_multi(&b.phi, r, &mut mphi);
        let mut g = vec![0.0; r * r];
        for i in 0..n {
            let (p, q) = (&b.phi[i * r..(i + 1) * r], &mphi[i * r..(i + 1) * r]);
            for a in 0..r {
                for (c, gv) in g[a * r..(a + 1) * r].iter_mut().enumerate() {
                    *gv += p[a] * q[c];
                }
            }
        }
        (0..r * r)
            .map(|k| (g[k] - f64::from(u8::from(k / r == k % r))).abs())
            .fold(0.0, f64::max)
    }

    #[test]
    fn spring_mass_chain_eigenvalues() {
        // Source: fixed-fixed chain of unit masses and unit springs, ω² = 4 sin²(kπ / 2(n+1)).
        // Setup: n = 30, cut-off ω < 1. Goal: the count and the eigenvalues to 1e-12 absolute
        // (rounding of O(1) numbers); the residual flexibility of the discarded modes has a
        // positive diagonal.
        let n = 30;
        let mut k = SymBand::zeros(n, 3);
        let mut m = SymBand::zeros(n, 3);
        for i in 0..n {
            k.add(i, i, 2.0);
            m.add(i, i, 1.0);
            if i > 0 {
                k.add(i, i - 1, -1.0);
            }
        }
        let cutoff = 1.0 / (2.0 * std::f64::consts::PI); // ω < 1
        let b = modal_basis(&k, &m, cutoff, 100).unwrap();
        let expect: Vec<f64> = (1..=n)
            .map(|kk| {
                4.0 * (kk as f64 * std::f64::consts::PI / (2.0 * (n as f64 + 1.0)))
                    .sin()
                    .powi(2)
            })
            .filter(|&w| w < 1.0)
            .collect();
        assert_eq!(b.modes, expect.len());
        for (a, e) in b.omega2.iter().zip(&expect) {
            assert!((a - e).abs() < 1e-12, "{a} vs {e}");
        }
        for i in 0..n {
            assert!(b.residual.get(i, i) > 0.0);
        }
    }

    #[test]
    fn paper_rail_basis_equals_former_solver() {
        // Source: the former solver (Sturm bisection of every eigenvalue to 1e-8, inverse
        // iteration), kept in `reference`. Setup: the paper rail, 150 Hz cut-off.
        // Goal: the same basis. Same mode count; eigenvalues within 1e-10 relative (the
        // issue's bound; both are Rayleigh quotients of converged vectors, measured 7e-13);
        // mode shapes equal up to sign within 1e-8 of the largest entry (measured 1.5e-10: the
        // former shapes are only M-orthonormal to 1.1e-10, so they cannot agree much better);
        // residual flexibility band within 1e-9 of its largest entry (measured 1.3e-10).
        let rail = paper_rail();
        let new = modal_basis(&rail.k, &rail.m, 150.0, rail.ndof()).unwrap();
        let old = reference::modal_basis(&rail.k, &rail.m, 150.0, rail.ndof()).unwrap();
        assert_eq!(new.modes, old.modes);
        assert_eq!(new.modes, 255, "the paper rail has 255 modes below 150 Hz");
        let r = new.modes;
        let mut worst = (0.0f64, 0.0f64);
        for j in 0..r {
            let rel = (new.omega2[j] - old.omega2[j]).abs() / old.omega2[j];
            let col =
                |b: &ModalBasis| -> Vec<f64> { (0..b.ndof).map(|i| b.phi[i * r + j]).collect() };
            let (pn, po) = (col(&new), col(&old));
            let dot: f64 = pn.iter().zip(&po).map(|(a, b)| a * b).sum();
            let sign = dot.signum();
            let big = po.iter().fold(0.0f64, |s, v| s.max(v.abs()));
            let dv = pn
                .iter()
                .zip(&po)
                .fold(0.0f64, |s, (a, b)| s.max((a - sign * b).abs()))
                / big;
            worst = (worst.0.max(rel), worst.1.max(dv));
        }
        eprintln!(
            "largest eigenvalue difference {:.2e} (relative), shape difference {:.2e}",
            worst.0, worst.1
        );
        assert!(worst.0 < 1e-10, "eigenvalues differ by {:.2e}", worst.0);
        assert!(worst.1 < 1e-8, "shapes differ by {:.2e}", worst.1);
        let n = new.ndof;
        let big = (0..n)
            .map(|i| old.residual.get(i, i).abs())
            .fold(0.0, f64::max);
        let mut dr = 0.0f64;
        for i in 0..n {
            for j in i.saturating_sub(3)..=i {
                dr = dr.max((new.residual.get(i, j) - old.residual.get(i, j)).abs());
            }
        }
        eprintln!(
            "residual flexibility difference {:.2e} (of the largest)",
            dr / big
        );
        assert!(dr <= 1e-9 * big, "residual flexibility differs by {dr:e}");
    }

    #[test]
    fn paper_rail_modes_are_m_orthonormal_eigenpairs() {
        // Source: definition of a mass-normalised modal basis. Setup: the paper rail, 150 Hz.
        // Goal: |ΦᵀMΦ − I| < 1e-10 (the bound; measured 2.3e-11, the former solver
        // reached 1.1e-10); every mode's residual, recomputed from Φ, below
        // MAX_MODE_RESIDUAL = 1e-8 (measured 4.5e-11) and equal to the stored one (same
        // function on the same vectors).
        let rail = paper_rail();
        let b = modal_basis(&rail.k, &rail.m, 150.0, rail.ndof()).unwrap();
        let orth = orthonormality_error(&rail.m, &b);
        eprintln!("largest |ΦᵀMΦ − I| = {orth:.2e}");
        assert!(orth < 1e-10, "M-orthonormality error {orth:e}");
        let res = mode_residuals(&rail.k, &rail.m, &b);
        let worst = res.iter().fold(0.0f64, |s, &v| s.max(v));
        eprintln!("largest mode residual {worst:.2e}");
        let scale = b.lambda_max / b.omega2[0] * f64::EPSILON;
        eprintln!(
            "mode 1: residual {:.2e} = {:.3} ε λ_max/λ₁",
            res[0],
            res[0] / scale
        );
        assert!(check_mode_residuals(&b.omega2, &res, b.lambda_max).is_ok());
        assert_eq!(res, b.eigen_residual);
    }

    #[test]
    fn residual_check_names_the_bad_mode() {
        // Source: issue 6 ("above 1e-8 the build fails with a message"). Setup: the chain basis
        // of `spring_mass_chain_eigenvalues` with the third eigenvalue raised by 1e-6 relative:
        // its residual becomes ~1e-6 (‖Kφ − (1+ε)ω²Mφ‖ = ε ω² ‖Mφ‖ ≈ ε ‖Kφ‖), far above 1e-8,
        // while the others stay at rounding. Goal: the check fails on mode 3, with its
        // frequency and residual in the error and in the message.
        let n = 30;
        let mut k = SymBand::zeros(n, 3);
        let mut m = SymBand::zeros(n, 3);
        for i in 0..n {
            k.add(i, i, 2.0);
            m.add(i, i, 1.0);
            if i > 0 {
                k.add(i, i - 1, -1.0);
            }
        }
        let mut b = modal_basis(&k, &m, 0.2, 100).unwrap();
        let lam = b.lambda_max;
        assert!(check_mode_residuals(&b.omega2, &mode_residuals(&k, &m, &b), lam).is_ok());
        b.omega2[2] *= 1.0 + 1e-6;
        let res = mode_residuals(&k, &m, &b);
        match check_mode_residuals(&b.omega2, &res, lam) {
            Err(e @ ModelError::ModeResidual { .. }) => {
                let ModelError::ModeResidual {
                    mode,
                    freq_hz,
                    residual,
                    limit,
                } = e.clone()
                else {
                    unreachable!()
                };
                assert_eq!(mode, 3);
                assert!((freq_hz - b.omega2[2].sqrt() / std::f64::consts::TAU).abs() < 1e-12);
                assert!((residual - 1e-6).abs() < 1e-8, "residual {residual:e}");
                assert_eq!(limit, MAX_MODE_RESIDUAL);
                let msg = e.to_string();
                assert!(msg.contains("rail mode 3") && msg.contains("e-6"), "{msg}");
            }
            other => panic!("expected a residual error, got {other:?}"),
        }
    }

    /// Two identical, uncoupled fixed-fixed chains of `n` unit masses and springs, interleaved
    /// (DOF 2i in one, 2i+1 in the other): every eigenvalue twice.
    fn doubled_chains(n: usize) -> (SymBand, SymBand) {
        let mut k = SymBand::zeros(2 * n, 3);
        let mut m = SymBand::zeros(2 * n, 3);
        for c in 0..2 {
            for i in 0..n {
                let d = 2 * i + c;
                k.add(d, d, 2.0);
                m.add(d, d, 1.0);
                if i > 0 {
                    k.add(d, d - 2, -1.0);
                }
            }
        }
        (k, m)
    }

    #[test]
    fn degenerate_pairs_are_solved_as_m_orthonormal_clusters() {
        // Source: two identical, uncoupled fixed-fixed chains (unit masses and springs) have
        // every eigenvalue 4 sin²(kπ / 2(n+1)) twice. Setup: the chains interleaved (DOF 2i
        // in one, 2i+1 in the other: half-bandwidth 2), n = 20 each, cut-off ω < 1.2.
        // Goal: the double eigenvalues found as clusters (slices of count 2), each twice to
        // 1e-12 absolute; the pairs M-orthonormal to 1e-12 and residuals at rounding (< 1e-12).
        let n = 20;
        let (k, m) = doubled_chains(n);
        let lam_c = 1.2f64 * 1.2;
        let cutoff = lam_c.sqrt() / std::f64::consts::TAU;
        let b = modal_basis(&k, &m, cutoff, 1000).unwrap();
        let expect: Vec<f64> = (1..=n)
            .map(|j| {
                4.0 * (j as f64 * std::f64::consts::PI / (2.0 * (n as f64 + 1.0)))
                    .sin()
                    .powi(2)
            })
            .filter(|&w| w < lam_c)
            .flat_map(|w| [w, w])
            .collect();
        assert_eq!(b.modes, expect.len());
        for (a, e) in b.omega2.iter().zip(&expect) {
            assert!((a - e).abs() < 1e-12, "{a} vs {e}");
        }
        let slices = slicing::isolate(&k, &m, b.modes, lam_c, 2 * n).unwrap();
        assert!(slices.iter().all(|s| s.count() == 2), "{slices:?}");
        assert!(orthonormality_error(&m, &b) < 1e-12);
        assert!(
            b.eigen_residual.iter().all(|&r| r < 1e-12),
            "{:?}",
            b.eigen_residual
        );
    }

    #[test]
    fn truncation_inside_a_cluster_keeps_the_lowest_modes() {
        // Setup: the doubled chains of the previous test, at most 3 modes (the cut falls
        // inside the second double eigenvalue). Goal: 3 modes, eigenvalues λ₁, λ₁, λ₂ (1e-12).
        let n = 20;
        let (k, m) = doubled_chains(n);
        let b = modal_basis(&k, &m, 1.0, 3).unwrap();
        let lam = |j: f64| {
            4.0 * (j * std::f64::consts::PI / (2.0 * (n as f64 + 1.0)))
                .sin()
                .powi(2)
        };
        assert_eq!(b.modes, 3);
        for (a, e) in b.omega2.iter().zip([lam(1.0), lam(1.0), lam(2.0)]) {
            assert!((a - e).abs() < 1e-12, "{a} vs {e}");
        }
    }
}
