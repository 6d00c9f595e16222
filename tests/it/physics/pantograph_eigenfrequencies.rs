//! Source: issue 6: the pantograph's eigenfrequencies, free and with the contact spring to
//! ground, against the 3×3 closed-form eigenproblem det(K − ω²M) = 0, a cubic in λ = ω² solved
//! analytically (trigonometric form, three real roots since M > 0 and K ≥ 0 are symmetric).
//! Newmark average acceleration stretches the period of a mode: ω̄Δt = 2·atan(ωΔt/2) (Hughes,
//! The Finite Element Method, §9.3; the step is the trapezoidal rule on (u, v)).
//! Setup: the docs/model.md pantograph with its dampers set to 0 through the settings, free
//! (k₃ = 1 N/m to the car body) and with k_p = 50e3 N/m from the head to a rigid rail. Oracle:
//! nalgebra's symmetric eigensolver of M^(−1/2) K M^(−1/2). Production: each mode's free
//! vibration stepped by the simulator's pantograph code (`verify::pantograph_free_vibration`:
//! `PanLanes` predict/correct, the contact spring solved inside the step as in run.rs),
//! Newmark, Δt = 0.5 ms, started at rest from the closed-form mode shape (so a single mode
//! oscillates: Newmark keeps the modes uncoupled), 100 periods; the frequency is read off the
//! zero crossings of the largest component (linear interpolation between records, slope of
//! crossing time against crossing number by least squares).
//! Goal: closed form = oracle within 1e-10 relative (rounding of the trigonometric form on
//! eigenvalues up to 6e4 apart; the smallest root from Vieta); measured frequency, corrected for the Newmark elongation
//! (ω = (2/Δt)·tan(ω̄Δt/2)), = closed form within 1e-6 relative, far below the uncorrected
//! elongation of the highest mode with contact ((ωΔt)²/12 ≈ 1.4e-4), which is also asserted to
//! be seen (measured uncorrected error within 5 % of the predicted elongation, for modes whose
//! elongation is above 1e-5). The interpolation error of a zero crossing is O((ωΔt)²)·Δt per
//! crossing and averages out over 200 crossings; the lowest free mode (0.0376 Hz, ωΔt = 1.2e-4)
//! is further limited by rounding: the step carries its stiffness only as a (ωΔt)² ≈ 1.4e-8
//! part of a₀M, so ω² is resolved to ≈ 1e-16/1.4e-8 ≈ 1e-8 relative. Hence 1e-6.

use nalgebra::{Matrix3, SymmetricEigen, Vector3};
use ocrtol::model::{Pantograph, PantographSettings};
use ocrtol::sim::Integrator;
use ocrtol::sim::newmark::Coeffs;
use ocrtol::sim::verify::pantograph_free_vibration;
use std::f64::consts::PI;

const KP: f64 = 50e3;
const DT: f64 = 5e-4;
const PERIODS: f64 = 100.0;

/// Roots λ = ω² of det(K − λM) = 0 for diagonal M, ascending, by the trigonometric form of the
/// cubic λ³ − c₂λ² + c₁λ − c₀ = 0 (coefficients of the characteristic polynomial of M⁻¹K).
fn cubic_roots(m: &[f64; 3], k: &Matrix3<f64>) -> [f64; 3] {
    let a = Matrix3::from_fn(|i, j| k[(i, j)] / m[i]);
    let c2 = a.trace();
    let c1 = a[(0, 0)] * a[(1, 1)] - a[(0, 1)] * a[(1, 0)] + a[(0, 0)] * a[(2, 2)]
        - a[(0, 2)] * a[(2, 0)]
        + a[(1, 1)] * a[(2, 2)]
        - a[(1, 2)] * a[(2, 1)];
    let c0 = a.determinant();
    // λ = t + c₂/3: t³ + p t + q = 0
    let p = c1 - c2 * c2 / 3.0;
    let q = -2.0 * c2.powi(3) / 27.0 + c2 * c1 / 3.0 - c0;
    let r = 2.0 * (-p / 3.0).sqrt();
    let phi = ((3.0 * q / (p * r)).clamp(-1.0, 1.0)).acos() / 3.0;
    let mut l: [f64; 3] =
        std::array::from_fn(|j| r * (phi - 2.0 * PI * j as f64 / 3.0).cos() + c2 / 3.0);
    l.sort_by(f64::total_cmp);
    // The smallest root from Vieta (c₀ = λ₁λ₂λ₃): the trigonometric form gives it only to the
    // absolute rounding of the largest one, 5e4 times larger in the free case.
    l[0] = c0 / (l[1] * l[2]);
    l
}

/// Mode shape of eigenvalue `l`: cross product of two rows of K − λM.
fn mode_shape(m: &[f64; 3], k: &Matrix3<f64>, l: f64) -> [f64; 3] {
    let d = Matrix3::from_fn(|i, j| k[(i, j)] - if i == j { l * m[i] } else { 0.0 });
    let x: Vector3<f64> = d.row(0).transpose().cross(&d.row(2).transpose());
    let x = x / x.amax();
    [x[0], x[1], x[2]]
}

/// Frequency [Hz] from the zero crossings of `u` (records at step DT).
fn zero_crossing_frequency(u: &[f64]) -> f64 {
    let t: Vec<f64> = u
        .windows(2)
        .enumerate()
        .filter(|(_, w)| w[0] != 0.0 && (w[0] > 0.0) != (w[1] > 0.0))
        .map(|(n, w)| DT * (n as f64 + w[0] / (w[0] - w[1])))
        .collect();
    assert!(t.len() > 10, "{} crossings", t.len());
    let n = t.len() as f64;
    let mj = (n - 1.0) / 2.0;
    let mt = t.iter().sum::<f64>() / n;
    let (mut sjt, mut sjj) = (0.0, 0.0);
    for (j, &tj) in t.iter().enumerate() {
        sjt += (j as f64 - mj) * (tj - mt);
        sjj += (j as f64 - mj).powi(2);
    }
    // half a period per crossing
    1.0 / (2.0 * sjt / sjj)
}

#[test]
fn pantograph_eigenfrequencies_match_the_cubic() {
    let s = PantographSettings {
        damping_ns_per_m: [0.0; 3],
        ..Default::default()
    };
    let p = Pantograph::new(&s);
    let m = s.masses_kg;
    let c = Coeffs::new(Integrator::Newmark, DT, 0.0);
    for (name, kp) in [("free", 0.0), ("contact spring to ground", KP)] {
        let mut k = Matrix3::from_row_slice(&p.k);
        k[(0, 0)] += kp;
        let l = cubic_roots(&m, &k);
        let ms = Matrix3::from_fn(|i, j| k[(i, j)] / (m[i] * m[j]).sqrt());
        let mut oracle: Vec<f64> = SymmetricEigen::new(ms)
            .eigenvalues
            .iter()
            .copied()
            .collect();
        oracle.sort_by(f64::total_cmp);
        for j in 0..3 {
            let w = l[j].sqrt();
            let f_cf = w / (2.0 * PI);
            let f_or = oracle[j].sqrt() / (2.0 * PI);
            let e_or = (f_cf / f_or - 1.0).abs();
            let z0 = mode_shape(&m, &k, l[j]);
            let big = (0..3)
                .max_by(|&a, &b| z0[a].abs().total_cmp(&z0[b].abs()))
                .unwrap();
            let steps = (PERIODS / f_cf / DT).ceil() as usize;
            let tr = pantograph_free_vibration(&p, c, kp, z0, steps);
            let u: Vec<f64> = tr.z.iter().map(|z| z[big]).collect();
            let f_meas = zero_crossing_frequency(&u);
            let wbar = 2.0 * PI * f_meas;
            let f_corr = 2.0 / DT * (0.5 * wbar * DT).tan() / (2.0 * PI);
            let e_corr = (f_corr / f_cf - 1.0).abs();
            let elong = (w * DT) / (2.0 * (0.5 * w * DT).atan()) - 1.0;
            let e_raw = f_cf / f_meas - 1.0;
            eprintln!(
                "{name}, mode {}: closed form {f_cf:.9} Hz, oracle {f_or:.9} Hz ({e_or:.1e}); \
                 stepped {f_meas:.9} Hz, period elongation {e_raw:.3e} (predicted {elong:.3e}), \
                 corrected {f_corr:.9} Hz ({e_corr:.1e}); shape {z0:.4?}",
                j + 1
            );
            assert!(e_or < 1e-10, "{name} mode {}: oracle {e_or:e}", j + 1);
            assert!(e_corr < 1e-6, "{name} mode {}: stepped {e_corr:e}", j + 1);
            if elong > 1e-5 {
                assert!(
                    (e_raw / elong - 1.0).abs() < 0.05,
                    "{name} mode {}: elongation {e_raw:e} vs {elong:e}",
                    j + 1
                );
            }
        }
    }
}
