//! Source: issue 20, rows 1, 2, 3 and 8 of its table ("write probe follows a symlink", "a kill
//! during the final move loses the earlier result", "a different study's run leaves a mixed
//! folder", "Ctrl-C") and items 1, 2, 3 and 6 of "What to build".
//! Setup: the `ocrtol` binary on the bundled paper study with few samples: a folder seeded with
//! symlinks at every name a run creates (the old write probe, the temporary folder, a
//! temporary file, a result); a `montecarlo` rerun killed (test hook `OCRTOL_FAULT_AT_STEP`,
//! an abort like a kill) just before each rename of its final move in turn; a `tolerance` run
//! of another speed into a `montecarlo` folder; SIGINT during a `montecarlo` run.
//! Goal: no symlink's target is written or created; after a kill at any rename the folder holds
//! a complete result (summary.json readable, complete, and every file of the result present),
//! the next command completes the move and samples.csv equals the uninterrupted run's; the run
//! of another study is refused before any work, naming the key with both values, leaving every
//! file unchanged, and `--force` replaces the other study's results; SIGINT exits 130 saying
//! what is kept, releases the lock, keeps the finished cases, a rerun without `--resume`
//! refuses to discard them, and `--resume` says how many it kept.

use crate::common::{PAPER_STUDY, mc_args, paper_study_with, run, tmpdir};
use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

/// Every file of `dir` (not its hidden entries) with its bytes.
fn files(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap())
        .filter(|e| e.file_type().unwrap().is_file())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| !n.starts_with('.'))
        .map(|n| {
            let b = std::fs::read(dir.join(&n)).unwrap();
            (n, b)
        })
        .collect()
}

#[test]
fn no_write_follows_a_symlink_or_leaves_the_folder() {
    let d = tmpdir("symlinks");
    let (out, outside) = (d.join("out"), d.join("outside"));
    std::fs::create_dir_all(&out).unwrap();
    std::fs::create_dir_all(&outside).unwrap();
    let victim = d.join("VICTIM");
    std::fs::write(&victim, "keep me").unwrap();
    let link = |target: &Path, name: &str| std::os::unix::fs::symlink(target, out.join(name));
    link(&victim, ".ocrtol-write-test").unwrap();
    link(&victim, "indicators.json").unwrap();
    link(&d.join("CREATED"), "contact_force.csv.partial").unwrap();
    link(&outside, ".partial-simulate").unwrap();
    let o = out.to_str().unwrap();
    // --force: the linked indicators.json cannot be read as a result, so it counts as another
    // study's
    let (code, _, err) = run(&["-q", "simulate", PAPER_STUDY, "--out", o, "--force"]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "keep me");
    assert!(!d.join("CREATED").exists(), "a file was created outside");
    assert_eq!(
        std::fs::read_dir(&outside).unwrap().count(),
        0,
        "written outside"
    );
    let ind = std::fs::symlink_metadata(out.join("indicators.json")).unwrap();
    assert!(ind.is_file(), "the result replaced the link, as a file");
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn a_kill_at_every_rename_of_the_move_keeps_a_complete_result() {
    let d = tmpdir("killswap");
    let o = d.to_str().unwrap();
    let (code, _, err) = run(&mc_args(o, "20", "3"));
    assert_eq!(code, 0, "{err}");
    let first = files(&d);
    let mut k = 1;
    loop {
        let st = Command::new(env!("CARGO_BIN_EXE_ocrtol"))
            .args(mc_args(o, "20", "3"))
            .env("OCRTOL_FAULT_AT_STEP", k.to_string())
            .output()
            .unwrap();
        if st.status.success() {
            break; // k is past the last rename: the run finished
        }
        assert!(st.status.code().is_none(), "k = {k}: not killed: {st:?}");
        // at this instant: a complete result, every file of it present
        let now = files(&d);
        let sum: serde_json::Value = serde_json::from_slice(&now["summary.json"]).unwrap();
        assert_eq!(sum["complete"], true, "k = {k}");
        for name in first.keys() {
            assert!(now.contains_key(name), "k = {k}: {name} missing");
        }
        assert_eq!(now["samples.csv"], first["samples.csv"], "k = {k}");
        // the next command completes the interrupted move
        let (code, _, err) = run(&["report", o]);
        assert_eq!(code, 0, "k = {k}: {err}");
        assert!(!d.join(".partial-montecarlo").exists(), "k = {k}");
        k += 1;
        assert!(k < 40, "the move never finished");
    }
    assert!(k > 5, "only {k} steps: the hook did not fire");
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn another_study_is_refused_before_any_work_and_force_replaces_it() {
    let d = tmpdir("mixed");
    let o = d.join("f");
    let o = o.to_str().unwrap();
    // 300 samples: the tolerance run below certifies the paper limits with them; with the
    // report
    let with_report: Vec<&str> = mc_args(o, "300", "3")
        .into_iter()
        .filter(|a| *a != "--no-report")
        .collect();
    let (code, _, err) = run(&with_report);
    assert_eq!(code, 0, "{err}");
    let other = paper_study_with(&d, "b.toml", "speed_kmh = 130.0", "speed_kmh = 100.0");
    let before = files(Path::new(o));
    assert!(before.contains_key("report.html"));
    let tol = [
        "-q",
        "tolerance",
        other.to_str().unwrap(),
        "--samples",
        "300",
        "--no-report",
        "--out",
        o,
    ];
    let t0 = Instant::now();
    let (code, _, err) = run(&tol);
    assert_eq!(code, 2, "{err}");
    assert!(t0.elapsed() < Duration::from_secs(5), "refused late");
    for m in ["run.speed_kmh", "130", "100", "summary.json", "--force"] {
        assert!(err.contains(m), "{m:?} not in {err}");
    }
    assert_eq!(files(Path::new(o)), before, "a file changed");
    assert!(!Path::new(o).join(".partial-tolerance").exists());
    // without the study record, the results' study_hash still refuses it (the second review
    // found it mixed in)
    let record = Path::new(o).join("study.resolved.toml");
    std::fs::remove_file(&record).unwrap();
    let (code, _, err) = run(&tol);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("no study.resolved.toml"), "{err}");
    std::fs::write(&record, &before["study.resolved.toml"]).unwrap();
    // forced, with the report (the review found --force left the other study's CSV files, so
    // the report failed: "summary.json: missing (it belongs to samples.csv)")
    let mut forced: Vec<&str> = tol
        .iter()
        .copied()
        .filter(|a| *a != "--no-report")
        .collect();
    forced.push("--force");
    // files of the user's in the folder are not the other study's (the second review found
    // --force removed every .csv, .json, .svg, .html, .toml and .txt there)
    let mine = [
        "notes.txt",
        "survey.csv",
        "my-data.json",
        "sketch.svg",
        "mystudy.toml",
    ];
    for m in mine {
        std::fs::write(Path::new(o).join(m), "mine").unwrap();
    }
    // a move that fails part-way (a folder where a file goes) keeps its journal, and the next
    // run completes it first (the review found the old result lost and the folder mixed)
    let obstacle = Path::new(o).join("thresholds.csv");
    std::fs::create_dir(&obstacle).unwrap();
    let (code, _, err) = run(&forced);
    assert_eq!(code, 1, "{err}");
    assert!(
        Path::new(o)
            .join(".partial-tolerance/.remove-after-move")
            .exists()
    );
    std::fs::remove_dir(&obstacle).unwrap();
    let (code, _, err) = run(&forced);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("completed the move"), "{err}");
    let after = files(Path::new(o));
    for m in mine {
        assert_eq!(
            after.get(m).map(Vec::as_slice),
            Some(&b"mine"[..]),
            "{m} removed"
        );
    }
    assert!(after.contains_key("tolerance.json") && after.contains_key("report.html"));
    for gone in [
        "summary.json",
        "samples.csv",
        "example_offsets.csv",
        "histogram_std.svg",
    ] {
        assert!(
            before.contains_key(gone) && !after.contains_key(gone),
            "{gone}: the other study's file kept"
        );
    }
    assert_ne!(after["report.html"], before["report.html"]);
    let rec = String::from_utf8_lossy(&after["study.resolved.toml"]).into_owned();
    assert!(rec.contains("speed_kmh = 100.0"), "{rec}");
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn sigint_keeps_the_finished_cases_and_resume_says_so() {
    let d = tmpdir("sigint");
    let o = d.to_str().unwrap();
    let args = mc_args(o, "2000", "0,1,2,3,4,5,6,7,8,9");
    let child = Command::new(env!("CARGO_BIN_EXE_ocrtol"))
        .args(&args)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let progress = d.join(".partial-montecarlo/progress.json");
    let t0 = Instant::now();
    let has_case = || {
        std::fs::read(&progress)
            .ok()
            .and_then(|b| serde_json::from_slice::<serde_json::Value>(&b).ok())
            .is_some_and(|v| v["cases"].as_array().is_some_and(|c| !c.is_empty()))
    };
    while !has_case() {
        assert!(t0.elapsed() < Duration::from_secs(60), "no case finished");
        std::thread::sleep(Duration::from_millis(10));
    }
    let pid = child.id().to_string();
    assert!(
        Command::new("kill")
            .args(["-INT", &pid])
            .status()
            .unwrap()
            .success()
    );
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{err}");
    assert!(
        err.contains("of 10 σ cases kept") && err.contains("--resume"),
        "{err}"
    );
    assert!(!d.join(".lock").exists(), "lock left");
    assert!(progress.exists(), "finished cases removed");
    // a fresh run would discard them: refused
    let (code, _, err) = run(&args);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("of 10 σ cases") && err.contains("--resume"),
        "{err}"
    );
    let mut resume = args.clone();
    resume.push("--resume");
    let (code, _, err) = run(&resume);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("--resume: ") && err.contains("of 10 σ cases kept"),
        "{err}"
    );
    // --resume into a folder that does not exist creates none (a debt of issue 19)
    let none = d.join("none");
    let mut args = mc_args(none.to_str().unwrap(), "20", "3");
    args.push("--resume");
    let (code, _, err) = run(&args);
    assert_eq!(code, 2, "{err}");
    assert!(!none.exists(), "an empty folder was left");
    std::fs::remove_dir_all(&d).unwrap();
}

/// Copies the files of `from` (not its hidden entries) into the new folder `to`.
fn copy_files(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for (n, b) in files(from) {
        std::fs::write(to.join(n), b).unwrap();
    }
}

// Source: review of issue 20 (a kill during a `--force` move over another study's results left
// a mixed folder for good: the next command completed the move but not the removals, and
// `report` failed with "different physics").
// Setup: a folder of study A (`montecarlo` and `tolerance`, 300 samples, with the report); a
// forced `montecarlo` of study B (20 samples, one σ) over a copy of it, aborted before every third step
// of its move (a withdrawal, a rename or a removal) until it finishes.
// Goal: at every kill, the folder holds either A's whole result (its summary.json and every
// file byte-identical) or no finished result of A at all; the next command (`report`) completes the move and
// exits 0, and the folder then holds B's summary.json and none of A's results.
#[test]
fn a_kill_during_a_forced_move_never_leaves_a_mixed_folder() {
    let d = tmpdir("killforce");
    let tpl = d.join("a");
    let t = tpl.to_str().unwrap();
    let all_sigma = [
        "-q",
        "montecarlo",
        PAPER_STUDY,
        "--samples",
        "300",
        "--out",
        t,
    ];
    let (code, _, err) = run(&all_sigma);
    assert_eq!(code, 0, "{err}");
    let tol = [
        "-q",
        "tolerance",
        PAPER_STUDY,
        "--samples",
        "300",
        "--out",
        t,
    ];
    let (code, _, err) = run(&tol);
    assert_eq!(code, 0, "{err}");
    let a = files(&tpl);
    let a_hash =
        serde_json::from_slice::<serde_json::Value>(&a["summary.json"]).unwrap()["study_hash"]
            .clone();
    let hash_of = |dir: &Path| -> Option<serde_json::Value> {
        let bytes = std::fs::read(dir.join("summary.json")).ok()?;
        Some(serde_json::from_slice::<serde_json::Value>(&bytes).ok()?["study_hash"].clone())
    };
    let mut k = 1;
    loop {
        let f = d.join(format!("f{k}"));
        copy_files(&tpl, &f);
        let st = Command::new(env!("CARGO_BIN_EXE_ocrtol"))
            .args(mc_args(f.to_str().unwrap(), "20", "3"))
            .arg("--force")
            .env("OCRTOL_FAULT_AT_STEP", k.to_string())
            .output()
            .unwrap();
        let done = st.status.success();
        if !done {
            assert!(st.status.code().is_none(), "k = {k}: not killed: {st:?}");
            if hash_of(&f) == Some(a_hash.clone()) {
                assert!(files(&f) == a, "k = {k}: A's summary.json beside B's files");
            }
            let (code, _, err) = run(&["report", f.to_str().unwrap()]);
            assert_eq!(code, 0, "k = {k}: {err}");
        }
        let now = files(&f);
        assert!(
            !now.contains_key("tolerance.json"),
            "k = {k}: A's tolerance kept"
        );
        assert!(hash_of(&f).is_some_and(|h| h != a_hash), "k = {k}");
        assert!(!f.join(".partial-montecarlo").exists(), "k = {k}");
        if done {
            break;
        }
        k += 3;
        assert!(k < 80, "the move never finished");
    }
    assert!(k > 6, "only {k} steps: the hook did not fire");
    std::fs::remove_dir_all(&d).unwrap();
}
