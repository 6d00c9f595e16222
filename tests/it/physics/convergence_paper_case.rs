//! Source: the convergence criteria, on the docs/model.md paper case (nominal heights).
//! Setup: defaults (Δt = 0.5 ms, 0.2 m elements, modal solver); then Δt = 0.25 ms; then
//! 0.1 m elements.
//! Goal: each refinement changes the window std by < 1 % and the window max by < 1 N.

use ocrtol::sim::{Indicators, ModelSettings, Simulator};

fn nominal(s: &ModelSettings) -> Indicators {
    let sim = Simulator::new(s).unwrap();
    let t = sim.simulate_offsets(&vec![0.0; sim.supports()]);
    sim.indicators(&t.force)
}

fn check(name: &str, base: &Indicators, fine: &Indicators) {
    let dstd = (fine.std - base.std).abs() / base.std;
    let dmax = (fine.max - base.max).abs();
    eprintln!(
        "{name}: std {:.4} → {:.4} N ({:.3} %), max {:.3} → {:.3} N",
        base.std,
        fine.std,
        dstd * 100.0,
        base.max,
        fine.max
    );
    assert!(dstd < 0.01, "{name}: std changes by {:.3} %", dstd * 100.0);
    assert!(dmax < 1.0, "{name}: max changes by {dmax} N");
}

#[test]
fn halving_time_step_and_element_length_converges() {
    let s = ModelSettings::default();
    let base = nominal(&s);
    let mut dt = s.clone();
    dt.run.dt_ms /= 2.0;
    check("dt/2", &base, &nominal(&dt));
    let mut h = s.clone();
    h.rail.element_length_m /= 2.0;
    check("h/2", &base, &nominal(&h));
}
