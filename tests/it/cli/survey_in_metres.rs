//! Source: issue 20 row 7 (the bundled survey written in metres → "verdict: PASS", std of the
//! nominal section, no warning).
//! Setup: studies/as-built-survey.csv with every offset divided by 1000 (the same survey in
//! metres), read by `asbuilt --quiet` and `simulate --json`; the survey in mm as it is.
//! Goal: the survey in metres gets the warning on stderr (with `--quiet` too) and the run
//! continues (exit 0, `simulate`'s stdout still one JSON object); the survey in mm gets none.

use crate::common::{PAPER_STUDY, run, tmpdir};

const SURVEY: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/studies/as-built-survey.csv");
const WARNING: &str = "warning: every offset is below 0.5 mm in magnitude; offsets are in mm, \
                       these look like metres";

/// The bundled survey with every offset [mm] divided by 1000.
fn in_metres() -> String {
    let text = std::fs::read_to_string(SURVEY).unwrap();
    let row = |l: &str| match l.split_once(',') {
        Some((s, v)) if !l.starts_with('#') && s != "support" => {
            format!("{s},{}", v.parse::<f64>().unwrap() / 1000.0)
        }
        _ => l.to_string(),
    };
    text.lines().map(|l| row(l) + "\n").collect()
}

/// (exit code, stdout, stderr) of `asbuilt --quiet` and of `simulate --json` on `survey`.
fn both(survey: &str) -> [(i32, String, String); 2] {
    let common = [PAPER_STUDY, "--offsets-mm", survey];
    let asbuilt = run(&[&["asbuilt"][..], &common, &["--quiet"]].concat());
    let simulate = run(&[&["simulate"][..], &common, &["--json"]].concat());
    [asbuilt, simulate]
}

#[test]
fn a_survey_in_metres_is_warned_about_and_run() {
    let d = tmpdir("survey-metres");
    let metres = d.join("metres.csv");
    let text = in_metres();
    assert!(text.contains("\n4,0.01\n"), "{text}");
    std::fs::write(&metres, text).unwrap();
    for (cmd, (code, out, err)) in ["asbuilt", "simulate"]
        .iter()
        .zip(both(metres.to_str().unwrap()))
    {
        assert_eq!(code, 0, "{cmd}: {err}");
        assert!(err.contains(WARNING), "{cmd}: {err}");
        assert!(err.contains("the largest is 0.026 mm"), "{cmd}: {err}");
        assert_eq!(err.lines().count(), 1, "{cmd}: {err}");
        if *cmd == "simulate" {
            serde_json::from_str::<serde_json::Value>(&out).unwrap();
        }
    }
    for (cmd, (code, _, err)) in ["asbuilt", "simulate"].iter().zip(both(SURVEY)) {
        assert_eq!(code, 0, "{cmd}: {err}");
        assert!(!err.contains("warning"), "{cmd}: {err}");
    }
    std::fs::remove_dir_all(&d).unwrap();
}
