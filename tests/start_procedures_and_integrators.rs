//! Source: MODEL.md, "Procedure of one simulation": both start procedures and both integrators.
//! Setup: the nominal paper case with (a) the default static-contact start and Newmark,
//! (b) the paper's ramp start (uplift 0 → 105 N over 1 s, over in 36 m, long before the 81 m
//! window), (c) HHT-α with α = −0.05.
//! Goal: (a) starts in equilibrium: the first force equals F0 − k₃z₃ ≈ F0 within 0.01 N;
//! (b) starts at zero force and reaches the same mean window force within 0.5 N (the mean over
//! the window is set by the uplift, the transient of the start has decayed to a few tenths of a
//! newton there); (c) HHT's mild numerical damping changes the window std by < 2 % and the mean by
//! < 0.05 N.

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
    eprintln!(
        "mean: static {:.3} N, ramp {:.3} N; std {:.3} / {:.3} N",
        a.mean, b.mean, a.std, b.std
    );
    assert!(
        (a.mean - b.mean).abs() < 0.5,
        "ramp mean {} vs {}",
        b.mean,
        a.mean
    );
    let mut hht = base.clone();
    hht.run.integrator = Integrator::Hht;
    let (_, c) = run(&hht);
    eprintln!(
        "HHT: mean {:.4} N, std {:.4} N (Newmark {:.4}, {:.4})",
        c.mean, c.std, a.mean, a.std
    );
    assert!((c.std - a.std).abs() < 0.02 * a.std);
    assert!((c.mean - a.mean).abs() < 0.05);
}
