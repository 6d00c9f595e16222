//! Source: issue 22, item 5 (`ocrtol errors-fit STUDY.toml SURVEY...`).
//! Setup: the command on the bundled surveys of studies/surveys/ (40 replicates, to stay
//! cheap), with `--out` and with `--json`; then on bad inputs.
//! Goal: exit 0; errors_fit.json reads back as the typed result and agrees with `--json`;
//! errors.toml pasted as the paper study's `[errors]` passes `ocrtol check`; bad inputs exit
//! 2 naming the file, line or flag.

use ocrtol::results::errors_fit::ErrorsFitReport;

use super::bundled::{COUNT, dir, name};
use crate::common::{PAPER_STUDY, assert_refused, run, tmpdir};

fn surveys() -> Vec<String> {
    (1..=COUNT)
        .map(|k| dir().join(name(k)).display().to_string())
        .collect()
}

/// `errors-fit PAPER_STUDY <bundled surveys> --bootstrap 40 <extra>`.
fn args<'a>(s: &'a [String], extra: &[&'a str]) -> Vec<&'a str> {
    let mut a = vec!["errors-fit", PAPER_STUDY];
    a.extend(s.iter().map(String::as_str));
    a.extend(["--bootstrap", "40"]);
    a.extend(extra);
    a
}

#[test]
fn errors_fit_writes_a_paste_block_that_checks_as_the_studys_errors() {
    let d = tmpdir("errors-fit");
    let out = d.join("out");
    let s = surveys();
    let (code, stdout, stderr) = run(&args(&s, &["--out", out.to_str().unwrap()]));
    assert_eq!(code, 0, "{stderr}");
    for must in [
        "short-wave σ",
        "long-wave std",
        "correlation length ℓ",
        "[errors.long_wave]",
    ] {
        assert!(stdout.contains(must), "{must:?} not in {stdout}");
    }
    let text = std::fs::read_to_string(out.join("errors_fit.json")).unwrap();
    let report: ErrorsFitReport = serde_json::from_str(&text).unwrap();
    assert_eq!(report.surveys.len(), COUNT);
    assert_eq!(report.qq.points, COUNT * 48);
    let qq = std::fs::read_to_string(out.join("qq.csv")).unwrap();
    assert_eq!(qq.lines().count(), 1 + COUNT * 48);
    assert!(out.join("study.resolved.toml").exists());
    // --json prints the same fit (same seed, same replicates)
    let (code, json, _) = run(&args(&s, &["--json"]));
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    for key in ["sigma_mm", "long_wave_sigma_mm", "correlation_length_m"] {
        let e = &v[key];
        assert_eq!(
            e["estimate"].as_f64(),
            Some(field(&report, key).estimate),
            "{key}"
        );
        assert_eq!(e["interval"].as_array().map(Vec::len), Some(2), "{key}");
    }
    // the paste block replaces the paper study's sigma_mm; its other [errors] keys stay
    let block = std::fs::read_to_string(out.join("errors.toml")).unwrap();
    let paper = std::fs::read_to_string(PAPER_STUDY).unwrap();
    let (head, rest) = paper.split_once("[errors]\n").unwrap();
    let (errors, limits) = rest.split_once("[limits]").unwrap();
    assert!(errors.contains("sigma_mm = "), "{errors}");
    let keep: String = errors
        .lines()
        .filter(|l| !l.starts_with("sigma_mm") && !l.trim().is_empty())
        .map(|l| format!("{l}\n"))
        .collect();
    let block = block.replacen("[errors]\n", &format!("[errors]\n{keep}"), 1);
    let study = d.join("fitted.toml");
    std::fs::write(&study, format!("{head}{block}\n[limits]{limits}")).unwrap();
    let (code, out_text, err) = run(&["check", study.to_str().unwrap()]);
    assert_eq!(
        code,
        0,
        "{err}\n{}",
        std::fs::read_to_string(&study).unwrap()
    );
    assert!(out_text.contains("[errors.survey_fit]"), "{out_text}");
}

fn field<'a>(r: &'a ErrorsFitReport, key: &str) -> &'a ocrtol::results::errors_fit::Estimate {
    match key {
        "sigma_mm" => &r.sigma_mm,
        "long_wave_sigma_mm" => &r.long_wave_sigma_mm,
        _ => &r.correlation_length_m,
    }
}

#[test]
fn bad_surveys_and_options_are_refused_naming_them() {
    let d = tmpdir("errors-fit-bad");
    let short = d.join("short.txt");
    std::fs::write(&short, "0\n1\n2\n0\n").unwrap();
    let empty = d.join("empty.txt");
    std::fs::write(&empty, "# nothing\n").unwrap();
    let s = surveys();
    let (sh, em) = (short.display().to_string(), empty.display().to_string());
    assert_refused(
        "wrong supports",
        &args(&[s[0].clone(), sh.clone()], &[]),
        &[&sh, "line 4", "need one per support, 50"],
    );
    assert_refused(
        "empty",
        &args(std::slice::from_ref(&em), &[]),
        &[&em, "no offsets"],
    );
    assert_refused(
        "resolution",
        &args(&s, &["--resolution-mm", "0"]),
        &["--resolution-mm = 0", "> 0"],
    );
    assert_refused(
        "no surveys",
        &["errors-fit", PAPER_STUDY],
        &["at least one SURVEY"],
    );
}
