//! Modal basis of the rail (supports included): the eigenpairs K φ = ω² M φ below a cut-off
//! frequency, found by Sturm-sequence bisection on banded LDLᵀ factorisations and inverse
//! iteration, plus the banded part of the residual flexibility K⁻¹ − Φ Ω⁻² Φᵀ that restores the
//! quasi-static contribution of the discarded modes at the contact point.

use super::ModelError;
use super::band::SymBand;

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
}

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
    Ok(ModalBasis {
        ndof: n,
        modes: total,
        omega2,
        phi,
        residual,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spring_mass_chain_eigenvalues() {
        // Fixed-fixed chain of unit masses and unit springs: ω² = 4 sin²(kπ / 2(n+1)).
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
        // The residual flexibility is the flexibility of the discarded modes: positive diagonal.
        for i in 0..n {
            assert!(b.residual.get(i, i) > 0.0);
        }
    }
}
