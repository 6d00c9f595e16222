//! Source: issue 7, "Command" and "Bad input".
//! Setup: the `ocrtol tolerance` binary on the bundled paper study (few samples) and on study
//! files with one bad `[limits]` key each.
//! Goal: bad limits → exit code 2 naming the key and value, nothing written; a limit that no σ
//! meets (std limit below the nominal std) or that the sample count cannot certify (uniform
//! errors, or the search method: with normal errors the exact method uses importance sampling
//! for p_loss_max, issue 12) → exit code 3 saying which limit and why; a good run → one JSON object with the documented keys, a σ* > 0,
//! T = 3σ*, and tolerance.json, thresholds.csv (one row per sample), curves.csv in the folder.

use crate::common::{self, assert_study_refused, run, tmpdir};

/// A study of the reference model with these `[limits]` lines: (folder, study file).
fn study_with(tag: &str, limits: &str) -> (std::path::PathBuf, std::path::PathBuf) {
    common::study_with(tag, &format!("[limits]\n{limits}"))
}

fn bad(tag: &str, limits: &str, must: &[&str]) {
    assert_study_refused(tag, "tolerance", &format!("[limits]\n{limits}"), must);
}

#[test]
fn bad_limits_are_named() {
    bad(
        "prob",
        "std_max_ratio = 0.3\nstd_exceed_prob = 1.5",
        &["limits.std_exceed_prob", "1.5"],
    );
    bad("ploss", "p_loss_max = 0", &["limits.p_loss_max", "0"]);
    bad("conf", "confidence = 0.4", &["limits.confidence", "0.4"]);
    bad("k", "k_tolerance = 0", &["limits.k_tolerance", "0"]);
    bad(
        "both",
        "std_max_ratio = 0.3\nstd_max_n = 20.0",
        &["limits.std_max_n", "not both"],
    );
    bad(
        "maxprob",
        "max_force_n = 200.0",
        &["limits.max_exceed_prob", "max_force_n"],
    );
    bad(
        "minonly",
        "min_exceed_prob = 0.01",
        &["limits.min_force_n", "0.01"],
    );
    bad("unknown", "std_max = 3", &["std_max"]);
    bad(
        "stdprobonly",
        "std_exceed_prob = 0.05",
        &["limits.std_exceed_prob", "no std limit"],
    );
}

fn no_answer(tag: &str, limits: &str, samples: &str, must: &[&str]) {
    no_answer_with(tag, limits, samples, "exact", must);
    no_answer_with(&format!("{tag}-search"), limits, samples, "search", must);
}

/// The same messages from both methods (the search checks before it searches).
fn no_answer_with(tag: &str, limits: &str, samples: &str, method: &str, must: &[&str]) {
    let (d, study) = study_with(tag, limits);
    let out = d.join("out");
    let (code, _, stderr) = run(&[
        "tolerance",
        study.to_str().unwrap(),
        "--samples",
        samples,
        "--method",
        method,
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 3, "{tag}: exit code {code}, stderr {stderr}");
    for m in must {
        assert!(stderr.contains(m), "{tag}: {m:?} not in {stderr:?}");
    }
    assert!(
        !out.join("tolerance.json").exists(),
        "{tag}: an answer was written"
    );
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn unreachable_limits_exit_3() {
    no_answer(
        "nominal",
        "std_max_n = 1.0",
        "400",
        &["limits.std_max_n", "σ = 0", "nominal window std"],
    );
    // with normal errors the exact method judges an uncertifiable p_loss_max by importance
    // sampling instead (issue 12, cli_rare_events); uniform errors keep the count's exit 3 in
    // both methods, and so does the search method with normal errors
    let must = &["limits.p_loss_max", "cannot be certified", "100 samples"];
    no_answer(
        "certify",
        "p_loss_max = 0.001\n[errors]\ndistribution = \"uniform\"",
        "100",
        must,
    );
    no_answer_with(
        "certify-normal-search",
        "p_loss_max = 0.001",
        "100",
        "search",
        must,
    );
}

#[test]
fn tolerance_json_and_files() {
    let d = tmpdir("good");
    let out = d.join("out");
    let (code, stdout, stderr) = run(&[
        "tolerance",
        "studies/support-height-errors.toml",
        "--samples",
        "400",
        "--json",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    let v: serde_json::Value = serde_json::from_str(stdout.trim()).expect("one JSON object");
    for k in [
        "format_version",
        "sigma_star_mm",
        "tolerance_mm",
        "active_limit",
        "criteria",
        "confirmation",
        "direct_samples",
        "elapsed_s",
    ] {
        assert!(v.get(k).is_some(), "missing {k}");
    }
    let s = v["sigma_star_mm"].as_f64().unwrap();
    let t = v["tolerance_mm"].as_f64().unwrap();
    eprintln!(
        "400 samples: σ* = {s:.3} mm, T = ±{t:.2} mm, active {}",
        v["active_limit"]
    );
    assert!(s > 1.0 && s < 30.0, "σ* = {s} mm");
    assert!((t - 3.0 * s).abs() < 1e-9);
    for c in v["criteria"].as_array().unwrap() {
        for k in ["estimate", "upper_bound", "limit"] {
            assert!(c.get(k).is_some(), "criterion without {k}");
        }
        assert!(c["upper_bound"].as_f64().unwrap() <= c["limit"].as_f64().unwrap());
    }
    // issue 11: units map covering every number, tool version and command line recorded
    common::assert_units_cover(&v, "tolerance --json");
    assert_eq!(v["units"]["sigma_star_mm"], "mm");
    assert_eq!(v["tool_version"], env!("CARGO_PKG_VERSION"));
    assert!(v["command_line"].as_str().unwrap().contains("tolerance"));
    // normal offsets: their standard deviation is σ
    assert_eq!(v["offset_std_at_sigma_star_mm"], v["sigma_star_mm"]);
    let thr = std::fs::read_to_string(out.join("thresholds.csv")).unwrap();
    assert_eq!(thr.lines().count(), 401);
    assert!(
        thr.starts_with(
            "sample,sigma_first_fail_loss_mm,sigma_first_fail_std_mm,sigma_affine_valid_until_mm,\
             method\n"
        ),
        "{thr:.200}"
    );
    assert!(out.join("curves.csv").exists() && out.join("tolerance.json").exists());
    std::fs::remove_dir_all(&d).unwrap();
}
