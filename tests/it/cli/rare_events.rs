//! Source: issue 12, item 3 (`montecarlo --rare-events`, the tolerance search's use of the IS
//! interval when p_loss_max is below what the sample count can certify, the message for other
//! distributions).
//! Setup: the paper study; `montecarlo --rare-events` at σ = 6 and 10 mm with 300 samples; the
//! same study with `p_loss_max = 0.0001` through `tolerance --samples 2000` (no failure among
//! 2 000 samples still bounds P at 1.5e-3 > 1e-4); the study with uniform errors.
//! Goal: each case has `p_loss_is` {`estimate`, `std_error`, `ci`} and `p_loss_bounds` with
//! lower ≤ estimate ≤ upper and units; the tolerance answer says it judged contact loss by
//! importance sampling, its loss σ* is where the IS bound meets 1e-4 (the bound at σ* within
//! [0.5, 1] × 1e-4), and σ* is below the 11.2–11.6 mm of p_loss_max = 0.01; uniform errors exit
//! 2 naming the distribution.

use crate::common::{
    PAPER_STUDY, assert_refused, assert_units_cover, paper_study_with, run, tmpdir,
};

#[test]
fn montecarlo_rare_events_json() {
    let d = tmpdir("rare-mc");
    let (code, out, err) = run(&[
        "montecarlo",
        PAPER_STUDY,
        "--samples",
        "300",
        "--sigma-mm",
        "6,10",
        "--rare-events",
        "--is-samples",
        "4000",
        "--json",
        "--no-report",
        "--out",
        d.join("out").to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_units_cover(&v, "--json");
    let mut last = 0.0;
    for c in v["cases"].as_array().unwrap() {
        let e = c["p_loss_is"]["estimate"].as_f64().unwrap();
        let se = c["p_loss_is"]["std_error"].as_f64().unwrap();
        let (lo, hi) = (
            c["p_loss_bounds"][0].as_f64().unwrap(),
            c["p_loss_bounds"][1].as_f64().unwrap(),
        );
        assert!(lo <= e && e <= hi && se > 0.0 && se < 0.05 * e, "{c}");
        assert!(c["p_loss_is"]["ci"][0].as_f64().unwrap() <= e);
        assert_eq!(c["is_samples"], 4000);
        assert!(e > last);
        last = e;
    }
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn tolerance_judges_a_rare_loss_limit_by_importance_sampling() {
    let d = tmpdir("rare-tol");
    let study = paper_study_with(&d, "rare.toml", "p_loss_max = 0.01", "p_loss_max = 0.0001");
    let (code, out, err) = run(&[
        "tolerance",
        study.to_str().unwrap(),
        "--samples",
        "2000",
        "--json",
        "--no-report",
        "--out",
        d.join("out").to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let l = &v["loss_importance_sampling"];
    assert!(
        l["reason"]
            .as_str()
            .unwrap()
            .contains("importance sampling"),
        "{l}"
    );
    let star = v["sigma_star_mm"].as_f64().unwrap();
    let loss_star = l["sigma_star_mm"].as_f64().unwrap();
    assert!(
        star <= loss_star + 1e-12 && star < 11.0,
        "{star} {loss_star}"
    );
    let up = l["upper_bound"].as_f64().unwrap();
    assert!(up <= 1e-4 && up > 0.5e-4, "{up}");
    assert_units_cover(&v, "--json");
    // uniform errors: no rare-event estimate
    let uni = paper_study_with(
        &d,
        "uniform.toml",
        "distribution = \"normal\"",
        "distribution = \"uniform\"",
    );
    let args = [
        "montecarlo",
        uni.to_str().unwrap(),
        "--rare-events",
        "--samples",
        "10",
    ];
    assert_refused("uniform", &args, &["normal", "uniform"]);
    std::fs::remove_dir_all(&d).unwrap();
}
