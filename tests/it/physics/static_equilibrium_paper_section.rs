//! Source: docs/model.md, the paper section (50 supports, 43 flanges, gravity on rail and flanges).
//! Setup: static equilibrium of the rail alone at the nominal support heights.
//! Goal: the support reactions add up to the total weight to 1e-9 relative (global
//! equilibrium of the assembled system), and each regular support carries about its
//! tributary weight (simple-beam shares of rail and flange weight).

use ocrtol::sim::{ModelSettings, Simulator};

#[test]
fn reactions_balance_the_weight() {
    let s = ModelSettings::default();
    let sim = Simulator::new(&s).unwrap();
    let n = sim.supports();
    let zero = vec![0.0; n];
    let u = sim.static_rail(&zero);
    let r = sim.support_reactions(&u, &zero);
    let g = s.rail.gravity_m_s2;
    let rho_a = s.rail.area_m2 * s.rail.density_kg_m3;
    let flanges = sim.rail.section.flange_x.len() as f64;
    let weight = rho_a * g * 362.0 + flanges * s.flange.mass_kg * g;
    let sum: f64 = r.iter().sum();
    assert!(
        ((sum - weight) / weight).abs() < 1e-9,
        "{sum} vs {weight} N"
    );

    // Tributary weight of a regular interior support: half of each adjacent 8 m span of rail,
    // plus the flange shares by the lever rule (flange 2 m after the left support of a span:
    // 3/4 to the left support, 1/4 to the right one).
    let xs = &sim.rail.section.support_x;
    let trib = rho_a * g * 8.0 + s.flange.mass_kg * g * (0.75 + 0.25);
    // Interior supports far from the end spans: continuity of the rail moves load between
    // neighbours (measured 0.15 % here); 1 % leaves room without hiding a wrong share.
    let mut worst: f64 = 0.0;
    for i in 6..n - 6 {
        assert!((xs[i] - xs[i - 1] - 8.0).abs() < 1e-9);
        worst = worst.max(((r[i] - trib) / trib).abs());
    }
    eprintln!("worst tributary deviation {:.3} %", worst * 100.0);
    assert!(
        worst < 0.01,
        "largest deviation from the tributary weight {:.2} %",
        worst * 100.0
    );
}
