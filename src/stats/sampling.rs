//! Seeded sampling: one master seed, one independent ChaCha stream per sample, so sample i
//! draws the same standardised vector z whatever the thread count or order of work.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution as _, StandardNormal};

use crate::study::Distribution;

/// Draws the standardised offsets z (length `n`) of sample `sample` from stream (seed, sample).
/// Offsets are then δ = σ z. `trunc` is the truncation bound / half-width in units of σ.
pub fn standard_draws(
    seed: u64,
    sample: u64,
    n: usize,
    dist: Distribution,
    trunc: f64,
) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(sample);
    (0..n)
        .map(|_| match dist {
            Distribution::Normal => StandardNormal.sample(&mut rng),
            Distribution::TruncatedNormal => loop {
                let z: f64 = StandardNormal.sample(&mut rng);
                if z.abs() <= trunc {
                    break z;
                }
            },
            Distribution::Uniform => rand_distr::Uniform::new_inclusive(-trunc, trunc)
                .expect("trunc > 0")
                .sample(&mut rng),
        })
        .collect()
}

/// Population standard deviation of the standardised draws z of `dist` with truncation bound /
/// half-width `trunc` (analytic): the offsets δ = σ z have standard deviation σ times this.
/// `normal`: 1; `truncated-normal` at ±T: √(1 − 2Tφ(T)/(2Φ(T) − 1)) (φ the normal density),
/// 0.98658 at T = 3; `uniform` on ±T: T/√3, 1.7321 at T = 3.
pub fn draw_std(dist: Distribution, trunc: f64) -> f64 {
    match dist {
        Distribution::Normal => 1.0,
        Distribution::TruncatedNormal => {
            let density = (-0.5 * trunc * trunc).exp() / (2.0 * std::f64::consts::PI).sqrt();
            let inside = 1.0 - crate::stats::normal::two_sided_tail(trunc);
            (1.0 - 2.0 * trunc * density / inside).sqrt()
        }
        Distribution::Uniform => trunc / 3f64.sqrt(),
    }
}

/// Offsets [m] of every support for draws `z` of the free supports and σ [m]: the two end
/// supports get 0.
pub fn offsets(z: &[f64], sigma: f64) -> Vec<f64> {
    let mut d = Vec::with_capacity(z.len() + 2);
    d.push(0.0);
    d.extend(z.iter().map(|v| v * sigma));
    d.push(0.0);
    d
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streams_are_reproducible_and_distinct() {
        let a = standard_draws(7, 3, 48, Distribution::Normal, 3.0);
        let b = standard_draws(7, 3, 48, Distribution::Normal, 3.0);
        let c = standard_draws(7, 4, 48, Distribution::Normal, 3.0);
        assert_eq!(a, b);
        assert_ne!(a, c);
    }

    #[test]
    fn normal_moments_and_bounds() {
        // 48 × 2000 draws: the mean's standard error is 1/√96000 ≈ 0.0032, so ±0.015 is 4.6 SE;
        // the variance's is √(2/96000) ≈ 0.0046, so ±0.02 is 4.4 SE.
        let z: Vec<f64> = (0..2000)
            .flat_map(|i| standard_draws(11, i, 48, Distribution::Normal, 3.0))
            .collect();
        let n = z.len() as f64;
        let m = z.iter().sum::<f64>() / n;
        let v = z.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / n;
        assert!(m.abs() < 0.015, "mean {m}");
        assert!((v - 1.0).abs() < 0.02, "variance {v}");
        let t = standard_draws(11, 0, 5000, Distribution::TruncatedNormal, 1.5);
        assert!(t.iter().all(|x| x.abs() <= 1.5));
        let u = standard_draws(11, 0, 5000, Distribution::Uniform, 2.0);
        assert!(u.iter().all(|x| x.abs() <= 2.0));
        assert!(u.iter().any(|x| *x > 1.9) && u.iter().any(|x| *x < -1.9));
    }

    #[test]
    fn draw_std_is_the_std_of_the_draws() {
        // closed forms (scipy.stats.truncnorm(-3, 3).std() = 0.98657839…)
        assert_eq!(draw_std(Distribution::Normal, 3.0), 1.0);
        let t3 = draw_std(Distribution::TruncatedNormal, 3.0);
        assert!((t3 - 0.986_578_39).abs() < 1e-8, "{t3}");
        assert!((draw_std(Distribution::Uniform, 3.0) - 3f64.sqrt()).abs() < 1e-15);
        // and the sampler: 200 000 draws each, the std's standard error is below 0.004
        for (dist, t) in [
            (Distribution::Normal, 3.0),
            (Distribution::TruncatedNormal, 3.0),
            (Distribution::TruncatedNormal, 1.0),
            (Distribution::Uniform, 3.0),
            (Distribution::Uniform, 0.5),
        ] {
            let z: Vec<f64> = (0..4000)
                .flat_map(|i| standard_draws(5, i, 50, dist, t))
                .collect();
            let n = z.len() as f64;
            let m = z.iter().sum::<f64>() / n;
            let sd = (z.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / n).sqrt();
            let want = draw_std(dist, t);
            assert!(
                (sd / want - 1.0).abs() < 0.01,
                "{dist:?} {t}: {sd} vs {want}"
            );
        }
    }

    #[test]
    fn end_supports_get_no_offset() {
        let d = offsets(&[1.0, -2.0], 0.001);
        assert_eq!(d, vec![0.0, 0.001, -0.002, 0.0]);
    }
}
