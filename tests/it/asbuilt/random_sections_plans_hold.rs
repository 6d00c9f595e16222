//! Source: issue 10, verification 2 ("for 20 random failing sections at σ = 10 mm: every plan's
//! direct re-simulation passes every limit, and the predicted and direct indicators agree to
//! 1e-6 N").
//! Setup: the paper section (docs/model.md defaults) with normal support errors at σ = 10 mm
//! from the paper study's seed (sample streams 0, 1, 2, …), judged against a window std limit of
//! 0.2 × the mean force (raw; tighter than EN 50367's 0.3, so that about half of the sections
//! fail) and no contact loss; plan defaults (margins 5 % of each limit, ±30 mm).
//! Goal: the first 20 failing sections each get a plan (corrections within ±30 mm exist for
//! every one of them), and the direct nonlinear simulation of every corrected section passes
//! every limit and agrees with the plan's prediction to 1e-6 N in max, min, mean and std, raw
//! and filtered (in contact the affine map is exact: the differences are round-off, ~1e-10 N).

use ocrtol::plan::{self, Margins, PlanOutcome, PlanSettings, SectionLimits, StdLimit};
use ocrtol::sim::filter::filtfilt;
use ocrtol::sim::{ModelSettings, Simulator};
use ocrtol::study::ErrorSettings;
use ocrtol::surrogate::AffineSurrogate;
use ocrtol::surrogate::montecarlo::sample_offsets;

#[test]
fn twenty_random_failing_sections_get_plans_that_hold() {
    let sim = Simulator::new(&ModelSettings::default()).unwrap();
    let sur = AffineSurrogate::build(&sim);
    let nk = sur.free_supports();
    let nominal = sur.evaluate(&vec![0.0; nk]).indicators;
    let limits = SectionLimits {
        std: Some(StdLimit::Ratio(0.2)),
        max_force_n: None,
        min_force_n: None,
        filtered: false,
    };
    let margins = Margins::new(&limits, None, &nominal);
    let errors = ErrorSettings {
        seed: 20240611,
        ..Default::default()
    };
    let model = ocrtol::errors::ErrorModel::new(&errors, &sim.rail.section).unwrap();
    let (mut failing, mut worst) = (0, 0.0f64);
    for i in 0..400 {
        let d = sample_offsets(&model, i, 10.0);
        if plan::verdict(&sur, &limits, &d).pass {
            continue;
        }
        failing += 1;
        let outcome = plan::plan(&sur, &limits, &margins, &d, &PlanSettings::default()).unwrap();
        let PlanOutcome::Planned(p) = outcome else {
            panic!("sample {i}: no plan: {outcome:?}");
        };
        let c: Vec<f64> = d.iter().zip(&p.adjust_m).map(|(a, b)| a + b).collect();
        let t = sim.simulate_offsets(&sur.full_offsets(&c));
        let direct = sim.indicators_filtered(&t.force, &filtfilt(&sim.filter, &t.force));
        let checks = limits.check(&direct);
        assert!(checks.iter().all(|c| c.pass), "sample {i}: {checks:?}");
        let pred = sur.evaluate(&c).indicators;
        for (a, b) in [
            (pred.max, direct.max),
            (pred.min, direct.min),
            (pred.mean, direct.mean),
            (pred.std, direct.std),
            (pred.filtered_max, direct.filtered_max),
            (pred.filtered_min, direct.filtered_min),
            (pred.filtered_std, direct.filtered_std),
        ] {
            worst = worst.max((a - b).abs());
            assert!(
                (a - b).abs() < 1e-6,
                "sample {i}: predicted {a} N, direct {b} N"
            );
        }
        if failing == 20 {
            break;
        }
    }
    assert_eq!(
        failing, 20,
        "20 failing sections among the first 400 samples"
    );
    eprintln!("largest |predicted − direct| {worst:e} N");
}
