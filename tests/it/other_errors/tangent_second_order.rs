//! Source: issue 23, verification: "The tangent model against direct simulation at two small
//! parameter sizes: the error ratio is ≈ 4 when the size halves (second-order remainder)".
//! Setup: the short study; one sample's draws θ of each error type (stiffness cv 10 %, support
//! position σ 20 mm, flange position σ 100 mm), scaled by s and s/2. The direct force record
//! is the installed section simulated at its design heights (it keeps contact, so the penalty
//! and the bilateral model agree); the tangent model's is F_nom + T·(sθ).
//! s = 0.1 for the stiffness and support position (moves up to 8 mm), 0.5 for the flanges.
//! Goal: the RMS difference over the window records falls by 4 when s halves, within ±15 % (the
//! third-order term: the ratios measured 4.07, 4.01 and 4.11), and is below a fifth of the
//! first-order change itself (the tangent does carry the response).
//! Why RMS and not the largest difference, and s = 0.5 for the flanges: a moved flange moves the
//! nodes of its two stretches, and where a node crosses a record's contact point (every 18 mm at
//! 130 km/h) the force record is only piecewise smooth in θ. At flange moves of a few mm those
//! kinks dominate the remainder (ratio 2.5 measured at s = 0.1, largest difference); over the
//! window and at moves beyond the record spacing the second-order term does.

use super::{parts, short_study};
use ocrtol::model::ElementLibrary;
use ocrtol::progress::Silent;
use ocrtol::surrogate::AffineSurrogate;
use ocrtol::surrogate::tangent::TangentModel;

fn rms_diff(a: &[f64], b: &[f64], win: std::ops::Range<usize>) -> f64 {
    let n = win.len() as f64;
    (win.map(|r| (a[r] - b[r]).powi(2)).sum::<f64>() / n).sqrt()
}

#[test]
fn tangent_remainder_is_second_order() {
    for (name, table, s) in [
        (
            "support stiffness",
            "[errors.support_stiffness]\ncv = 0.1\n",
            0.1,
        ),
        (
            "support position",
            "[errors.support_position]\nsigma_mm = 20.0\n",
            0.1,
        ),
        (
            "flange position",
            "[errors.flange_position]\nsigma_mm = 100.0\n",
            0.5,
        ),
    ] {
        let study = short_study(table);
        let (sim, _, errors) = parts(&study);
        let sur = AffineSurrogate::build(&sim);
        let tangent = TangentModel::build(&sur, &errors, &Silent).unwrap();
        let theta = errors.theta(1);
        let lib = ElementLibrary::new();
        let win = sim.window_steps.clone();
        let zero = vec![0.0; sim.supports()];
        let nominal = sim.simulate_offsets(&zero).force;
        let err = |scale: f64| {
            let th: Vec<f64> = theta.iter().map(|t| t * scale).collect();
            let inst = sim.installed(&errors.section(&th), &lib).unwrap();
            let direct = inst.simulate_offsets(&zero).force;
            let low = tangent.shifted_nominal(&th);
            (
                rms_diff(&direct, &low, win.clone()),
                rms_diff(&direct, &nominal, win.clone()),
            )
        };
        let ((e1, change), (e2, _)) = (err(s), err(s / 2.0));
        let ratio = e1 / e2;
        assert!(
            (ratio / 4.0 - 1.0).abs() < 0.15,
            "{name}: remainder {e1:.3e} N at s = {s}, {e2:.3e} N at s/2: ratio {ratio:.3}"
        );
        assert!(
            e1 < 0.2 * change,
            "{name}: remainder {e1:.3e} N against a change of {change:.3e} N"
        );
        eprintln!(
            "{name}: remainder {e1:.3e} / {e2:.3e} N, ratio {ratio:.3}, change {change:.3e} N"
        );
    }
}
