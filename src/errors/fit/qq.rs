//! The Q–Q check: the whitened residuals e = L⁻¹d of every survey at the fitted Σ are, under the
//! model, independent standard normal; sorted, they lie on the normal quantiles at the Hazen
//! positions (i + ½)/M.

use faer::Mat;

use super::likelihood::whiten;
use crate::stats::normal::inv_phi;

/// One point of the Q–Q plot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QqPoint {
    /// The standard normal quantile.
    pub normal: f64,
    /// The sorted whitened residual.
    pub residual: f64,
}

/// The Q–Q points and their two figures of merit.
#[derive(Debug, Clone, PartialEq)]
pub struct QqCheck {
    /// Every residual of every survey, sorted, with its normal quantile.
    pub points: Vec<QqPoint>,
    /// Pearson correlation of the points (1 on a straight line).
    pub correlation: f64,
    /// The largest |residual − normal quantile|.
    pub max_deviation: f64,
}

/// The Q–Q check of surveys `d` with Cholesky factor `l` of the fitted Σ.
pub(crate) fn check(l: &Mat<f64>, d: &[Vec<f64>]) -> QqCheck {
    let mut e: Vec<f64> = d.iter().flat_map(|s| whiten(l, s)).collect();
    e.sort_by(f64::total_cmp);
    let m = e.len() as f64;
    let points: Vec<QqPoint> = e
        .iter()
        .enumerate()
        .map(|(i, &r)| QqPoint {
            normal: inv_phi((i as f64 + 0.5) / m),
            residual: r,
        })
        .collect();
    let max_deviation = points
        .iter()
        .map(|p| (p.residual - p.normal).abs())
        .fold(0.0, f64::max);
    QqCheck {
        correlation: pearson(&points),
        max_deviation,
        points,
    }
}

fn pearson(p: &[QqPoint]) -> f64 {
    let m = p.len() as f64;
    let (mx, my) = (
        p.iter().map(|q| q.normal).sum::<f64>() / m,
        p.iter().map(|q| q.residual).sum::<f64>() / m,
    );
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for q in p {
        let (a, b) = (q.normal - mx, q.residual - my);
        sxy += a * b;
        sxx += a * a;
        syy += b * b;
    }
    sxy / (sxx * syy).sqrt()
}
