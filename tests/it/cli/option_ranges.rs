//! Source: issue 20 row 6 (`--is-samples 1000000000` and `--threads 100000` ran past 60 s, the
//! latter made the machine unusable).
//! Setup: `montecarlo`, `tolerance` and `spans` on the bundled studies with `--threads 100000`
//! and `--threads 0`; `montecarlo --rare-events` with `--is-samples 1000000000` and `0`; each
//! killed after 20 s. The largest allowed values on a study file that does not exist.
//! Goal: the bad values exit 2 at once, before any work (nothing on stdout, no folder), the
//! message naming the option, the value and the allowed range; the largest allowed values
//! pass the command line and fail only on the missing study.

use crate::common::{PAPER_STUDY, run_within, tmpdir};

const SPANS_STUDY: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/studies/span-whatif.toml");

/// `args` exit 2 within 20 s with nothing on stdout and every text of `must` on stderr, which
/// is returned.
fn refused_at_once(args: &[&str], must: &[&str]) -> String {
    let (code, out, err) = run_within(20, args);
    assert_eq!(code, 2, "{args:?}: {err}");
    assert!(out.is_empty(), "{args:?}: {out}");
    for m in must {
        assert!(err.contains(m), "{args:?}: {m:?} not in {err:?}");
    }
    err
}

#[test]
fn threads_and_is_samples_out_of_range_are_refused_before_any_work() {
    let d = tmpdir("option-ranges");
    let out = d.join("out");
    let out = out.to_str().unwrap();
    let range = format!("not within 1 to {}", ocrtol::cli::max_threads());
    for (cmd, study) in [
        ("montecarlo", PAPER_STUDY),
        ("tolerance", PAPER_STUDY),
        ("spans", SPANS_STUDY),
    ] {
        for t in ["100000", "0"] {
            let args = [cmd, study, "--threads", t, "--out", out];
            refused_at_once(&args, &["--threads", &format!("'{t}'"), &range]);
        }
    }
    for n in ["1000000000", "0"] {
        let args = [
            "montecarlo",
            PAPER_STUDY,
            "--rare-events",
            "--is-samples",
            n,
            "--out",
            out,
        ];
        refused_at_once(
            &args,
            &["--is-samples", &format!("'{n}'"), "not within 1 to 1000000"],
        );
    }
    assert!(!d.join("out").exists());
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn the_largest_threads_and_is_samples_pass_the_command_line() {
    let max = ocrtol::cli::max_threads().to_string();
    let is = ocrtol::cli::MAX_IS_SAMPLES.to_string();
    assert_eq!(is, "1000000");
    let missing = "no-such-study.toml";
    let runs: [&[&str]; 2] = [
        &["tolerance", missing, "--threads", &max],
        &["montecarlo", missing, "--rare-events", "--is-samples", &is],
    ];
    for args in runs {
        let err = refused_at_once(args, &["cannot read study file no-such-study.toml"]);
        assert!(!err.contains("not within"), "{args:?}: {err}");
    }
}
