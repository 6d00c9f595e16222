//! Regression: a snapshot stored the pantograph state lane by lane while `Snapshot::combine`
//! reads every quantity as `[k][lane]`, so a direct fallback resumed from a combined snapshot
//! started with a scrambled pantograph (found by surrogate_equals_direct: 12 N off at σ = 10 mm).
//! Setup: paper case; a 3-lane bilateral run (nominal + two support sensitivities) and a
//! 1-lane bilateral run of the combination nominal + 2 mm · s₅ − 3 mm · s₂₀, both snapshotted.
//! Goal: the combined 3-lane snapshot equals the 1-lane snapshot (linearity), to 1e-9 relative.

use ocrtol::sim::run::LaneInputs;
use ocrtol::sim::{ContactLaw, ModelSettings, Simulator};

#[test]
fn combined_snapshot_equals_direct_linear_state() {
    let sim = Simulator::new(&ModelSettings::default()).unwrap();
    let n = sim.rail.ndof();
    let nom = sim.static_rail(&vec![0.0; sim.supports()]);
    let (s5, s20) = (sim.support_influence(5), sim.support_influence(20));
    let w = [1.0, 0.002, -0.003];
    let mut p3 = vec![0.0; 3 * n];
    let mut p1 = vec![0.0; n];
    for i in 0..n {
        p3[3 * i] = nom[i];
        p3[3 * i + 1] = s5[i];
        p3[3 * i + 2] = s20[i];
        p1[i] = w[0] * nom[i] + w[1] * s5[i] + w[2] * s20[i];
    }
    let run = |profile: &[f64], uplift: &[f64]| {
        sim.run_lanes(&LaneInputs {
            profile,
            uplift,
            law: ContactLaw::Bilateral,
            from: None,
            snapshot_every: 400,
            last: 800,
        })
        .1
    };
    let three = run(&p3, &[1.0, 0.0, 0.0]);
    let one = run(&p1, &[1.0]);
    assert_eq!(three.len(), one.len());
    let c = three[2].combine(&w);
    assert_eq!(c.step, one[2].step);
    let scale = one[2].data.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for (k, (a, b)) in c.data.iter().zip(&one[2].data).enumerate() {
        assert!((a - b).abs() <= 1e-9 * scale, "entry {k}: {a} vs {b}");
    }
}
