//! Source: beam deflection tables (Timoshenko & Gere, "Mechanics of Materials"): an interior
//! span of a long continuous beam on equal spans under a uniform load w deflects at mid-span by
//! w·L⁴/(384·EI) below its supports (symmetry clamps the rail over every interior support; shear
//! adds w·L²/(8·κGA)); a span clamped at one end and simply supported at the other, by about
//! w·L⁴/(185·EI).
//! Setup: the paper section without flange mass (the rail's own weight only), regular spans of
//! 8 m; `Simulator::span_sags`, the sag of every span from the chord of its supports.
//! Goal: every interior regular span (ten spans away from the ends) sags as the clamped beam to
//! 0.5 % (what remains is the elastic supports' uneven settlement near the ends, 0.1 % there);
//! the largest sag (`static_sag`) is the first (or last) regular span next to the short end spans, which
//! clamp it less: between the two closed forms. With the flanges' weight the sag grows.

use ocrtol::sim::{ModelSettings, Simulator};

#[test]
fn interior_span_sag_is_the_clamped_beam_deflection() {
    let mut s = ModelSettings::default();
    s.flange.mass_kg = 0.0;
    let sim = Simulator::new(&s).unwrap();
    let p = s.rail.beam_props();
    let w = p.rho_a * s.rail.gravity_m_s2;
    let l = 8.0_f64;
    let clamped = w * l.powi(4) / (384.0 * p.ei) + w * l * l / (8.0 * p.kga);
    let propped = w * l.powi(4) / (185.0 * p.ei);
    let sags = sim.span_sags();
    let n = sags.len();
    for (i, &sag) in sags.iter().enumerate().take(n - 13).skip(13) {
        assert!(
            ((sag - clamped) / clamped).abs() < 0.005,
            "span {i}: sag {sag} m against {clamped} m"
        );
    }
    let worst = sim.static_sag();
    let first_regular = sags[3].max(sags[n - 4]);
    eprintln!(
        "interior {:.4} mm (closed form {:.4}), largest {:.4} mm (propped {:.4})",
        sags[n / 2] * 1e3,
        clamped * 1e3,
        worst * 1e3,
        propped * 1e3
    );
    assert_eq!(worst, first_regular, "{sags:?}");
    assert!(worst > clamped && worst < propped, "{worst} m");
    let with_flanges = Simulator::new(&ModelSettings::default())
        .unwrap()
        .static_sag();
    assert!(with_flanges > worst * 1.01, "{with_flanges} vs {worst}");
}
