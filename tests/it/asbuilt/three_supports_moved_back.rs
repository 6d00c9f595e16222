//! Source: issue 10, verification 1 ("a section built from a known good one plus large errors at
//! three supports: the plan moves those supports back (within 1 mm) and touches no other
//! support").
//! Setup: the paper section (docs/model.md defaults: 50 supports, 8 m spans, 130 km/h, window
//! 81–281 m). The known good section is the nominal one (all offsets 0). Limits tight around it,
//! so that little more than the good section's neighbourhood passes: raw window max force <
//! nominal max + 0.3 N, min > nominal min − 0.3 N, std ≤ nominal std + 0.02 N; margins 0.01 N.
//! Errors of +25, −20 and +22 mm at supports 16, 25 and 33 (inside the window, 64–72 m apart, so
//! their force bumps do not overlap).
//! Goal: the least-total-correction plan moves those three supports back to within 1 mm of their
//! good height, and the corrected section's direct simulation passes every limit and agrees
//! with the prediction to 1e-6 N. The L1 optimum may still move a neighbour by a few µm where
//! that is cheaper than the last µm at the wrong support (measured: 7 µm at support 15): other
//! supports move by at most 0.01 mm, far below an installer's 1 mm. With `max_supports = 3` no
//! other support moves at all (exactly 0).

use ocrtol::plan::{self, Margins, PlanOutcome, PlanSettings, SectionLimits, StdLimit};
use ocrtol::sim::filter::filtfilt;
use ocrtol::sim::{ModelSettings, Simulator};
use ocrtol::surrogate::AffineSurrogate;

const ERRORS: [(usize, f64); 3] = [(16, 25e-3), (25, -20e-3), (33, 22e-3)];

#[test]
fn plan_moves_three_wrong_supports_back() {
    let sim = Simulator::new(&ModelSettings::default()).unwrap();
    let sur = AffineSurrogate::build(&sim);
    let nk = sur.free_supports();
    let good = sur.evaluate(&vec![0.0; nk]).indicators;
    let limits = SectionLimits {
        std: Some(StdLimit::Abs(good.std + 0.02)),
        max_force_n: Some(good.max + 0.3),
        min_force_n: Some(good.min - 0.3),
        filtered: false,
    };
    let margins = Margins::new(&limits, Some(0.01), &good);
    let free = sur.free_indices().to_vec();
    let mut d = vec![0.0; nk];
    for &(s, e) in &ERRORS {
        d[free.iter().position(|&f| f == s).unwrap()] = e;
    }
    let v = plan::verdict(&sur, &limits, &d);
    assert!(!v.pass, "the wrong section must fail: {:?}", v.checks);
    for (max_supports, others_m) in [(None, 1e-5), (Some(3), 0.0)] {
        let settings = PlanSettings {
            max_supports,
            ..Default::default()
        };
        let PlanOutcome::Planned(p) = plan::plan(&sur, &limits, &margins, &d, &settings).unwrap()
        else {
            panic!("a plan exists: moving the three supports back is one");
        };
        for (k, &a) in p.adjust_m.iter().enumerate() {
            let s = free[k];
            if ERRORS.iter().any(|e| e.0 == s) {
                let left = (d[k] + a) * 1e3;
                assert!(
                    left.abs() < 1.0,
                    "{max_supports:?}: support {s} corrected to {left} mm"
                );
            } else {
                assert!(
                    a.abs() <= others_m,
                    "{max_supports:?}: support {s} moved {} mm",
                    a * 1e3
                );
            }
        }
        let corrected: Vec<f64> = d.iter().zip(&p.adjust_m).map(|(a, b)| a + b).collect();
        let t = sim.simulate_offsets(&sur.full_offsets(&corrected));
        let direct = sim.indicators_filtered(&t.force, &filtfilt(&sim.filter, &t.force));
        let checks = limits.check(&direct);
        assert!(checks.iter().all(|c| c.pass), "{checks:?}");
        let pred = sur.evaluate(&corrected).indicators;
        for (a, b) in [
            (pred.max, direct.max),
            (pred.min, direct.min),
            (pred.std, direct.std),
        ] {
            assert!((a - b).abs() < 1e-6, "predicted {a} N, direct {b} N");
        }
    }
}
