//! Source: issue 11, "Runs that fail or are interrupted lose nothing" (items 6, 7, 9, 11).
//! Setup: `ocrtol montecarlo` (and `tolerance`) on the bundled paper study with few samples,
//! writing one folder: runs of different studies, a run killed with SIGKILL part-way, a second
//! run while a first holds the folder, and an absurd `--samples`.
//! Goal: a finished result of a different study is never replaced without `--force` (exit 2,
//! files untouched); a killed run leaves the earlier result untouched and `--resume` finishes
//! it to a samples.csv byte-identical to an uninterrupted run; a second run on a folder in use
//! exits 2 "folder in use"; `--samples 2000000000` exits 2 at once naming the memory; a run
//! that fails (exit 3) leaves no temporary folder; `simulate` does not replace the study record
//! of another command's result without `--force`.

use crate::common::{run, tmpdir};
use std::path::Path;
use std::time::{Duration, Instant};

use crate::common::PAPER_STUDY as STUDY;

fn mc(out: &Path, samples: &str, sigma: &str, extra: &[&str]) -> (i32, String, String) {
    let mut a = crate::common::mc_args(out.to_str().unwrap(), samples, sigma);
    a.extend_from_slice(extra);
    run(&a)
}

fn read(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn json(p: &Path) -> serde_json::Value {
    serde_json::from_slice(&read(p)).unwrap()
}

#[test]
fn different_study_is_not_replaced_without_force_same_study_is() {
    let d = tmpdir("replace");
    let (code, _, err) = mc(&d, "20", "3", &[]);
    assert_eq!(code, 0, "{err}");
    let csv = read(&d.join("samples.csv"));
    let sum = read(&d.join("summary.json"));
    assert!(json(&d.join("summary.json"))["study_hash"].is_string());

    // A different resolved study (other sample count): refused, nothing changed.
    let (code, _, err) = mc(&d, "25", "3", &[]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("different study") && err.contains("--force"),
        "{err}"
    );
    assert!(
        err.contains("summary.json") && err.contains("--samples 20"),
        "{err}"
    );
    assert_eq!(read(&d.join("samples.csv")), csv);
    assert_eq!(read(&d.join("summary.json")), sum);
    assert!(
        !d.join(".lock").exists(),
        "the lock is removed after a refusal"
    );

    // The same resolved study again: replaced (same samples).
    let (code, _, err) = mc(&d, "20", "3", &[]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(read(&d.join("samples.csv")), csv);

    // Another command's run of a different study (400 samples, the study's σ list): refused
    // too, before any work, naming the keys that differ.
    let (code, _, err) = run(&[
        "-q",
        "tolerance",
        STUDY,
        "--samples",
        "400",
        "--no-report",
        "--out",
        d.to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("errors.samples: 20 there, 400 for this run"),
        "{err}"
    );
    assert_eq!(read(&d.join("samples.csv")), csv);
    assert!(!d.join("tolerance.json").exists());

    // --force replaces the different study.
    let (code, _, err) = mc(&d, "25", "3", &["--force"]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(json(&d.join("summary.json"))["cases"][0]["samples"], 25);
    assert!(!d.join(".partial-montecarlo").exists());
    assert!(!d.join(".lock").exists());
}

#[test]
fn killed_run_keeps_earlier_result_and_resume_reproduces_samples() {
    let d = tmpdir("kill");
    let done = d.join("result");
    let reference = d.join("reference");
    let (samples, sigmas) = ("3000", "2,4,6,8");

    // The earlier complete result (another study: 20 samples).
    let (code, _, err) = mc(&done, "20", "3", &[]);
    assert_eq!(code, 0, "{err}");
    let csv = read(&done.join("samples.csv"));
    let sum = read(&done.join("summary.json"));

    // A run of a different study, killed after its first σ case is on disk.
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_ocrtol"))
        .args([
            "-q",
            "montecarlo",
            STUDY,
            "--samples",
            samples,
            "--sigma-mm",
            sigmas,
            "--no-report",
            "--force",
            "--out",
            done.to_str().unwrap(),
        ])
        .spawn()
        .unwrap();
    let progress = done.join(".partial-montecarlo").join("progress.json");
    let t0 = Instant::now();
    while !progress.exists() {
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run ended before its first case was written"
        );
        assert!(t0.elapsed() < Duration::from_secs(600), "no progress file");
        std::thread::sleep(Duration::from_millis(10));
    }
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    let prog = json(&progress);
    let finished = prog["cases"].as_array().unwrap().len();
    assert!(
        (1..4).contains(&finished),
        "killed after {finished} of 4 cases: make the cases longer"
    );
    assert_eq!(
        read(&done.join("samples.csv")),
        csv,
        "earlier result touched"
    );
    assert_eq!(
        read(&done.join("summary.json")),
        sum,
        "earlier result touched"
    );

    // --resume of another study says why and does nothing (on a copy of the partial run in a
    // folder without a finished result).
    let other = d.join("other");
    std::fs::create_dir_all(other.join(".partial-montecarlo")).unwrap();
    for e in std::fs::read_dir(done.join(".partial-montecarlo")).unwrap() {
        let e = e.unwrap();
        std::fs::copy(
            e.path(),
            other.join(".partial-montecarlo").join(e.file_name()),
        )
        .unwrap();
    }
    let (code, _, err) = mc(&other, "6001", sigmas, &["--resume"]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("interrupted run") && err.contains("different resolved study"),
        "{err}"
    );
    assert!(
        other
            .join(".partial-montecarlo")
            .join("progress.json")
            .exists()
    );
    assert!(!other.join("summary.json").exists());

    // --resume of the same study (--force: it replaces the earlier, different result).
    let (code, _, err) = mc(&done, samples, sigmas, &["--resume", "--force"]);
    assert_eq!(code, 0, "{err}");
    let resumed = json(&done.join("summary.json"));
    assert_eq!(resumed["complete"], true);
    assert_eq!(resumed["cases"].as_array().unwrap().len(), 4);
    // The finished cases were taken over, not run again: their recorded wall time is kept.
    assert_eq!(
        resumed["cases"][0]["elapsed_s"],
        prog["cases"][0]["elapsed_s"]
    );

    let (code, _, err) = mc(&reference, samples, sigmas, &[]);
    assert_eq!(code, 0, "{err}");
    assert!(
        read(&done.join("samples.csv")) == read(&reference.join("samples.csv")),
        "resumed samples.csv differs from an uninterrupted run"
    );
    let mut a = resumed;
    let mut b = json(&reference.join("summary.json"));
    for v in [&mut a, &mut b] {
        let m = v.as_object_mut().unwrap();
        m.remove("elapsed_s");
        m.remove("command_line");
        m.remove("surrogate");
        for c in m["cases"].as_array_mut().unwrap() {
            c.as_object_mut().unwrap().remove("elapsed_s");
        }
    }
    assert_eq!(a, b, "resumed summary differs from an uninterrupted run");
    assert!(!done.join(".partial-montecarlo").exists());
}

#[test]
fn second_run_on_a_folder_in_use_exits_2_and_stale_lock_is_taken_over() {
    let d = tmpdir("lock");
    // A live run holds the folder.
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_ocrtol"))
        .args([
            "-q",
            "montecarlo",
            STUDY,
            "--samples",
            "4000",
            "--sigma-mm",
            "2,4,6",
            "--no-report",
            "--out",
            d.to_str().unwrap(),
        ])
        .spawn()
        .unwrap();
    let lock = d.join(".lock");
    let t0 = Instant::now();
    while !lock.exists() {
        assert!(child.try_wait().unwrap().is_none(), "first run ended early");
        assert!(t0.elapsed() < Duration::from_secs(600), "no lock file");
        std::thread::sleep(Duration::from_millis(5));
    }
    let (code, _, err) = mc(&d, "20", "3", &["--force"]);
    assert!(
        child.try_wait().unwrap().is_none(),
        "the first run ended before the second was tried: make it longer"
    );
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("folder in use"), "{err}");
    assert!(
        lock.exists(),
        "the second run must not remove the first run's lock"
    );
    assert!(child.wait().unwrap().success());
    assert!(!lock.exists(), "the lock is removed at the end");
    assert_eq!(json(&d.join("summary.json"))["cases"][0]["samples"], 4000);

    // A lock left by a process that is gone is taken over.
    let mut gone = std::process::Command::new("true").spawn().unwrap();
    let pid = gone.id();
    gone.wait().unwrap();
    std::fs::write(&lock, format!("{pid}\n")).unwrap();
    let (code, _, err) = mc(&d, "20", "3", &["--force"]);
    assert_eq!(code, 0, "{err}");
    assert!(!lock.exists());
    // with a note (issue 20, row 8)
    assert!(
        err.contains(&format!("(pid {pid} is not running): taken over")),
        "{err}"
    );

    // An empty lock older than 5 s (a run killed before it wrote its pid) is taken over too.
    std::fs::write(&lock, "").unwrap();
    let aged = std::process::Command::new("touch")
        .args(["-d", "1 minute ago", lock.to_str().unwrap()])
        .status()
        .unwrap();
    assert!(aged.success());
    let (code, _, err) = mc(&d, "20", "3", &[]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("(it is empty): taken over"), "{err}");
    assert!(!lock.exists());
}

#[test]
fn absurd_sample_count_exits_2_at_once_naming_the_memory() {
    let d = tmpdir("memory");
    let out = d.join("out");
    for (cmd, study) in [
        ("montecarlo", STUDY),
        ("tolerance", STUDY),
        ("spans", "studies/span-whatif.toml"),
    ] {
        let t0 = Instant::now();
        let (code, _, err) = run(&[
            cmd,
            study,
            "--samples",
            "2000000000",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_eq!(code, 2, "{cmd}: {err}");
        // the count as the user gave it (regression: spans quoted it times the thread count)
        assert!(
            err.contains("--samples = 2000000000:")
                && err.contains("GiB")
                && err.contains("memory"),
            "{cmd}: {err}"
        );
        assert!(t0.elapsed() < Duration::from_secs(10), "{cmd}: not at once");
        assert!(!out.exists(), "{cmd}: nothing is written");
    }
}

/// The `.partial-*` folders and hidden files of `dir`.
fn partials(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with(".partial-") || n == ".lock")
        .collect()
}

/// Source: review of issue 11 (a failed run left `DIR/.partial-tolerance/` behind).
/// Setup: a finished `tolerance` result (300 samples) in a folder, then `tolerance --force`
/// with 20 samples into it, which cannot certify p_loss_max = 0.01 (no admissible σ, exit 3).
/// Goal: the failed run leaves no `.partial-*` folder (nor the lock), and the earlier result's
/// files are byte-identical.
#[test]
fn failed_run_removes_its_temporary_folder_and_keeps_the_earlier_result() {
    let d = tmpdir("failed");
    let tol = |samples: &str, extra: &[&str]| {
        let mut a = vec![
            "-q",
            "tolerance",
            STUDY,
            "--samples",
            samples,
            "--no-report",
            "--out",
            d.to_str().unwrap(),
        ];
        a.extend_from_slice(extra);
        run(&a)
    };
    let (code, _, err) = tol("300", &[]);
    assert_eq!(code, 0, "{err}");
    let names = ["tolerance.json", "thresholds.csv", "study.resolved.toml"];
    let before: Vec<Vec<u8>> = names.iter().map(|n| read(&d.join(n))).collect();

    let (code, _, err) = tol("20", &["--force"]);
    assert_eq!(code, 3, "{err}");
    assert!(err.contains("no admissible σ"), "{err}");
    assert_eq!(partials(&d), Vec::<String>::new(), "left behind");
    for (n, b) in names.iter().zip(&before) {
        assert_eq!(&read(&d.join(n)), b, "{n} touched by the failed run");
    }
    std::fs::remove_dir_all(&d).unwrap();
}

/// Source: review of issue 11 (`simulate --out` into a tolerance result's folder replaced the
/// shared study.resolved.toml, and `report` then showed the simulated study).
/// Setup: a finished `tolerance` result (300 samples, so its resolved study differs from the
/// bundled file's 10 000), then `simulate` of the bundled study into the same folder, of the
/// folder's own study.resolved.toml, and of the bundled study with `--force`.
/// Goal: the first simulate exits 2 naming study.resolved.toml, tolerance.json and `--force`,
/// writing nothing (record byte-identical, no indicators.json); the rerun of the record itself
/// is allowed (same resolved study); `--force` replaces the record.
#[test]
fn simulate_does_not_replace_another_commands_study_record() {
    let d = tmpdir("record");
    let o = d.to_str().unwrap();
    let (code, _, err) = run(&[
        "-q",
        "tolerance",
        STUDY,
        "--samples",
        "300",
        "--no-report",
        "--out",
        o,
    ]);
    assert_eq!(code, 0, "{err}");
    let rec = d.join("study.resolved.toml");
    let record = read(&rec);

    let (code, _, err) = run(&["-q", "simulate", STUDY, "--out", o]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("study.resolved.toml")
            && err.contains("tolerance.json")
            && err.contains("--force"),
        "{err}"
    );
    assert_eq!(read(&rec), record, "record replaced");
    assert!(!d.join("indicators.json").exists(), "something was written");

    let copy = d.join("copy.toml");
    std::fs::copy(&rec, &copy).unwrap();
    let (code, _, err) = run(&["-q", "simulate", copy.to_str().unwrap(), "--out", o]);
    assert_eq!(code, 0, "the folder's own study is refused: {err}");
    assert!(d.join("indicators.json").exists());

    let (code, _, err) = run(&["-q", "simulate", STUDY, "--out", o, "--force"]);
    assert_eq!(code, 0, "{err}");
    assert_ne!(read(&rec), record, "--force did not replace the record");
    std::fs::remove_dir_all(&d).unwrap();
}
