//! Regression (issue 8, speed of `ocrtol spans`): a sample whose prediction first touches zero
//! *after* the window (within the filter's settle distance) was sent to direct simulation even
//! when the limits judge the raw force, which lies in that touch's past and stays affine.
//! Source: causality of the time integration (docs/model.md, "The property the tool rests on":
//! the force is F_nom + σ·G·z exactly while contact holds, record by record from the start).
//! Setup: the paper case (defaults) and the paper study's draws (seed 20240611), samples whose
//! first outside touch lies after the window only (`loss_before` > `loss_outside`).
//! Goal: at a σ between the two touches, the raw window indicators of a direct nonlinear
//! simulation equal the affine prediction within 1e-8 N (round-off of sums over ~5 500 records
//! of ~100 N, as in `surrogate_first_touch_equals_direct`), and the raw-judged thresholds take
//! `loss_before` as the end of their affine range; at least 3 such samples are checked.

use ocrtol::sim::{ModelSettings, Simulator};
use ocrtol::stats::sampling::{offsets, standard_draws};
use ocrtol::study::{Distribution, ErrorSettings, LimitSettings};
use ocrtol::surrogate::{AffineSurrogate, Levels};
use ocrtol::tolerance::{Criteria, compute_thresholds};

#[test]
fn raw_window_is_affine_until_the_first_touch_before_the_window() {
    let sim = Simulator::new(&ModelSettings::default()).unwrap();
    let sur = AffineSurrogate::build(&sim);
    let nk = sur.free_supports();
    let n: usize = 2000;
    let zs: Vec<Vec<f64>> = (0..n as u64)
        .map(|i| standard_draws(20240611, i, nk, Distribution::Normal, 3.0))
        .collect();
    let touches = sur.first_touches(&zs, Levels::default());
    let limits = LimitSettings {
        std_max_ratio: Some(0.3),
        ..Default::default()
    };
    let criteria = Criteria::new(&limits);
    let errors = ErrorSettings {
        samples: n,
        ..Default::default()
    };
    let model = ocrtol::errors::ErrorModel::new(&errors, &sim.rail.section).unwrap();
    let thr = compute_thresholds(&sur, &criteria, &model, n, &ocrtol::progress::Silent);
    let raw = sur.window_moments(false);
    let mut checked = 0;
    for (i, (z, t)) in zs.iter().zip(&touches).enumerate() {
        assert_eq!(thr.samples[i].affine_until, t.loss_before, "sample {i}");
        assert!(t.loss_before >= t.loss_outside, "sample {i}");
        // touching after the window first, well below the next touch and any window loss
        let sigma = 1.05 * t.loss_outside;
        if !(t.loss_outside.is_finite() && sigma < t.loss_before && sigma < t.loss_window) {
            continue;
        }
        let d = sim.indicators(&sim.simulate_offsets(&offsets(z, sigma)).force);
        let m = raw.along(z);
        let (dm, ds) = ((m.mean(sigma) - d.mean).abs(), (m.std(sigma) - d.std).abs());
        eprintln!(
            "sample {i}: touch after the window at {:.3} mm, before it at {:.3} mm; at {:.3} mm \
             |Δmean| {dm:.1e} N, |Δstd| {ds:.1e} N, direct loss anywhere: {}",
            t.loss_outside * 1e3,
            t.loss_before * 1e3,
            sigma * 1e3,
            d.loss_any
        );
        assert!(dm < 1e-8 && ds < 1e-8, "sample {i}: {dm} / {ds} N");
        assert!(!d.contact_loss, "sample {i}: no loss in the window");
        checked += 1;
        if checked == 6 {
            break;
        }
    }
    assert!(
        checked >= 3,
        "only {checked} samples touch after the window first"
    );
}
