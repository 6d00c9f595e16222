//! Source: issue 22's review: a class left empty by an earlier class printed "±0.0 mm", and an
//! allocation with one class ran a whole tolerance run before being refused without naming a key.
//! Setup: the paper section's defaults with `[[errors.classes]]` as given, through `check` and
//! `tolerance` (20 samples).
//! Goal: each is refused with exit 2, naming the key, before any work (no output folder); the
//! other structured-model refusals (a correlation length without `correlation`, uniform draws
//! with a long-wave part, an end support in a class, `--frontier` without a long-wave part)
//! name theirs too.

use crate::common::{assert_refused, assert_study_refused, study_with};

const ENDS: &str = "[[errors.classes]]\nname = \"ends\"\nrule = \"end-spans\"\n";

#[test]
fn structured_errors_refused_naming_the_key() {
    let empty = format!("{ENDS}[[errors.classes]]\nname = \"x\"\nsupports = [3]\n");
    let one = "[[errors.classes]]\nname = \"all\"\nsupports = [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, \
               12, 13, 14, 15, 16, 17, 18, 19, 20, 21, 22, 23, 24, 25, 26, 27, 28, 29, 30, 31, 32, \
               33, 34, 35, 36, 37, 38, 39, 40, 41, 42, 43, 44, 45, 46, 47, 48]\n\
               [errors.allocation]\n";
    let cases: [(&str, String, &[&str]); 5] = [
        (
            "empty class",
            empty,
            &["errors.classes[1]", "holds no support"],
        ),
        (
            "one class",
            one.into(),
            &["errors.classes", "at least two classes"],
        ),
        (
            "length alone",
            "[errors]\ncorrelation_length_m = 16.0\n".into(),
            &["errors.correlation_length_m"],
        ),
        (
            "uniform long wave",
            "[errors]\ndistribution = \"uniform\"\n[errors.long_wave]\nsigma_ratio = 1.0\n\
             correlation_length_m = 50.0\n"
                .into(),
            &["errors.distribution", "normal"],
        ),
        (
            "end support",
            "[[errors.classes]]\nname = \"e\"\nsupports = [49]\n".into(),
            &["errors.classes[0].supports", "1 … 48"],
        ),
    ];
    for (tag, body, must) in &cases {
        let (d, study) = study_with(&format!("refused-check-{tag}"), body);
        assert_refused(tag, &["check", study.to_str().unwrap()], must);
        std::fs::remove_dir_all(&d).unwrap();
        assert_study_refused(&format!("refused-tol-{tag}"), "tolerance", body, must);
    }
    let (d, study) = study_with("refused-frontier", "");
    let out = d.join("out");
    let args = [
        "tolerance",
        study.to_str().unwrap(),
        "--frontier",
        "--out",
        out.to_str().unwrap(),
    ];
    assert_refused("frontier", &args, &["--frontier", "[errors.long_wave]"]);
    assert!(!out.exists());
    std::fs::remove_dir_all(&d).unwrap();
}
