//! Source: issue 10, verification 3 ("the L1 plan's total adjustment is no larger than the best
//! single-support or two-support correction found by brute force on a small section").
//! Setup: a short section of six 8 m spans (7 supports, 5 free; start at x = 0, window 8–40 m,
//! otherwise docs/model.md defaults). Surveyed offsets +12, −6, +2, −1, +3 mm at supports 1–5;
//! limits: window std ≤ nominal std + 1 N (raw) and no contact loss, margins 0.1 N (the contact
//! margin: 5 % of the nominal mean force). The brute force is independent of the programme and of
//! clarabel: it evaluates the affine force at every record that the plan constrains (contact rows
//! and window rows) on a grid of corrections: every single support over ±30 mm in 0.01 mm steps,
//! every pair over ±30 mm in 0.25 mm steps, and keeps the feasible point of least |Δ|₁.
//! Goal: the plan is feasible by the same evaluation (to 1e-6 N) and its total correction is no
//! larger than the best single-support and two-support totals (a grid point is a feasible
//! correction, so the true optimum lies at or below it; 1e-6 mm allows for clarabel's
//! tolerance).

use ocrtol::plan::{self, Margins, PlanOutcome, PlanSettings, SectionLimits, StdLimit};
use ocrtol::sim::{ModelSettings, Simulator};
use ocrtol::surrogate::{AffineRows, AffineSurrogate};

/// Worst slack [N] of corrections `delta` [m] added to `d`: ≥ 0 meets every constraint.
fn slack(
    contact: &AffineRows,
    window: &AffineRows,
    d: &[f64],
    delta: &[f64],
    loss_n: f64,
    std_n: f64,
) -> f64 {
    let x: Vec<f64> = d.iter().zip(delta).map(|(a, b)| a + b).collect();
    let mut worst = f64::INFINITY;
    for i in 0..contact.len() {
        worst = worst.min(contact.force(i, &x) - loss_n);
    }
    let f: Vec<f64> = (0..window.len()).map(|i| window.force(i, &x)).collect();
    let n = f.len() as f64;
    let mean = f.iter().sum::<f64>() / n;
    let std = (f.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n).sqrt();
    worst.min(std_n - std)
}

#[test]
fn l1_plan_is_no_worse_than_brute_force_singles_and_pairs() {
    let mut m = ModelSettings::default();
    m.section.spans_m = Some(vec![8.0; 6]);
    m.run.x_start_m = Some(0.0);
    m.window.start_m = Some(8.0);
    m.window.end_m = Some(40.0);
    let sim = Simulator::new(&m).unwrap();
    let sur = AffineSurrogate::build(&sim);
    let nk = sur.free_supports();
    assert_eq!(nk, 5);
    let nominal = sur.evaluate(&vec![0.0; nk]).indicators;
    let std_limit = nominal.std + 1.0;
    let limits = SectionLimits {
        std: Some(StdLimit::Abs(std_limit)),
        max_force_n: None,
        min_force_n: None,
        filtered: false,
    };
    let mut margins = Margins::new(&limits, None, &nominal);
    margins.std_n = 0.1;
    let d: Vec<f64> = [12.0, -6.0, 2.0, -1.0, 3.0]
        .iter()
        .map(|v| v * 1e-3)
        .collect();
    assert!(
        !plan::verdict(&sur, &limits, &d).pass,
        "the survey must fail"
    );
    let PlanOutcome::Planned(p) =
        plan::plan(&sur, &limits, &margins, &d, &PlanSettings::default()).unwrap()
    else {
        panic!("a plan exists");
    };
    let (contact, window) = (sur.contact_rows(), sur.window_rows(false));
    let ok = |delta: &[f64], tol: f64| {
        slack(
            &contact,
            &window,
            &d,
            delta,
            margins.loss_n,
            std_limit - margins.std_n,
        ) >= -tol
    };
    assert!(ok(&p.adjust_m, 1e-6), "the plan must meet every constraint");
    let l1 = p.total_m;
    // singles
    let mut best1 = f64::INFINITY;
    for k in 0..nk {
        for s in -3000..=3000 {
            let a = s as f64 * 1e-5;
            if a.abs() < best1 {
                let mut delta = vec![0.0; nk];
                delta[k] = a;
                if ok(&delta, 0.0) {
                    best1 = a.abs();
                }
            }
        }
    }
    // pairs
    let mut best2 = f64::INFINITY;
    for i in 0..nk {
        for j in i + 1..nk {
            for si in -120..=120 {
                for sj in -120..=120 {
                    let (a, b) = (si as f64 * 2.5e-4, sj as f64 * 2.5e-4);
                    if a.abs() + b.abs() < best2 {
                        let mut delta = vec![0.0; nk];
                        delta[i] = a;
                        delta[j] = b;
                        if ok(&delta, 0.0) {
                            best2 = a.abs() + b.abs();
                        }
                    }
                }
            }
        }
    }
    assert!(
        best1.is_finite() || best2.is_finite(),
        "the brute force finds a correction"
    );
    eprintln!(
        "L1 plan {:.4} mm; best single {:.4} mm, best pair {:.4} mm",
        l1 * 1e3,
        best1 * 1e3,
        best2 * 1e3
    );
    assert!(l1 <= best1 + 1e-9, "L1 {l1} m vs single {best1} m");
    assert!(l1 <= best2 + 1e-9, "L1 {l1} m vs pair {best2} m");
}
