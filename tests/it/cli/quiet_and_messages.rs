//! Source: issue 11, items 13 and 14.
//! Setup: the binary with `--quiet`, with `--out` / `report DIR` pointing at a file, with a bad
//! offsets file, `--sigma-mm "1, 3.5"`, and `completions bash|zsh|fish`.
//! Goal: `--quiet` prints nothing and still writes the files; messages name the file and say
//! "is a file, not a folder"; supports counted from 0; the completion scripts know every
//! subcommand.

use crate::common::{run, tmpdir};

use crate::common::PAPER_STUDY as STUDY;

#[test]
fn quiet_prints_nothing_and_writes_files() {
    let d = tmpdir("quiet");
    let sim = d.join("sim");
    let (code, out, err) = run(&["simulate", STUDY, "--out", sim.to_str().unwrap(), "--quiet"]);
    assert_eq!((code, out.as_str(), err.as_str()), (0, "", ""));
    for f in ["contact_force.csv", "indicators.json", "static_profile.svg"] {
        assert!(sim.join(f).is_file(), "{f} missing");
    }
    let mc = d.join("mc");
    let (code, out, err) = run(&[
        "--quiet",
        "montecarlo",
        STUDY,
        "--samples",
        "16",
        "--sigma-mm",
        "1, 3.5",
        "--out",
        mc.to_str().unwrap(),
    ]);
    assert_eq!((code, out.as_str(), err.as_str()), (0, "", ""));
    assert!(mc.join("summary.json").is_file() && mc.join("report.html").is_file());
    let summary = std::fs::read_to_string(mc.join("summary.json")).unwrap();
    let j: serde_json::Value = serde_json::from_str(&summary).unwrap();
    let sig: Vec<f64> = j["cases"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["sigma_mm"].as_f64().unwrap())
        .collect();
    assert_eq!(sig, [1.0, 3.5]);
    let (code, out, err) = run(&["report", mc.to_str().unwrap(), "-q"]);
    assert_eq!((code, out.as_str(), err.as_str()), (0, "", ""));
    // errors are still printed under --quiet
    let (code, out, err) = run(&["simulate", "/nonexistent.toml", "--quiet"]);
    assert_eq!(code, 2);
    assert!(out.is_empty() && err.contains("/nonexistent.toml"), "{err}");
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn file_where_a_folder_belongs() {
    let d = tmpdir("notdir");
    let f = d.join("a-file");
    std::fs::write(&f, "x").unwrap();
    let fs = f.to_str().unwrap();
    let below = f.join("sub");
    for args in [
        vec!["simulate", STUDY, "--out", fs],
        vec!["montecarlo", STUDY, "--samples", "4", "--out", fs],
        vec![
            "tolerance",
            STUDY,
            "--samples",
            "4",
            "--out",
            below.to_str().unwrap(),
        ],
        vec!["report", fs],
    ] {
        let (code, out, err) = run(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(out.is_empty(), "{args:?}: {out}");
        assert!(
            err.contains(fs) && err.contains("is a file, not a folder"),
            "{args:?}: {err}"
        );
    }
    assert_eq!(std::fs::read_to_string(&f).unwrap(), "x");
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn offsets_errors_name_the_file_and_count_from_zero() {
    let d = tmpdir("offsets");
    let p = d.join("offsets.txt");
    let mut lines = vec!["0"; 50];
    lines[7] = "2000";
    std::fs::write(&p, lines.join("\n")).unwrap();
    let (code, _, err) = run(&["simulate", STUDY, "--offsets-mm", p.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains(p.to_str().unwrap()), "{err}");
    assert!(err.contains("support 7 (counted from 0)"), "{err}");
    std::fs::write(&p, "0\n1\n0\n").unwrap();
    let (code, _, err) = run(&["simulate", STUDY, "--offsets-mm", p.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains(p.to_str().unwrap()) && err.contains("3 values"),
        "{err}"
    );
    std::fs::write(&p, "0\nabc\n").unwrap();
    let (code, _, err) = run(&["simulate", STUDY, "--offsets-mm", p.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains(p.to_str().unwrap()) && err.contains("line 2"),
        "{err}"
    );
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn completions_for_bash_zsh_fish() {
    for shell in ["bash", "zsh", "fish"] {
        let (code, out, err) = run(&["completions", shell]);
        assert_eq!(code, 0, "{shell}: {err}");
        for sub in [
            "simulate",
            "montecarlo",
            "tolerance",
            "spans",
            "report",
            "check",
            "completions",
            "quiet",
        ] {
            assert!(out.contains(sub), "{shell}: {sub} missing");
        }
    }
    let (code, _, _) = run(&["completions", "tcsh"]);
    assert_eq!(code, 2);
}
