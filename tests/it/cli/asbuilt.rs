//! Source: issue 10 (outputs, a passing section's empty plan, infeasibility, bad input).
//! Setup: the `ocrtol asbuilt` binary on the paper study with its std limit tightened to
//! 0.15 × the mean force (so that a section with 10 mm-scale errors fails), and a survey of 50
//! supports written by the test (offsets of a fixed pseudo-random sequence, ±17 mm, ends 0).
//! Goal: the verdict, plan, direct check and files as the issue lists them; the nominal section's
//! plan is empty; corrections bounded to 0.5 mm cannot make the section pass (exit 3, with the
//! smallest std the bounds allow); a CSV survey by x gives the same verdict as the plain one; bad
//! input exits 2 naming the line or the option.

use crate::common::{assert_refused, assert_units_cover, paper_study_with, run_json, tmpdir};
use std::path::{Path, PathBuf};

/// The tight study and a failing survey (plain format) in `d`.
fn setup(d: &Path) -> (PathBuf, PathBuf, Vec<f64>) {
    let study = paper_study_with(
        d,
        "tight.toml",
        "std_max_ratio = 0.3",
        "std_max_ratio = 0.15",
    );
    let mut v = vec![0.0; 50];
    let mut s: u64 = 12345;
    for x in v.iter_mut().take(49).skip(1) {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        *x = ((s >> 33) % 341) as f64 / 10.0 - 17.0;
    }
    let survey = d.join("survey.txt");
    let lines: String = v.iter().map(|x| format!("{x}\n")).collect();
    std::fs::write(&survey, lines).unwrap();
    (study, survey, v)
}

#[test]
fn failing_survey_gets_a_valid_plan_and_files() {
    let d = tmpdir("asbuilt-plan");
    let (study, survey, offsets) = setup(&d);
    let out = d.join("out");
    let (code, v, err) = run_json(&[
        "asbuilt",
        study.to_str().unwrap(),
        "--offsets-mm",
        survey.to_str().unwrap(),
        "--plan",
        "--json",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(v["pass"], false);
    assert_eq!(v["verdict"]["std"]["pass"], false);
    assert_eq!(v["verdict"]["loss"]["pass"], true);
    let std = &v["verdict"]["std"];
    let margin = std["limit"].as_f64().unwrap() - std["value"].as_f64().unwrap();
    assert!((std["margin"].as_f64().unwrap() - margin).abs() < 1e-12);
    let p = &v["plan"];
    assert_eq!(p["feasible"], true);
    assert_eq!(p["valid"], true, "{p}");
    assert_eq!(p["solver"]["status"], "Solved");
    assert!(p["solver"]["iterations"].as_u64().unwrap() > 0);
    assert!(p["max_difference_n"].as_f64().unwrap() < 1e-6);
    let adj = p["adjustments"].as_array().unwrap();
    assert!(!adj.is_empty());
    for a in adj {
        let s = a["support"].as_u64().unwrap() as usize;
        assert!(s > 0 && s < 49, "an end support corrected: {a}");
        let (m, da, c) = (
            a["measured_mm"].as_f64().unwrap(),
            a["adjust_mm"].as_f64().unwrap(),
            a["corrected_mm"].as_f64().unwrap(),
        );
        assert!((m - offsets[s]).abs() < 1e-9, "{a}");
        assert!((m + da - c).abs() < 1e-9 && da.abs() <= 30.0 + 1e-9, "{a}");
    }
    // the direct run keeps the std margin (5 % of the nominal section's limit)
    let dv = &p["direct_verdict"]["std"];
    let want = p["margins"]["std_n"].as_f64().unwrap();
    let lim = std["limit"].as_f64().unwrap();
    assert!(want > 0.04 * lim && want < 0.06 * lim, "{want}");
    assert!(dv["margin"].as_f64().unwrap() >= want - 1e-6, "{dv}");
    assert_units_cover(&v, "--json");
    for f in [
        "verdict.json",
        "plan.csv",
        "surveyed_force.svg",
        "corrected_force.svg",
        "study.resolved.toml",
    ] {
        assert!(out.join(f).exists(), "{f} missing");
    }
    let file: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("verdict.json")).unwrap()).unwrap();
    assert_eq!(file["plan"]["adjustments"], p["adjustments"]);
    let csv = std::fs::read_to_string(out.join("plan.csv")).unwrap();
    let rows: Vec<&str> = csv.lines().collect();
    assert_eq!(rows[0], "support,x_m,measured_mm,adjust_mm,corrected_mm");
    assert_eq!(rows.len(), 51, "one row per support");
    let svg = std::fs::read_to_string(out.join("corrected_force.svg")).unwrap();
    assert!(svg.contains("corrected by the plan"));
    // `--margin 0` still keeps 1 mN: a plan exactly on the std limit failed the direct check
    // by clarabel's round-off (review of issue 10: exit 1, "NOT VALID")
    let (code, v, err) = run_json(&[
        "asbuilt",
        study.to_str().unwrap(),
        "--offsets-mm",
        survey.to_str().unwrap(),
        "--plan",
        "--margin",
        "0",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(v["plan"]["valid"], true, "{}", v["plan"]);
    assert_eq!(v["plan"]["margins"]["std_n"], 1e-3);
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn passing_section_has_an_empty_plan_and_csv_by_x_is_the_same_survey() {
    let d = tmpdir("asbuilt-pass");
    let (study, survey, offsets) = setup(&d);
    let zeros = d.join("zeros.txt");
    std::fs::write(&zeros, "0\n".repeat(50)).unwrap();
    let (code, v, err) = run_json(&[
        "asbuilt",
        study.to_str().unwrap(),
        "--offsets-mm",
        zeros.to_str().unwrap(),
        "--plan",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(v["pass"], true);
    assert_eq!(v["plan"]["adjustments"].as_array().unwrap().len(), 0);
    // the same survey as x_m,offset_mm (reversed order, positions off by 2 cm)
    let x: Vec<f64> = [0.0, 1.0, 4.0]
        .into_iter()
        .chain((0..44).map(|k| 9.0 + 8.0 * k as f64))
        .chain([358.0, 361.0, 362.0])
        .collect();
    assert_eq!(x.len(), 50);
    let mut csv = String::from("x_m,offset_mm\n");
    for s in (0..50).rev() {
        csv.push_str(&format!("{},{}\n", x[s] + 0.02, offsets[s]));
    }
    let by_x = d.join("survey.csv");
    std::fs::write(&by_x, csv).unwrap();
    let a = run_json(&[
        "asbuilt",
        study.to_str().unwrap(),
        "--offsets-mm",
        survey.to_str().unwrap(),
        "--json",
    ]);
    let b = run_json(&[
        "asbuilt",
        study.to_str().unwrap(),
        "--offsets-mm",
        by_x.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!((a.0, b.0), (0, 0), "{} {}", a.2, b.2);
    assert_eq!(a.1["verdict"], b.1["verdict"]);
    assert_eq!(a.1["survey_hash"], b.1["survey_hash"]);
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn corrections_too_small_exit_3_with_the_smallest_std() {
    let d = tmpdir("asbuilt-infeasible");
    let (study, survey, _) = setup(&d);
    let (code, v, err) = run_json(&[
        "asbuilt",
        study.to_str().unwrap(),
        "--offsets-mm",
        survey.to_str().unwrap(),
        "--plan",
        "--max-adjust-mm",
        "0.5",
        "--json",
    ]);
    assert_eq!(code, 3, "{err}");
    assert!(err.contains("no corrections within ±0.5 mm"), "{err}");
    let p = &v["plan"];
    assert_eq!(p["feasible"], false);
    let smallest = p["smallest_std_n"].as_f64().unwrap();
    // above the limit less its margin (else a plan would exist), below the survey's std
    let std = &v["verdict"]["std"];
    assert!(
        smallest > 0.95 * std["limit"].as_f64().unwrap() - 1e-6,
        "{smallest}"
    );
    assert!(smallest < std["value"].as_f64().unwrap(), "{smallest}");
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn bad_input_exits_2_naming_the_line_or_option() {
    let d = tmpdir("asbuilt-bad");
    let (study, _, _) = setup(&d);
    let cases: [(&str, String, &[&str], &[&str]); 5] = [
        (
            "short",
            "0\n".repeat(49),
            &[],
            &[
                "last offset on line 49",
                "49 values",
                "need one per support, 50",
            ],
        ),
        (
            "nan",
            format!("0\n1\nNaN\n{}", "0\n".repeat(47)),
            &[],
            &["line 3", "NaN"],
        ),
        (
            "end",
            format!("{}5\n", "0\n".repeat(49)),
            &[],
            &["line 50", "end support 49", "5 mm"],
        ),
        (
            "range",
            format!("0\n1e300\n{}", "0\n".repeat(48)),
            &[],
            &["line 2", "1000 mm"],
        ),
        (
            "adjust",
            "0\n".repeat(50),
            &["--plan", "--max-adjust-mm", "-1"],
            &["--max-adjust-mm = -1 mm"],
        ),
    ];
    for (tag, text, extra, must) in cases {
        let f = d.join(format!("{tag}.txt"));
        std::fs::write(&f, text).unwrap();
        let mut args = vec![
            "asbuilt",
            study.to_str().unwrap(),
            "--offsets-mm",
            f.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        let err = assert_refused(tag, &args, must);
        if tag != "adjust" {
            assert!(
                err.contains(f.to_str().unwrap()),
                "{tag}: the file is not named: {err}"
            );
        }
    }
    std::fs::remove_dir_all(&d).unwrap();
}

/// Issue 21, part 5: the plan's table says which way an adjustment goes, and its rows agree
/// (corrected = measured + adjust, so + raises the support).
#[test]
fn plan_table_header_gives_the_sign_of_the_adjustment() {
    let survey = concat!(env!("CARGO_MANIFEST_DIR"), "/studies/as-built-survey.csv");
    let (code, text, err) = crate::common::run(&[
        "asbuilt",
        crate::common::PAPER_STUDY,
        "--offsets-mm",
        survey,
        "--plan",
    ]);
    assert_eq!(code, 0, "{err}");
    let head = text
        .lines()
        .position(|l| l.contains("adjust [mm], + raises the support"))
        .unwrap_or_else(|| panic!("no sign in the plan's header: {text}"));
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip(head + 1)
        .take_while(|l| !l.starts_with("corrected section"))
        .map(|l| l.split_whitespace().map(|f| f.parse().unwrap()).collect())
        .collect();
    assert!(!rows.is_empty(), "{text}");
    for r in &rows {
        assert!((r[2] + r[3] - r[4]).abs() < 0.011, "{r:?}");
    }
}
