//! Source: issue 12, verification 2 and 3: against plain Monte Carlo ("10⁵ samples through the
//! surrogate at a σ where P(loss) ≈ 1e-2: the two agree within their combined 99 % intervals")
//! and the bounds and growth ("lower bound ≤ estimate ≤ upper bound on the paper study for σ
//! from 3 to 15 mm, and the estimate increases from 3 to 6 to 10 to 15 mm by more than the
//! combined standard errors").
//! Setup: the paper study's section (docs/model.md defaults), normal errors; the event is
//! "the affine prediction reaches zero at a window record"; importance-sampling draws of seed
//! 20240611; the plain Monte Carlo draws standard normal vectors of seed 7 and evaluates the
//! same event through the affine map (one batched product per 128 draws). The paper-scale
//! version (`scripts/validate`) takes the 10 000 IS and 100 000 plain draws; CI 4 000
//! and 30 000 (both tests below scale their tolerances with the standard errors they measure).
//! Goal: at σ = 12.5 mm (P ≈ 1e-2) |IS − MC| ≤ 2.576 √(se_IS² + p(1 − p)/N); at σ = 3, 6, 10,
//! 15 mm max P_t ≤ estimate ≤ min(1, ΣP_t) and each estimate exceeds the previous one by more
//! than √(se₁² + se₂²). Both can fail: a wrong weight, draw or count moves the estimate by
//! many standard errors (the standard error is ~1 % of the estimate).

use ocrtol::sim::{ModelSettings, Simulator};
use ocrtol::surrogate::AffineSurrogate;
use ocrtol::surrogate::rare::{HalfSpaces, RareLimit};

const SEED: u64 = 20240611;

#[test]
fn importance_sampling_agrees_with_plain_monte_carlo_and_bounds() {
    check(4_000, 30_000);
}

#[test]
#[ignore = "paper scale (10 000 IS and 100 000 plain draws, about 15 s): scripts/validate"]
fn importance_sampling_agrees_with_plain_monte_carlo_and_bounds_paper_scale() {
    check(10_000, 100_000);
}

/// The comparison and the bounds with `is_draws` IS draws per σ and `plain` plain draws.
fn check(is_draws: usize, plain: usize) {
    let sim = Simulator::new(&ModelSettings::default()).unwrap();
    let sur = AffineSurrogate::build(&sim);
    let model = ocrtol::errors::ErrorModel::new(&Default::default(), &sim.rail.section).unwrap();
    let h = HalfSpaces::new(&sur, &model, RareLimit::Loss, false);

    let r = h.estimate(12.5e-3, is_draws, SEED);
    let (k, n) = h.plain(12.5e-3, plain, 7);
    let p = k as f64 / n as f64;
    let se_mc = (p * (1.0 - p) / n as f64).sqrt();
    let tol = 2.576 * (r.std_error.powi(2) + se_mc.powi(2)).sqrt();
    eprintln!(
        "σ = 12.5 mm: IS {:.5e} ± {:.1e}, plain {p:.5e} ± {se_mc:.1e} ({k} of {n}); |diff| {:.1e} vs {tol:.1e}",
        r.estimate,
        r.std_error,
        (r.estimate - p).abs()
    );
    assert!(p > 3e-3 && p < 3e-2, "P ≈ 1e-2 at 12.5 mm: {p}");
    assert!((r.estimate - p).abs() <= tol);

    let mut last: Option<(f64, f64)> = None;
    for sigma_mm in [3.0, 6.0, 10.0, 15.0] {
        let r = h.estimate(sigma_mm * 1e-3, is_draws, SEED);
        eprintln!(
            "σ = {sigma_mm} mm: {:.4e} ± {:.1e}, bounds [{:.3e}, {:.3e}], {} draws touch before the window",
            r.estimate, r.std_error, r.bounds.0, r.bounds.1, r.touch_before_range
        );
        assert!(
            r.bounds.0 <= r.estimate && r.estimate <= r.bounds.1,
            "{r:?}"
        );
        assert!(r.std_error < 0.05 * r.estimate, "{r:?}");
        if let Some((e, s)) = last {
            assert!(
                r.estimate - e > (s * s + r.std_error.powi(2)).sqrt(),
                "σ = {sigma_mm} mm: {} after {e}",
                r.estimate
            );
        }
        last = Some((r.estimate, r.std_error));
    }
}
