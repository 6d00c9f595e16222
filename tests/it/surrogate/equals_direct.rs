//! Source: docs/model.md, "The property the tool rests on": while the head stays in contact the response is
//! affine in the support offsets, so the surrogate must reproduce direct simulation exactly.
//! Setup: the paper study (σ = 0, 1, 3.5, 10 mm, its seed), plus σ = 25 mm where most samples
//! lose contact. Per σ: the first 20 samples (paper-scale version, `scripts/validate`) or 3 (CI;
//! at σ = 0 they are all the nominal section), plus up to 5 samples whose affine prediction loses
//! contact anywhere and up to 3 that lose it inside the window (scanning all 10 000 samples at
//! 10 and 25 mm, 3000 below at paper scale, 500 in CI): these go through the snapshot-resumed
//! direct fallback.
//! Samples whose prediction loses contact only after the window end plus the filter's settle
//! distance (the nominal run does, in the last end span) stay with the prediction.
//! Goal: every indicator of every sample equal to the direct nonlinear simulation from the start
//! within 1e-6 N (raw and filtered), and the same contact-loss classification.

use ocrtol::sim::{ModelSettings, Simulator};
use ocrtol::stats::sampling::standard_draws;
use ocrtol::study::ErrorSettings;
use ocrtol::surrogate::{AffineSurrogate, SampleMethod};

#[test]
fn surrogate_indicators_equal_direct_simulation() {
    check(3, 500);
}

#[test]
#[ignore = "paper scale (the first 20 samples per σ, about 25 s): scripts/validate"]
fn surrogate_indicators_equal_direct_simulation_paper_scale() {
    check(20, 3000);
}

/// The comparison on the first `first` samples per σ plus the samples whose prediction loses
/// contact (among the first `scan_small` below σ = 10 mm).
fn check(first: u64, scan_small: u64) {
    let sim = Simulator::new(&ModelSettings::default()).unwrap();
    let sur = AffineSurrogate::build(&sim);
    let e = ErrorSettings::default();
    let nk = sur.free_supports();
    let draw = |i: u64| standard_draws(e.seed, i, nk, e.distribution, e.truncation_sigmas);
    let mut work = vec![0.0; sim.steps + 1];
    let mut direct_seen = 0;
    let mut window_losses = 0;
    // The nominal run loses contact in the last end span (rising to the +20 mm end support),
    // beyond the window end plus the filter's settle distance: every sample below is taken
    // from the prediction there, so the settle bound itself is checked against direct runs.
    sur.predict(&vec![0.0; nk], &mut work);
    let rel = sur.relevant_records();
    assert!(rel < work.len() && work[rel..].iter().any(|&f| f <= 0.0));
    assert!(work[..rel].iter().all(|&f| f > 0.0));
    for sigma_mm in [0.0, 1.0, 3.5, 10.0, 25.0] {
        let s = sigma_mm * 1e-3;
        let mut ids: Vec<u64> = (0..first).collect();
        // Samples whose prediction loses contact anywhere (first 5) and inside the window
        // (first 3), among the study's 10 000 (`scan_small` where none is expected).
        let scan = if sigma_mm >= 10.0 { 10_000 } else { scan_small };
        let win = sim.window_steps.clone();
        let (mut anywhere, mut in_window) = (Vec::new(), Vec::new());
        for i in first..scan {
            if anywhere.len() >= 5 && in_window.len() >= 3 {
                break;
            }
            let d: Vec<f64> = draw(i).iter().map(|z| z * s).collect();
            sur.predict(&d, &mut work);
            if work[..sur.relevant_records()].iter().any(|&f| f <= 0.0) && anywhere.len() < 5 {
                anywhere.push(i);
            }
            if work[win.clone()].iter().any(|&f| f <= 0.0) && in_window.len() < 3 {
                in_window.push(i);
            }
        }
        if sigma_mm == 10.0 {
            assert!(
                !in_window.is_empty(),
                "no window contact loss among 10 000 samples at 10 mm"
            );
        }
        let mut losing = anywhere.clone();
        losing.extend(in_window.iter().filter(|i| !anywhere.contains(i)));
        ids.extend(&losing);
        for i in ids {
            let d: Vec<f64> = draw(i).iter().map(|z| z * s).collect();
            let a = sur.evaluate(&d);
            let b = sur.direct(&d);
            if a.method == SampleMethod::Direct {
                direct_seen += 1;
            }
            if b.contact_loss {
                window_losses += 1;
            }
            for (x, y) in a.indicators.forces().iter().zip(b.forces()) {
                assert!(
                    (x - y).abs() < 1e-6,
                    "σ {sigma_mm} mm, sample {i}: {x} vs {y} N ({:?})",
                    a.method
                );
            }
            assert_eq!(
                a.indicators.contact_loss, b.contact_loss,
                "σ {sigma_mm}, sample {i}"
            );
            assert_eq!(
                a.indicators.loss_any, b.loss_any,
                "σ {sigma_mm}, sample {i}"
            );
            assert!((a.indicators.loss_time_fraction - b.loss_time_fraction).abs() < 1e-12);
        }
        eprintln!(
            "σ = {sigma_mm} mm: {} predicted-loss samples checked",
            losing.len()
        );
    }
    // The fallback path must have been exercised, or the test proves only half of the claim.
    assert!(
        direct_seen >= 5,
        "only {direct_seen} fallback samples checked"
    );
    // ... and so must the window classification of samples that really lose contact.
    assert!(
        window_losses >= 3,
        "only {window_losses} samples with window contact loss checked"
    );
}
