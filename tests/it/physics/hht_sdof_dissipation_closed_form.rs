//! Source: Hilber, Hughes & Taylor (1977), Earthquake Eng. Struct. Dyn. 5, 283–292 (also Hughes,
//! The Finite Element Method, §9.3): for the undamped SDOF ü + ω²u = 0 and the α-method
//! M a₁ + (1+α) K u₁ − α K u₀ = 0, β = (1−α)²/4, γ = ½ − α, the state X = (u, Δt v, Δt² a)
//! advances by X₁ = A X₀ with, for Ω = ωΔt and D = 1 + (1+α)βΩ²,
//!   D·A = [ 1 + αβΩ²,   1,                   ½ − β
//!           −γΩ²,       1 − (1+α)(γ−β)Ω²,    1 − γ − (1+α)(γ/2 − β)Ω²
//!           −Ω²,        −(1+α)Ω²,            −(1+α)(½ − β)Ω² ].
//! Its principal eigenvalues λ = exp(Ω̄(−ξ̄ ± i)) give the algorithmic damping ratio
//! ξ̄ = −ln(|λ|²)/(2Ω̄), the period ratio T̄/T = Ω/Ω̄, and the decay per cycle exp(−2πξ̄); the
//! third (spurious) eigenvalue is real and small. For α = 0: |λ| = 1 and Ω̄ = 2·atan(Ω/2).
//! Setup: the production `Coeffs` (its `history`/`effective`/`update`, as the modal rail uses
//! them per mode), ω = 2π·10 rad/s, Δt = Ω/ω, u(0) = 1, at rest, consistent a(0) = −ω²;
//! α ∈ {0, −0.05, −0.1, −0.3}, Ω ∈ {0.1, 0.5, 1.0}. After 200 steps (the spurious root, |λ₃| ≤
//! 0.03 here, has died out to < 1e-300) and over 30 periods, the record is a sampled damped
//! cosine, which obeys u_{n+1} = 2ρ cos Ω̄ · u_n − ρ² u_{n−1} exactly at any sampling rate: the
//! two coefficients are fitted by least squares, giving the measured ρ = |λ| and Ω̄.
//! Goal: measured ξ̄ within 1e-11 (absolute) and T̄/T within 1e-11 (relative) of the closed
//! form (measured: ≤ 2e-13, rounding of the fit; the closed-form ξ̄ range from 0 to 0.012 here,
//! growing as Ω³, T̄/T − 1 from 8e-4 to 0.11: a mis-set β, γ or α term would show orders of
//! magnitude above); α = 0 dissipates nothing: |1 − ρ| < 1e-12,
//! and its closed form equals 2·atan(Ω/2) within 1e-12.

use nalgebra::{Matrix2, Matrix3, Vector2};
use ocrtol::sim::Integrator;
use ocrtol::sim::newmark::Coeffs;
use std::f64::consts::PI;

/// Closed form: (ρ = |λ|, Ω̄, |λ₃|) from the HHT amplification matrix.
fn closed_form(alpha: f64, om: f64) -> (f64, f64, f64) {
    let beta = 0.25 * (1.0 - alpha).powi(2);
    let gamma = 0.5 - alpha;
    let o2 = om * om;
    let d = 1.0 + (1.0 + alpha) * beta * o2;
    let a = Matrix3::new(
        1.0 + alpha * beta * o2,
        1.0,
        0.5 - beta,
        -gamma * o2,
        1.0 - (1.0 + alpha) * (gamma - beta) * o2,
        1.0 - gamma - (1.0 + alpha) * (0.5 * gamma - beta) * o2,
        -o2,
        -(1.0 + alpha) * o2,
        -(1.0 + alpha) * (0.5 - beta) * o2,
    ) / d;
    let ev = a.complex_eigenvalues();
    let mut v: Vec<_> = ev.iter().copied().collect();
    v.sort_by(|x, y| y.im.abs().total_cmp(&x.im.abs()));
    let l = v[0];
    assert!(l.im.abs() > 0.0 && v[2].im == 0.0, "{v:?}");
    (l.norm(), l.im.abs().atan2(l.re), v[2].norm())
}

/// Production stepping of ü + ω²u = 0: records 0..=steps of u.
fn simulate(alpha: f64, w: f64, dt: f64, steps: usize) -> Vec<f64> {
    let co = Coeffs::new(Integrator::Hht, dt, alpha);
    let (m, c, k) = (1.0, 0.0, w * w);
    let (hu, hv, ha) = co.history(m, c, k);
    let a_eff = co.effective(m, c, k);
    let (mut u, mut v, mut a) = (1.0, 0.0, -k * 1.0 / m);
    let mut out = vec![u];
    for _ in 0..steps {
        let un = (hu * u + hv * v + ha * a) / a_eff;
        let (an, vn) = co.update(un - u, v, a);
        (u, v, a) = (un, vn, an);
        out.push(u);
    }
    out
}

/// Least-squares fit of u_{n+1} = p u_n + q u_{n−1} over n in `n0..`: (ρ, Ω̄).
fn fit_pair(u: &[f64], n0: usize) -> (f64, f64) {
    let mut ata = Matrix2::<f64>::zeros();
    let mut atb = Vector2::<f64>::zeros();
    for n in n0..u.len() - 1 {
        // scale each row by the local amplitude so that the decayed end weighs as much
        let s = 1.0 / (u[n].abs() + u[n - 1].abs());
        let row = Vector2::new(u[n], u[n - 1]) * s;
        ata += row * row.transpose();
        atb += row * (u[n + 1] * s);
    }
    let x = ata.lu().solve(&atb).unwrap();
    let rho = (-x[1]).sqrt();
    (rho, (x[0] / (2.0 * rho)).acos())
}

#[test]
fn hht_damping_and_period_match_the_amplification_matrix() {
    let w = 2.0 * PI * 10.0;
    for alpha in [0.0, -0.05, -0.1, -0.3] {
        for om in [0.1, 0.5, 1.0] {
            let (rho_cf, ob_cf, l3) = closed_form(alpha, om);
            let xi_cf = -(rho_cf * rho_cf).ln() / (2.0 * ob_cf);
            let tr_cf = om / ob_cf;
            let n0 = 200;
            assert!(l3.powi(n0 as i32) < 1e-30, "spurious root {l3}");
            let steps = n0 + (30.0 * 2.0 * PI / ob_cf).ceil() as usize;
            let u = simulate(alpha, w, om / w, steps);
            let (rho, ob) = fit_pair(&u, n0);
            let xi = -(rho * rho).ln() / (2.0 * ob);
            let tr = om / ob;
            eprintln!(
                "α = {alpha:5.2}, Ω = {om:.1}: ξ̄ {xi:.10} (closed form {xi_cf:.10}), T̄/T {tr:.10} \
                 ({tr_cf:.10}), decay per cycle {:.8} ({:.8}), |λ₃| {l3:.3}; errors {:.1e}, {:.1e}",
                (-2.0 * PI * xi).exp(),
                (-2.0 * PI * xi_cf).exp(),
                (xi - xi_cf).abs(),
                (tr / tr_cf - 1.0).abs()
            );
            assert!((xi - xi_cf).abs() < 1e-11, "ξ̄ {xi} vs {xi_cf}");
            assert!((tr / tr_cf - 1.0).abs() < 1e-11, "T̄/T {tr} vs {tr_cf}");
            if alpha == 0.0 {
                assert!((1.0 - rho).abs() < 1e-12, "Newmark dissipates: ρ = {rho}");
                assert!((rho_cf - 1.0).abs() < 1e-12);
                let nm = 2.0 * (0.5 * om).atan();
                assert!((ob_cf - nm).abs() < 1e-12, "{ob_cf} vs {nm}");
            } else {
                assert!(xi_cf > 0.0);
            }
        }
    }
}

/// The published high-frequency limit of the same closed form, a check of the matrix above
/// independent of the stepping: the spectral radius tends to (1+α)/(1−α) as Ω → ∞ (HHT 1977;
/// Hughes §9.3), 1 for Newmark. At Ω = 1e4 the closed form is within 1e-5 of the limit (it is
/// still approaching it: 1.5e-6 off for α = −0.3), and the production stepping (ρ from the
/// Casoratian of steps 200 and 299) within 1e-9 of the closed form.
#[test]
fn hht_spectral_radius_tends_to_its_high_frequency_limit() {
    let (w, om) = (2.0 * PI * 10.0, 1e4);
    for alpha in [0.0, -0.05, -0.1, -0.3] {
        let limit = (1.0 + alpha) / (1.0 - alpha);
        let (rho_cf, _, _) = closed_form(alpha, om);
        let u = simulate(alpha, w, om / w, 300);
        // the principal roots are nearly a real double root −ρ here, which makes the two-term fit
        // ill-conditioned; the Casoratian u_n² − u_{n+1}u_{n−1} = C ρ^{2n} of a damped sinusoid
        // gives ρ directly
        let cas = |n: usize| u[n] * u[n] - u[n + 1] * u[n - 1];
        let rho = (cas(299) / cas(200)).powf(1.0 / (2.0 * 99.0));
        eprintln!(
            "α = {alpha:5.2}: ρ(Ω = 1e4) closed form {rho_cf:.9}, stepped {rho:.9} ({:.1e}), \
             limit {limit:.9}",
            (rho - rho_cf).abs()
        );
        assert!((rho_cf - limit).abs() < 1e-5, "{rho_cf} vs {limit}");
        assert!((rho - rho_cf).abs() < 1e-9, "{rho} vs {rho_cf}");
    }
}
