//! Regression: issue 20 row 6 (`simulate --offsets-mm /dev/zero` → 14 GB RSS in 30 s). Offsets
//! files were read whole before issue 19, then with a 16 MiB bound; the study file was still
//! read whole.
//! Setup: `simulate --offsets-mm /dev/zero`, `asbuilt --offsets-mm /dev/zero` and
//! `check /dev/zero`, each killed after 20 s; a sparse file one byte over the 1 MiB cap given as
//! the offsets file of `simulate --out` and of `asbuilt`, and as the study of `check`; a sparse
//! file exactly at the cap given to `simulate`.
//! Goal: every one is refused with exit 2 at once, the message naming the file and the cap (and
//! the size, where the file has one), and no output folder is written; the file at the cap is
//! read and refused for its content instead (line 1, the value cut in the message, no cap
//! named).

use ocrtol::app::input_file::{MAX_OFFSETS_FILE_BYTES, MAX_STUDY_FILE_BYTES};

use crate::common::{PAPER_STUDY, assert_refused, run_within, tmpdir};

/// A sparse file of `len` bytes (all zero) in `d`.
fn sparse(d: &std::path::Path, name: &str, len: u64) -> String {
    let p = d.join(name);
    std::fs::File::create(&p).unwrap().set_len(len).unwrap();
    p.to_str().unwrap().to_string()
}

#[test]
fn dev_zero_as_offsets_or_study_is_refused_at_once() {
    let zero = "/dev/zero";
    let runs: [&[&str]; 3] = [
        &["simulate", PAPER_STUDY, "--offsets-mm", zero],
        &["asbuilt", PAPER_STUDY, "--offsets-mm", zero],
        &["check", zero],
    ];
    for args in runs {
        let t0 = std::time::Instant::now();
        let (code, out, err) = run_within(20, args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(out.is_empty(), "{args:?}: {out}");
        let what = if args[0] == "check" {
            "study file"
        } else {
            "offsets file"
        };
        let must = format!("{what} /dev/zero holds more than the 1 MiB (1048576 bytes)");
        assert!(err.contains(&must), "{args:?}: {err}");
        assert!(t0.elapsed().as_secs() < 20, "{args:?}");
    }
}

#[test]
fn an_input_file_over_1_mib_is_refused_unread() {
    assert_eq!(MAX_OFFSETS_FILE_BYTES, 1 << 20);
    assert_eq!(MAX_STUDY_FILE_BYTES, 1 << 20);
    let d = tmpdir("offsets-huge");
    let big = sparse(&d, "big.txt", MAX_OFFSETS_FILE_BYTES + 1);
    let out = d.join("out");
    let size = format!("is {} bytes", MAX_OFFSETS_FILE_BYTES + 1);
    let must = [big.as_str(), size.as_str(), "1 MiB (1048576 bytes)"];
    let args = ["--offsets-mm", &big, "--out", out.to_str().unwrap()];
    for cmd in ["simulate", "asbuilt"] {
        let mut a = vec![cmd, PAPER_STUDY];
        a.extend(args);
        let err = assert_refused(cmd, &a, &must);
        assert!(err.contains("that offsets files may have"), "{err}");
        assert!(!out.exists(), "{cmd}: output folder written");
    }
    let err = assert_refused("study", &["check", &big], &must);
    assert!(err.contains("study file"), "{err}");
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn an_offsets_file_at_the_cap_is_read() {
    let d = tmpdir("offsets-at-bound");
    let at = sparse(&d, "at.txt", MAX_OFFSETS_FILE_BYTES);
    let args = ["simulate", PAPER_STUDY, "--offsets-mm", &at];
    let must = [at.as_str(), "line 1 (support 0)", "is not a number", "…"];
    let err = assert_refused("at the cap", &args, &must);
    assert!(!err.contains("MiB") && err.len() < 500, "{err}");
    std::fs::remove_dir_all(&d).unwrap();
}
