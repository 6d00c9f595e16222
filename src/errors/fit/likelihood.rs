//! The Gaussian log-likelihood of the surveys: Σ = (σ² + q²/12)·I + σ_l²·C(ℓ), its lower
//! Cholesky factor L by faer, log det Σ = 2·Σ log Lᵢᵢ and dᵀΣ⁻¹d = |L⁻¹d|².

use faer::{Mat, Side};

use super::Params;

/// log 2π.
const LN_2PI: f64 = 1.837_877_066_409_345_5;

/// Σ for interior positions `x` [m], parameters `p` and rounding variance `noise` [m²].
pub(crate) fn covariance(x: &[f64], p: &Params, noise: f64) -> Mat<f64> {
    let (s2, l2, ell) = (
        p.sigma_m * p.sigma_m + noise,
        p.long_wave_sigma_m * p.long_wave_sigma_m,
        p.correlation_length_m,
    );
    let n = x.len();
    let corr = crate::errors::exponential_correlation(x, ell);
    Mat::from_fn(n, n, |i, j| {
        let c = l2 * corr[i * n + j];
        if i == j { c + s2 } else { c }
    })
}

/// The lower Cholesky factor of Σ, None when Σ is not positive definite in floating point.
pub(crate) fn factor(x: &[f64], p: &Params, noise: f64) -> Option<Mat<f64>> {
    let llt = covariance(x, p, noise).llt(Side::Lower).ok()?;
    Some(llt.L().to_owned())
}

/// L⁻¹d by forward substitution.
pub(crate) fn whiten(l: &Mat<f64>, d: &[f64]) -> Vec<f64> {
    let mut e = vec![0.0; d.len()];
    for i in 0..d.len() {
        let s: f64 = (0..i).map(|j| l[(i, j)] * e[j]).sum();
        e[i] = (d[i] - s) / l[(i, i)];
    }
    e
}

/// The log-likelihood of independent surveys `d` (interior offsets [m]) at positions `x` [m]
/// under `p` with rounding variance `noise` [m²]; −∞ when Σ is not positive definite.
pub fn log_likelihood(x: &[f64], d: &[Vec<f64>], p: &Params, noise: f64) -> f64 {
    let Some(l) = factor(x, p, noise) else {
        return f64::NEG_INFINITY;
    };
    let n = x.len() as f64;
    let log_det: f64 = 2.0 * (0..x.len()).map(|i| l[(i, i)].ln()).sum::<f64>();
    let quad: f64 = d
        .iter()
        .map(|s| whiten(&l, s).iter().map(|e| e * e).sum::<f64>())
        .sum();
    -0.5 * (quad + d.len() as f64 * (log_det + n * LN_2PI))
}
