//! Source: review of the tool as a new user: a long `ocrtol simulate` showed no progress.
//! Setup: the pure simulation's progress callback (`Simulator::simulate_offsets_observed`,
//! `run_lanes_observed`) on the paper case (19 551 steps) with support offsets, on a resumed
//! lane run and on a run of one step; the `simulate` command with stderr not a terminal.
//! Goal: the observer (`progress::Recorder`) sees one phase of the run's steps whose counts
//! give increasing fractions in (0, 1], between half of `PROGRESS_CALLS` and all of it, the
//! last exactly 1; the trace is bit-identical with and without it; without a terminal the
//! command prints no bar (stderr empty).

use ocrtol::progress::{Event, Recorder};
use ocrtol::sim::run::{ContactLaw, LaneInputs, PROGRESS_CALLS};
use ocrtol::sim::{ModelSettings, Simulator, Snapshot, Trace};

/// Bit patterns of a series (a resumed run's first record holds NaN, which `==` never
/// matches; equal bits do).
fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// Asserts two runs' traces and snapshots are the same bit for bit.
fn assert_same_run(a: &(Trace, Vec<Snapshot>), b: &(Trace, Vec<Snapshot>), what: &str) {
    assert_eq!((a.0.lanes, a.0.first), (b.0.lanes, b.0.first), "{what}");
    assert!(
        bits(&a.0.force) == bits(&b.0.force),
        "{what}: force differs"
    );
    assert!(bits(&a.0.head) == bits(&b.0.head), "{what}: head differs");
    assert!(bits(&a.0.rail) == bits(&b.0.rail), "{what}: rail differs");
    assert_eq!(a.1.len(), b.1.len(), "{what}: snapshots");
    for (x, y) in a.1.iter().zip(&b.1) {
        assert_eq!((x.step, x.lanes), (y.step, y.lanes), "{what}");
        assert!(
            bits(&x.data) == bits(&y.data),
            "{what}: snapshot {} differs",
            x.step
        );
    }
}

/// The fractions of its steps a run reported to `rec`: one phase "time steps" of `steps`, the
/// cumulative counts of its `inc` calls over the total, and a `finish` last.
fn fractions(rec: &Recorder, steps: usize) -> Vec<f64> {
    let ev = rec.events();
    assert_eq!(ev.first(), Some(&Event::Start("time steps".into(), steps)));
    assert_eq!(ev.last(), Some(&Event::Finish));
    let mut done = 0;
    ev[1..ev.len() - 1]
        .iter()
        .map(|e| match e {
            Event::Inc(k) => {
                done += k;
                done as f64 / steps as f64
            }
            e => panic!("unexpected {e:?} inside the phase"),
        })
        .collect()
}

/// Checks the fractions a run reported: increasing, in (0, 1], ending at exactly 1, and
/// between `min` and `max` calls.
fn assert_fractions(seen: &[f64], min: usize, max: usize, what: &str) {
    assert!(
        (min..=max).contains(&seen.len()),
        "{what}: {} calls, expected {min}..={max}",
        seen.len()
    );
    assert!(seen[0] > 0.0, "{what}: first fraction {}", seen[0]);
    for w in seen.windows(2) {
        assert!(w[1] > w[0], "{what}: fractions not increasing: {w:?}");
    }
    assert_eq!(*seen.last().unwrap(), 1.0, "{what}: last fraction");
}

// What: the progress callback of one simulation. Setup: paper case, offsets of ±5 mm on every
// other interior support (so contact varies), run without and with the callback. Goal: the
// same force, head and rail series bit for bit; fractions as `assert_fractions` demands.
#[test]
fn progress_reports_fractions_and_leaves_the_run_unchanged() {
    let sim = Simulator::new(&ModelSettings::default()).unwrap();
    let n = sim.supports();
    let offsets: Vec<f64> = (0..n)
        .map(|i| {
            if i == 0 || i == n - 1 {
                0.0
            } else if i % 2 == 0 {
                0.005
            } else {
                -0.005
            }
        })
        .collect();
    let plain = sim.simulate_offsets(&offsets);
    let rec = Recorder::default();
    let observed = sim.simulate_offsets_observed(&offsets, Some(&rec));
    let seen = fractions(&rec, sim.steps);
    assert_eq!(plain.force.len(), sim.steps + 1);
    let steps = sim.steps;
    assert_same_run(&(plain, vec![]), &(observed, vec![]), "paper case");
    assert_fractions(&seen, PROGRESS_CALLS / 2, PROGRESS_CALLS, "paper case");
    eprintln!(
        "{} calls over {} steps, first {:.4}",
        seen.len(),
        steps,
        seen[0]
    );
}

// What: the callback on runs that do not start at record 0 or are short. Setup: a bilateral
// lane run with snapshots, resumed from its snapshot at record 10 000 to record 12 000; a
// run stopped after one step. Goal: fractions count the resumed run's own steps (increasing,
// last exactly 1); the one-step run reports exactly [1.0]; traces and snapshots bit-identical
// to the runs without the callback.
#[test]
fn progress_of_resumed_and_one_step_runs() {
    let sim = Simulator::new(&ModelSettings::default()).unwrap();
    let profile = sim.static_rail(&vec![0.0; sim.supports()]);
    let full = LaneInputs {
        profile: &profile,
        uplift: &[1.0],
        law: ContactLaw::Bilateral,
        from: None,
        snapshot_every: 2000,
        last: 10_000,
    };
    let (_, snaps) = sim.run_lanes(&full);
    let from = snaps.last().unwrap();
    assert_eq!(from.step, 10_000);
    let resumed = LaneInputs {
        from: Some(from),
        snapshot_every: 500,
        last: 12_000,
        ..full
    };
    let plain = sim.run_lanes(&resumed);
    let rec = Recorder::default();
    let observed = sim.run_lanes_observed(&resumed, Some(&rec));
    let seen = fractions(&rec, 2000);
    assert_eq!(
        plain.1.len(),
        5,
        "snapshots of the resumed run (records 10 000, 10 500, …, 12 000)"
    );
    assert_same_run(&plain, &observed, "resumed run");
    assert_fractions(&seen, PROGRESS_CALLS / 2, PROGRESS_CALLS, "resumed run");
    let one = LaneInputs { last: 1, ..full };
    let rec = Recorder::default();
    let observed = sim.run_lanes_observed(&one, Some(&rec));
    assert_same_run(&sim.run_lanes(&one), &observed, "one step");
    assert_eq!(fractions(&rec, 1), vec![1.0]);
}

// What: `ocrtol simulate` with its output piped (stderr not a terminal, as in CI). Setup: the
// bundled paper study, `--json`-less, not `--quiet`. Goal: exit 0, the table on stdout and
// nothing on stderr: the progress bar is drawn only on a terminal.
#[test]
fn simulate_without_a_terminal_prints_no_bar() {
    let study = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/studies/support-height-errors.toml"
    );
    let (code, out, err) = crate::common::run(&["simulate", study]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("19551 steps"), "{out}");
    assert_eq!(err, "", "stderr");
}
