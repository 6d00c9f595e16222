//! Source: issue 22, verification "errors-fit recovers known parameters from synthetic surveys
//! within its intervals (coverage over repeated synthetic sets near 95 %)".
//! Setup: sets of synthetic surveys drawn from known (σ, σ_l, ℓ), rounded to 1 mm, each fitted
//! with its parametric-bootstrap intervals.
//! Goal: every interval of one paper-like set holds the truth, and over repeated sets each
//! parameter's interval holds the truth in about 95 % of them.

use std::time::Instant;

use ocrtol::errors::fit::{FitSettings, Params, SurveyFit, fit_surveys, synthetic_surveys};

use super::{RESOLUTION_M, TRUTH, paper_interior_x};

/// Fits set `k` of `surveys` synthetic surveys at positions `x` with `bootstrap` replicates.
fn fit_set(x: &[f64], surveys: usize, k: u64, bootstrap: usize) -> SurveyFit {
    let d = synthetic_surveys(x, &TRUTH, RESOLUTION_M, 1000 + k, 0, surveys);
    let s = FitSettings {
        resolution_m: RESOLUTION_M,
        bootstrap,
        resampled: 5,
        seed: 2000 + k,
    };
    fit_surveys(x, &d, &s).unwrap()
}

/// Whether each of σ, σ_l, ℓ's intervals holds the truth.
fn covered(f: &SurveyFit) -> [bool; 3] {
    let t = &TRUTH;
    let inside = |iv: [f64; 2], v: f64| iv[0] <= v && v <= iv[1];
    [
        inside(f.sigma_interval_m, t.sigma_m),
        inside(f.long_wave_interval_m, t.long_wave_sigma_m),
        inside(f.length_interval_m, t.correlation_length_m),
    ]
}

/// Coverage counts of σ, σ_l, ℓ over `sets` sets.
fn coverage(x: &[f64], surveys: usize, sets: u64, bootstrap: usize) -> [usize; 3] {
    let mut c = [0; 3];
    for k in 0..sets {
        let f = fit_set(x, surveys, k, bootstrap);
        for (n, hit) in c.iter_mut().zip(covered(&f)) {
            *n += usize::from(hit);
        }
    }
    c
}

/// Interior positions of the cheap sets: the first 20 interior supports of the paper section
/// (the 1-3-5 m end spans, then 8 m spans: 148 m).
fn short_x() -> Vec<f64> {
    paper_interior_x()[..20].to_vec()
}

// What: the bundled paper-scale set (studies/surveys/: 8 surveys of the 48 interior supports,
// drawn once with seed 22, not chosen among seeds), 100 replicates.
// Goal: each of σ, σ_l, ℓ and √(σ² + σ_l²) lies within its 95 % interval, the estimate within
// it, and no interval is uninformative (each narrower than the truth itself on either side:
// hi/lo below 3 for the stds, below 6 for ℓ; the run gave 1.7, 1.5 and 2.5, see
// docs/verification.md). A single set misses a true value with 5 % chance per parameter (set 0
// of the coverage seeds misses σ: 3.12 mm in [1.14, 3.99]); the coverage tests judge the rate.
#[test]
fn paper_set_recovers_the_truth_within_its_intervals() {
    let t = Instant::now();
    let x = paper_interior_x();
    let d = synthetic_surveys(&x, &TRUTH, RESOLUTION_M, super::bundled::SEED, 0, 8);
    let s = FitSettings {
        resolution_m: RESOLUTION_M,
        bootstrap: 100,
        resampled: 5,
        seed: 20_240_611,
    };
    let f = fit_surveys(&x, &d, &s).unwrap();
    let e = &f.estimate;
    let all = [
        ("σ", f.sigma_interval_m, e.sigma_m, TRUTH.sigma_m, 3.0),
        (
            "σ_l",
            f.long_wave_interval_m,
            e.long_wave_sigma_m,
            TRUTH.long_wave_sigma_m,
            3.0,
        ),
        (
            "ℓ",
            f.length_interval_m,
            e.correlation_length_m,
            TRUTH.correlation_length_m,
            6.0,
        ),
        (
            "abs",
            f.absolute_interval_m,
            e.absolute_std_m(),
            TRUTH.absolute_std_m(),
            3.0,
        ),
    ];
    for (name, iv, est, truth, ratio) in all {
        assert!(
            iv[0] <= truth && truth <= iv[1],
            "{name}: truth {truth} outside {iv:?}"
        );
        assert!(
            iv[0] <= est && est <= iv[1],
            "{name}: estimate {est} outside {iv:?}"
        );
        assert!(iv[1] / iv[0] < ratio, "{name}: {iv:?} wider than ×{ratio}");
    }
    // the whitened residuals of the true model are standard normal: 384 points lie on the
    // normal quantiles with correlation > 0.99 (the 1 % point of the Q–Q correlation for
    // n = 384 is ≈ 0.993 by Filliben's table extrapolated) and within 1.0 everywhere
    assert!(
        f.qq.correlation > 0.99,
        "Q–Q correlation {}",
        f.qq.correlation
    );
    assert!(
        f.qq.max_deviation < 1.0,
        "Q–Q deviation {}",
        f.qq.max_deviation
    );
    eprintln!("paper set: {} in {:.1?}", show(e), t.elapsed());
}

// What: coverage of the 95 % intervals over 40 synthetic sets (8 surveys of 20 interior
// supports each, 40 replicates), the CI version (a few seconds). Goal: each parameter's
// interval holds the truth in at least 33 of 40 sets. At the nominal 95 % the count is
// Binomial(40, 0.95): mean 38, sd 1.4, P(count ≤ 32) = 0.07 % per parameter; a true coverage of
// 80 % fails with probability 0.56, 75 % with 0.82 (this cheap version catches gross
// undercoverage; the paper-scale version below is the sharp one). 40 replicates put Monte Carlo noise on the interval
// ends (lowering coverage slightly), which this bound leaves room for.
#[test]
fn coverage_is_near_95_percent_over_repeated_sets() {
    let t = Instant::now();
    let c = coverage(&short_x(), 8, 40, 40);
    eprintln!(
        "coverage of σ, σ_l, ℓ over 40 sets: {c:?} in {:.1?}",
        t.elapsed()
    );
    for (name, n) in ["σ", "σ_l", "ℓ"].iter().zip(c) {
        assert!(n >= 33, "{name}: {n} of 40 intervals hold the truth");
    }
}

// What: the paper-scale coverage (`scripts/validate`): 200 sets of 8 surveys of the paper
// section, 200 replicates each (about 8 min on 2 cores). Goal: each count within
// Binomial(200, 0.95)'s central 99.9 % range [178, 199] (P(≤ 177) ≈ 0.02 %,
// P(200) = 0.95^200 ≈ 3.5e-5): both too narrow and too wide intervals fail.
#[test]
#[ignore]
fn paper_scale_coverage_is_near_95_percent() {
    let c = coverage(&paper_interior_x(), 8, 200, 200);
    eprintln!("paper-scale coverage of σ, σ_l, ℓ over 200 sets: {c:?}");
    for (name, n) in ["σ", "σ_l", "ℓ"].iter().zip(c) {
        assert!(
            (178..=199).contains(&n),
            "{name}: {n} of 200 intervals hold the truth"
        );
    }
}

fn show(p: &Params) -> String {
    format!(
        "σ {:.2} mm, σ_l {:.2} mm, ℓ {:.1} m",
        p.sigma_m * 1e3,
        p.long_wave_sigma_m * 1e3,
        p.correlation_length_m
    )
}
