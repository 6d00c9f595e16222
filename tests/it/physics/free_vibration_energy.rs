//! Source: Hughes, The Finite Element Method, §9.1.3: Newmark average acceleration conserves
//! the energy of an undamped linear system exactly (up to rounding).
//! Setup: the paper section's rail (banded, supports included), damping 0, released at rest
//! from its gravity-sag shape, Δt = 0.5 ms, 1 s (2000 steps).
//! Goal: ½vᵀMv + ½uᵀKu stays constant to 1e-6 relative (the bound).

use ocrtol::model::{
    DampingSettings, FlangeSettings, RailModel, RailSettings, Section, SectionSettings,
};
use ocrtol::sim::Integrator;
use ocrtol::sim::newmark::Coeffs;
use ocrtol::sim::verify::free_vibration_energy;

#[test]
fn undamped_free_vibration_conserves_energy() {
    let sec = Section::new(&SectionSettings::default()).unwrap();
    let d = DampingSettings {
        alpha_per_s: 0.0,
        beta_s: 0.0,
    };
    let rail = RailModel::new(
        &sec,
        &RailSettings::default(),
        &FlangeSettings::default(),
        &d,
    )
    .unwrap();
    let mut u0 = rail.f_gravity.clone();
    rail.k.ldlt().unwrap().solve_in_place(&mut u0);
    let e = free_vibration_energy(
        &rail,
        Coeffs::new(Integrator::Newmark, 5e-4, 0.0),
        &u0,
        2000,
    )
    .unwrap();
    let e0 = e[0];
    assert!(e0 > 0.0);
    let worst = e.iter().map(|x| ((x - e0) / e0).abs()).fold(0.0, f64::max);
    eprintln!("energy {e0:.6e} J, largest relative drift {worst:.2e}");
    assert!(worst < 1e-6, "energy drift {worst:e}");
}
