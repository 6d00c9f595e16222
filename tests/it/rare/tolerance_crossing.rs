//! Source: issue 12, item 3 (the tolerance search uses the importance-sampling interval for the
//! loss criterion when p_loss_max is below what the sample count can certify), checked against
//! an independent path: plain Monte Carlo counting of the same event.
//! Setup: the paper section (docs/model.md defaults), normal errors, p_loss_max = 1e-3 at 95 %
//! one-sided confidence (1 000 samples could not certify it: no failure still bounds P at 3e-3);
//! σ* of contact loss from `tolerance::rare::loss_sigma_star` (IS draws per σ, seed 20240611);
//! then plain standard normal draws (seed 7) through the affine map at 0.95·σ* and 1.05·σ*,
//! counting the sections whose prediction touches zero in the window. The paper-scale version
//! (`scripts/validate`) takes 10 000 IS draws and 100 000 plain draws; CI 4 000 and 30 000 (the
//! standard error of the count grows by √(10/3), still well inside the 5 % step below).
//! Goal: the IS bound at σ* is within p_loss_max, and the plain counts bracket the crossing:
//! below p_loss_max at 0.95·σ* and above it at 1.05·σ*, each by more than 2.576 standard errors
//! of the count (measured at paper scale: 3.3e-4 and 2.3e-3 around σ* = 10.52 mm, so a σ* off
//! by 5 % fails).

use ocrtol::sim::{ModelSettings, Simulator};
use ocrtol::surrogate::AffineSurrogate;
use ocrtol::surrogate::rare::{HalfSpaces, RareLimit};
use ocrtol::tolerance::rare::loss_sigma_star;

#[test]
fn importance_sampling_sigma_star_is_where_plain_counts_cross_the_limit() {
    check(4_000, 30_000);
}

#[test]
#[ignore = "paper scale (10 000 IS and 100 000 plain draws, about 30 s): scripts/validate"]
fn importance_sampling_sigma_star_is_where_plain_counts_cross_the_limit_paper_scale() {
    check(10_000, 100_000);
}

/// σ* by `is_draws` importance-sampling draws per σ, checked by `plain` plain draws.
fn check(is_draws: usize, plain: usize) {
    let sim = Simulator::new(&ModelSettings::default()).unwrap();
    let sur = AffineSurrogate::build(&sim);
    let model = ocrtol::errors::ErrorModel::new(&Default::default(), &sim.rail.section).unwrap();
    let p_max = 1e-3;
    let r = loss_sigma_star(&sur, &model, p_max, 0.95, is_draws, 20240611)
        .expect("a crossing below 1 m");
    assert!(r.upper_bound <= p_max, "{r:?}");
    let h = HalfSpaces::new(&sur, &model, RareLimit::Loss, false);
    for (f, below) in [(0.95, true), (1.05, false)] {
        let (k, n) = h.plain(f * r.sigma_star, plain, 7);
        let p = k as f64 / n as f64;
        let se = (p * (1.0 - p) / n as f64).sqrt();
        eprintln!(
            "σ* = {:.4} mm; plain at {f} σ*: {p:.4e} ± {se:.1e}",
            r.sigma_star * 1e3
        );
        if below {
            assert!(p + 2.576 * se < p_max, "{p} at {f} σ*");
        } else {
            assert!(p - 2.576 * se > p_max, "{p} at {f} σ*");
        }
    }
}
