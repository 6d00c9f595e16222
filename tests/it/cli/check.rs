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
// `run.modal_cutoff_hz = 1e4` on 5 cm elements (4 342 modes × 14 482 DOFs), once as a
// `[spans] span_m = [8, 40]` study (before, `check` passed such a layout and `spans` failed
// after seconds) and once as a plain section; `check`, then the run (`spans` / `simulate`) with
// 20 samples. Goal: `check` exits 2 with the run's message (the layout, the key and the
// budget), the run exits 2 with the same; `check` within 10 s.
#[test]
fn check_and_run_agree_on_a_failing_modal_basis() {
    let d = tmpdir("check-modal");
    let big = "[run]\nmodal_cutoff_hz = 1e4\n[rail]\nelement_length_m = 0.05\n";
    let cases = [
        (
            "spans",
            format!("name = \"s40\"\n{big}[spans]\nspan_m = [8.0, 40.0]\n"),
            vec!["spans", "--samples", "20", "--no-report"],
            "layout span_m = 8 m, speed_kmh = 130 km/h (spans.span_m): run.modal_cutoff_hz = 10000 Hz",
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
        let message = |e: &str| e.split(": ").skip(1).collect::<Vec<_>>().join(": ");
        assert_eq!(message(&err), message(&err2), "{tag}: check and run differ");
    }
    std::fs::remove_dir_all(&d).unwrap();
}
