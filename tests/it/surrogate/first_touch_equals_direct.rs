//! Source: docs/model.md, "The property the tool rests on": with δ = σ·z the force is F_nom + σ·G·z exactly
//! while contact holds, so a sample's first contact loss in the window, its first crossing of a
//! force level and its window std along σ are closed forms of the affine map.
//! Setup: the paper case (defaults), the paper study's standardised draws z of samples 0..20
//! (seed 20240611). For each: the first-touch σ of contact loss in the window and of the raw and
//! filtered window force reaching 150 N, and the window moments along z.
//! Goal: direct nonlinear simulations at 0.99·σᵢ and 1.01·σᵢ fall on either side of each
//! threshold (a loss / no loss, max below / at or above 150 N), for every sample whose prediction
//! touches zero outside the window only beyond 1.01·σᵢ; the closed-form window mean and std at
//! σ = 10 mm equal the direct simulation's within 1e-8 N (round-off of sums over 5 538 records
//! of ~100 N; measured 1.3e-10 N), raw and filtered.

use ocrtol::sim::{ModelSettings, Simulator};
use ocrtol::stats::sampling::{offsets, standard_draws};
use ocrtol::study::Distribution;
use ocrtol::surrogate::{AffineSurrogate, Levels};

#[test]
fn first_touch_and_window_moments_equal_direct_simulation() {
    let sim = Simulator::new(&ModelSettings::default()).unwrap();
    let sur = AffineSurrogate::build(&sim);
    let nk = sur.free_supports();
    let zs: Vec<Vec<f64>> = (0..20)
        .map(|i| standard_draws(20240611, i, nk, Distribution::Normal, 3.0))
        .collect();
    let level = 150.0;
    let touches = sur.first_touches(
        &zs,
        Levels {
            max_n: Some(level),
            min_n: None,
        },
    );
    let raw = sur.window_moments(false);
    let filt = sur.window_moments(true);
    let run = |z: &[f64], sigma: f64| {
        let t = sim.simulate_offsets(&offsets(z, sigma));
        sim.indicators(&t.force)
    };
    let (mut checked_loss, mut checked_max, mut checked_fmax) = (0, 0, 0);
    let mut worst_moment: f64 = 0.0;
    for (i, (z, t)) in zs.iter().zip(&touches).enumerate() {
        eprintln!(
            "sample {i}: loss in window at σ = {:.2} mm, outside at {:.2} mm; max 150 N at {:.2} mm, filtered {:.2} mm",
            t.loss_window * 1e3,
            t.loss_outside * 1e3,
            t.max * 1e3,
            t.filtered_max * 1e3
        );
        // beyond the first outside touch the window indicators are no longer affine
        let affine_until = t.loss_outside;
        if t.loss_window.is_finite() && 1.01 * t.loss_window < affine_until {
            let lo = run(z, 0.99 * t.loss_window);
            let hi = run(z, 1.01 * t.loss_window);
            assert!(
                !lo.contact_loss && hi.contact_loss,
                "sample {i}: loss threshold"
            );
            checked_loss += 1;
        }
        let below = t.loss_window.min(affine_until);
        for (name, s, count) in [
            ("max", t.max, &mut checked_max),
            ("filtered max", t.filtered_max, &mut checked_fmax),
        ] {
            if s.is_finite() && 1.01 * s < below {
                let lo = run(z, 0.99 * s);
                let hi = run(z, 1.01 * s);
                let (a, b) = if name == "max" {
                    (lo.max, hi.max)
                } else {
                    (lo.filtered_max, hi.filtered_max)
                };
                assert!(a < level && b >= level, "sample {i}: {name} {a} / {b} N");
                *count += 1;
            }
        }
        let sigma = 0.010;
        if sigma < below {
            let d = run(z, sigma);
            let (r, f) = (raw.along(z), filt.along(z));
            for (x, y) in [
                (r.mean(sigma), d.mean),
                (r.std(sigma), d.std),
                (f.mean(sigma), d.filtered_mean),
                (f.std(sigma), d.filtered_std),
            ] {
                worst_moment = worst_moment.max((x - y).abs());
            }
        }
    }
    eprintln!(
        "thresholds checked: loss {checked_loss}, max {checked_max}, filtered max {checked_fmax}; \
         largest moment difference at 10 mm {worst_moment:.2e} N"
    );
    assert!(checked_loss >= 10 && checked_max >= 10 && checked_fmax >= 10);
    assert!(worst_moment < 1e-8, "{worst_moment} N");
}
