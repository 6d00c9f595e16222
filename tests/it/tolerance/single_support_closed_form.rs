//! Source: issue 7, "analytic case": with one support carrying the error, δ = σ·z with z a
//! scalar standard normal, and the force affine in δ while in contact, a section loses contact in
//! the window exactly when z ≥ A/σ or z ≤ −B/σ, where ±A, ∓B are the offsets of that support at
//! which the head first loses contact in the window. So P(loss | σ) = Φ(−A/σ) + Φ(−B/σ) in
//! closed form, and the σ at which it equals p_loss_max is the exact answer.
//! Setup: two 8 m spans (supports at 0, 8, 16 m; the middle one free), window 4–12 m, start at
//! x = 0, otherwise docs/model.md defaults; A and B found by bisection of the *direct* nonlinear model
//! over the offset (independent of the surrogate); p_loss_max = 0.05 at 95 % confidence; 4 000
//! samples. The head here loses contact outside the window (near the ends) before it does in
//! the window for every sample. With the limits judging the raw force a touch after the window
//! lies in the window's future, so the samples touching there first keep exact (affine)
//! thresholds (1 939 of them); with the filtered force judged such a touch moves the window
//! indicators, and the thresholds are resolved by direct simulation (3 632 samples). Both run.
//! Goal: ten thresholds of the expected method (exact for raw, direct for filtered) are
//! bracketed by direct runs at 0.99·σᵢ and 1.01·σᵢ;
//! the tool's σ* lies below the exact σ (it certifies an upper bound) and its true loss
//! probability P(σ*) lies within 4 standard errors √(p(1−p)/N) below p_loss_max (the one-sided
//! 95 % bound sits about 1.645 standard errors above the estimate; 4 leaves room for the sampling
//! error of the estimate itself).

use crate::common::one_free_support;
use ocrtol::progress::Silent;
use ocrtol::sim::Simulator;
use ocrtol::stats::normal::phi;
use ocrtol::study::{ErrorSettings, JudgedIndicators, LimitSettings};
use ocrtol::surrogate::AffineSurrogate;
use ocrtol::tolerance::{Criteria, Resolve, ThresholdMethod, exact_sigma_star};

#[test]
fn single_support_loss_probability_closed_form() {
    let sim = Simulator::new(&one_free_support()).unwrap();
    assert_eq!(sim.supports(), 3);
    // offset d [m] of the middle support at which the window first loses contact (direct model)
    let loses = |d: f64| {
        let t = sim.simulate_offsets(&[0.0, d, 0.0]);
        sim.indicators(&t.force).contact_loss
    };
    // ∞ when the window never loses contact in that direction (up to 2 m)
    let edge = |sign: f64| {
        let (mut a, mut b) = (0.0, 2.0);
        assert!(!loses(0.0));
        if !loses(sign * b) {
            return f64::INFINITY;
        }
        while b - a > 1e-9 {
            let m = 0.5 * (a + b);
            if loses(sign * m) { b = m } else { a = m }
        }
        b
    };
    let (a_up, b_down) = (edge(1.0), edge(-1.0));
    assert!(a_up.is_finite() || b_down.is_finite(), "no loss either way");
    let p_of = |sigma: f64| phi(-a_up / sigma) + phi(-b_down / sigma);
    let p = 0.05;
    // exact σ with P = p, by bisection of the closed form (increasing in σ)
    let (mut lo, mut hi) = (1e-6, 1.0);
    while hi - lo > 1e-12 {
        let m = 0.5 * (lo + hi);
        if p_of(m) < p { lo = m } else { hi = m }
    }
    let sigma_exact = lo;

    let sur = AffineSurrogate::build(&sim);
    let nominal = sim.indicators(&sim.simulate_offsets(&[0.0; 3]).force);
    let errors = ErrorSettings {
        samples: 4000,
        ..Default::default()
    };
    let n = errors.samples as f64;
    let se = (p * (1.0 - p) / n).sqrt();
    let model = ocrtol::errors::ErrorModel::new(&errors, &sim.rail.section).unwrap();
    for judged in [JudgedIndicators::Raw, JudgedIndicators::Filtered] {
        let criteria = Criteria::new(&LimitSettings {
            p_loss_max: p,
            indicators: judged,
            ..Default::default()
        });
        let (star, thr) = exact_sigma_star(
            &sur,
            &criteria,
            &model,
            &nominal,
            Resolve::EveryLimit,
            &Silent,
        )
        .unwrap();
        let want = match judged {
            JudgedIndicators::Raw => ThresholdMethod::Exact,
            JudgedIndicators::Filtered => ThresholdMethod::Direct,
        };
        let resolved = thr.samples.iter().filter(|s| s.method == want).count();
        let p_star = p_of(star.sigma_star);
        eprintln!(
            "{judged:?}: A = {:.3} mm, B = {:.3} mm; exact σ = {:.4} mm; tool σ* = {:.4} mm with \
             true P = {:.5} (limit {p}, standard error {se:.5}); {resolved} samples {want:?}",
            a_up * 1e3,
            b_down * 1e3,
            sigma_exact * 1e3,
            star.sigma_star * 1e3,
            p_star
        );
        assert!(star.sigma_star < sigma_exact);
        // the thresholds themselves: direct runs at 0.99·σᵢ and 1.01·σᵢ fall on either side
        // (no window loss / window loss), for the first 10 finite ones of the expected method
        let mut bracketed = 0;
        for (i, t) in thr.samples.iter().enumerate() {
            let si = t.sigma[0];
            if t.method != want || !si.is_finite() {
                continue;
            }
            let z = model.unit_offsets(i)[0];
            assert!(
                !loses(0.99 * si * z) && loses(1.01 * si * z),
                "{judged:?}, sample {i}: σᵢ = {si}"
            );
            bracketed += 1;
            if bracketed == 10 {
                break;
            }
        }
        assert_eq!(bracketed, 10, "{judged:?}");
        assert!(
            p_star > p - 4.0 * se && p_star < p,
            "{judged:?}: P(σ*) = {p_star}"
        );
    }
    rays_of_the_structured_models(&sur, &sim, &errors, p, &|s: f64| p_of(s), sigma_exact);
}

/// Issue 22: along any ray δ = σ·A·z the one free support's offset is σ·s·(a standard normal),
/// s = ‖row of A‖ (√(1 + r²) with a long-wave part of ratio r, ρ for a class of ratio ρ, 1 for an
/// exponential correlation), so P(loss | σ) = P₁(s·σ) with P₁ the closed form above and the exact
/// answer is σ_exact / s. Goal: for each ray, the tool's σ* lies below σ_exact / s and its true
/// probability P₁(s·σ*) within 4 standard errors below p_loss_max (as above, raw force).
fn rays_of_the_structured_models(
    sur: &AffineSurrogate,
    sim: &Simulator,
    errors: &ErrorSettings,
    p: f64,
    p_of: &dyn Fn(f64) -> f64,
    sigma_exact: f64,
) {
    use ocrtol::study::{ClassSettings, Correlation, LongWaveSettings};
    let long = |r: f64| LongWaveSettings {
        sigma_ratio: r,
        correlation_length_m: 50.0,
        frontier_ratios: vec![0.0],
    };
    let rays: [(&str, ErrorSettings, f64); 3] = [
        (
            "long-wave r = 2",
            ErrorSettings {
                long_wave: Some(long(2.0)),
                ..errors.clone()
            },
            5f64.sqrt(),
        ),
        (
            "class ρ = 0.5",
            ErrorSettings {
                classes: vec![ClassSettings {
                    name: "middle".into(),
                    supports: Some(vec![1]),
                    rule: None,
                    sigma_ratio: 0.5,
                }],
                ..errors.clone()
            },
            0.5,
        ),
        (
            "exponential ℓ = 16 m",
            ErrorSettings {
                correlation: Correlation::Exponential,
                correlation_length_m: Some(16.0),
                ..errors.clone()
            },
            1.0,
        ),
    ];
    let n = errors.samples as f64;
    let se = (p * (1.0 - p) / n).sqrt();
    let criteria = Criteria::new(&LimitSettings {
        p_loss_max: p,
        ..Default::default()
    });
    let nominal = sim.indicators(&sim.simulate_offsets(&[0.0; 3]).force);
    for (name, e, scale) in rays {
        let model = ocrtol::errors::ErrorModel::new(&e, &sim.rail.section).unwrap();
        let (star, _) = exact_sigma_star(
            sur,
            &criteria,
            &model,
            &nominal,
            Resolve::EveryLimit,
            &Silent,
        )
        .unwrap();
        let p_star = p_of(scale * star.sigma_star);
        eprintln!(
            "{name}: exact σ {:.4} mm, tool σ* {:.4} mm, true P {p_star:.5}",
            sigma_exact / scale * 1e3,
            star.sigma_star * 1e3
        );
        assert!(star.sigma_star < sigma_exact / scale, "{name}");
        assert!(
            p_star > p - 4.0 * se && p_star < p,
            "{name}: P(σ*) = {p_star}"
        );
    }
}
