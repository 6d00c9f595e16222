//! Source: docs/guide.md, "The surrogate, and why it is exact": a sample whose prediction loses contact is simulated
//! directly from the last stored state before its first predicted loss; the exact method's
//! probes run such samples as lanes of one run (`AffineSurrogate::evaluate_lanes`).
//! Setup: the paper case (defaults), the paper study's draws (seed 20240611) of samples 0..80 in
//! CI, 0..400 in the paper-scale version (`scripts/validate`), at σ = 25 mm (where most of them
//! lose contact: 343 of 400), evaluated one direct run per
//! sample (`evaluate_batch`) and as lanes of 8 and of 3 (groups resume from the earliest state
//! of their members, so lanes start at other records than their own runs).
//! Goal: the same method per sample and the same loss flags, every window indicator within
//! 1e-6 N (the bound `surrogate_equals_direct` uses between prediction and direct simulation;
//! the start state differs only by round-off), at least 50 samples simulated directly (so the
//! 8-lane groups are full and resume from states other than their own).

use ocrtol::sim::{ModelSettings, Simulator};
use ocrtol::stats::sampling::standard_draws;
use ocrtol::study::Distribution;
use ocrtol::surrogate::{AffineSurrogate, SampleMethod};

#[test]
fn lanes_give_the_direct_runs_of_single_samples() {
    check(80);
}

#[test]
#[ignore = "paper scale (400 samples, about 50 s): scripts/validate"]
fn lanes_give_the_direct_runs_of_single_samples_paper_scale() {
    check(400);
}

/// The comparison on the paper study's samples 0..`samples` at σ = 25 mm.
fn check(samples: u64) {
    let sim = Simulator::new(&ModelSettings::default()).unwrap();
    let sur = AffineSurrogate::build(&sim);
    let nk = sur.free_supports();
    // the free supports' offsets δ = σ·z (all supports but the two end ones)
    let ds: Vec<Vec<f64>> = (0..samples)
        .map(|i| {
            let z = standard_draws(20240611, i, nk, Distribution::Normal, 3.0);
            z.iter().map(|v| v * 0.025).collect()
        })
        .collect();
    let single = sur.evaluate_batch(&ds);
    let direct = single
        .iter()
        .filter(|r| r.method == SampleMethod::Direct)
        .count();
    eprintln!("{direct} of {} samples simulated directly", ds.len());
    assert!(direct >= 50);
    for lanes in [8, 3] {
        let many = sur.evaluate_lanes(&ds, lanes);
        let mut worst: f64 = 0.0;
        for (i, (a, b)) in single.iter().zip(&many).enumerate() {
            assert_eq!(a.method, b.method, "sample {i}");
            let (x, y) = (&a.indicators, &b.indicators);
            assert_eq!(x.contact_loss, y.contact_loss, "sample {i}");
            assert_eq!(x.loss_any, y.loss_any, "sample {i}");
            for (p, q) in [
                (x.max, y.max),
                (x.min, y.min),
                (x.mean, y.mean),
                (x.std, y.std),
                (x.filtered_max, y.filtered_max),
                (x.filtered_min, y.filtered_min),
                (x.filtered_mean, y.filtered_mean),
                (x.filtered_std, y.filtered_std),
            ] {
                worst = worst.max((p - q).abs());
            }
        }
        eprintln!("{lanes} lanes: largest difference {worst:.2e} N");
        assert!(worst < 1e-6, "{lanes} lanes: {worst} N");
    }
}
