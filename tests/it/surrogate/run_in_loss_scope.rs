//! Source: issue 6, `run.run_in_m`: `loss_any` judges losses from x_start + run_in to the window
//! end; a loss inside the window always counts.
//! Setup: the paper case (x_start = 9 m, 130 km/h, Δt = 0.5 ms, so 18.06 mm per record) with the
//! default run-in (one regular span, 8 m), with run_in_m = 0, and with a run-in reaching past the
//! window start (100 m); synthetic force series of 100 N with one record set to 0 N.
//! Goal: the first judged record is the first at or beyond x_start + run_in; a zero-force record
//! just before it does not set `loss_any`, one at it does; a zero in the window sets both
//! `contact_loss` and `loss_any` whatever the run-in.

use ocrtol::sim::{ModelSettings, Simulator};

fn sim(run_in: Option<f64>) -> Simulator {
    let mut s = ModelSettings::default();
    s.run.run_in_m = run_in;
    Simulator::new(&s).unwrap()
}

fn with_zero_at(sim: &Simulator, k: usize) -> Vec<f64> {
    let mut f = vec![100.0; sim.steps + 1];
    f[k] = 0.0;
    f
}

#[test]
fn run_in_decides_which_early_losses_count() {
    let s = sim(None);
    assert_eq!(s.run_in, 8.0);
    let k = s.loss_from();
    assert!(
        s.position(k) >= 17.0 - 1e-9 && s.position(k - 1) < 17.0,
        "record {k}"
    );
    assert!(!s.indicators(&with_zero_at(&s, k - 1)).loss_any);
    assert!(s.indicators(&with_zero_at(&s, k)).loss_any);

    let z = sim(Some(0.0));
    assert_eq!(z.loss_from(), 0);
    assert!(z.indicators(&with_zero_at(&z, 1)).loss_any);

    let far = sim(Some(100.0));
    let w = far.window_steps.start + 10;
    assert!(
        far.loss_from() > w,
        "the run-in reaches past the window start"
    );
    let i = far.indicators(&with_zero_at(&far, w));
    assert!(i.contact_loss && i.loss_any);
    assert!(!far.indicators(&with_zero_at(&far, 100)).loss_any);
}
