//! Source: issue 12, verification 1 ("one half-space (one record, or a section where one
//! support dominates): the estimate equals the closed form Φ(·) to its standard error, and the
//! weights are then constant").
//! Setup: two 8 m spans with only the middle support free (z is one number), start at x = 0,
//! window 4–12 m, otherwise docs/model.md defaults; σ = 20, 30 and 40 mm (probabilities 8e-5,
//! 6e-3, 3e-2); 100 000 importance-sampling draws (common random numbers across σ). With one free support, the half-space
//! of record t is a half-line: z ≤ −c_t / (σ g_t) where g_t > 0, z ≥ c_t / (σ |g_t|) where
//! g_t < 0, so the union is z ≤ A or z ≥ B with A the largest of the former bounds and B the
//! smallest of the latter: P = Φ(A) + Φ(−B), computed here from the rows of the affine map
//! alone. For one record t, P = P_t = Φ(−c_t / (σ |g_t|)).
//! Goal: the estimate of the union lies within 4 standard errors of the closed form (and the
//! standard error is below 5 % of it; measured 1.3–2.2 standard errors with seed 11, of
//! either sign with seeds 12–14); for one record the estimate equals P_t to round-off
//! (1e-12 relative) with every weight equal (standard error 0).

use crate::common::one_free_support;
use ocrtol::sim::Simulator;
use ocrtol::stats::normal::phi;
use ocrtol::surrogate::AffineSurrogate;
use ocrtol::surrogate::rare::{HalfSpaces, RareLimit};

#[test]
fn one_free_support_union_and_one_record_closed_forms() {
    let sim = Simulator::new(&one_free_support()).unwrap();
    let sur = AffineSurrogate::build(&sim);
    let model = ocrtol::errors::ErrorModel::new(&Default::default(), &sim.rail.section).unwrap();
    assert_eq!(sur.free_supports(), 1);
    let rows = sur.window_rows(false);
    for sigma in [0.02, 0.03, 0.04] {
        let (mut a, mut b) = (f64::NEG_INFINITY, f64::INFINITY);
        for i in 0..rows.len() {
            let (c, g) = (rows.nominal[i], rows.row(i)[0]);
            assert!(c > 0.0, "the nominal section keeps contact");
            if g > 0.0 {
                a = a.max(-c / (sigma * g));
            } else if g < 0.0 {
                b = b.min(c / (sigma * -g));
            }
        }
        let exact = phi(a) + phi(-b);
        let h = HalfSpaces::new(&sur, &model, RareLimit::Loss, false);
        let r = h.estimate(sigma, 100_000, 11);
        eprintln!(
            "σ = {} mm: IS {:.5e} ± {:.1e}, closed form {exact:.5e}, bounds {:?}",
            sigma * 1e3,
            r.estimate,
            r.std_error,
            r.bounds
        );
        assert!(exact > 1e-9 && exact < 0.1, "{exact}");
        assert!(r.std_error < 0.05 * exact, "{r:?}");
        assert!(
            (r.estimate - exact).abs() < 4.0 * r.std_error,
            "{r:?} vs {exact}"
        );
        // one record: the half-space with the largest probability
        let p = h.probabilities(sigma);
        let t = (0..p.len()).max_by(|&i, &j| p[i].total_cmp(&p[j])).unwrap();
        let one = HalfSpaces::new(&sur, &model, RareLimit::Loss, false).restricted(t..t + 1);
        let r1 = one.estimate(sigma, 1000, 3);
        let pt = phi(-rows.nominal[t] / (sigma * rows.row(t)[0].abs()));
        assert!(
            (r1.estimate - pt).abs() <= 1e-12 * pt,
            "{} vs {pt}",
            r1.estimate
        );
        assert_eq!(r1.weight_range.0, r1.weight_range.1, "weights constant");
        assert!(r1.std_error <= 1e-12 * pt);
    }
}
