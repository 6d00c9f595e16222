//! The two-model multi-fidelity Monte Carlo estimator (the control-variate form of
//! Peherstorfer, Willcox & Gunzburger, SIAM Review 60 (2018), §3.2): N samples of a cheap
//! low-fidelity output x, the first n of them also of the high-fidelity output y, and
//!
//!   ŷ = ȳ_n + α·(x̄_N − x̄_n),
//!
//! unbiased for E[y] for every fixed α. With f = n/N and the N − n unpaired samples independent
//! of the paired ones, ŷ = mean_n(y − α(1 − f)x) + α(1 − f)·mean_{N−n}(x), so
//!
//!   Var ŷ = Var(y − α(1 − f)x)/n + α²(1 − f)²·Var(x)/(N − n),
//!
//! which the estimate's standard error takes with sample (co)variances. The optimal α is
//! ρ·σ_y/σ_x = Cov(x, y)/Var(x) (`Alpha::Optimal`, for continuous outputs); for the indicator
//! of an event the low-fidelity indicator estimates the same event and α = 1 (`Alpha::Unit`,
//! the difference estimator) keeps it unbiased without an α estimated from a handful of
//! events. Pure.

/// How α is chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Alpha {
    /// Cov(x, y)/Var(x) over the pairs (0 when x does not vary there).
    Optimal,
    /// 1: the difference estimator.
    Unit,
}

/// One multi-fidelity estimate.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CvEstimate {
    /// ŷ.
    pub estimate: f64,
    /// Its standard error.
    pub se: f64,
    /// α used.
    pub alpha: f64,
    /// Correlation of x and y over the pairs (0 when either is constant there).
    pub rho: f64,
    /// Samples of the direct (high-fidelity) output alone that would give the same standard
    /// error: Var(y)/se² (n when se is 0 or y does not vary over the pairs).
    pub direct_equivalent: f64,
    /// Plain direct mean ȳ_n, for comparison.
    pub direct_mean: f64,
    /// Low-fidelity mean over all N samples.
    pub low_mean: f64,
}

impl CvEstimate {
    /// How many times fewer direct simulations the estimate needs than plain direct Monte
    /// Carlo of the same standard error: `direct_equivalent / n`.
    pub fn variance_reduction(&self, n: usize) -> f64 {
        self.direct_equivalent / n as f64
    }
}

/// Sums of a paired sample (counts suffice for indicators).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PairSums {
    /// Pairs n.
    pub n: f64,
    /// Σy, Σx, Σy², Σx², Σxy over the pairs.
    pub y: f64,
    /// Σx over the pairs.
    pub x: f64,
    /// Σy² over the pairs.
    pub yy: f64,
    /// Σx² over the pairs.
    pub xx: f64,
    /// Σxy over the pairs.
    pub xy: f64,
}

impl PairSums {
    /// The sums of pairs (y, x).
    pub fn of(y: &[f64], x: &[f64]) -> Self {
        let mut s = Self::default();
        for (&a, &b) in y.iter().zip(x) {
            s.add(a, b);
        }
        s
    }

    /// Adds one pair.
    pub fn add(&mut self, y: f64, x: f64) {
        self.n += 1.0;
        self.y += y;
        self.x += x;
        self.yy += y * y;
        self.xx += x * x;
        self.xy += x * y;
    }
}

/// The estimate from the pair sums `p` (n pairs), the low-fidelity mean `x_mean` and
/// variance `x_var` over all `big_n` samples (the pairs among them).
pub fn estimate(p: &PairSums, x_mean: f64, x_var: f64, big_n: usize, alpha: Alpha) -> CvEstimate {
    let n = p.n;
    let nn = big_n as f64;
    let (my, mx) = (p.y / n, p.x / n);
    let d = (n - 1.0).max(1.0);
    let vy = ((p.yy - n * my * my) / d).max(0.0);
    let vx = ((p.xx - n * mx * mx) / d).max(0.0);
    let cxy = (p.xy - n * mx * my) / d;
    let a = match alpha {
        Alpha::Unit => 1.0,
        Alpha::Optimal if vx > 0.0 => cxy / vx,
        Alpha::Optimal => 0.0,
    };
    let rho = if vx > 0.0 && vy > 0.0 {
        cxy / (vx * vy).sqrt()
    } else {
        0.0
    };
    let g = a * (1.0 - n / nn);
    let v_pairs = (vy - 2.0 * g * cxy + g * g * vx).max(0.0) / n;
    let v_rest = if big_n as f64 > n {
        g * g * x_var / (nn - n)
    } else {
        0.0
    };
    let var = v_pairs + v_rest;
    CvEstimate {
        estimate: my + a * (x_mean - mx),
        se: var.sqrt(),
        alpha: a,
        rho,
        // with y constant over the pairs there is nothing to compare: n
        direct_equivalent: if var > 0.0 && vy > 0.0 { vy / var } else { n },
        direct_mean: my,
        low_mean: x_mean,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use rand_distr::{Distribution, StandardNormal};

    // What: the estimator on a model pair with a known mean and correlation. Setup: y = x + e,
    // x, e ~ N(0, 1) and N(0, 0.2²) independent, E[y] = 3 (x shifted by 3), ρ = 1/√1.04;
    // 400 repetitions of n = 100, N = 10 000. Goal: the mean of ŷ is 3 within 4 s.e. of the
    // repetitions, the spread of ŷ over the repetitions matches the formula's se within 15 %
    // (the sampling error of a std over 400 repetitions is 3.5 %), and the variance reduction
    // is ≈ 1/(1 − (1 − f)ρ²) = 20.2.
    #[test]
    fn control_variate_of_a_known_pair() {
        let (n, big_n, reps) = (100usize, 10_000usize, 400);
        let mut est = Vec::new();
        let mut se = Vec::new();
        let mut red = Vec::new();
        for r in 0..reps {
            let mut rng = ChaCha8Rng::seed_from_u64(7);
            rng.set_stream(r as u64);
            let x: Vec<f64> = (0..big_n)
                .map(|_| 3.0 + Distribution::<f64>::sample(&StandardNormal, &mut rng))
                .collect();
            let y: Vec<f64> = x[..n]
                .iter()
                .map(|v| v + 0.2 * Distribution::<f64>::sample(&StandardNormal, &mut rng))
                .collect();
            let xm = x.iter().sum::<f64>() / big_n as f64;
            let xv = x.iter().map(|v| (v - xm).powi(2)).sum::<f64>() / (big_n - 1) as f64;
            let e = estimate(&PairSums::of(&y, &x[..n]), xm, xv, big_n, Alpha::Optimal);
            est.push(e.estimate);
            se.push(e.se);
            red.push(e.variance_reduction(n));
        }
        let m = est.iter().sum::<f64>() / reps as f64;
        let spread = (est.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (reps - 1) as f64).sqrt();
        let se_mean = se.iter().sum::<f64>() / reps as f64;
        assert!(
            (m - 3.0).abs() < 4.0 * spread / (reps as f64).sqrt(),
            "mean {m}"
        );
        assert!(
            (spread / se_mean - 1.0).abs() < 0.15,
            "spread {spread}, se {se_mean}"
        );
        let r = red.iter().sum::<f64>() / reps as f64;
        let want = 1.0 / (1.0 - 0.99 / 1.04);
        assert!((r / want - 1.0).abs() < 0.15, "reduction {r}, want {want}");
    }

    // What: the difference estimator of an event that both models see alike. Setup: 50 pairs
    // that agree (5 events), N = 1000 with 100 events. Goal: ŷ is the low-fidelity rate 0.1
    // exactly and its se is the low-fidelity part alone.
    #[test]
    fn agreeing_indicators_give_the_low_fidelity_rate() {
        let y: Vec<f64> = (0..50).map(|i| f64::from(i % 10 == 0)).collect();
        let e = estimate(&PairSums::of(&y, &y), 0.1, 0.1 * 0.9, 1000, Alpha::Unit);
        assert!((e.estimate - 0.1).abs() < 1e-15);
        let g: f64 = 1.0 - 50.0 / 1000.0;
        let vy = (5.0 - 50.0 * 0.01) / 49.0;
        let want = ((1.0 - g) * (1.0 - g) * vy / 50.0 + g * g * 0.09 / 950.0).sqrt();
        assert!((e.se - want).abs() < 1e-12, "{} {want}", e.se);
    }
}
