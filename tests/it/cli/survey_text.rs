//! Source: issue 20 row 9 (an Excel "CSV UTF-8" export of a survey: `"\u{feff}0" is not a
//! number`; CRLF line ends must be accepted everywhere).
//! Setup: the bundled survey (studies/as-built-survey.csv, a `support,offset_mm` CSV with
//! comments) written as exported: a UTF-8 byte order mark and CRLF line ends, and once with a
//! lone CR (classic Mac) instead; the paper study likewise with a byte order mark and CRLF.
//! Goal: `asbuilt --json` and `simulate --json` read each of them as the plain files: the same
//! JSON numbers (only the file names and the timings differ).

use std::path::Path;

use crate::common::{PAPER_STUDY, run_json, tmpdir};

const SURVEY: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/studies/as-built-survey.csv");

/// `text` as an Excel export writes it: a byte order mark, every line ended by `eol`.
fn exported(text: &str, eol: &str) -> String {
    let body: String = text.lines().map(|l| format!("{l}{eol}")).collect();
    format!("\u{feff}{body}")
}

/// `ocrtol CMD STUDY --offsets-mm SURVEY --json`'s object without what names a file or a time.
fn answer(cmd: &str, study: &Path, survey: &Path) -> serde_json::Map<String, serde_json::Value> {
    let args = [
        cmd,
        study.to_str().unwrap(),
        "--offsets-mm",
        survey.to_str().unwrap(),
        "--json",
    ];
    let (code, v, err) = run_json(&args);
    assert_eq!(code, 0, "{args:?}: {err}");
    assert!(!err.contains("error"), "{args:?}: {err}");
    let mut m = v.as_object().unwrap().clone();
    for k in ["survey", "command_line", "elapsed_s", "build_s", "run_s"] {
        m.remove(k);
    }
    m
}

#[test]
fn excel_exports_with_bom_and_crlf_read_as_the_plain_files() {
    let d = tmpdir("survey-text");
    let plain = std::fs::read_to_string(SURVEY).unwrap();
    assert!(plain.starts_with('#') && !plain.contains('\r'));
    let study = d.join("study.toml");
    let study_text = std::fs::read_to_string(PAPER_STUDY).unwrap();
    std::fs::write(&study, exported(&study_text, "\r\n")).unwrap();
    let paper = Path::new(PAPER_STUDY);
    for cmd in ["asbuilt", "simulate"] {
        let want = answer(cmd, paper, Path::new(SURVEY));
        assert!(want.len() > 3, "{cmd}: {want:?}");
        for (name, eol) in [("crlf.csv", "\r\n"), ("cr.csv", "\r")] {
            let file = d.join(name);
            std::fs::write(&file, exported(&plain, eol)).unwrap();
            assert_eq!(answer(cmd, paper, &file), want, "{cmd} {name}");
        }
        let crlf = d.join("crlf.csv");
        assert_eq!(
            answer(cmd, &study, &crlf),
            want,
            "{cmd}: BOM and CRLF study"
        );
    }
    std::fs::remove_dir_all(&d).unwrap();
}
