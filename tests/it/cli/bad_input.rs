//! Source: the bad-input list.
//! Setup: the `ocrtol` binary run on study and offsets files with one error each.
//! Goal: exit code 2, one clear message on stderr that names the key (or the file, its line and
//! the support) and the value, and no output folder left behind.

use crate::common::{run, tmpdir};

fn bad_study(tag: &str, toml: &str, must: &[&str]) {
    let d = tmpdir(tag);
    let study = d.join("study.toml");
    std::fs::write(&study, toml).unwrap();
    let out = d.join("out");
    let (code, stdout, stderr) = run(&[
        "simulate",
        study.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{tag}: exit code {code}, stderr {stderr}");
    assert!(stdout.is_empty(), "{tag}: stdout {stdout}");
    for m in must {
        assert!(stderr.contains(m), "{tag}: {m:?} not in {stderr:?}");
    }
    assert!(!out.exists(), "{tag}: output folder left behind");
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn negative_span() {
    bad_study(
        "span",
        "[section]\nspans_m = [8.0, -1.0, 8.0]\n",
        &["section.spans_m[1]", "-1"],
    );
}

#[test]
fn zero_support_stiffness() {
    bad_study(
        "stiff",
        "[section]\nsupport_stiffness_n_per_m = 0\n",
        &["section.support_stiffness_n_per_m", "= 0"],
    );
}

#[test]
fn window_outside_section() {
    bad_study(
        "window",
        "[window]\nstart_m = 100.0\nend_m = 400.0\n",
        &["window.end_m", "400"],
    );
}

#[test]
fn bad_start_keys() {
    bad_study("runin", "[run]\nrun_in_m = -1.0\n", &["run.run_in_m", "-1"]);
    bad_study(
        "iv",
        "[run]\ninitial_velocity = \"sideways\"\n",
        &["initial_velocity", "sideways", "moving-load"],
    );
}

#[test]
fn non_positive_time_step() {
    bad_study("dt", "[run]\ndt_ms = -0.5\n", &["run.dt_ms", "-0.5"]);
    bad_study("dt0", "[run]\ndt_ms = 0.0\n", &["run.dt_ms", "0"]);
}

#[test]
fn unknown_key() {
    bad_study("key", "[run]\nspeed_kph = 130\n", &["speed_kph"]);
}

#[test]
fn non_numeric_value() {
    bad_study(
        "type",
        "[pantograph]\nuplift_n = \"strong\"\n",
        &["uplift_n", "strong"],
    );
}

#[test]
fn nan_in_study() {
    bad_study("nan", "[run]\nspeed_kmh = nan\n", &["run.speed_kmh", "NaN"]);
}

fn bad_offsets(tag: &str, lines: &str, must: &[&str]) {
    let d = tmpdir(tag);
    let off = d.join("offsets.txt");
    std::fs::write(&off, lines).unwrap();
    let out = d.join("out");
    let study = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/studies/support-height-errors.toml"
    );
    let (code, _, stderr) = run(&[
        "simulate",
        study,
        "--offsets-mm",
        off.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{tag}: {stderr}");
    for m in must {
        assert!(stderr.contains(m), "{tag}: {m:?} not in {stderr:?}");
    }
    assert!(!out.exists(), "{tag}: output folder left behind");
    std::fs::remove_dir_all(&d).unwrap();
}

/// An offsets file of `values` (one per support) under a comment line and a blank line, so
/// that the offset of support i stands on line i + 3 of the file.
fn offsets_file(values: &[&str]) -> String {
    format!("# offsets [mm]\n\n{}\n", values.join("\n"))
}

// Offsets errors name the file, the 1-based line of the file (review: the line number was
// missing for range errors) and the support counted from 0; the files start with a comment
// and a blank line, so a line number counting offsets instead of lines fails the tests.

#[test]
fn offsets_with_wrong_line_count() {
    bad_offsets(
        "count",
        &offsets_file(&["0", "1", "2", "0"]),
        &["offsets.txt: last offset on line 6", "4 values", "50"],
    );
    let lines = vec!["0"; 51];
    bad_offsets(
        "count51",
        &offsets_file(&lines),
        &["offsets.txt: line 53 (support 50)", "51 values", "50"],
    );
}

#[test]
fn offsets_with_nan_or_text() {
    let mut lines = vec!["0"; 50];
    lines[7] = "NaN";
    bad_offsets(
        "nan",
        &offsets_file(&lines),
        &["offsets.txt: line 10 (support 7)", "NaN"],
    );
    lines[7] = "1.5mm";
    bad_offsets(
        "text",
        &offsets_file(&lines),
        &["offsets.txt: line 10 (support 7)", "1.5mm"],
    );
}

#[test]
fn offsets_on_end_support() {
    let mut lines = vec!["0"; 50];
    lines[49] = "2.0";
    bad_offsets(
        "end",
        &offsets_file(&lines),
        &["offsets.txt: line 52", "support 49", "2 mm"],
    );
}

#[test]
fn offsets_beyond_a_metre() {
    let mut lines = vec!["0"; 50];
    lines[7] = "1e300";
    bad_offsets(
        "huge",
        &offsets_file(&lines),
        &["offsets.txt: line 10", "support 7", "e300 mm", "1000 mm"],
    );
    lines[7] = "-1000.5";
    bad_offsets(
        "huge2",
        &offsets_file(&lines),
        &["offsets.txt: line 10", "support 7", "-1000.", "1000 mm"],
    );
}

#[test]
fn other_study_format() {
    bad_study("format", "format = 2\n", &["format", "2", "format = 1"]);
    bad_study(
        "trunc",
        "[errors]\ntruncation_sigmas = 0.1\n",
        &["errors.truncation_sigmas", "0.1"],
    );
}

/// Runs `ocrtol <command> STUDY` on `toml` and returns (exit code, stderr, wall time [s]).
fn timed(tag: &str, command: &str, toml: &str) -> (i32, String, f64) {
    let d = tmpdir(tag);
    let study = d.join("study.toml");
    std::fs::write(&study, toml).unwrap();
    let t0 = std::time::Instant::now();
    let (code, stdout, stderr) = run(&[command, study.to_str().unwrap()]);
    let secs = t0.elapsed().as_secs_f64();
    assert!(stdout.is_empty(), "{tag} {command}: stdout {stdout}");
    std::fs::remove_dir_all(&d).unwrap();
    (code, stderr, secs)
}

// What: studies whose counts are beyond the study budgets (docs/reference/study-file.md, size budgets:
// 600 000 time steps, 50 000 rail elements). Setup: `run.speed_kmh = 0.001` (2.5e9 steps;
// before the budget `simulate` and `check` aborted on a 122 GB allocation, exit 134),
// `run.dt_ms = 1e-5`, `rail.element_length_m = 0.005` (72 400 elements; at 1e-5, 3.6e7 elements,
// `check` hung; since issue 20 1e-5 is below the key's plausible range of 1 mm and refused so),
// `section.supports = 1e12`, and `[spans] speed_kmh = [130, 0.001]`, each through `check` and
// `simulate` (`spans` for the span study). Goal: exit 2 within a second, the message naming
// the file, the key, the value with its unit, the count, the memory and the budget.
#[test]
fn beyond_the_budgets_is_refused_fast() {
    let spans = "[spans]\nspan_m = 8.0\nspeed_kmh = [130.0, 0.001]\n";
    let cases: [(&str, &str, &[&str], &[&str]); 5] = [
        (
            "slow",
            "[run]\nspeed_kmh = 0.001\n",
            &["check", "simulate"],
            &[
                "run.speed_kmh = 0.001 km/h",
                "2.54e9 time steps",
                "GiB",
                "600000 steps",
                "speed_kmh ≥ 4.24 km/h",
            ],
        ),
        (
            "tiny-dt",
            "[run]\ndt_ms = 1e-5\n",
            &["check", "simulate"],
            &[
                "run.dt_ms = 0.00001 ms",
                "time steps",
                "GiB",
                "dt_ms ≥ 0.0163 ms",
            ],
        ),
        (
            "fine",
            "[rail]\nelement_length_m = 0.005\n",
            &["check", "simulate"],
            &[
                "rail.element_length_m = 0.005 m",
                "72400 rail elements",
                "GiB",
                "50000 elements",
                "element_length_m ≥ 0.00726 m",
            ],
        ),
        (
            "supports",
            "[section]\nsupports = 1000000000000\n",
            &["check", "simulate"],
            &["section.supports = 1000000000000", "50000 elements"],
        ),
        (
            "spans-speed",
            spans,
            &["check", "spans"],
            &["spans.speed_kmh", "0.001 km/h", "time steps"],
        ),
    ];
    for (tag, toml, commands, must) in cases {
        for command in commands {
            let (code, stderr, secs) = timed(tag, command, toml);
            assert_eq!(
                code, 2,
                "{tag} {command}: exit code {code}, stderr {stderr}"
            );
            assert!(stderr.contains("study.toml: "), "{tag} {command}: {stderr}");
            for m in must {
                assert!(
                    stderr.contains(m),
                    "{tag} {command}: {m:?} not in {stderr:?}"
                );
            }
            assert!(secs < 1.0, "{tag} {command}: took {secs:.2} s");
            eprintln!("{tag} {command}: exit 2 in {secs:.3} s");
        }
    }
}
