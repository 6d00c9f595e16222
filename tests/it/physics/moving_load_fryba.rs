//! Source: Frýba, Vibration of Solids and Structures under Moving Loads (1972), §1.3: a
//! constant force F moving at speed v over a simply supported Euler–Bernoulli beam,
//! w(x,t) = (2F/ρAL) Σₙ sin(nπx/L) [sin Ωₙt − (Ωₙ/ωₙ) sin ωₙt] / (ωₙ² − Ωₙ²), Ωₙ = nπv/L.
//! Setup: the rail's cross-section, one 8 m span on two very stiff supports (1e12 N/m), no
//! damping, no gravity, F = 105 N down, v = 130 km/h, Δt = 0.5 ms, 0.2 m elements.
//! Goal: the mid-span deflection history during the crossing within 1 % of its peak (the
//! issue's bound; Timoshenko shear changes the static deflection by φ = 12EI/(κGAL²) ≈ 0.2 %
//! at this length, rotary inertia by less).

use ocrtol::model::{
    DampingSettings, FlangeSettings, RailModel, RailSettings, Section, SectionSettings,
};
use ocrtol::sim::Integrator;
use ocrtol::sim::newmark::Coeffs;
use ocrtol::sim::verify::moving_force;

#[test]
fn moving_force_midspan_deflection_matches_fryba() {
    let l = 8.0;
    let sec = Section::new(&SectionSettings {
        spans_m: Some(vec![l]),
        flange_min_span_m: 100.0,
        support_stiffness_n_per_m: 1e12,
        ..Default::default()
    })
    .unwrap();
    let rs = RailSettings {
        gravity_m_s2: 0.0,
        ..Default::default()
    };
    let rail = RailModel::new(
        &sec,
        &rs,
        &FlangeSettings::default(),
        &DampingSettings {
            alpha_per_s: 0.0,
            beta_s: 0.0,
        },
    )
    .unwrap();
    let (f, v, dt) = (105.0, 130.0 / 3.6, 5e-4);
    let steps = (l / v / dt).floor() as usize;
    let mid = rail
        .mesh
        .node_x
        .iter()
        .position(|&x| (x - l / 2.0).abs() < 1e-9)
        .unwrap();
    let fe = moving_force(
        &rail,
        Coeffs::new(Integrator::Newmark, dt, 0.0),
        f,
        v,
        dt,
        steps,
        2 * mid,
    )
    .unwrap();
    let p = rail.props;
    let analytic = |t: f64| -> f64 {
        let mut w = 0.0;
        for n in 1..=60 {
            let nf = n as f64;
            let wn = (nf * std::f64::consts::PI / l).powi(2) * (p.ei / p.rho_a).sqrt();
            let om = nf * std::f64::consts::PI * v / l;
            w += (nf * std::f64::consts::PI / 2.0).sin()
                * ((om * t).sin() - om / wn * (wn * t).sin())
                / (wn * wn - om * om);
        }
        -2.0 * f / (p.rho_a * l) * w
    };
    let peak = (0..=steps)
        .map(|n| analytic(n as f64 * dt).abs())
        .fold(0.0, f64::max);
    let worst = (0..=steps)
        .map(|n| (fe[n] - analytic(n as f64 * dt)).abs())
        .fold(0.0, f64::max);
    eprintln!(
        "peak {:.4} mm, worst error {:.4} % of peak",
        peak * 1e3,
        worst / peak * 100.0
    );
    assert!(peak > 1e-4, "peak deflection {peak} m");
    assert!(
        worst < 0.01 * peak,
        "worst error {worst} m vs peak {peak} m"
    );
}
