//! The exact Cholesky factor of the exponential correlation between points on a line,
//! C_ij = exp(−|x_i − x_j| / ℓ). On a line this correlation is a first-order Markov process, so
//! its lower Cholesky factor has the closed form
//!   L_i0 = exp(−(x_i − x_0)/ℓ),  L_ij = exp(−(x_i − x_j)/ℓ)·√(1 − ρ_j²) (1 ≤ j ≤ i),
//! with ρ_j = exp(−(x_j − x_{j−1})/ℓ): the recursion w_0 = z_0, w_j = ρ_j·w_{j−1} + √(1 − ρ_j²)·z_j.
//! It never factorises a nearly singular C (long ℓ), and ℓ → 0 gives the identity exactly
//! (every exp underflows to 0).

/// L (n × n, row-major, lower triangular) with L Lᵀ = C for increasing positions `x` [m] and
/// correlation length `ell` [m] > 0.
pub(crate) fn factor(x: &[f64], ell: f64) -> Vec<f64> {
    let n = x.len();
    let mut l = vec![0.0; n * n];
    for j in 0..n {
        let scale = if j == 0 {
            1.0
        } else {
            let rho = (-(x[j] - x[j - 1]) / ell).exp();
            (1.0 - rho * rho).sqrt()
        };
        for i in j..n {
            l[i * n + j] = (-(x[i] - x[j]) / ell).exp() * scale;
        }
    }
    l
}

/// C_ij = exp(−|x_i − x_j| / ℓ) (n × n, row-major).
pub fn correlation(x: &[f64], ell: f64) -> Vec<f64> {
    let n = x.len();
    let mut c = vec![0.0; n * n];
    for i in 0..n {
        for j in 0..n {
            c[i * n + j] = (-(x[i] - x[j]).abs() / ell).exp();
        }
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;

    // What: the closed-form factor against faer's Cholesky of C. Goal: L Lᵀ = C to round-off
    // and the same factor (Cholesky factors are unique), for uneven spacing.
    #[test]
    fn closed_form_is_the_cholesky_factor() {
        use faer::prelude::*;
        let x = [1.0, 4.0, 9.0, 17.0, 25.0, 33.0, 38.0];
        let n = x.len();
        for ell in [0.5, 16.0, 500.0] {
            let l = factor(&x, ell);
            let c = correlation(&x, ell);
            let cm = Mat::<f64>::from_fn(n, n, |i, j| c[i * n + j]);
            let chol = cm.llt(faer::Side::Lower).expect("C is positive definite");
            let lf = chol.L();
            for i in 0..n {
                for j in 0..n {
                    let llt: f64 = (0..n).map(|k| l[i * n + k] * l[j * n + k]).sum();
                    assert!((llt - c[i * n + j]).abs() < 1e-12, "ℓ {ell}: ({i},{j})");
                    // a long ℓ leaves C nearly singular: faer's factor loses digits there
                    let tol = if ell > 100.0 { 1e-6 } else { 1e-10 };
                    assert!(
                        (lf[(i, j)] - l[i * n + j]).abs() < tol,
                        "ℓ {ell}: L({i},{j})"
                    );
                }
            }
        }
    }

    // What: ℓ → 0. Goal: the identity exactly, so the independent model is reproduced bit for bit.
    #[test]
    fn zero_length_is_the_identity() {
        let x = [1.0, 4.0, 9.0];
        let l = factor(&x, 1e-6);
        assert_eq!(l, vec![1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]);
    }
}
