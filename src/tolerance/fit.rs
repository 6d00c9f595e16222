//! Shape-constrained least-squares fits of the curves over σ, solved by clarabel as QPs:
//! min ½βᵀ(XᵀWX)β − (XᵀWy)ᵀβ subject to D·β ≥ 0 (a non-negative derivative at every data σ).
//! - exceedance probability on the probit scale: Φ⁻¹(P(σ)) = a + b·u + c·u², u = ln(σ/σ_ref),
//!   c ≤ 0 and non-decreasing at the top of the grid, hence non-decreasing for every smaller σ,
//!   weighted by the inverse delta-method variance of the probit of k/N;
//! - a quantile of the window std: s(σ) = s₀ + c₁σ + c₂σ², through the nominal std s₀ at σ = 0,
//!   non-decreasing.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus,
};
use serde::{Deserialize, Serialize};

use crate::stats::normal::{inv_phi, phi};

/// A solved fit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Fit {
    /// The model, in words.
    pub model: String,
    /// Coefficients in the order of the model.
    pub coefficients: Vec<f64>,
    /// Root mean square residual over the data points, in the fitted scale (probit units, or N).
    pub rms_residual: f64,
    /// Data points used.
    pub points: usize,
    /// clarabel's status.
    pub status: String,
    /// clarabel's iterations.
    pub iterations: u32,
    /// clarabel's solve time [s].
    pub solve_time_s: f64,
}

/// Weighted least squares with linear constraints D·β ≥ 0, by clarabel.
fn constrained_lsq(
    rows: &[Vec<f64>],
    y: &[f64],
    w: &[f64],
    d: &[Vec<f64>],
) -> Result<(Vec<f64>, String, u32, f64), String> {
    let p = rows[0].len();
    // P = XᵀWX (upper triangle, CSC), q = −XᵀWy
    let mut pm = vec![vec![0.0; p]; p];
    let mut q = vec![0.0; p];
    for ((r, &yy), &ww) in rows.iter().zip(y).zip(w) {
        for i in 0..p {
            q[i] -= ww * r[i] * yy;
            for j in i..p {
                pm[i][j] += ww * r[i] * r[j];
            }
        }
    }
    let (mut colptr, mut rowval, mut nzval) = (vec![0usize], Vec::new(), Vec::new());
    for j in 0..p {
        for (i, row) in pm.iter().enumerate().take(j + 1) {
            rowval.push(i);
            nzval.push(row[j]);
        }
        colptr.push(rowval.len());
    }
    let pc = CscMatrix::new(p, p, colptr, rowval, nzval);
    // −D β + s = 0, s ≥ 0
    let m = d.len();
    let (mut colptr, mut rowval, mut nzval) = (vec![0usize], Vec::new(), Vec::new());
    for j in 0..p {
        for (i, row) in d.iter().enumerate() {
            if row[j] != 0.0 {
                rowval.push(i);
                nzval.push(-row[j]);
            }
        }
        colptr.push(rowval.len());
    }
    let a = CscMatrix::new(m, p, colptr, rowval, nzval);
    let b = vec![0.0; m];
    let cones = [NonnegativeConeT(m)];
    let settings = DefaultSettingsBuilder::<f64>::default()
        .verbose(false)
        .build()
        .map_err(|e| format!("clarabel settings: {e:?}"))?;
    let mut solver = DefaultSolver::<f64>::new(&pc, &q, &a, &b, &cones, settings)
        .map_err(|e| format!("clarabel: {e:?}"))?;
    solver.solve();
    let st = solver.solution.status;
    if !matches!(st, SolverStatus::Solved | SolverStatus::AlmostSolved) {
        return Err(format!("clarabel status {st:?}"));
    }
    Ok((
        solver.solution.x.clone(),
        format!("{st:?}"),
        solver.solution.iterations,
        solver.solution.solve_time,
    ))
}

/// A probit fit of an exceedance curve.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ProbitFit {
    /// The fit.
    pub fit: Fit,
    /// σ_ref of u = ln(σ/σ_ref) [m] (written in mm, as `sigma_ref_mm`).
    #[serde(rename = "sigma_ref_mm", with = "crate::units::mm")]
    pub sigma_ref: f64,
}

impl ProbitFit {
    /// Fitted probability at σ [m] (0 at σ = 0).
    pub fn p(&self, sigma: f64) -> f64 {
        if sigma <= 0.0 {
            return 0.0;
        }
        let u = (sigma / self.sigma_ref).ln();
        let c = &self.fit.coefficients;
        phi(c[0] + c[1] * u + c[2] * u * u)
    }

    /// Smallest σ [m] in (0, `hi`] at which the fitted probability reaches `p` (bisection on
    /// the monotone fit over the data range), None if it does not.
    pub fn sigma_at(&self, p: f64, hi: f64) -> Option<f64> {
        if self.p(hi) < p {
            return None;
        }
        let (mut a, mut b) = (hi * 1e-3, hi);
        if self.p(a) >= p {
            return Some(a);
        }
        while b - a > 1e-9 * hi {
            let m = 0.5 * (a + b);
            if self.p(m) >= p {
                b = m;
            } else {
                a = m;
            }
        }
        Some(b)
    }
}

/// Fits Φ⁻¹(P) = a + b·u + c·u², u = ln(σ/σ_ref), to the empirical exceedance k_j/n at σ_j, over
/// the points with 0 < k_j < n (the probit of 0 or 1 is infinite), non-decreasing at every σ_j > 0
/// of the grid (also where no sample fails, so the model-based part stays monotone). Needs at
/// least 3 data points.
pub fn fit_probit(
    sigma: &[f64],
    k: &[u64],
    n: u64,
    sigma_ref: f64,
    top: f64,
) -> Result<ProbitFit, String> {
    let nf = n as f64;
    let mut rows = Vec::new();
    let (mut y, mut w) = (Vec::new(), Vec::new());
    for (&s, &kk) in sigma.iter().zip(k) {
        if kk == 0 || kk >= n || s <= 0.0 {
            continue;
        }
        let ph = kk as f64 / nf;
        let yy = inv_phi(ph);
        // var(Φ⁻¹(p̂)) ≈ p(1−p) / (n φ(y)²)
        let dens = (-0.5 * yy * yy).exp() / (2.0 * std::f64::consts::PI).sqrt();
        let u = (s / sigma_ref).ln();
        rows.push(vec![1.0, u, u * u]);
        y.push(yy);
        w.push(nf * dens * dens / (ph * (1.0 - ph)));
    }
    if rows.len() < 3 {
        return Err(format!(
            "{} σ values with 0 < failures < samples: too few for a probit fit",
            rows.len()
        ));
    }
    // d/du (a + b u + c u²) = b + 2 c u ≥ 0 at every fitted σ and at `top`, and c ≤ 0: the
    // derivative then falls with u, so it is ≥ 0 for every σ up to `top`, down to σ → 0
    let d: Vec<Vec<f64>> = sigma
        .iter()
        .chain(std::iter::once(&top))
        .filter(|&&s| s > 0.0)
        .map(|&s| vec![0.0, 1.0, 2.0 * (s / sigma_ref).ln()])
        .chain(std::iter::once(vec![0.0, 0.0, -1.0]))
        .collect();
    let (beta, status, iterations, solve_time_s) = constrained_lsq(&rows, &y, &w, &d)?;
    let rms = (rows
        .iter()
        .zip(&y)
        .map(|(r, yy)| (r[0] * beta[0] + r[1] * beta[1] + r[2] * beta[2] - yy).powi(2))
        .sum::<f64>()
        / rows.len() as f64)
        .sqrt();
    Ok(ProbitFit {
        fit: Fit {
            model: "probit(P) = a + b·u + c·u², u = ln(σ/σ_ref), c ≤ 0, non-decreasing for σ up to the grid's top (c = 0: a lognormal law)".into(),
            coefficients: beta,
            rms_residual: rms,
            points: rows.len(),
            status,
            iterations,
            solve_time_s,
        },
        sigma_ref,
    })
}

/// A quadratic fit of a window-std quantile through the nominal std.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct QuantileFit {
    /// The fit; coefficients (s₀ [N], c₁ [N/m], c₂ [N/m²]), written per mm (N, N/mm, N/mm²)
    /// like every σ of the result files.
    #[serde(with = "per_mm")]
    pub fit: Fit,
}

/// A quadratic in σ [m] written and read as one in σ [mm]: coefficient k × 1e-3ᵏ.
mod per_mm {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    use super::Fit;
    use crate::units::unscaled;

    const FACTORS: [f64; 3] = [1.0, 1e-3, 1e-6];

    /// Writes `f` with its coefficients per mm.
    pub fn serialize<S: Serializer>(f: &Fit, s: S) -> Result<S::Ok, S::Error> {
        let mut f = f.clone();
        for (c, k) in f.coefficients.iter_mut().zip(FACTORS) {
            *c *= k;
        }
        f.serialize(s)
    }

    /// Reads coefficients per mm as per m.
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Fit, D::Error> {
        let mut f = Fit::deserialize(d)?;
        for (c, k) in f.coefficients.iter_mut().zip(FACTORS) {
            *c = unscaled(*c, k);
        }
        Ok(f)
    }
}

impl QuantileFit {
    /// Fitted quantile [N] at σ [m].
    pub fn at(&self, sigma: f64) -> f64 {
        let c = &self.fit.coefficients;
        c[0] + c[1] * sigma + c[2] * sigma * sigma
    }
}

/// Fits s(σ) = s₀ + c₁σ + c₂σ² with s₀ the nominal std, non-decreasing at every data σ, to
/// quantile values `q` [N] at `sigma` [m] (unweighted). Needs at least 2 points with σ > 0.
pub fn fit_quantile(sigma: &[f64], q: &[f64], nominal: f64) -> Result<QuantileFit, String> {
    let pts: Vec<(f64, f64)> = sigma
        .iter()
        .zip(q)
        .filter(|(s, v)| **s > 0.0 && v.is_finite())
        .map(|(s, v)| (*s, *v))
        .collect();
    if pts.len() < 2 {
        return Err(format!("{} finite quantile points: too few", pts.len()));
    }
    let scale = pts.iter().map(|p| p.0).fold(0.0, f64::max);
    // unknowns c₁·scale, c₂·scale² (well scaled); data y = q − s₀
    let rows: Vec<Vec<f64>> = pts
        .iter()
        .map(|&(s, _)| vec![s / scale, (s / scale).powi(2)])
        .collect();
    let y: Vec<f64> = pts.iter().map(|&(_, v)| v - nominal).collect();
    let w = vec![1.0; pts.len()];
    let d: Vec<Vec<f64>> = pts
        .iter()
        .map(|&(s, _)| vec![1.0, 2.0 * s / scale])
        .chain(std::iter::once(vec![1.0, 0.0]))
        .collect();
    let (beta, status, iterations, solve_time_s) = constrained_lsq(&rows, &y, &w, &d)?;
    let c = vec![nominal, beta[0] / scale, beta[1] / (scale * scale)];
    let rms = (pts
        .iter()
        .map(|&(s, v)| (c[0] + c[1] * s + c[2] * s * s - v).powi(2))
        .sum::<f64>()
        / pts.len() as f64)
        .sqrt();
    Ok(QuantileFit {
        fit: Fit {
            model: "s(σ) = s0 + c1·σ + c2·σ², σ in mm, s0 = nominal std, non-decreasing".into(),
            coefficients: c,
            rms_residual: rms,
            points: pts.len(),
            status,
            iterations,
            solve_time_s,
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn probit_fit_recovers_a_lognormal_threshold_law() {
        // P(σ) = Φ(2 + 3 ln(σ/0.01)) sampled exactly with n = 10⁶ (k rounded)
        let n = 1_000_000u64;
        let sig: Vec<f64> = (1..=20).map(|j| 0.004 + 0.0004 * j as f64).collect();
        let k: Vec<u64> = sig
            .iter()
            .map(|&s| (phi(2.0 + 3.0 * (s / 0.01f64).ln()) * n as f64).round() as u64)
            .collect();
        let f = fit_probit(&sig, &k, n, 0.01, 0.05).unwrap();
        let c = &f.fit.coefficients;
        assert!(
            (c[0] - 2.0).abs() < 1e-3 && (c[1] - 3.0).abs() < 1e-2 && c[2].abs() < 1e-2,
            "{c:?}"
        );
        let s = f.sigma_at(0.5, 0.012).unwrap();
        assert!((s - 0.01 * (-2.0f64 / 3.0).exp()).abs() < 1e-6, "{s}");
    }

    #[test]
    fn monotone_constraint_binds_on_decreasing_data() {
        // decreasing data: the best non-decreasing quadratic through s0 is flat
        let sig = [0.001, 0.002, 0.003, 0.004];
        let q = [4.0, 3.9, 3.8, 3.7];
        let f = fit_quantile(&sig, &q, 4.0).unwrap();
        for &s in &sig {
            assert!(f.at(s) >= 4.0 - 1e-6, "{}", f.at(s));
        }
        // increasing exact quadratic is recovered
        let q2: Vec<f64> = sig.iter().map(|s| 4.0 + 100.0 * s + 2e5 * s * s).collect();
        let g = fit_quantile(&sig, &q2, 4.0).unwrap();
        assert!(
            (g.fit.coefficients[1] - 100.0).abs() < 1e-2
                && (g.fit.coefficients[2] - 2e5).abs() < 10.0
        );
    }
}
