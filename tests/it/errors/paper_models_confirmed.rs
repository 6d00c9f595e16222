//! Source: issue 22, done-when: "the paper section with correlation = "exponential", ℓ = 16 m,
//! and with [errors.long_wave] sigma_ratio = 3, correlation_length_m = 50 give σ* that an
//! independent computation on the same model confirms".
//! Setup: the paper study with each model; the CI version takes 600 samples, the paper-scale one
//! (`scripts/validate`) the study's 10 000. The confirmation builds the offsets itself: C_ij =
//! exp(−|xᵢ − xⱼ|/ℓ) at the interior support positions, its Cholesky factor by faer (not the
//! tool's closed form), and w = L z (correlated) or w = z + r·L z′ (long-wave) from the same
//! standard normal streams (seed, i); the samples are then evaluated by the surrogate (exact while
//! in contact, direct simulation after a loss), and a few per-sample thresholds by direct
//! simulation alone.
//! Goal: (a) at σ*·(1 − 1e-6) every limit's one-sided 95 % Clopper–Pearson bound is within its
//! admissible probability, at σ*·(1 + 1e-6) one is not (σ* is the exact step of these samples);
//! (b) for the first 5 samples with a finite exact threshold of each criterion, direct nonlinear
//! simulations at 0.99·σᵢ and 1.01·σᵢ pass and fail that criterion.

use faer::prelude::*;
use ocrtol::sim::Simulator;
use ocrtol::stats::sampling::standard_draws;
use ocrtol::stats::summary::upper_bound_one_sided;
use ocrtol::study::{Correlation, Distribution, LongWaveSettings, Study};
use ocrtol::surrogate::AffineSurrogate;
use ocrtol::tolerance::{Criteria, ThresholdMethod};

use crate::common::{PAPER_STUDY, design_of};

#[test]
fn exponential_and_long_wave_sigma_star_confirmed() {
    check(600);
}

#[test]
#[ignore = "paper scale (10 000 samples per model, about 30 s): scripts/validate"]
fn exponential_and_long_wave_sigma_star_confirmed_paper_scale() {
    check(10_000);
}

/// The two models of the done-when: (ℓ of the correlated part, long-wave ratio r or none).
fn check(samples: usize) {
    let base = Study::from_toml(&std::fs::read_to_string(PAPER_STUDY).unwrap()).unwrap();
    let mut exp16 = base.clone();
    exp16.errors.correlation = Correlation::Exponential;
    exp16.errors.correlation_length_m = Some(16.0);
    let mut long = base.clone();
    long.errors.long_wave = Some(LongWaveSettings {
        sigma_ratio: 3.0,
        correlation_length_m: 50.0,
        frontier_ratios: vec![0.0],
    });
    for (name, mut s, ell, r) in [
        ("exponential ℓ = 16 m", exp16, 16.0, None),
        ("long-wave r = 3, ℓ = 50 m", long, 50.0, Some(3.0)),
    ] {
        s.errors.samples = samples;
        s.validate().unwrap();
        confirm(name, &s, ell, r);
    }
}

/// Confirms the engine's σ* of `study` with offsets built here (correlation length `ell`,
/// long-wave ratio `r`).
fn confirm(name: &str, study: &Study, ell: f64, r: Option<f64>) {
    let d = design_of(study);
    let sim = Simulator::new(&study.model()).unwrap();
    let sur = AffineSurrogate::build(&sim);
    let x: Vec<f64> = sur
        .free_indices()
        .iter()
        .map(|&k| sim.rail.section.support_x[k])
        .collect();
    let n = x.len();
    let c = Mat::<f64>::from_fn(n, n, |i, j| (-(x[i] - x[j]).abs() / ell).exp());
    let llt = c.llt(faer::Side::Lower).expect("C is positive definite");
    let l = llt.L();
    let e = &study.errors;
    let m = if r.is_some() { 2 * n } else { n };
    let unit = |i: usize| -> Vec<f64> {
        let z = standard_draws(e.seed, i as u64, m, Distribution::Normal, 3.0);
        (0..n)
            .map(|p| match r {
                None => (0..=p).map(|q| l[(p, q)] * z[q]).sum(),
                Some(r) => z[p] + r * (0..=p).map(|q| l[(p, q)] * z[n + q]).sum::<f64>(),
            })
            .collect()
    };
    let ws: Vec<Vec<f64>> = (0..e.samples).map(unit).collect();
    let criteria = Criteria::new(&study.limits);
    let counts = |sigma: f64| -> Vec<u64> {
        let ds: Vec<Vec<f64>> = ws
            .iter()
            .map(|w| w.iter().map(|v| v * sigma).collect())
            .collect();
        let res = sur.evaluate_batch(&ds);
        criteria.failing(res.iter().map(|s| &s.indicators))
    };
    let ok = |k: &[u64]| {
        k.iter().zip(&criteria.list).all(|(&k, &(_, p))| {
            upper_bound_one_sided(k, e.samples as u64, criteria.confidence) <= p
        })
    };
    let (below, above) = (
        counts(d.sigma_star * (1.0 - 1e-6)),
        counts(d.sigma_star * (1.0 + 1e-6)),
    );
    eprintln!(
        "{name}: σ* {:.4} mm ({}); failing just below {below:?}, just above {above:?}",
        d.sigma_star * 1e3,
        d.active_limit
    );
    assert!(ok(&below), "{name}: a limit is violated just below σ*");
    assert!(!ok(&above), "{name}: every limit still holds just above σ*");
    let thr = d.thresholds.as_ref().expect("exact method");
    for (ci, &(crit, _)) in criteria.list.iter().enumerate() {
        let mut checked = 0;
        for (i, t) in thr.samples.iter().enumerate() {
            let si = t.sigma[ci];
            if t.method != ThresholdMethod::Exact || !si.is_finite() || 1.01 * si >= t.affine_until
            {
                continue;
            }
            let run = |f: f64| sur.direct(&ws[i].iter().map(|v| v * f * si).collect::<Vec<_>>());
            assert!(
                !criteria.fails(crit, &run(0.99)) && criteria.fails(crit, &run(1.01)),
                "{name}, sample {i}, {}: σᵢ = {:.4} mm",
                crit.name(),
                si * 1e3
            );
            checked += 1;
            if checked == 5 {
                break;
            }
        }
        assert_eq!(checked, 5, "{name}, {}", crit.name());
    }
}
