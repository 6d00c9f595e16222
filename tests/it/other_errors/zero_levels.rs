//! Source: issue 23, verification: "With every new error at 0 the results equal today's bit for
//! bit" and "Position errors of 0 mm with a non-zero seed give the nominal mesh exactly".

use super::{parts, short_study};
use crate::common::{run_json, study_with};
use ocrtol::model::ElementLibrary;

// What: the installed section of an all-zero θ. Setup: the short study with stiffness, support
// and flange position errors switched on (so θ has every kind of parameter) and a seed ≠ 0.
// Goal: the installed simulator of θ = 0 has the nominal mesh, stiffness matrix, static state and
// force record bit for bit, and the simulator of the nominal section itself too.
#[test]
fn zero_theta_installs_the_nominal_section() {
    let study = short_study(
        "[errors.support_stiffness]\ncv = 0.1\n[errors.support_position]\nsigma_mm = 20.0\n\
         [errors.flange_position]\nsigma_mm = 100.0\n",
    );
    let (sim, _, errors) = parts(&study);
    assert!(errors.params().len() > 20);
    let lib = ElementLibrary::new();
    let zero = vec![0.0; errors.params().len()];
    for installed in [
        sim.installed(&errors.section(&zero), &lib).unwrap(),
        sim.installed(&sim.rail.section, &lib).unwrap(),
    ] {
        assert_eq!(installed.rail.mesh, sim.rail.mesh);
        assert_eq!(installed.rail.k, sim.rail.k);
        assert_eq!(installed.u_static, sim.u_static);
        let z = vec![0.0; sim.supports()];
        assert_eq!(
            installed.simulate_offsets(&z).force,
            sim.simulate_offsets(&z).force
        );
    }
    // a non-zero θ does move the mesh (the test above can fail)
    let moved = sim
        .installed(&errors.section(&errors.theta(3)), &lib)
        .unwrap();
    assert_ne!(moved.rail.mesh.node_x, sim.rail.mesh.node_x);
    assert_eq!(moved.rail.mesh.node_x.len(), sim.rail.mesh.node_x.len());
}

// What: `ocrtol tolerance` with every new error at level 0. Setup: a short study, once without
// the tables and once with `[errors.support_stiffness] cv = 0`, `[errors.support_position]
// sigma_mm = 0` and `[errors.flange_position] sigma_mm = 0`, 300 samples. Goal: the same σ*
// bit for bit, the exact method, and no multi-fidelity answer.
#[test]
fn zero_levels_give_the_heights_alone_bit_for_bit() {
    let body = "[section]\nspans_m = [8.0, 8.0, 8.0, 8.0, 8.0, 8.0, 8.0, 8.0]\n[run]\nx_start_m = 0.0\n\
                [window]\nstart_m = 16.0\nend_m = 48.0\n[errors]\nsamples = 300\n";
    let zero = "[errors.support_stiffness]\ncv = 0.0\n[errors.support_position]\nsigma_mm = 0.0\n\
                [errors.flange_position]\nsigma_mm = 0.0\n";
    let mut sigma = Vec::new();
    for (tag, extra) in [("plain", ""), ("zero", zero)] {
        let (d, study) = study_with(tag, &format!("{body}{extra}"));
        let out = d.join("out");
        let (code, v, err) = run_json(&[
            "tolerance",
            study.to_str().unwrap(),
            "--json",
            "--no-report",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_eq!(code, 0, "{err}");
        assert_eq!(v["method"], "exact");
        assert!(v.get("multifidelity").is_none(), "{tag}");
        sigma.push(v["sigma_star_mm"].as_f64().unwrap());
        std::fs::remove_dir_all(&d).unwrap();
    }
    assert_eq!(sigma[0].to_bits(), sigma[1].to_bits(), "{sigma:?}");
}
