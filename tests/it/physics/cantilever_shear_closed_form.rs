//! Source: Timoshenko & Gere, Mechanics of Materials: tip deflection of a cantilever with
//! shear, δ = PL³/(3EI) + PL/(κGA).
//! Setup: the rail's cross-section, L = 1 m clamped at x = 0, 10 and 3 IIE elements, tip load P.
//! Goal: the interdependent-interpolation element is exact for nodal loads, so the FE tip
//! deflection equals the closed form to rounding (1e-9 relative, as the issue asks).

use ocrtol::model::RailSettings;
use ocrtol::model::band::SymBand;
use ocrtol::model::beam;

fn tip_deflection(ne: usize, l: f64, p: f64, props: &beam::BeamProps) -> f64 {
    let le = l / ne as f64;
    let k = beam::stiffness(props, le);
    // DOFs 0,1 of the clamped node are removed: reduced DOF = global − 2.
    let n = 2 * ne;
    let mut a = SymBand::zeros(n, 3);
    for e in 0..ne {
        for r in 0..4 {
            for c in 0..=r {
                let (gr, gc) = (2 * e + r, 2 * e + c);
                if gr >= 2 && gc >= 2 {
                    a.add(gr - 2, gc - 2, k[r * 4 + c]);
                }
            }
        }
    }
    let mut f = vec![0.0; n];
    f[n - 2] = p;
    a.ldlt().unwrap().solve_in_place(&mut f);
    f[n - 2]
}

#[test]
fn cantilever_tip_deflection_with_shear_is_exact() {
    let props = RailSettings::default().beam_props();
    let (l, p) = (1.0f64, -1000.0f64);
    let exact = p * l.powi(3) / (3.0 * props.ei) + p * l / props.kga;
    for ne in [3, 10] {
        let fe = tip_deflection(ne, l, p, &props);
        eprintln!(
            "ne = {ne}: relative error {:.1e}",
            ((fe - exact) / exact).abs()
        );
        assert!(
            ((fe - exact) / exact).abs() < 1e-9,
            "ne = {ne}: {fe} vs {exact}"
        );
    }
    // The shear part is not negligible here (it is what the test is about): > 1 % of the total.
    assert!((p * l / props.kga / exact).abs() > 0.01);
}
