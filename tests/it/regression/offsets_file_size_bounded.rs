//! Regression: offsets files were read whole (`read_to_string`), so `ocrtol simulate
//! --offsets-mm /dev/zero` read until the memory ran out. Found in review of issue 19.
//! Setup: a sparse file one byte over the 16 MiB bound given to `simulate --out` and to
//! `asbuilt`; a sparse file exactly at the bound given to `simulate`. (An endless stream such
//! as /dev/zero, which has no size to check, is refused by the reader's own unit test in
//! `app::offsets_file`.)
//! Goal: the larger file is refused with exit 2, the message naming the file, its size and the
//! bound, and no output folder is written; the file at the bound is read and refused for its
//! content instead (line 1, the value cut in the message, no size named).

use ocrtol::app::offsets_file::MAX_OFFSETS_FILE_BYTES;

use crate::common::{PAPER_STUDY, assert_refused, tmpdir};

/// A sparse file of `len` bytes (all zero) in `d`.
fn sparse(d: &std::path::Path, name: &str, len: u64) -> String {
    let p = d.join(name);
    std::fs::File::create(&p).unwrap().set_len(len).unwrap();
    p.to_str().unwrap().to_string()
}

#[test]
fn an_offsets_file_over_16_mib_is_refused_unread() {
    assert_eq!(MAX_OFFSETS_FILE_BYTES, 16 * 1024 * 1024);
    let d = tmpdir("offsets-huge");
    let big = sparse(&d, "big.txt", MAX_OFFSETS_FILE_BYTES + 1);
    let out = d.join("out");
    let size = format!("is {} bytes", MAX_OFFSETS_FILE_BYTES + 1);
    let must = [big.as_str(), size.as_str(), "16 MiB"];
    let args = ["--offsets-mm", &big, "--out", out.to_str().unwrap()];
    for cmd in ["simulate", "asbuilt"] {
        let mut a = vec![cmd, PAPER_STUDY];
        a.extend(args);
        assert_refused(cmd, &a, &must);
        assert!(!out.exists(), "{cmd}: output folder written");
    }
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn an_offsets_file_at_the_bound_is_read() {
    let d = tmpdir("offsets-at-bound");
    let at = sparse(&d, "at.txt", MAX_OFFSETS_FILE_BYTES);
    let args = ["simulate", PAPER_STUDY, "--offsets-mm", &at];
    let must = [at.as_str(), "line 1 (support 0)", "is not a number", "…"];
    let err = assert_refused("at the bound", &args, &must);
    assert!(!err.contains("MiB") && err.len() < 500, "{err}");
    std::fs::remove_dir_all(&d).unwrap();
}
