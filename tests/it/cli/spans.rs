//! Source: issue 8, "Command" and "Verification" (bad input; a 1- and a 2-thread run give
//! identical spans.json apart from timings).
//! Setup: the `ocrtol spans` binary on small study files: one bad `[spans]` key each; a study
//! whose std limit lies below every nominal std (no admissible σ anywhere); a 3-span grid plus a
//! speed case with a 2-evaluation Brent refinement of the nominal std (smallest at the middle
//! span), 150 samples per layout (few samples keep it
//! short; the thread count does not enter the numbers whatever the count).
//! The studies of tests that are not about contact loss set `p_loss_max = 0.5`, which their 20
//! or 50 samples certify: with the default 0.01 every layout would be judged by importance
//! sampling (about 7 s each), which these tests do not check.
//! Goal: bad input → exit code 2 naming the key and value, no output folder; a layout without an
//! admissible σ is a row with its reason and exit code 0; `--json` prints one object with the
//! documented keys; spans.json with `--threads 1` and `--threads 2` is identical once the
//! wall-time fields (`elapsed_s`, `layouts_s`, `refinement_s`) are removed, and layouts.csv and
//! candidates.csv are identical byte for byte.

use crate::common::{assert_study_refused, run, study_with};
use serde_json::Value;
use std::path::PathBuf;

fn bad(tag: &str, body: &str, must: &[&str]) {
    assert_study_refused(tag, "spans", body, must);
}

/// Runs `ocrtol spans` on a study of `body` with `samples` per layout (and `extra` options)
/// into `DIR/out` and expects exit code 0: (DIR, stdout, spans.json).
fn good(tag: &str, body: &str, samples: &str, extra: &[&str]) -> (PathBuf, String, Value) {
    let (d, study) = study_with(tag, body);
    let out = d.join("out");
    let mut a = vec![
        "spans",
        study.to_str().unwrap(),
        "--samples",
        samples,
        "--out",
        out.to_str().unwrap(),
    ];
    a.extend_from_slice(extra);
    let (code, stdout, stderr) = run(&a);
    assert_eq!(code, 0, "{tag}: {stderr}");
    let v =
        serde_json::from_str(&std::fs::read_to_string(out.join("spans.json")).unwrap()).unwrap();
    (d, stdout, v)
}

#[test]
fn bad_spans_input_is_named() {
    bad(
        "inverted",
        "[spans]\nspan_m = { from = 10.0, to = 6.0, step = 0.5 }",
        &["spans.span_m.to", "6", "inverted"],
    );
    bad(
        "step0",
        "[spans]\nspan_m = { from = 6.0, to = 10.0, step = 0.0 }",
        &["spans.span_m.step", "0", "> 0"],
    );
    bad(
        "stepneg",
        "[spans]\nspan_m = { from = 6.0, to = 10.0, step = -1.0 }",
        &["spans.span_m.step", "-1"],
    );
    bad("empty", "[spans]\nspan_m = []", &["spans.span_m", "[]"]);
    bad(
        "speed0",
        "[spans]\nspeed_kmh = [130.0, 0.0]",
        &["spans.speed_kmh[1]", "0"],
    );
    bad(
        "speedneg",
        "[spans]\ncases = [{ speed_kmh = -90.0 }]",
        &["spans.cases[0].speed_kmh", "-90"],
    );
    bad(
        "toolong",
        "[spans]\nspan_m = [8.0, 100.0]\nregular_length_m = 40.0\nwindow_length_m = 40.0",
        // the element, not the list (review: `spans.span_m = 800` for a list; since issue 20
        // 800 m is beyond the plausible spans, so 100 m on a 40 m regular length)
        &["spans.span_m[1] = 100", "cannot fill the section"],
    );
    bad(
        "tooshort",
        "[spans]\nspan_m = 4.5",
        &["spans.span_m", "4.5", "longest end span"],
    );
    bad(
        "optrange",
        "[spans]\nspan_m = [7.0, 8.0]\noptimise = { range = [9.0, 7.0] }",
        &["spans.optimise.range", "[9, 7]", "inverted"],
    );
    bad(
        "optone",
        "[spans]\nspan_m = 8.0\noptimise = { parameter = \"span_m\" }",
        &["spans.optimise.parameter", "span_m", "two values"],
    );
    bad(
        "rulekey",
        "[spans]\nparameters = { \"window.spans\" = [3.0] }",
        &["window.spans", "layout rule"],
    );
    bad(
        "unknownkey",
        "[spans]\nparameters = { \"damping.beta\" = [1e-4] }",
        &["damping.beta", "not a numeric key"],
    );
    bad("nospans", "[run]\nspeed_kmh = 100.0", &["spans", "missing"]);
}

#[test]
fn a_layout_without_admissible_sigma_is_a_row() {
    // every nominal window std is above 1 N: no σ ≥ 0 is admissible (exit 3 for `tolerance`)
    let (d, stdout, v) = good(
        "noanswer",
        "[limits]\nstd_max_n = 1.0\np_loss_max = 0.5\n[spans]\nspan_m = 8.0",
        "50",
        &[],
    );
    assert!(stdout.contains("none: no admissible σ"), "{stdout}");
    let l = &v["layouts"][0];
    assert!(l["sigma_star_mm"].is_null());
    assert!(
        l["no_answer"]
            .as_str()
            .unwrap()
            .contains("limits.std_max_n"),
        "{l}"
    );
    std::fs::remove_dir_all(&d).unwrap();
}

fn strip_times(v: &mut serde_json::Value) {
    match v {
        serde_json::Value::Object(m) => {
            // the command lines differ by --threads and --out
            for k in ["elapsed_s", "layouts_s", "refinement_s", "command_line"] {
                m.remove(k);
            }
            m.values_mut().for_each(strip_times);
        }
        serde_json::Value::Array(a) => a.iter_mut().for_each(strip_times),
        _ => {}
    }
}

#[test]
fn one_and_two_threads_give_the_same_files() {
    let (d, study) = study_with(
        "threads",
        // p_loss_max = 0.05: certifiable by 150 samples, so the layouts answer from the samples'
        // counts; the importance-sampling path (a tight p_loss_max) is compared across thread
        // counts in spans::tight_loss_limit
        "[limits]\nstd_max_ratio = 0.3\np_loss_max = 0.05\n[spans]\nspan_m = [8.5, 9.0, 9.5]\n\
         cases = [{ speed_kmh = 110.0 }]\n\
         optimise = { parameter = \"span_m\", objective = \"nominal-std\", max_evaluations = 2 }",
    );
    let mut files = Vec::new();
    for t in ["1", "2"] {
        let out = d.join(format!("out{t}"));
        let (code, stdout, stderr) = run(&[
            "spans",
            study.to_str().unwrap(),
            "--samples",
            "150",
            "--threads",
            t,
            "--json",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_eq!(code, 0, "{stderr}");
        let v: serde_json::Value = serde_json::from_str(stdout.trim()).expect("one JSON object");
        for k in [
            "format_version",
            "units",
            "layouts",
            "best",
            "samples",
            "seed",
        ] {
            assert!(v.get(k).is_some(), "missing {k}");
        }
        crate::common::assert_units_cover(&v, "spans --json");
        assert!(v["command_line"].as_str().unwrap().contains("spans"));
        let layouts = v["layouts"].as_array().unwrap();
        assert_eq!(layouts.len(), 4);
        for l in layouts {
            for k in [
                "span_m",
                "speed_kmh",
                "n_supports",
                "section_m",
                "sigma_star_mm",
                "tolerance_mm",
                "active_limit",
            ] {
                assert!(l.get(k).is_some(), "layout without {k}");
            }
            for k in ["max", "min", "mean", "std"] {
                assert!(l["nominal"][k].is_f64(), "nominal without {k}");
            }
        }
        let best = &v["best"];
        assert_eq!(best["evaluations"], 2);
        // the nominal std is smallest at 9 m of the three (4.86 N against 5.09 and 5.12 N)
        assert_eq!(best["grid_best"], 1);
        let b = best["value"].as_f64().unwrap();
        assert!((8.5..=9.5).contains(&b), "best span {b}");
        let mut json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("spans.json")).unwrap())
                .unwrap();
        strip_times(&mut json);
        let read = |n: &str| std::fs::read_to_string(out.join(n)).unwrap();
        // 3 grid points + 2 refinement evaluations, header
        assert_eq!(read("candidates.csv").lines().count(), 6);
        assert!(read("layouts.csv").starts_with("layout,span_m,speed_kmh,n_supports"));
        assert!(out.join("study.resolved.toml").exists());
        files.push((json, read("layouts.csv"), read("candidates.csv")));
    }
    assert_eq!(
        files[0].0, files[1].0,
        "spans.json differs between 1 and 2 threads"
    );
    assert_eq!(files[0].1, files[1].1, "layouts.csv differs");
    assert_eq!(files[0].2, files[1].2, "candidates.csv differs");
    std::fs::remove_dir_all(&d).unwrap();
}

/// Regression (issue 8 review): with the best grid point at an end of the grid the refinement
/// crept towards that end in 8 evaluations, none better than the grid point; and candidates.csv
/// listed grid points outside `optimise.range`.
#[test]
fn no_refinement_without_a_bracket_and_candidates_only_in_the_range() {
    // the nominal std rises with the span over 6.5–7.5 m (1.35, 1.55, 2.05 N at 130 km/h): the
    // best of the range [6.5, 7.0] is its end 6.5 m, which is also the grid's end
    let (d, stdout, v) = good(
        "edge",
        "[limits]\nstd_max_ratio = 0.3\np_loss_max = 0.5\n[spans]\nspan_m = [6.5, 7.0, 7.5]\n\
         optimise = { parameter = \"span_m\", objective = \"nominal-std\", range = [6.5, 7.0] }",
        "20",
        &[],
    );
    let out = d.join("out");
    assert!(stdout.contains("refinement not run"), "{stdout}");
    let best = &v["best"];
    assert_eq!(best["evaluations"], 0);
    assert_eq!(best["value"], 6.5);
    assert_eq!(best["at_grid_edge"], true);
    let cand = std::fs::read_to_string(out.join("candidates.csv")).unwrap();
    // header + the two grid points inside [6.5, 7.0]; 7.5 m lies outside the range
    assert_eq!(cand.lines().count(), 3, "{cand}");
    assert!(
        !cand.lines().any(|l| l.split(',').nth(3) == Some("7.5")),
        "{cand}"
    );
    std::fs::remove_dir_all(&d).unwrap();
}

/// Regression (issue 8 review): a layout whose model cannot be built (then a 40 m span, whose
/// slowest rail mode failed the modal basis's accuracy check; since issue 20 40 m spans build,
/// and a basis beyond the budget of modes × degrees of freedom, `run.modal_cutoff_hz = 1e4` on
/// 5 cm elements, is what cannot be built; given to one case only, so only that layout fails)
/// failed without saying which layout.
#[test]
fn a_layout_that_cannot_be_built_is_named() {
    let (d, study) = study_with(
        "forty",
        "[limits]\np_loss_max = 0.5\n[spans]\nspan_m = [8.0]\ncases = [{ span_m = 40.0, \
         \"run.modal_cutoff_hz\" = 1e4, \"rail.element_length_m\" = 0.05 }]",
    );
    let (code, _, stderr) = run(&[
        "spans",
        study.to_str().unwrap(),
        "--samples",
        "20",
        "--no-report",
        "--out",
        d.join("out").to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{stderr}");
    assert!(
        stderr.contains("layout span_m = 40 m, speed_kmh = 130 km/h, ")
            && stderr.contains("(spans.cases[0]): run.modal_cutoff_hz = 10000 Hz"),
        "{stderr}"
    );
    std::fs::remove_dir_all(&d).unwrap();
}

/// Regression (issue 8 review): a bad value given in `spans.parameters` or `spans.cases` was
/// named by its study key only, not by the `[spans]` key it was written under.
#[test]
fn bad_values_are_named_by_their_spans_key() {
    bad(
        "param",
        "[spans]\nspan_m = [8.0]\nparameters = { \"damping.beta_s\" = [-1.0] }",
        &["spans.parameters.\"damping.beta_s\"", "-1"],
    );
    bad(
        "case",
        "[spans]\nspan_m = [8.0]\ncases = [{ \"damping.beta_s\" = -1.0 }]",
        &["spans.cases[0].\"damping.beta_s\"", "-1"],
    );
}

/// Regression (issue 8 review): with the range cutting the grid, the best grid point at the
/// range's end but a worse grid neighbour beyond it still brackets the optimum; the refinement
/// was skipped and the command warned that the optimum might lie beyond.
#[test]
fn a_neighbour_beyond_the_range_still_brackets() {
    // nominal std 5.09, 4.86, 5.12 N at 8.5, 9, 9.5 m (130 km/h): best in [9, 9.5] is 9 m,
    // and 8.5 m, outside the range, is worse
    let (d, stdout, v) = good(
        "cut",
        "[limits]\nstd_max_ratio = 0.3\np_loss_max = 0.5\n[spans]\nspan_m = [8.5, 9.0, 9.5]\n\
         optimise = { parameter = \"span_m\", objective = \"nominal-std\", range = [9.0, 9.5], \
         max_evaluations = 2 }",
        "20",
        &["--no-report"],
    );
    assert!(!stdout.contains("warning"), "{stdout}");
    let best = &v["best"];
    assert_eq!(best["evaluations"], 2, "{best}");
    assert_eq!(best["at_grid_edge"], false);
    assert_eq!(best["bracket"], serde_json::json!([9.0, 9.5]));
    std::fs::remove_dir_all(&d).unwrap();
}

// Source: the review of issue 21 (defects 1 and 5): `--write-layouts` named values by three
// decimals, so damping.beta_s = 1e-4 and 2e-4 shared a name and the second layout was never
// written; and a bad folder was found only after the whole run (exit 1).
// Setup: 8 m at 130 km/h with beta_s 1e-4 and 2e-4, 20 samples; then --write-layouts at a file.
// Goal: two files, each named and holding its own beta_s; the bad folder is refused with exit 2
// before any work (no output folder made).
#[test]
fn write_layouts_names_every_value_and_refuses_a_bad_folder_first() {
    let body = "[limits]\nstd_max_ratio = 0.3\np_loss_max = 0.5\n[spans]\nspan_m = 8.0\n\
                parameters = { \"damping.beta_s\" = [1e-4, 2e-4] }";
    let (d, study) = study_with("write-layouts", body);
    let to = d.join("layouts");
    let (code, _, err) = run(&[
        "-q",
        "spans",
        study.to_str().unwrap(),
        "--samples",
        "20",
        "--no-report",
        "--out",
        d.join("out").to_str().unwrap(),
        "--write-layouts",
        to.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    for (name, beta) in [
        ("span-8m-damping.beta_s-0.0001-130kmh.toml", "0.0001"),
        ("span-8m-damping.beta_s-0.0002-130kmh.toml", "0.0002"),
    ] {
        let text = std::fs::read_to_string(to.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(
            text.contains(&format!("beta_s = {beta}")),
            "{name}: {text:.400}"
        );
    }
    assert_eq!(std::fs::read_dir(&to).unwrap().count(), 2);
    let file = d.join("a-file");
    std::fs::write(&file, "x").unwrap();
    let out2 = d.join("out2");
    let t0 = std::time::Instant::now();
    let (code, _, err) = run(&[
        "spans",
        study.to_str().unwrap(),
        "--samples",
        "20",
        "--out",
        out2.to_str().unwrap(),
        "--write-layouts",
        file.to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("--write-layouts") && err.contains("is a file, not a folder"),
        "{err}"
    );
    assert!(!out2.exists(), "the run started: {err}");
    eprintln!("refused in {:.2} s", t0.elapsed().as_secs_f64());
}
