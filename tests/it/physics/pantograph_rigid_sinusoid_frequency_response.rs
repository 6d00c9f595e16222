//! Source: issue 6: a pantograph on a rigid rail with a prescribed sinusoidal height profile
//! r(x) = a·sin(2πx/λ) has, after the transient, the contact-force amplitude and phase of the
//! closed-form frequency response of the three-mass chain with the penalty spring. Linearised
//! about the static contact state (z measured as in the code, positive up; F = k_p (z₁ − r) > 0
//! pushes the rail up and the head down):
//! (−ω²M + iωC + K + k_p e₁e₁ᵀ) Z = k_p e₁ R,  F = k_p (Z₁ − R),  ω = 2πv/λ.
//! Setup: the docs/model.md pantograph (8.5, 4.63, 4.8 kg; 6045, 5400, 1 N/m; 10, 5, 32 N s/m; 105 N
//! uplift), k_p = 50e3 N/m, v = 130 km/h, Δt = 0.5 ms, Newmark and HHT-α (α = −0.05), stepped by
//! the production pantograph code (`verify::pantograph_on_rigid_rail`: `PanLanes`
//! predict/correct and the contact law of run.rs) from the static contact state. Four λ:
//! excitation at 2 Hz, 12.5 Hz (5 % below the head resonance), 13.16 Hz (on the resonance peak,
//! 13.14 Hz) and 20 Hz; each period is a whole number of steps. The amplitude a is set per case
//! so that the force amplitude is 20 N, and contact is asserted never to be lost (min force >
//! 50 N over the whole run).
//! Transient: the slowest damped mode of the chain in contact decays at 1.01 1/s (the
//! eigenvalues of the 6×6 state matrix, computed here), so after the 25 s waited the start
//! transient is below e^(−25) ≈ 1e-11 of its size; the fit then runs over whole periods
//! (≥ 2 s), F ≈ F̄ + A sin ωt + B cos ωt by least squares, phasor F̂ = A + iB.
//! Goal: (a) |F̂ − F̂_cf| ≤ 0.5 % |F̂_cf| (bounds the amplitude error by 0.5 % and the phase
//! error by 0.005 rad) against the continuous closed form, for the three cases off the peak.
//! Newmark's frequency error there: the average-acceleration (trapezoidal) step responds to a
//! sampled sinusoid exactly like the continuous system at ω' = (2/Δt)·tan(ωΔt/2), a relative
//! shift (ωΔt)²/12 ≤ 1.3e-4 up to 20 Hz, far below 0.5 %, but amplified by the resonance
//! quality factor (≈ 40 for the head mode) on the peak, where the phase moves by ≈ 0.01 rad:
//! the peak case is therefore held to (b) only, and its continuous discrepancy is printed.
//! HHT's period error is 14 % larger and its algorithmic damping ratio ≈ 1e-6 at ωΔt ≤ 0.063
//! (see hht_sdof_dissipation_closed_form), both negligible against 0.5 %.
//! (b) all four cases within 1e-6 relative of the exact steady state of the discrete scheme:
//! with q = e^(iωΔt) and the Newmark relations between the phasors of z, v, a, the HHT equation
//! M a₁ + (1+α)(C v₁ + K z₁) − α(C v₀ + K z₀) = (1+α) f₁ − α f₀ becomes one complex 3×3 system
//! (for Newmark it is the continuous one at ω', also asserted, to 1e-12). Anything above
//! rounding and the 1e-11 transient residue is an error in the stepping or the contact law.
//! (c) The same through the production time loop of `src/sim/run.rs` (start procedure with the
//! moving-load state, contact law inside the step, pantograph stepping): `verify::rigid_rail_force`
//! replaces only the rail by a rigid one whose height is a nodal (w, θ = w′) sinusoid interpolated
//! by the element shape functions (Euler–Bernoulli limit, 0.05 m elements: cubic Hermite error
//! (2πh/λ)⁴/384 ≤ 5e-5 of the amplitude at the shortest λ = 0.83 m), at 130 and 60 km/h, for 2,
//! 12.5 and 20 Hz: within 0.5 % of the continuous closed form.

use nalgebra::{Complex, Matrix3, Matrix6, Vector3};
use ocrtol::model::{Pantograph, PantographSettings};
use ocrtol::sim::Integrator;
use ocrtol::sim::newmark::Coeffs;
use ocrtol::sim::verify::{pantograph_on_rigid_rail, rigid_rail_force};
use ocrtol::sim::{ModelSettings, Simulator, Solver};
use std::f64::consts::PI;

const KP: f64 = 50e3;
const DT: f64 = 5e-4;
/// Waiting time before the fit [s] (25 slowest time constants).
const WAIT: f64 = 25.0;
/// Least fit duration [s].
const FIT: f64 = 2.0;
/// Force amplitude the profile amplitude is chosen for [N].
const F_AMP: f64 = 20.0;

fn mat(a: &[f64; 9]) -> Matrix3<f64> {
    Matrix3::from_row_slice(a)
}

/// Closed-form contact-force phasor per metre of profile amplitude [N/m] at circular frequency
/// `w` [rad/s].
fn response(p: &Pantograph, w: f64) -> Complex<f64> {
    operator_response(
        p,
        Complex::new(-w * w, 0.0),
        Complex::new(0.0, w),
        Complex::ONE,
    )
}

/// Contact-force phasor per metre of profile amplitude [N/m] of
/// (s₂M + s₁C + K + k_p e₁e₁ᵀ) Z = k_p e₁ R, with the operators s₂ (of d²/dt²) and s₁ (of d/dt)
/// and the force weight `fw` scaling stiffness and load together.
fn operator_response(
    p: &Pantograph,
    s2: Complex<f64>,
    s1: Complex<f64>,
    fw: Complex<f64>,
) -> Complex<f64> {
    let (m, c) = (mat(&p.m), mat(&p.c));
    let mut k = mat(&p.k);
    k[(0, 0)] += KP;
    let d: Matrix3<Complex<f64>> = Matrix3::from_fn(|i, j| {
        s2 * m[(i, j)] + fw * (s1 * c[(i, j)] + Complex::new(k[(i, j)], 0.0))
    });
    let rhs = Vector3::new(fw * KP, Complex::ZERO, Complex::ZERO);
    let z = d.lu().solve(&rhs).expect("dynamic stiffness is regular");
    (z[0] - Complex::new(1.0, 0.0)) * KP
}

/// Exact steady-state phasor of the Newmark/HHT-α step (β = (1−α)²/4, γ = ½ − α) under the
/// sampled profile: with q = e^(iωΔt), the Newmark relations give V = Δt h A and Z = Δt² g A,
/// and the HHT equation weighs stiffness, damping and force by (1+α)q − α against M A q.
fn discrete_response(p: &Pantograph, w: f64, alpha: f64) -> Complex<f64> {
    let beta = 0.25 * (1.0 - alpha).powi(2);
    let gamma = 0.5 - alpha;
    let one = Complex::new(1.0, 0.0);
    let q = Complex::from_polar(1.0, w * DT);
    let h = (one * (1.0 - gamma) + q * gamma) / (q - one);
    let g = (h + one * (0.5 - beta) + q * beta) / (q - one);
    // A/Z = 1/(Δt² g), V/Z = h/(Δt g)
    let s2 = q / (g * DT * DT);
    let s1 = h / (g * DT);
    let fw = q * (1.0 + alpha) - one * alpha;
    operator_response(p, s2, s1, fw)
}

/// Slowest decay rate [1/s] of the damped chain in contact: eigenvalues of the state matrix.
fn slowest_decay(p: &Pantograph) -> f64 {
    let mi = mat(&p.m).try_inverse().unwrap();
    let mut k = mat(&p.k);
    k[(0, 0)] += KP;
    let (mk, mc) = (-mi * k, -mi * mat(&p.c));
    let a = Matrix6::from_fn(|i, j| match (i < 3, j < 3) {
        (true, true) => 0.0,
        (true, false) => f64::from(u8::from(j - 3 == i)),
        (false, true) => mk[(i - 3, j)],
        (false, false) => mc[(i - 3, j - 3)],
    });
    a.complex_eigenvalues()
        .iter()
        .map(|l| -l.re)
        .fold(f64::INFINITY, f64::min)
}

/// Least-squares fit of F̄ + A sin ωt + B cos ωt over records `n0..n1`: (F̄, A + iB).
fn fit(force: &[f64], w: f64, n0: usize, n1: usize) -> (f64, Complex<f64>) {
    let mut ata = Matrix3::<f64>::zeros();
    let mut atb = Vector3::<f64>::zeros();
    for (n, &f) in force.iter().enumerate().take(n1).skip(n0) {
        let t = DT * n as f64;
        let row = Vector3::new(1.0, (w * t).sin(), (w * t).cos());
        ata += row * row.transpose();
        atb += row * f;
    }
    let x = ata.lu().solve(&atb).unwrap();
    (x[0], Complex::new(x[1], x[2]))
}

#[test]
fn contact_force_matches_closed_form_frequency_response() {
    let p = Pantograph::new(&PantographSettings::default());
    let v = 130.0 / 3.6;
    let sigma = slowest_decay(&p);
    eprintln!(
        "slowest decay rate {sigma:.4} 1/s: transient after {WAIT} s ≈ {:.1e}",
        (-sigma * WAIT).exp()
    );
    assert!(
        sigma * WAIT > 24.0,
        "the wait no longer covers the transient"
    );
    for (name, c) in [
        ("Newmark", Coeffs::new(Integrator::Newmark, DT, 0.0)),
        ("HHT α = −0.05", Coeffs::new(Integrator::Hht, DT, -0.05)),
    ] {
        // (steps per period, held to the continuous closed form)
        for (per, continuous) in [(1000, true), (160, true), (152, false), (100, true)] {
            let f_hz = 1.0 / (DT * per as f64);
            let lambda = v / f_hz;
            let w = 2.0 * PI * f_hz;
            let h = response(&p, w);
            let h_disc = discrete_response(&p, w, c.alpha);
            if c.alpha == 0.0 {
                let w_warp = 2.0 / DT * (0.5 * w * DT).tan();
                let h_warp = response(&p, w_warp);
                let e = (h_disc - h_warp).norm() / h_warp.norm();
                assert!(e < 1e-12, "Newmark steady state vs ω': {e:e}");
            }
            let a = F_AMP / h.norm();
            let n0 = (WAIT / DT).round() as usize;
            let periods = (FIT / (DT * per as f64)).ceil() as usize;
            let n1 = n0 + periods * per;
            let tr = pantograph_on_rigid_rail(&p, c, KP, DT, n1, |t| {
                a * (2.0 * PI * v * t / lambda).sin()
            });
            let fmin = tr.force.iter().copied().fold(f64::INFINITY, f64::min);
            let (mean, fh) = fit(&tr.force, w, n0, n1);
            let err = (fh - h * a).norm() / (h * a).norm();
            let err_disc = (fh - h_disc * a).norm() / (h_disc * a).norm();
            eprintln!(
                "{name}, f = {f_hz:.4} Hz (λ = {lambda:.4} m, a = {:.3} µm): |F| = {:.5} N \
                 (closed form {:.5} N), phase {:.6} rad (closed form {:.6} rad), mean {mean:.4} \
                 N, min {fmin:.3} N; phasor error vs continuous {err:.2e}, vs discrete {err_disc:.2e}",
                a * 1e6,
                fh.norm(),
                (h * a).norm(),
                fh.arg(),
                h.arg(),
            );
            assert!(fmin > 50.0, "contact nearly lost: {fmin} N");
            if continuous {
                assert!(
                    err < 5e-3,
                    "{name}, {f_hz} Hz: {err:e} vs continuous closed form"
                );
            }
            assert!(
                err_disc < 1e-6,
                "{name}, {f_hz} Hz: {err_disc:e} vs discrete closed form"
            );
        }
    }
}

/// A straight section long enough for `duration` [s] at `speed_kmh`, run through the production
/// loop with a rigid rail (the FE rail is only needed for the contact shapes).
fn long_rigid_section(speed_kmh: f64, duration: f64) -> Simulator {
    let v = speed_kmh / 3.6;
    let spans = (v * duration / 8.0).ceil() as usize + 2;
    let mut s = ModelSettings::default();
    s.section.spans_m = Some(vec![8.0; spans]);
    s.rail.shear_factor = 1e9; // Euler–Bernoulli limit: Hermite interpolation of the profile
    s.rail.element_length_m = 0.05;
    s.run.speed_kmh = speed_kmh;
    s.run.x_start_m = Some(0.0);
    s.run.solver = Solver::Banded; // no modal basis: the rail is replaced anyway
    s.window.start_m = Some(0.0);
    s.window.end_m = Some(8.0 * spans as f64);
    Simulator::new(&s).unwrap()
}

#[test]
fn production_loop_on_rigid_rail_matches_closed_form() {
    let p = Pantograph::new(&PantographSettings::default());
    for speed_kmh in [130.0, 60.0] {
        let sim = long_rigid_section(speed_kmh, WAIT + FIT + 0.5);
        let v = sim.speed;
        for f in [2.0, 12.5, 20.0] {
            let w = 2.0 * PI * f;
            let h = response(&p, w);
            let a = F_AMP / h.norm();
            let lambda = v / f;
            let k = 2.0 * PI / lambda;
            let mut profile = vec![0.0; sim.rail.ndof()];
            for (node, &x) in sim.rail.mesh.node_x.iter().enumerate() {
                // x_c(t) = v t from x = 0, so r(t) = a sin(ωt)
                profile[2 * node] = a * (k * x).sin();
                profile[2 * node + 1] = a * k * (k * x).cos();
            }
            let force = rigid_rail_force(&sim, &profile);
            let n0 = (WAIT / DT).round() as usize;
            let per = (1.0 / (f * DT)).round() as usize;
            let n1 = n0 + per * ((FIT / DT) as usize / per);
            assert!(n1 < force.len(), "section too short");
            let fmin = force.iter().cloned().fold(f64::INFINITY, f64::min);
            let (_, got) = fit(&force, w, n0, n1);
            let want = h * a;
            let err = (got - want).norm() / want.norm();
            eprintln!(
                "production loop, {speed_kmh} km/h, f = {f} Hz (λ = {lambda:.3} m): |F| = {:.4} N \
                 (closed form {:.4} N), phase {:.5} rad ({:.5}), error {err:.2e}, min force {fmin:.1} N",
                got.norm(),
                want.norm(),
                got.arg(),
                want.arg()
            );
            assert!(fmin > 50.0, "contact nearly lost: {fmin} N");
            assert!(err < 5e-3, "{speed_kmh} km/h, {f} Hz: {err}");
        }
    }
}
