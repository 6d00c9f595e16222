//! The modal solver as it was before spectrum slicing (kept for tests only): Sturm bisection of
//! every eigenvalue to 1e-8 relative, one banded LDLᵀ per count, then three inverse iterations
//! per mode, M-orthogonalised against neighbours within 1e-4. Slow (≈ 0.45 s on the paper
//! rail) but simple: the reference the fast solver is compared with.

use super::super::ModelError;
use super::super::band::SymBand;
use super::ModalBasis;

fn shifted(k: &SymBand, m: &SymBand, sigma: f64) -> SymBand {
    k.combine(1.0, m, -sigma)
}

fn count_below(k: &SymBand, m: &SymBand, sigma: f64) -> Result<usize, ModelError> {
    // A zero pivot exactly at an eigenvalue is practically impossible; nudge if it happens.
    for nudge in [0.0, 1e-12, -1e-12] {
        if let Some(c) = k.inertia_shifted(m, sigma * (1.0 + nudge)) {
            return Ok(c);
        }
    }
    Err(ModelError::Singular {
        what: "shifted rail",
    })
}

/// Eigenpairs of (K, M) with ω < 2π `cutoff_hz`, at most `max_modes`.
pub(crate) fn modal_basis(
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
    let total = count_below(k, m, lam_c)?.min(max_modes);
    // Bisection of every eigenvalue index below the cut-off.
    let mut approx = vec![f64::NAN; total];
    let mut stack = vec![(0.0, lam_c, 0usize, count_below(k, m, lam_c)?)];
    while let Some((lo, hi, clo, chi)) = stack.pop() {
        if clo >= total || chi == clo {
            continue;
        }
        if hi - lo <= 1e-8 * hi {
            for v in approx.iter_mut().take(chi.min(total)).skip(clo) {
                *v = 0.5 * (lo + hi);
            }
            continue;
        }
        let mid = 0.5 * (lo + hi);
        let cm = count_below(k, m, mid)?;
        stack.push((lo, mid, clo, cm));
        stack.push((mid, hi, cm, chi));
    }
    // Inverse iteration, M-orthogonalised against close neighbours already found.
    let mut vecs: Vec<Vec<f64>> = Vec::with_capacity(total);
    let mut omega2: Vec<f64> = Vec::with_capacity(total);
    let mut mx = vec![0.0; n];
    for (j, &lam) in approx.iter().enumerate() {
        let f = [0.0, 1e-10, -1e-10]
            .iter()
            .find_map(|e| shifted(k, m, lam * (1.0 + e)).ldlt())
            .ok_or(ModelError::Singular {
                what: "shifted rail",
            })?;
        let mut x: Vec<f64> = (0..n)
            .map(|i| ((i as f64 + 1.0) * (0.618_033_988_7 + j as f64 * 0.1234)).sin() + 0.1)
            .collect();
        let neighbours: Vec<usize> = (0..j)
            .filter(|&i| (omega2[i] - lam).abs() <= 1e-4 * lam)
            .collect();
        for _ in 0..3 {
            m.mul_vec(&x, &mut mx);
            std::mem::swap(&mut x, &mut mx);
            f.solve_in_place(&mut x);
            for &i in &neighbours {
                let v: &Vec<f64> = &vecs[i];
                m.mul_vec(v, &mut mx);
                let p: f64 = x.iter().zip(&mx).map(|(a, b)| a * b).sum();
                x.iter_mut().zip(v).for_each(|(a, b)| *a -= p * b);
            }
            let nrm = m.quad(&x).sqrt();
            x.iter_mut().for_each(|a| *a /= nrm);
        }
        omega2.push(k.quad(&x));
        vecs.push(x);
    }
    let mut phi = vec![0.0; n * total];
    for (j, v) in vecs.iter().enumerate() {
        for i in 0..n {
            phi[i * total + j] = v[i];
        }
    }
    let mut residual = kf.selected_inverse();
    for i in 0..n {
        for d in 0..=k.kd().min(i) {
            let (ri, rj) = (
                &phi[i * total..(i + 1) * total],
                &phi[(i - d) * total..(i - d + 1) * total],
            );
            let s: f64 = (0..total).map(|j| ri[j] * rj[j] / omega2[j]).sum();
            residual.add(i, i - d, -s);
        }
    }
    let mut b = ModalBasis {
        ndof: n,
        modes: total,
        omega2,
        phi,
        residual,
        eigen_residual: Vec::new(),
        lambda_max: super::lambda_max_estimate(k, m),
    };
    b.eigen_residual = super::mode_residuals(k, m, &b);
    Ok(b)
}
