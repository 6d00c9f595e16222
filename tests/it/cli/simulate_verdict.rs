//! Source: issue 21, part 5 (`simulate` judges the study's `[limits]` when it has them).
//! Setup: `ocrtol simulate` of the nominal paper section on the paper study (std ≤ 0.3 × mean),
//! on the same study with `max_force_n = 110` added (the nominal raw max is 114.178 N), and on
//! it without its std limit (no section limit left); text, `--json` and `--out`.
//! Goal: one row per limit the study sets, contact loss first, with the value, the limit and
//! pass/fail, and the verdict line; the JSON holds the same per limit (`value`, `limit`,
//! `margin`, `pass`) and `pass`, with units; a failing limit is FAIL in both and the exit code
//! stays 0; without section limits there is no verdict at all.

use crate::common::{PAPER_STUDY, assert_units_cover, paper_study_with, run, run_json, tmpdir};

#[test]
fn simulate_judges_every_limit_the_study_sets() {
    let (code, text, err) = run(&["simulate", PAPER_STUDY]);
    assert_eq!(code, 0, "{err}");
    let loss = text
        .lines()
        .position(|l| l.starts_with("raw window min force > 0 N"))
        .unwrap_or_else(|| panic!("no contact-loss row: {text}"));
    let std = text.lines().nth(loss + 1).unwrap();
    assert!(
        std.starts_with("window std ≤ 0.3 × window mean force") && std.ends_with("pass"),
        "{text}"
    );
    assert!(text.contains("verdict: PASS (every limit met)"), "{text}");

    let (code, v, err) = run_json(&["simulate", PAPER_STUDY, "--json"]);
    assert_eq!(code, 0, "{err}");
    assert_units_cover(&v, "simulate --json");
    assert_eq!(v["pass"], true);
    let verdict = v["verdict"].as_object().unwrap();
    assert_eq!(verdict.keys().collect::<Vec<_>>(), ["loss", "std"]);
    let s = &verdict["std"];
    assert_eq!(s["value"], v["std"], "the std judged is the raw window std");
    let want = 0.3 * v["mean"].as_f64().unwrap();
    assert!((s["limit"].as_f64().unwrap() - want).abs() < 1e-9, "{s}");
    assert_eq!(s["key"], "limits.std_max_ratio");
    assert_eq!(verdict["loss"]["value"], v["min"]);
}

#[test]
fn a_failing_limit_is_reported_and_exits_0() {
    let d = tmpdir("simulate-verdict");
    let study = paper_study_with(
        &d,
        "max.toml",
        "p_loss_max = 0.01",
        "p_loss_max = 0.01\nmax_force_n = 110.0\nmax_exceed_prob = 0.05",
    );
    let out = d.join("out");
    let (code, text, err) = run(&[
        "simulate",
        study.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "a FAIL verdict is not a failed run: {err}");
    let max = text
        .lines()
        .find(|l| l.starts_with("window max force < 110 N"))
        .unwrap_or_else(|| panic!("no max row: {text}"));
    assert!(max.contains("114.178") && max.ends_with("FAIL"), "{max}");
    assert!(text.contains("verdict: FAIL (max)"), "{text}");
    let file: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("indicators.json")).unwrap()).unwrap();
    assert_eq!(file["pass"], false);
    let m = &file["verdict"]["max"];
    assert_eq!(
        (m["limit"].as_f64(), m["pass"].as_bool()),
        (Some(110.0), Some(false))
    );
    assert!(m["margin"].as_f64().unwrap() < 0.0, "{m}");
    assert_eq!(file["verdict"]["std"]["pass"], true);

    // without a std, max or min limit: no verdict
    let none = paper_study_with(
        &d,
        "none.toml",
        "std_max_ratio = 0.3\nstd_exceed_prob = 0.05\n",
        "",
    );
    let (code, text, err) = run(&["simulate", none.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(
        text.contains("no verdict: the study sets no std, max or min force limit")
            && !text.contains("verdict: PASS"),
        "{text}"
    );
    let (_, v, _) = run_json(&["simulate", none.to_str().unwrap(), "--json"]);
    assert!(v.get("verdict").is_none() && v.get("pass").is_none(), "{v}");
    std::fs::remove_dir_all(&d).unwrap();
}
