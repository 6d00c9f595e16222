//! Source: Euler–Bernoulli beam theory (e.g. Clough & Penzien, Dynamics of Structures):
//! a simply supported beam has ωₙ = (nπ/L)² √(EI/ρA).
//! Setup: the rail's EI and ρA, L = 8 m (one span), 0.2 m IIE elements, Euler–Bernoulli limit
//! (κGA × 1e6, no rotary inertia), w = 0 at both ends; eigenpairs by the project's banded
//! Sturm-bisection solver.
//! Goal: the first 5 eigenfrequencies within 0.5 % of the analytic values (the bound).

use ocrtol::model::RailSettings;
use ocrtol::model::band::SymBand;
use ocrtol::model::beam;
use ocrtol::model::modal::modal_basis;

#[test]
fn first_five_modes_of_simply_supported_beam() {
    let mut props = RailSettings::default().beam_props();
    props.kga *= 1e6;
    props.rho_i = 0.0;
    let (l, ne) = (8.0, 40);
    let le = l / ne as f64;
    let ke = beam::stiffness(&props, le);
    let me = beam::mass(&props, le);
    let nfull = 2 * (ne + 1);
    // kept DOFs: all but w at node 0 and w at node ne
    let keep: Vec<usize> = (0..nfull).filter(|&d| d != 0 && d != 2 * ne).collect();
    let mut map = vec![usize::MAX; nfull];
    for (i, &d) in keep.iter().enumerate() {
        map[d] = i;
    }
    let mut k = SymBand::zeros(keep.len(), 3);
    let mut m = SymBand::zeros(keep.len(), 3);
    for e in 0..ne {
        for r in 0..4 {
            for c in 0..=r {
                let (gr, gc) = (map[2 * e + r], map[2 * e + c]);
                if gr != usize::MAX && gc != usize::MAX {
                    k.add(gr, gc, ke[r * 4 + c]);
                    m.add(gr, gc, me[r * 4 + c]);
                }
            }
        }
    }
    let b = modal_basis(&k, &m, 200.0, 10).unwrap();
    assert!(b.modes >= 5, "found {} modes below 200 Hz", b.modes);
    for n in 1..=5 {
        let exact = (n as f64 * std::f64::consts::PI / l).powi(2) * (props.ei / props.rho_a).sqrt();
        let fe = b.omega2[n - 1].sqrt();
        let rel = (fe - exact) / exact;
        eprintln!(
            "mode {n}: {:.4} Hz vs {:.4} Hz analytic ({:+.4} %)",
            fe / std::f64::consts::TAU,
            exact / std::f64::consts::TAU,
            rel * 100.0
        );
        assert!(
            rel.abs() < 5e-3,
            "mode {n}: {fe} vs {exact} rad/s ({:.4} %)",
            rel * 100.0
        );
    }
}
