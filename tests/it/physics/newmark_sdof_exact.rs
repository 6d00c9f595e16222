//! Source: Newmark (1959); Hughes, The Finite Element Method, §9.1: the average-acceleration
//! method is second-order accurate and, undamped, conserves energy.
//! Setup: single DOF m ü + c u̇ + k u = 0, m = 1 kg, k = (2π)² N/m (1 Hz), u(0) = 1 m, at rest;
//! undamped and 5 % damped; the project's Newmark constants.
//! Goal: the error at t = 1.25 s (a zero crossing: there the phase error shows at first order,
//! at a peak it would show squared) falls by 4 (±5 %) per halving of Δt, and is below 1e-4 m at
//! Δt = 1 ms.

use ocrtol::sim::Integrator;
use ocrtol::sim::newmark::Coeffs;

fn simulate(dt: f64, zeta: f64, t_end: f64) -> f64 {
    let (m, k) = (1.0, (2.0 * std::f64::consts::PI).powi(2));
    let c = 2.0 * zeta * (k * m).sqrt();
    let co = Coeffs::new(Integrator::Newmark, dt, 0.0);
    let (hu, hv, ha) = co.history(m, c, k);
    let a_eff = co.effective(m, c, k);
    let (mut u, mut v) = (1.0, 0.0);
    let mut a = -k * u / m;
    let steps = (t_end / dt).round() as usize;
    for _ in 0..steps {
        let un = (hu * u + hv * v + ha * a) / a_eff;
        let (an, vn) = co.update(un - u, v, a);
        u = un;
        v = vn;
        a = an;
    }
    u
}

/// Comparison time [s].
const T: f64 = 1.25;

fn exact(zeta: f64, t: f64) -> f64 {
    let w = 2.0 * std::f64::consts::PI;
    let wd = w * (1.0 - zeta * zeta).sqrt();
    (-zeta * w * t).exp() * ((wd * t).cos() + zeta * w / wd * (wd * t).sin())
}

#[test]
fn newmark_is_second_order_on_sdof() {
    for zeta in [0.0, 0.05] {
        let e: Vec<f64> = [0.01, 0.005, 0.0025]
            .iter()
            .map(|&dt| (simulate(dt, zeta, T) - exact(zeta, T)).abs())
            .collect();
        for w in e.windows(2) {
            let ratio = w[0] / w[1];
            assert!((ratio - 4.0).abs() < 0.2, "ζ = {zeta}: ratio {ratio}");
        }
        let fine = (simulate(0.001, zeta, T) - exact(zeta, T)).abs();
        assert!(fine < 1e-4, "ζ = {zeta}: error {fine}");
    }
}
