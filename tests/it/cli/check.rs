//! Source: issue 11, item 12.
//! Setup: `ocrtol check` on every study in studies/, on its own output fed back in, and on bad
//! studies (a range error, a model-build error, a TOML type error).
//! Goal: exit 0 with the derived values, the steps and an estimate per command (spans only with
//! `[spans]`); the output is itself a study that checks to the same derived values; bad studies
//! exit 2 naming the file and the key (and the line where TOML gives one), writing nothing.

use crate::common::{run, tmpdir};

/// The `#` lines of the output (derived values and estimates), without the model build time
/// and the file name, which differ between runs and files.
fn derived(stdout: &str) -> Vec<String> {
    stdout
        .lines()
        .filter(|l| l.starts_with("# ") && !l.contains("model built in") && !l.contains(" ~"))
        .map(str::to_string)
        .collect()
}

#[test]
fn check_every_bundled_study() {
    let d = tmpdir("check");
    let mut n = 0;
    for e in std::fs::read_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/studies")).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_none_or(|x| x != "toml") {
            continue;
        }
        n += 1;
        let text = std::fs::read_to_string(&p).unwrap();
        let has_spans = text.contains("[spans]");
        let (code, out, err) = run(&["check", p.to_str().unwrap()]);
        assert_eq!(code, 0, "{}: {err}", p.display());
        assert!(err.is_empty(), "{}: stderr {err}", p.display());
        for must in [
            "is valid",
            "50 supports (counted from 0: 0–49)",
            "x_start_m = 9.000 m",
            "window start_m = 81.000 m, end_m = 281.000 m",
            "19551 time steps",
            "255 rail modes below the 150 Hz cut-off",
            "an estimate",
            "#   simulate ",
            "#   montecarlo ",
            "#   tolerance ",
            "#   asbuilt ",
        ] {
            assert!(
                out.contains(must),
                "{}: {must:?} not in\n{out}",
                p.display()
            );
        }
        assert_eq!(
            out.contains("#   spans "),
            has_spans,
            "{}: spans estimate iff [spans]",
            p.display()
        );
        // the output is a study file (comments + the resolved study) with the same derived values
        let again = d.join(format!("resolved-{n}.toml"));
        std::fs::write(&again, &out).unwrap();
        let (code2, out2, err2) = run(&["check", again.to_str().unwrap()]);
        assert_eq!(code2, 0, "{err2}");
        assert_eq!(derived(&out), derived(&out2));
        assert!(out2.contains("x_start_m = 9.0"), "{out2}");
        // --quiet: nothing on stdout, still exit 0
        let (code3, out3, err3) = run(&["check", p.to_str().unwrap(), "--quiet"]);
        assert_eq!((code3, out3.as_str(), err3.as_str()), (0, "", ""));
    }
    assert!(n >= 2, "only {n} studies found");
    std::fs::remove_dir_all(&d).unwrap();
}

fn bad(tag: &str, toml: &str, must: &[&str]) {
    let d = tmpdir(&format!("check-{tag}"));
    let study = d.join("bad.toml");
    std::fs::write(&study, toml).unwrap();
    let (code, out, err) = run(&["check", study.to_str().unwrap()]);
    assert_eq!(code, 2, "{tag}: {err}");
    assert!(out.is_empty(), "{tag}: stdout {out}");
    assert!(
        err.contains(study.to_str().unwrap()),
        "{tag}: file not named: {err}"
    );
    for m in must {
        assert!(err.contains(m), "{tag}: {m:?} not in {err}");
    }
    assert_eq!(
        std::fs::read_dir(&d).unwrap().count(),
        1,
        "{tag}: check wrote a file"
    );
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn check_bad_studies() {
    bad(
        "range",
        "[errors]\nsamples = 0\n",
        &["errors.samples", "= 0"],
    );
    // found only when the model is built
    bad(
        "window",
        "[window]\nstart_m = 100.0\nend_m = 400.0\n",
        &["window.end_m", "400"],
    );
    bad(
        "type",
        "name = \"x\"\n[run]\nspeed_kmh = \"fast\"\n",
        &["line 3", "speed_kmh", "fast"],
    );
    bad(
        "unknown",
        "[run]\nspeed_kmhh = 100\n",
        &["speed_kmhh", "line 2"],
    );
    // found only by the layout rule of [spans]
    bad(
        "spans",
        "[spans]\nspan_m = { from = 9.0, to = 6.0, step = 0.5 }\n",
        &["spans.span_m"],
    );
    let (code, _, err) = run(&["check", "/nonexistent/study.toml"]);
    assert_eq!(code, 2);
    assert!(err.contains("/nonexistent/study.toml"), "{err}");
}

// What: `check` and the run agree on a layout whose modal basis cannot be built.
// Setup: before issue 20, 40 m spans failed the modal accuracy check (relative residual 2.1e-8
// > 1e-8); they now build (the bound scales with the mode's condition). A basis beyond the
// budget of modes × degrees of freedom is found only when the model is built, as that was:
// `run.modal_cutoff_hz = 1e4` on 5 cm elements (4 342 modes × 14 482 DOFs), once as the one
// case of a `[spans]` study besides an 8 m layout that builds (before, `check` passed such a
// layout and `spans` failed after seconds; one failing layout only, as `spans` builds layouts in
// parallel and reports the first to fail) and once as a plain section; `check`, then the run (`spans` / `simulate`) with
// 20 samples. Goal: `check` exits 2 with the run's message (the layout, the key and the
// budget), the run exits 2 with the same; `check` within 10 s.
#[test]
fn check_and_run_agree_on_a_failing_modal_basis() {
    let d = tmpdir("check-modal");
    let big = "[run]\nmodal_cutoff_hz = 1e4\n[rail]\nelement_length_m = 0.05\n";
    let cases = [
        (
            "spans",
            "name = \"s40\"\n[spans]\nspan_m = [8.0]\ncases = [{ span_m = 40.0, \
             \"run.modal_cutoff_hz\" = 1e4, \"rail.element_length_m\" = 0.05 }]\n"
                .to_string(),
            vec!["spans", "--samples", "20", "--no-report"],
            "(spans.cases[0]): run.modal_cutoff_hz = 10000 Hz",
        ),
        (
            "section",
            format!("name = \"s40\"\n{big}"),
            vec!["simulate"],
            "run.modal_cutoff_hz = 10000 Hz",
        ),
    ];
    for (tag, toml, command, must) in cases {
        let study = d.join(format!("{tag}.toml"));
        std::fs::write(&study, toml).unwrap();
        let t0 = std::time::Instant::now();
        let (code, out, err) = run(&["check", study.to_str().unwrap()]);
        let secs = t0.elapsed().as_secs_f64();
        assert_eq!(code, 2, "{tag}: check exit {code}: {out}{err}");
        assert!(
            err.contains(must) && err.contains("entries of the modal basis exceed the budget"),
            "{tag}: {err}"
        );
        assert!(secs < 10.0, "{tag}: check took {secs:.1} s");
        eprintln!("{tag}: check refused in {secs:.2} s");
        let outdir = d.join(format!("out-{tag}"));
        let mut args = command.clone();
        args.insert(1, study.to_str().unwrap());
        args.extend(["--out", outdir.to_str().unwrap()]);
        let (code2, _, err2) = run(&args);
        assert_eq!(code2, 2, "{tag}: run exit {code2}: {err2}");
        // the error lines (a run also prints the study's plausibility warnings first)
        let message = |e: &str| {
            let line = e.lines().find(|l| l.starts_with("error: ")).unwrap_or(e);
            line.split(": ").skip(1).collect::<Vec<_>>().join(": ")
        };
        assert_eq!(message(&err), message(&err2), "{tag}: check and run differ");
    }
    std::fs::remove_dir_all(&d).unwrap();
}

/// `ocrtol check STUDY` on a study of `body`, after `name = "t"` unless it names itself:
/// (exit code, stdout, stderr).
fn check_of(tag: &str, body: &str) -> (i32, String, String) {
    let d = tmpdir(tag);
    let study = d.join("study.toml");
    let name = if body.starts_with("name") {
        ""
    } else {
        "name = \"t\"\n"
    };
    std::fs::write(&study, format!("{name}{body}")).unwrap();
    let r = run(&["check", study.to_str().unwrap()]);
    std::fs::remove_dir_all(&d).unwrap();
    r
}

// Source: issue 20, row 11 ("silent defaults a user misreads") and item 5.
// Setup: `ocrtol check` on the default study with a std limit (no warning expected), then with
// `speed_kmh = 10` (and 500, and a [spans] speed of 450), without a std limit, with
// `regular_span_m = 7` (the default `flange_min_span_m = 8` drops every flange), and `--quiet`.
// Goal: exit 0 each time; each warning on stderr as "warning: FILE: …" naming its key; the
// flange count on stdout (43 on the paper section, 0 at 7 m spans); `--quiet` keeps the
// warnings; the quiet study draws none.
#[test]
fn check_warns_of_misread_speeds_missing_std_limit_and_dropped_flanges() {
    let std = "[limits]\nstd_max_ratio = 0.3\n";
    let (code, out, err) = check_of("warn-none", std);
    assert_eq!((code, err.as_str()), (0, ""), "{err}");
    assert!(
        out.contains("50 supports (counted from 0: 0–49), 43 flanges"),
        "{out}"
    );
    let cases: [(&str, String, &[&str]); 5] = [
        (
            "slow",
            format!("{std}[run]\nspeed_kmh = 10.0\n"),
            &[
                "run.speed_kmh = 10 km/h is outside 20 … 400 km/h",
                "2.778 m/s",
            ],
        ),
        (
            "fast",
            format!("{std}[run]\nspeed_kmh = 500.0\n"),
            &["run.speed_kmh = 500 km/h"],
        ),
        (
            "spans-fast",
            format!("{std}[spans]\nspan_m = [8.0]\nspeed_kmh = [130.0, 450.0]\n"),
            &["spans.speed_kmh = 450 km/h is outside"],
        ),
        (
            "no-std",
            String::new(),
            &["[limits] sets no std limit", "only contact loss is judged"],
        ),
        (
            "flanges",
            format!("{std}[section]\nregular_span_m = 7.0\n"),
            &[
                "section.regular_span_m = 7 m is shorter than section.flange_min_span_m = 8 m",
                "(0 flanges in the section)",
            ],
        ),
    ];
    for (tag, body, must) in cases {
        let (code, out, err) = check_of(tag, &body);
        assert_eq!(code, 0, "{tag}: {err}");
        assert_eq!(err.lines().count(), 1, "{tag}: one warning expected: {err}");
        assert!(
            err.starts_with("warning: ") && err.contains("study.toml: "),
            "{tag}: {err}"
        );
        for m in must {
            assert!(err.contains(m), "{tag}: {m:?} not in {err}");
        }
        if tag == "flanges" {
            assert!(out.contains("), 0 flanges"), "{tag}: {out}");
        }
    }
    let (d, study) = crate::common::study_with("warn-quiet", "");
    let (code, out, err) = run(&["check", study.to_str().unwrap(), "--quiet"]);
    assert_eq!((code, out.as_str()), (0, ""));
    assert!(err.contains("only contact loss is judged"), "{err}");
    std::fs::remove_dir_all(&d).unwrap();
}

// Source: issue 20, rows 5, 6 and 10. Setup: `check` of studies that were wrongly refused or
// wrongly accepted: `flange.rotary_inertia_kg_m2 = 0` (documented ≥ 0; failed the modal
// accuracy check, 1.054e-8 > 1e-8), 40 m spans on 16 supports (2.1e-8), a ramp longer than the
// run (`ramp_s = 1e308`: every force 0 N), `regular_span_m = 1e308` (blamed
// `rail.element_length_m` with "≥ NaN m"), a 300-character name (the run failed "File name too
// long"), 2 000 supports at 1 m spans (passed, then the run aborted on a 15 GB allocation).
// Goal: the first two valid; the others exit 2 naming their own key, numbers in short form.
#[test]
fn documented_values_build_and_absurd_ones_are_named() {
    for (tag, body) in [
        ("rot0", "[flange]\nrotary_inertia_kg_m2 = 0.0\n"),
        (
            "forty",
            "[section]\nregular_span_m = 40.0\nsupports = 16\n[window]\nspans = 5\n",
        ),
    ] {
        let (code, _, err) = check_of(tag, body);
        assert_eq!(code, 0, "{tag}: {err}");
    }
    let name = "a".repeat(300);
    let long = format!("name = \"{name}\"\n");
    for (tag, body, must) in [
        (
            "ramp",
            "[run]\nstart = \"ramp\"\nramp_s = 1e308\n",
            "run.ramp_s = 1e308: the uplift ramp",
        ),
        (
            "span",
            "[section]\nregular_span_m = 1e308\n",
            "section.regular_span_m = 1e308: outside the plausible range: use 0.1 … 100 m",
        ),
        (
            "name",
            long.as_str(),
            "(300 characters): must be 1 to 100 characters",
        ),
        (
            "lanes",
            "[section]\nregular_span_m = 1.0\nsupports = 2000\n",
            "section.supports = 2000: 1999 surrogate lanes × 110880 time steps",
        ),
    ] {
        let (code, out, err) = check_of(tag, body);
        assert_eq!((code, out.as_str()), (2, ""), "{tag}: {err}");
        assert!(err.contains(must), "{tag}: {must:?} not in {err}");
        assert!(err.len() < 700, "{tag}: {err}");
    }
}

// Source: issue 20, item 5 ("plausibility warnings (stderr, the run continues; `--quiet` keeps
// them)"): `check` printed them, the runs did not.
// Setup: a study without a std limit and at 410 km/h, through `check`, `simulate` and
// `montecarlo` (20 samples, one σ), all with `--quiet`.
// Goal: every run exits 0 and prints on stderr the two warning lines `check` prints.
#[test]
fn runs_print_the_warnings_check_prints() {
    let (d, study) = crate::common::study_with("warn-runs", "[run]\nspeed_kmh = 410.0");
    let s = study.to_str().unwrap();
    let out = d.join("out");
    let o = out.to_str().unwrap();
    let warnings = |err: &str| -> Vec<String> {
        err.lines()
            .filter(|l| l.starts_with("warning: "))
            .map(str::to_string)
            .collect()
    };
    let (code, _, err) = run(&["-q", "check", s]);
    assert_eq!(code, 0, "{err}");
    let want = warnings(&err);
    assert_eq!(want.len(), 2, "{err}");
    for args in [
        vec!["-q", "simulate", s],
        vec![
            "-q",
            "montecarlo",
            s,
            "--samples",
            "20",
            "--sigma-mm",
            "3",
            "--no-report",
            "--out",
            o,
        ],
    ] {
        let (code, _, err) = run(&args);
        assert_eq!(code, 0, "{args:?}: {err}");
        assert_eq!(warnings(&err), want, "{args:?}");
    }
    std::fs::remove_dir_all(&d).unwrap();
}
