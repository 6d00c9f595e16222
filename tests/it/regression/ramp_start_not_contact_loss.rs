//! Regression: with the paper's `ramp` start the head touches the rail at zero force at
//! record 0, and F ≤ 0 there counted as a contact loss, so every sample got `loss_any = true`
//! (p_loss_any = 1) and the surrogate's first predicted loss was record 0. Found in review of
//! the Monte Carlo layer. The ramp itself (uplift below F0) is part of the start procedure:
//! on the paper case at 130 km/h the head leaves the rail at x = 10.9–16.0 m, with less than
//! 20 N of uplift, and that must not count either (docs/assumptions.md, 5).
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

/// Regression (found in review): with the ramp start and a window that begins at the start
/// position, record 0 (0 N by construction) counted as a window contact loss on the direct path
/// but not on the surrogate path, and a window loss could leave `loss_any` false.
/// Setup: ramp start at 40 km/h, window 9–57 m starting at x_start = 9 m, nominal offsets.
/// Goal: the window starts at record 0, which is 0 N; the surrogate and direct simulation agree
/// on every indicator (1e-6 N) and on both loss flags, and a window loss implies `loss_any`.
#[test]
fn ramp_start_window_at_start_position_counts_record_0_on_neither_path() {
    let mut s = ModelSettings::default();
    s.run.start = StartProcedure::Ramp;
    s.run.speed_kmh = 40.0;
    s.run.x_start_m = Some(9.0);
    s.window.start_m = Some(9.0);
    s.window.end_m = Some(57.0);
    let sim = Simulator::new(&s).unwrap();
    assert_eq!(sim.window_steps.start, 0);
    let sur = AffineSurrogate::build(&sim);
    let nk = sur.free_supports();
    let d = vec![0.0; nk];
    let t = sim.simulate_offsets(&vec![0.0; sim.supports()]);
    assert_eq!(t.force[0], 0.0);
    let (a, b) = (sur.evaluate(&d).indicators, sur.direct(&d));
    for (x, y) in a.forces().iter().zip(b.forces()) {
        assert!((x - y).abs() < 1e-6, "{x} vs {y} N");
    }
    assert_eq!(a.contact_loss, b.contact_loss);
    assert_eq!(a.loss_any, b.loss_any);
    assert_eq!(a.loss_time_fraction, b.loss_time_fraction);
    assert!(!b.contact_loss || b.loss_any);
}
