//! Source: issue 22, verification: "Allocation: on a two-class case brute-forced over a grid of
//! ratios, argmin's optimum is no worse than the grid's best; the allocated σ_c pass their own
//! Monte Carlo (confirmation with seed + 1)".
//! Setup: a short section of three 8 m spans (supports at 0, 8, 16, 24 m; the two middle ones
//! free), window 4–20 m, start at x = 0, otherwise docs/model.md defaults; classes "first"
//! (support 1) and "other" (support 2); limits: window std ≤ 0.3 × mean exceeded by at most 5 %,
//! contact loss in at most 1 %, 2 000 samples; ratios in [1/4, 4].
//! Goal: (a) the allocation's objective Σ n_c·ln σ_c is at least the best of 17 log-spaced ratios
//! evaluated here by the engine itself, less 1e-3 (the search's 2 % tolerance on ρ moves the
//! objective by at most n·0.02·|∂J/∂ln ρ|, and the grid's spacing is 17 % in ρ); (b) the
//! confirmation (seed + 1) at the allocated σ* has every point estimate within its limit.

use ocrtol::errors::ErrorModel;
use ocrtol::progress::Silent;
use ocrtol::sim::Simulator;
use ocrtol::study::{ClassSettings, ErrorSettings, LimitSettings};
use ocrtol::surrogate::AffineSurrogate;
use ocrtol::tolerance::allocation::allocate;
use ocrtol::tolerance::{Context, DesignSettings, design};

#[test]
fn two_classes_allocation_beats_the_grid_and_passes_its_confirmation() {
    let mut m = crate::common::one_free_support();
    m.section.spans_m = Some(vec![8.0, 8.0, 8.0]);
    m.window.end_m = Some(20.0);
    let sim = Simulator::new(&m).unwrap();
    let sur = AffineSurrogate::build(&sim);
    let nominal = sim.indicators(&sim.simulate_offsets(&[0.0; 4]).force);
    let errors = ErrorSettings {
        samples: 2000,
        classes: vec![ClassSettings {
            name: "first".into(),
            supports: Some(vec![1]),
            rule: None,
            sigma_ratio: 1.0,
        }],
        ..Default::default()
    };
    let limits = LimitSettings {
        std_max_ratio: Some(0.3),
        ..Default::default()
    };
    let model = ErrorModel::new(&errors, &sim.rail.section).unwrap();
    let ctx = Context {
        surrogate: &sur,
        nominal: &nominal,
        model: &model,
        limits: &limits,
    };
    let a = allocate(&ctx, 4.0, &Silent).unwrap();
    // the engine along each ray of the grid: ρ of "first", "other" at 1 (the reference)
    let best = (0..17)
        .filter_map(|i| {
            let rho = 4f64.powf(-1.0 + i as f64 / 8.0);
            let ray = model.with_class_ratios(&[rho, 1.0]);
            let c = Context { model: &ray, ..ctx };
            let s = design(&c, &DesignSettings::layout(), &Silent)
                .ok()?
                .sigma_star
                * 1e3;
            Some(((rho * s).ln() + s.ln(), rho))
        })
        .fold(
            (f64::NEG_INFINITY, 0.0),
            |b, p| if p.0 > b.0 { p } else { b },
        );
    eprintln!(
        "allocation: ρ {:.4}, σ* {:.4} mm, objective {:.5} ({} evaluations, {}); grid best {:.5} at \
         ρ {:.4}; common σ* {:.4} mm",
        a.classes[0].sigma_ratio,
        a.sigma_star_mm,
        a.objective_value,
        a.evaluations,
        a.search,
        best.0,
        best.1,
        a.common_sigma_mm
    );
    assert_eq!(a.reference, "other");
    assert!(
        a.objective_value >= best.0 - 1e-3,
        "{} < {}",
        a.objective_value,
        best.0
    );
    assert!(a.objective_value >= a.common_objective_value);
    for c in &a.confirmation.criteria {
        assert!(
            c.estimate <= c.limit,
            "confirmation: {} {} > {}",
            c.name,
            c.estimate,
            c.limit
        );
    }
}
