//! Source: the acceptance rule for a reduced scheme, on the docs/model.md paper case.
//! Setup: a section at the defaults, solved with the full banded FE system and with the modal
//! solver at its default cut-off; nominal heights, the first seeded sample (paper seed) of
//! σ = 10 mm support errors that keeps contact, and the first of σ = 25 mm that loses it in the
//! window (so the contact-loss path is compared too), with Newmark; the nominal heights and the
//! σ = 25 mm sample again with HHT-α (α = −0.05, the default), whose numerical damping acts on
//! the modal and the banded rail alike. The paper-scale version (`scripts/validate`) takes the
//! paper section (50 supports, 25-span window); CI a 20-support section of the same spans with a
//! 9-span window (the banded runs dominate, and their cost grows with the square of the length).
//! Goal: every window indicator of the modal solution within 0.05 N of the banded one, the
//! same contact-loss classification (`contact_loss` and `loss_any`) and loss-time fraction
//! within 1e-3.

use ocrtol::sim::filter::filtfilt;
use ocrtol::sim::{Indicators, Integrator, ModelSettings, Simulator, Solver};
use ocrtol::stats::sampling::{offsets, standard_draws};
use ocrtol::study::Distribution;

fn run(sim: &Simulator, off: &[f64]) -> Indicators {
    let t = sim.simulate_offsets(off);
    let f = filtfilt(&sim.filter, &t.force);
    sim.indicators_filtered(&t.force, &f)
}

/// Compares modal and banded on the cases; `loses` is the expected classification.
fn compare(tag: &str, modal: &Simulator, banded: &Simulator, cases: &[(&str, Vec<f64>, bool)]) {
    for (name, off, loses) in cases {
        let a = run(modal, off);
        let b = run(banded, off);
        let worst = a
            .forces()
            .iter()
            .zip(b.forces())
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        eprintln!(
            "{tag}, {name}: largest indicator difference {worst:.5} N, loss {} / any {}, \
             loss fraction {:.5} / {:.5}",
            a.contact_loss, a.loss_any, a.loss_time_fraction, b.loss_time_fraction
        );
        assert!(
            worst < 0.05,
            "{tag}, {name}: {worst} N\nmodal {a:?}\nbanded {b:?}"
        );
        assert_eq!(a.contact_loss, b.contact_loss, "{tag}, {name}");
        assert_eq!(a.loss_any, b.loss_any, "{tag}, {name}: loss_any");
        assert_eq!(
            a.contact_loss, *loses,
            "{tag}, {name}: the case no longer covers what it should"
        );
        assert!(
            (a.loss_time_fraction - b.loss_time_fraction).abs() < 1e-3,
            "{tag}, {name}"
        );
    }
}

fn solvers(s: &ModelSettings) -> (Simulator, Simulator) {
    let mut s = s.clone();
    s.run.solver = Solver::Modal;
    let modal = Simulator::new(&s).unwrap();
    s.run.solver = Solver::Banded;
    (modal, Simulator::new(&s).unwrap())
}

#[test]
fn modal_solver_matches_banded_within_005_n() {
    let mut s = ModelSettings::default();
    s.section.supports = 20;
    s.window.spans = 9;
    check(&s, None);
}

#[test]
#[ignore = "paper scale (the 50-support paper section, about 50 s): scripts/validate"]
fn modal_solver_matches_banded_within_005_n_paper_scale() {
    check(&ModelSettings::default(), Some((1, 32)));
}

/// Offsets of sample `i` (paper seed) at σ [m].
fn sample(modal: &Simulator, i: u64, sigma: f64) -> Vec<f64> {
    let n = modal.supports();
    offsets(
        &standard_draws(20240611, i, n - 2, Distribution::Normal, 3.0),
        sigma,
    )
}

/// The first sample (paper seed, from 0) whose σ offsets lose contact in the window on the
/// modal solver (`loses`), or keep it.
fn first_sample(modal: &Simulator, sigma: f64, loses: bool) -> u64 {
    (0..200)
        .find(|&i| run(modal, &sample(modal, i, sigma)).contact_loss == loses)
        .expect("such a sample among the first 200")
}

/// The comparison on section `s`; `ids` = the samples of σ = 10 mm (keeps contact) and of
/// σ = 25 mm (loses it), else the first such samples.
fn check(s: &ModelSettings, ids: Option<(u64, u64)>) {
    let (modal, banded) = solvers(s);
    let n = modal.supports();
    let (k, l) = ids.unwrap_or_else(|| {
        (
            first_sample(&modal, 0.010, false),
            first_sample(&modal, 0.025, true),
        )
    });
    let nominal = ("nominal", vec![0.0; n], false);
    let lossy = ("sigma 25 mm", sample(&modal, l, 0.025), true);
    let keeps = ("sigma 10 mm", sample(&modal, k, 0.010), false);
    compare(
        "Newmark",
        &modal,
        &banded,
        &[nominal.clone(), keeps, lossy.clone()],
    );
    let mut h = s.clone();
    h.run.integrator = Integrator::Hht;
    let (modal, banded) = solvers(&h);
    compare("HHT", &modal, &banded, &[nominal, lossy]);
}
