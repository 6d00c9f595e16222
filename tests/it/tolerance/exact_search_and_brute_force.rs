//! Source: issue 7's verification list; docs/model.md, "Acceptance limits and the tolerance".
//! Setup: the paper study's section and limits (window std ≤ 0.3 × mean exceeded by at most 5 %,
//! contact loss in at most 1 %, 95 % one-sided Clopper–Pearson bounds). The paper-scale version
//! (`scripts/validate`) takes the paper study's 10 000 samples of seed 20240611; the CI version
//! the first 2 000 samples of seed 2 (the paper seed's first 2 000 hold no finite threshold
//! resolved by direct simulation, seed 2's hold 4, so (d) is still exercised).
//! Goal: (a) the exact σ* from the sorted per-sample thresholds lies in the argmin root search's
//! final bracket (passing, failing], at most its tolerance (1 µm) wide;
//! (b) a plain Monte Carlo with the same seed at σ*·(1 − 1e-6) satisfies every limit and one at
//! σ*·(1 + 1e-6) violates the active one; (c) for 20 samples and each criterion, direct
//! nonlinear simulations at 0.99·σᵢ and 1.01·σᵢ fall on either side of the limit (pass below,
//! fail above) wherever σᵢ is finite and reached while the prediction is affine; (d) the same
//! for the (first 10) finite thresholds resolved by direct simulation (Brent beyond the outside
//! touch; 6 in the paper study, 4 in the CI version), and for
//! 10 samples resolved as passing up to the cap, direct runs at three σ between their touch and
//! the cap pass too (the assumption that lets one run at the cap stand for the whole interval);
//! (e) resolving only up to the overall optimistic bound (`Resolve::Binding`, `ocrtol spans`)
//! gives the same σ* within the direct search's 1 µm and the same active limit.

use ocrtol::errors::ErrorModel;
use ocrtol::progress::Silent;
use ocrtol::sim::{ModelSettings, Simulator};
use ocrtol::stats::summary::upper_bound_one_sided;
use ocrtol::study::{ErrorSettings, LimitSettings};
use ocrtol::surrogate::{AffineSurrogate, Method, run_case};
use ocrtol::tolerance::root_search::search_sigma_star;
use ocrtol::tolerance::{Criteria, Resolve, ThresholdMethod, exact_sigma_star};

#[test]
fn exact_sigma_star_equals_search_and_brute_force() {
    check(2_000, 2, 4);
}

#[test]
#[ignore = "paper scale (10 000 samples, about 1.5 min): scripts/validate"]
fn exact_sigma_star_equals_search_and_brute_force_paper_scale() {
    check(10_000, 20240611, 5);
}

/// The checks (a)–(e) on the first `samples` samples of `seed`; at least `min_direct` finite
/// thresholds resolved by direct simulation must be bracketed.
fn check(samples: usize, seed: u64, min_direct: usize) {
    let sim = Simulator::new(&ModelSettings::default()).unwrap();
    let sur = AffineSurrogate::build(&sim);
    let nominal = sim.indicators(&sim.simulate_offsets(&vec![0.0; sim.supports()]).force);
    let limits = LimitSettings {
        std_max_ratio: Some(0.3),
        ..Default::default()
    };
    let criteria = Criteria::new(&limits);
    let errors = ErrorSettings {
        samples,
        seed,
        ..Default::default()
    };
    let n = errors.samples;
    let model = ErrorModel::new(&errors, &sim.rail.section).unwrap();
    let (star, thr) = exact_sigma_star(
        &sur,
        &criteria,
        &model,
        &nominal,
        Resolve::EveryLimit,
        &Silent,
    )
    .unwrap();
    eprintln!(
        "{} samples resolved by direct simulation ({} runs)",
        thr.direct_samples, thr.direct_runs
    );
    // `ocrtol spans` resolves only up to the overall optimistic bound: the same σ* (within
    // the direct root search's 1 µm; bit for bit when σ* is an affine threshold) and active
    // limit, with at most as many direct samples
    let (bind, tb) =
        exact_sigma_star(&sur, &criteria, &model, &nominal, Resolve::Binding, &Silent).unwrap();
    eprintln!(
        "binding only: σ* {:.9} mm, {} direct samples ({} runs)",
        bind.sigma_star * 1e3,
        tb.direct_samples,
        tb.direct_runs
    );
    assert!((bind.sigma_star - star.sigma_star).abs() <= 1e-6);
    assert_eq!(bind.active, star.active);
    assert!(tb.direct_samples <= thr.direct_samples);
    let counts = |sigma: f64| -> Vec<u64> {
        let case = run_case(&sur, &model, sigma * 1e3, n, Method::Surrogate, &Silent);
        criteria.failing(case.samples.iter().map(|r| &r.indicators))
    };
    let search = search_sigma_star(&counts, n as u64, &criteria, 5e-3, 1e-6).unwrap();
    eprintln!(
        "σ* exact {:.6} mm (active {}), search {:.6} mm in {} Monte Carlo runs",
        star.sigma_star * 1e3,
        criteria.list[star.active].0.key(),
        search.sigma_star * 1e3,
        search.evaluations
    );
    // the search's final bracket (passing, failing] is at most 1 µm wide and holds the step,
    // which is the exact σ* (the smallest σ at which the count is inadmissible)
    assert!(
        search.passing < star.sigma_star && star.sigma_star <= search.sigma_star,
        "exact {} outside the search bracket ({}, {}]",
        star.sigma_star,
        search.passing,
        search.sigma_star
    );
    assert!(search.sigma_star - search.passing <= 1e-6 * (1.0 + 1e-9));

    let ok = |k: &[u64]| {
        k.iter()
            .zip(&criteria.list)
            .all(|(&k, &(_, p))| upper_bound_one_sided(k, n as u64, criteria.confidence) <= p)
    };
    let below = counts(star.sigma_star * (1.0 - 1e-6));
    let above = counts(star.sigma_star * (1.0 + 1e-6));
    eprintln!("failing just below σ*: {below:?}; just above: {above:?}");
    assert!(ok(&below), "a limit is violated just below σ*");
    assert!(!ok(&above), "every limit still holds just above σ*");

    // (c) per-sample thresholds against direct simulation
    let mut checked = 0;
    for (i, s) in thr.samples.iter().take(20).enumerate() {
        if s.method != ThresholdMethod::Exact {
            continue;
        }
        let z = model.unit_offsets(i);
        for (c, &(crit, _)) in criteria.list.iter().enumerate() {
            let t = s.sigma[c];
            if !(t.is_finite() && 1.01 * t < s.affine_until) {
                continue;
            }
            let run = |sigma: f64| {
                let off: Vec<f64> = std::iter::once(0.0)
                    .chain(z.iter().map(|v| v * sigma))
                    .chain(std::iter::once(0.0))
                    .collect();
                sim.indicators(&sim.simulate_offsets(&off).force)
            };
            let lo = criteria.fails(crit, &run(0.99 * t));
            let hi = criteria.fails(crit, &run(1.01 * t));
            assert!(
                !lo && hi,
                "sample {i}, {}: σᵢ = {:.4} mm",
                crit.name(),
                t * 1e3
            );
            checked += 1;
        }
    }
    eprintln!("per-sample thresholds checked by direct simulation: {checked}");
    assert!(checked >= 20, "{checked}");

    // (d) thresholds resolved by direct simulation
    let direct_run = |i: usize, sigma: f64| {
        let z = model.unit_offsets(i);
        sur.direct(&z.iter().map(|v| v * sigma).collect::<Vec<_>>())
    };
    let (mut bracketed, mut passing) = (0, 0);
    for (i, s) in thr.samples.iter().enumerate() {
        if s.method != ThresholdMethod::Direct || (bracketed >= 10 && passing >= 10) {
            continue;
        }
        for (c, &(crit, _)) in criteria.list.iter().enumerate() {
            let t = s.sigma[c];
            if t <= s.affine_until {
                continue; // exact
            }
            if t.is_finite() && bracketed < 10 {
                let lo = criteria.fails(crit, &direct_run(i, 0.99 * t));
                let hi = criteria.fails(crit, &direct_run(i, 1.01 * t));
                assert!(
                    !lo && hi,
                    "sample {i}, {} resolved directly: σᵢ = {:.4} mm",
                    crit.name(),
                    t * 1e3
                );
                bracketed += 1;
            } else if t.is_infinite() && passing < 10 {
                for f in [0.2, 0.4, 0.8] {
                    let sigma = s.affine_until + f * (thr.direct_cap - s.affine_until);
                    assert!(
                        !criteria.fails(crit, &direct_run(i, sigma)),
                        "sample {i}, {}: passes at the cap {:.4} mm but fails at {:.4} mm",
                        crit.name(),
                        thr.direct_cap * 1e3,
                        sigma * 1e3
                    );
                }
                passing += 1;
            }
        }
    }
    let finite_direct = thr
        .samples
        .iter()
        .filter(|s| s.method == ThresholdMethod::Direct)
        .flat_map(|s| {
            s.sigma
                .iter()
                .filter(|&&t| t > s.affine_until && t.is_finite())
        })
        .count();
    eprintln!(
        "directly resolved thresholds bracketed: {bracketed} of {finite_direct}; passing to the \
         cap checked: {passing}"
    );
    // every finite threshold beyond an outside touch (6 in the paper study, 4 in the CI
    // version) is checked, up to 10
    assert!(
        bracketed == finite_direct.min(10) && bracketed >= min_direct,
        "{bracketed}"
    );
    assert!(passing >= 10, "{passing}");
}
