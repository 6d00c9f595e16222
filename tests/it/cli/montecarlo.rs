//! Source: the Monte Carlo issue's verification list (determinism, statistics, bad input).
//! Setup: `ocrtol montecarlo` on the bundled paper study with fewer samples.
//! Goal: (1) 1 and 2 threads give byte-identical samples.csv and the same summary.json apart
//! from timings; (2) on the paper case the mean window std is at least the nominal std at each σ
//! and p_loss does not decrease with σ; (3) bad options exit with code 2, name the option (not
//! the study file) and write nothing.

use crate::common::{run, tmpdir};

use crate::common::PAPER_STUDY as STUDY;

fn strip_timings(v: &mut serde_json::Value) {
    match v {
        serde_json::Value::Object(m) => {
            // timings, and the command line (it differs by --threads and --out)
            m.retain(|k, _| !k.ends_with("_s") && k != "command_line");
            m.values_mut().for_each(strip_timings);
        }
        serde_json::Value::Array(a) => a.iter_mut().for_each(strip_timings),
        _ => {}
    }
}

#[test]
fn thread_count_does_not_change_results() {
    let d = tmpdir("threads");
    let mut outs = Vec::new();
    for t in ["1", "2"] {
        let out = d.join(format!("t{t}"));
        // Leftovers of an earlier, interrupted run must not survive this one.
        std::fs::create_dir_all(&out).unwrap();
        std::fs::write(out.join("samples.in-progress.csv"), "stale").unwrap();
        std::fs::write(out.join("summary.in-progress.json"), "stale").unwrap();
        let (code, _, err) = run(&[
            "montecarlo",
            STUDY,
            "--samples",
            "40",
            "--sigma-mm",
            "3.5,25",
            "--threads",
            t,
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_eq!(code, 0, "{err}");
        let csv = std::fs::read(out.join("samples.csv")).unwrap();
        let mut json: serde_json::Value =
            serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
        assert_eq!(json["complete"], true);
        assert!(!out.join("samples.in-progress.csv").exists());
        assert!(!out.join("summary.in-progress.json").exists());
        strip_timings(&mut json);
        outs.push((csv, json));
    }
    assert_eq!(
        outs[0].0, outs[1].0,
        "samples.csv differs between 1 and 2 threads"
    );
    assert_eq!(
        outs[0].1, outs[1].1,
        "summary.json differs between 1 and 2 threads"
    );
    // σ = 25 mm makes the run exercise the direct fallback as well.
    let direct = outs[0].1["cases"][1]["direct_samples"].as_u64().unwrap();
    assert!(direct > 0, "no direct sample at 25 mm");
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn paper_case_statistics_are_sane() {
    let d = tmpdir("sanity");
    let (code, stdout, err) = run(&[
        "montecarlo",
        STUDY,
        "--samples",
        "400",
        "--sigma-mm",
        "0,1,3.5,10,20",
        "--json",
        "--out",
        d.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(stdout.trim()).unwrap();
    let nominal = v["nominal"]["std"].as_f64().unwrap();
    let mut last_p = 0.0;
    for c in v["cases"].as_array().unwrap() {
        let mean_std = c["std"]["mean"].as_f64().unwrap();
        // 1e-9 N: at σ = 0 every sample is the nominal run; rounding only.
        assert!(
            mean_std >= nominal - 1e-9,
            "σ {}: mean std {mean_std} < nominal {nominal}",
            c["sigma_mm"]
        );
        let p = c["p_loss"].as_f64().unwrap();
        assert!(p >= last_p, "p_loss decreases at σ {}", c["sigma_mm"]);
        last_p = p;
        let ci = c["p_loss_ci"].as_array().unwrap();
        assert!(ci[0].as_f64().unwrap() <= p && p <= ci[1].as_f64().unwrap());
    }
    assert!(
        last_p > 0.0,
        "σ = 20 mm should lose contact in some samples"
    );
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn bad_options_exit_2_and_write_nothing() {
    let d = tmpdir("bad");
    let out = d.join("out");
    let o = out.to_str().unwrap();
    for (args, must) in [
        (vec!["--sigma-mm", "-1"], "--sigma-mm = -1"),
        // Above the 1000 mm bound of errors.sigma_mm: the option is named, not the study file
        // (a reviewer got the study file blamed), and the value is shown short.
        (vec!["--sigma-mm", "1,1e300"], "--sigma-mm = 1e300 mm"),
        (vec!["--samples", "0"], "--samples = 0"),
        (vec!["--method", "magic"], "magic"),
    ] {
        let mut a = vec!["montecarlo", STUDY, "--out", o];
        a.extend(args);
        let (code, _, err) = run(&a);
        assert_eq!(code, 2, "{a:?}: {err}");
        assert!(err.contains(must), "{must:?} not in {err:?}");
        assert!(!err.contains(".toml"), "{a:?} blames the study file: {err}");
        assert!(!out.exists(), "{a:?} left an output folder");
    }
    // An output folder that cannot be created: its parent is a file.
    let file = d.join("a-file");
    std::fs::write(&file, "x").unwrap();
    let bad = file.join("out");
    let (code, _, err) = run(&[
        "montecarlo",
        STUDY,
        "--samples",
        "2",
        "--out",
        bad.to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("output folder"), "{err}");
    assert_eq!(
        std::fs::read_dir(&d).unwrap().count(),
        1,
        "something was written"
    );
    std::fs::remove_dir_all(&d).unwrap();
}
