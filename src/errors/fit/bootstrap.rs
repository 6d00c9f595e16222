//! The parametric bootstrap: replicate b draws as many surveys as were given from the fitted
//! model (stream b of the master seed, rounded to the resolution as a survey is) and refits
//! them the same way; the 2.5 % and 97.5 % quantiles of the refits are the 95 % intervals.
//! Replicates run in parallel (rayon) and are collected in order, so the result is the same
//! for any thread count.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution as _, StandardNormal};
use rayon::prelude::*;

use super::{FitSettings, Interval, Params, estimate};

/// `count` surveys (interior offsets [m] at positions `x` [m]) drawn from `truth`,
/// d = σ·z + σ_l·L z′ with L Lᵀ = C(ℓ) (the closed-form factor of `crate::errors`), each
/// rounded to a multiple of `resolution_m`, from stream `stream` of `seed`.
pub fn synthetic_surveys(
    x: &[f64],
    truth: &Params,
    resolution_m: f64,
    seed: u64,
    stream: u64,
    count: usize,
) -> Vec<Vec<f64>> {
    let n = x.len();
    let l = super::super::exponential::factor(x, truth.correlation_length_m);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(stream);
    (0..count)
        .map(|_| {
            let z: Vec<f64> = (0..2 * n)
                .map(|_| StandardNormal.sample(&mut rng))
                .collect();
            (0..n)
                .map(|i| {
                    let long: f64 = (0..=i).map(|j| l[i * n + j] * z[n + j]).sum();
                    let d = truth.sigma_m * z[i] + truth.long_wave_sigma_m * long;
                    (d / resolution_m).round() * resolution_m
                })
                .collect()
        })
        .collect()
}

/// The refits of `s.bootstrap` replicates of `sections` surveys drawn from `est`, in order.
pub(crate) fn replicates(x: &[f64], est: &Params, sections: usize, s: &FitSettings) -> Vec<Params> {
    (0..s.bootstrap as u64)
        .into_par_iter()
        .map(|b| {
            let d = synthetic_surveys(x, est, s.resolution_m, s.seed, b, sections);
            estimate(x, &d, s.resolution_m).0
        })
        .collect()
}

/// The `p` quantile of sorted `v` (linear between order statistics, type 7).
fn quantile(v: &[f64], p: f64) -> f64 {
    let h = (v.len() - 1) as f64 * p;
    let (i, f) = (h.floor() as usize, h - h.floor());
    if i + 1 < v.len() {
        v[i] + f * (v[i + 1] - v[i])
    } else {
        v[i]
    }
}

/// Log-basic intervals: exp(2 ln θ̂ − ln q_hi), exp(2 ln θ̂ − ln q_lo) of percentile `iv`.
pub fn log_basic(est: f64, iv: Interval) -> Interval {
    [est * est / iv[1], est * est / iv[0]]
}

/// The 95 % percentile intervals of σ, σ_l, ℓ and √(σ² + σ_l²) over `reps`.
pub(crate) fn intervals(reps: &[Params]) -> [Interval; 4] {
    let of = |f: &dyn Fn(&Params) -> f64| {
        let mut v: Vec<f64> = reps.iter().map(f).collect();
        v.sort_by(f64::total_cmp);
        [quantile(&v, 0.025), quantile(&v, 0.975)]
    };
    [
        of(&|p| p.sigma_m),
        of(&|p| p.long_wave_sigma_m),
        of(&|p| p.correlation_length_m),
        of(&|p| p.absolute_std_m()),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    // What: the type-7 quantile on 0..=10. Goal: the interpolated order statistics.
    #[test]
    fn quantile_interpolates_order_statistics() {
        let v: Vec<f64> = (0..=10).map(f64::from).collect();
        assert_eq!(quantile(&v, 0.0), 0.0);
        assert_eq!(quantile(&v, 1.0), 10.0);
        assert!((quantile(&v, 0.025) - 0.25).abs() < 1e-12);
        assert!((quantile(&v, 0.975) - 9.75).abs() < 1e-12);
    }
}
