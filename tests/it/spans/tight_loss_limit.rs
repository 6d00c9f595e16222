//! Source: issue 19, first "Done when" item (and its measurement: a span study with
//! `p_loss_max = 1e-4` answered "none: … cannot be certified" while `ocrtol tolerance` on the
//! same study answered by importance sampling).
//! Setup: studies/span-whatif.toml with `p_loss_max = 1e-4`, 300 samples and one layout (8 m,
//! 130 km/h: the paper section, which is also the study's own section), run as a user runs it:
//! `ocrtol spans` (on one thread) and `ocrtol tolerance` (on all) with `--json`.
//! Goal: both exit 0; spans' layout has the σ*, tolerance and active limit (`p_loss_max`) that
//! tolerance reports, which judged contact loss by importance sampling (300 samples cannot
//! certify 1e-4: no failure gives an upper bound of 1 %). Also: the study has no refinement, so
//! spans.json records `refinement_s` as 0, not -0 (a regression of the same change). Equal to the last bit: both run the
//! one engine (`tolerance::design`) on the same section, samples and seed.

#[test]
fn spans_answers_a_tight_loss_limit_as_tolerance_does() {
    let d = crate::common::tmpdir("tight-loss");
    let text = std::fs::read_to_string("studies/span-whatif.toml").unwrap();
    let base = text.split("[spans]").next().unwrap();
    assert!(
        base.contains("p_loss_max = 0.01"),
        "the study's loss limit moved"
    );
    let study = base.replace("p_loss_max = 0.01", "p_loss_max = 1e-4")
        + "[spans]\nspan_m = 8.0\nspeed_kmh = 130.0\n";
    let path = d.join("tight.toml");
    std::fs::write(&path, study).unwrap();
    let p = path.to_str().unwrap();
    let common = ["--samples", "300", "--json", "--no-report", "--out"];
    let out_s = d.join("spans");
    // spans on one thread, tolerance on all: the importance-sampling answer does not depend on
    // the thread count either
    let mut args = vec!["spans", p, "--threads", "1"];
    args.extend(common);
    args.push(out_s.to_str().unwrap());
    let (code, spans, err) = crate::common::run_json(&args);
    assert_eq!(code, 0, "spans: {err}");
    let out_t = d.join("tol");
    let mut args = vec!["tolerance", p];
    args.extend(common);
    args.push(out_t.to_str().unwrap());
    let (code, tol, err) = crate::common::run_json(&args);
    assert_eq!(code, 0, "tolerance: {err}");
    assert!(
        tol["loss_importance_sampling"].is_object(),
        "tolerance did not judge the loss limit by importance sampling: {tol}"
    );
    assert_eq!(tol["active_limit"], "limits.p_loss_max");
    let l = &spans["layouts"][0];
    eprintln!(
        "8 m, 130 km/h: spans σ* {} mm, tolerance σ* {} mm",
        l["sigma_star_mm"], tol["sigma_star_mm"]
    );
    assert!(l["no_answer"].is_null(), "spans: {}", l["no_answer"]);
    assert_eq!(l["sigma_star_mm"], tol["sigma_star_mm"]);
    assert_eq!(l["tolerance_mm"], tol["tolerance_mm"]);
    assert_eq!(l["active_limit"], tol["active_limit"]);
    // regression (review of issue 19): without a refinement its time was written as -0.0 s
    let r = spans["refinement_s"].as_f64().unwrap();
    assert!(r == 0.0 && r.is_sign_positive(), "refinement_s = {r:?}");
    std::fs::remove_dir_all(&d).unwrap();
}
