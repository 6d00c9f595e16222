//! Regression: with the paper's `ramp` start the head touches the rail at zero force at
//! record 0, and F ≤ 0 there counted as a contact loss, so every sample got `loss_any = true`
//! (p_loss_any = 1) and the surrogate's first predicted loss was record 0. Found in review of
//! the Monte Carlo layer. The ramp itself (uplift below F0) is part of the start procedure:
//! on the paper case at 130 km/h the head leaves the rail at x = 10.9–16.0 m, with less than
//! 20 N of uplift, and that must not count either (README, assumption 5).
//! Setup: paper case with `start = "ramp"` (ramp over 1 s = 36.1 m), nominal offsets and
//! sample 0 at σ = 3.5 mm.
//! Goal: record 0 is exactly 0 N and the force really is 0 somewhere during the ramp (so the case
//! still holds what triggered the bug), yet `loss_any` is false for the nominal section; the
//! surrogate (prediction or its snapshot-resumed fallback) equals direct simulation within
//! 1e-6 N with the same loss flags.

use ocrtol::sim::{ModelSettings, Simulator, StartProcedure};
use ocrtol::stats::sampling::standard_draws;
use ocrtol::study::ErrorSettings;
use ocrtol::surrogate::AffineSurrogate;

#[test]
fn ramp_start_zero_force_records_are_not_a_contact_loss() {
    let mut s = ModelSettings::default();
    s.run.start = StartProcedure::Ramp;
    let sim = Simulator::new(&s).unwrap();
    let t = sim.simulate_offsets(&vec![0.0; sim.supports()]);
    assert_eq!(t.force[0], 0.0, "the ramp starts touching at zero force");
    let ramp_end = sim.loss_from();
    assert_eq!(ramp_end, 2000, "1 s ramp at 0.5 ms");
    assert!(
        t.force[1..ramp_end].iter().any(|&f| f <= 0.0),
        "no loss during the ramp: the case no longer shows the bug"
    );
    assert!(
        t.force[ramp_end..sim.window_steps.end]
            .iter()
            .all(|&f| f > 0.0)
    );
    assert!(!sim.indicators(&t.force).loss_any);

    let sur = AffineSurrogate::build(&sim);
    let nk = sur.free_supports();
    let e = ErrorSettings::default();
    let z = standard_draws(e.seed, 0, nk, e.distribution, e.truncation_sigmas);
    for (name, d) in [
        ("nominal", vec![0.0; nk]),
        ("sample 0 at 3.5 mm", z.iter().map(|v| v * 3.5e-3).collect()),
    ] {
        let a = sur.evaluate(&d);
        let b = sur.direct(&d);
        for (x, y) in a.indicators.forces().iter().zip(b.forces()) {
            assert!((x - y).abs() < 1e-6, "{name}: {x} vs {y} N");
        }
        assert_eq!(a.indicators.loss_any, b.loss_any, "{name}");
        assert_eq!(a.indicators.contact_loss, b.contact_loss, "{name}");
    }
}
