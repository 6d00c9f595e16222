//! Source: the acceptance rule for a reduced scheme, on the MODEL.md paper case.
//! Setup: the paper section at the defaults, solved with the full banded FE system and with the
//! modal solver at its default cut-off; nominal heights, one seeded sample of σ = 10 mm support
//! errors, and one of σ = 25 mm that loses contact (so the contact-loss path is compared too).
//! Goal: every window indicator of the modal solution within 0.05 N of the banded one, and the
//! same contact-loss classification.

use ocrtol::sim::filter::filtfilt;
use ocrtol::sim::{Indicators, ModelSettings, Simulator, Solver};
use ocrtol::stats::sampling::{offsets, standard_draws};
use ocrtol::study::Distribution;

fn run(sim: &Simulator, off: &[f64]) -> Indicators {
    let t = sim.simulate_offsets(off);
    let f = filtfilt(&sim.filter, &t.force);
    sim.indicators_filtered(&t.force, &f)
}

#[test]
fn modal_solver_matches_banded_within_005_n() {
    let mut s = ModelSettings::default();
    let modal = Simulator::new(&s).unwrap();
    s.run.solver = Solver::Banded;
    let banded = Simulator::new(&s).unwrap();
    let n = modal.supports();
    let z1 = standard_draws(20240611, 1, n - 2, Distribution::Normal, 3.0);
    let z32 = standard_draws(20240611, 32, n - 2, Distribution::Normal, 3.0);
    for (name, off, loses) in [
        ("nominal", vec![0.0; n], false),
        ("sigma 10 mm", offsets(&z1, 0.010), false),
        ("sigma 25 mm", offsets(&z32, 0.025), true),
    ] {
        let a = run(&modal, &off);
        let b = run(&banded, &off);
        let worst = a
            .forces()
            .iter()
            .zip(b.forces())
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        eprintln!(
            "{name}: largest indicator difference {worst:.5} N, loss {}",
            a.contact_loss
        );
        assert!(worst < 0.05, "{name}: {worst} N\nmodal {a:?}\nbanded {b:?}");
        assert_eq!(a.contact_loss, b.contact_loss, "{name}");
        assert_eq!(
            a.contact_loss, loses,
            "{name}: the case no longer covers what it should"
        );
        assert!(
            (a.loss_time_fraction - b.loss_time_fraction).abs() < 1e-3,
            "{name}"
        );
    }
}
