//! Source: docs/model.md, "One simulation": both start procedures and both integrators.
//! Setup: the nominal paper case with (a) the default static-contact start in the moving-load
//! state and Newmark, (b) the paper's ramp start (uplift 0 → 105 N over 1 s, over in 36 m, long
//! before the 81 m window), (c) HHT-α with α = −0.05.
//! Goal: (a) starts in equilibrium: the first force equals the static contact force F0 within
//! 0.01 N; (b) starts at zero force and reaches the same window force *variation*: window std
//! within 1 % and max and min within 0.5 N of (a) (measured 0.4 % and 0.10 / 0.26 N: the two
//! starts leave different transients that decay over the 72 m before the window with the rail's
//! ~2 % modal damping, so the window keeps a trace of them); (c) HHT's numerical damping, which
//! grows with ωΔt and is small at the 4–30 Hz content that makes the window force (ωΔt ≤ 0.09;
//! see `hht_sdof_dissipation_closed_form`), changes the window std by < 0.3 % and max and min
//! by < 0.05 N (measured 0.06 % and 0.004 N).
//! The window mean is not compared: the static balance pins it near F0 whatever the dynamics.

use ocrtol::sim::{Integrator, ModelSettings, Simulator, StartProcedure};

fn run(s: &ModelSettings) -> (Vec<f64>, ocrtol::sim::Indicators) {
    let sim = Simulator::new(s).unwrap();
    let t = sim.simulate_offsets(&vec![0.0; sim.supports()]);
    let i = sim.indicators(&t.force);
    (t.force, i)
}

#[test]
fn static_contact_ramp_and_hht_agree() {
    let base = ModelSettings::default();
    let (f, a) = run(&base);
    assert!((f[0] - 105.0).abs() < 0.01, "static start force {} N", f[0]);
    let mut ramp = base.clone();
    ramp.run.start = StartProcedure::Ramp;
    let (fr, b) = run(&ramp);
    assert_eq!(fr[0], 0.0);
    assert!(!b.contact_loss);
    let mut hht = base.clone();
    hht.run.integrator = Integrator::Hht;
    let (_, c) = run(&hht);
    for (name, x, std_rel, force_abs) in [("ramp", &b, 0.01, 0.5), ("HHT", &c, 0.003, 0.05)] {
        eprintln!(
            "{name}: std {:.4} N (Newmark static {:.4}), max {:.4} ({:.4}), min {:.4} ({:.4})",
            x.std, a.std, x.max, a.max, x.min, a.min
        );
        assert!(
            (x.std - a.std).abs() < std_rel * a.std,
            "{name}: std {} vs {}",
            x.std,
            a.std
        );
        assert!(
            (x.max - a.max).abs() < force_abs,
            "{name}: max {} vs {}",
            x.max,
            a.max
        );
        assert!(
            (x.min - a.min).abs() < force_abs,
            "{name}: min {} vs {}",
            x.min,
            a.min
        );
    }
}
