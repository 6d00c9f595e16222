//! Source: issue 23, "`montecarlo` and `tolerance` accept the new errors", "`--method
//! multifidelity` is the default when any non-affine error is present; `--method direct` stays
//! the plain reference", and the report's evidence.
//! Setup: a short study (eight 8 m spans) with stiffness cv 10 % and support position σ 20 mm,
//! 300 samples, 50 to 200 direct simulations (at least ⌈1.645/0.01⌉ = 165 for p_loss_max = 0.01).
//! Goal: `montecarlo` answers by multi-fidelity by default and its mean window std agrees with
//! `--method direct` (every sample simulated) within their combined 99 % intervals at every σ
//! (the same samples: a sanity check of the plumbing, the independent comparison is
//! `mf_against_direct`); `tolerance` answers by multi-fidelity, with the table of levels, and
//! the report shows the answer, the table and multifidelity.svg.

use crate::common::{run, run_json, study_with};

const BODY: &str = "[section]\nspans_m = [8.0, 8.0, 8.0, 8.0, 8.0, 8.0, 8.0, 8.0]\n[run]\nx_start_m = 0.0\n\
                    [window]\nstart_m = 16.0\nend_m = 48.0\n\
                    [errors]\nsigma_mm = [4.0, 8.0]\nsamples = 300\n\
                    [errors.support_stiffness]\ncv = 0.1\n[errors.support_position]\nsigma_mm = 20.0\n\
                    [errors.multifidelity]\ndirect_min = 50\ndirect_max = 200\n";

#[test]
fn montecarlo_and_tolerance_take_other_errors() {
    let (d, study) = study_with("mf-cmd", BODY);
    let s = study.to_str().unwrap();
    let mut means = Vec::new();
    for (tag, method) in [("mf", None), ("direct", Some("direct"))] {
        let out = d.join(tag);
        let mut args = vec!["montecarlo", s, "--json", "--no-report", "--out"];
        args.push(out.to_str().unwrap());
        if let Some(m) = method {
            args.extend(["--method", m]);
        }
        let (code, v, err) = run_json(&args);
        assert_eq!(code, 0, "{tag}: {err}");
        assert_eq!(v["method"], method.unwrap_or("multifidelity"), "{tag}");
        assert!(out.join("multifidelity.json").exists());
        let est = v["estimates"].as_array().unwrap().clone();
        assert_eq!(est.len(), 2);
        means.push(est);
    }
    for (mf, direct) in means[0].iter().zip(&means[1]) {
        let (a, b) = (&mf["mean_std_n"], &direct["mean_std_n"]);
        let diff = (a["estimate"].as_f64().unwrap() - b["estimate"].as_f64().unwrap()).abs();
        let se = a["se"].as_f64().unwrap().hypot(b["se"].as_f64().unwrap());
        assert!(
            diff <= 2.576 * se,
            "σ {}: {diff} against se {se}",
            mf["sigma_mm"]
        );
    }
    let out = d.join("tol");
    let (code, stdout, err) = run(&["tolerance", s, "--out", out.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(
        stdout.contains("height σ* given support stiffness cv 10 %"),
        "{stdout}"
    );
    assert!(
        stdout.contains("height σ* against each other error's level"),
        "{stdout}"
    );
    let v: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("tolerance.json")).unwrap()).unwrap();
    let m = &v["multifidelity"];
    assert_eq!(m["method"], "multifidelity");
    assert!(m["direct"].as_u64().unwrap() <= 200);
    assert_eq!(m["table"].as_array().unwrap().len(), 6);
    assert!(m["scan"]["sigma_star_mm"].as_f64().unwrap() > 0.0);
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.contains("Height σ* against each other error"));
    assert!(html.contains("<figure id=\"multifidelity\">"));
    assert!(out.join("multifidelity.svg").exists());
    std::fs::remove_dir_all(&d).unwrap();
}
