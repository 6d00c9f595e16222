//! Source: issue 23, "Validated like every key" and "a position error that would reorder
//! supports or collapse a span is refused or truncated (say which)": draws are clamped at ±4 std
//! and a σ for which a clamped draw could move a support or flange by more than a quarter of a
//! stretch beside it is refused, naming the key, before any output folder exists.

use crate::common::{PAPER_STUDY, assert_refused, assert_study_refused, tmpdir};

const SHORT: &str = "[section]\nspans_m = [8.0, 8.0, 8.0, 8.0, 8.0, 8.0]\n[run]\nx_start_m = 0.0\n\
                     [window]\nstart_m = 8.0\nend_m = 40.0\n";

#[test]
fn bad_levels_are_refused_naming_the_key() {
    for (tag, body, must) in [
        (
            "cv",
            "[errors.support_stiffness]\ncv = 0.3\n",
            &["errors.support_stiffness.cv", "0.3", "0.24"][..],
        ),
        (
            "cv-level",
            "[errors.support_stiffness]\ncv = 0.1\nlevels = [0.0, 0.5]\n",
            &["errors.support_stiffness.levels[1]", "0.5"][..],
        ),
        (
            "negative",
            "[errors.support_position]\nsigma_mm = -1.0\n",
            &["errors.support_position.sigma_mm", "-1"][..],
        ),
        // 2 m flange stretch: a move of 4 σ may take at most 0.5 m, so σ ≤ 125 mm
        (
            "collapse",
            "[errors.flange_position]\nsigma_mm = 200.0\n",
            &["errors.flange_position.sigma_mm", "200", "125 mm", "order"][..],
        ),
        (
            "level-collapse",
            "[errors.support_position]\nsigma_mm = 20.0\nlevels_mm = [0.0, 400.0]\n",
            &["errors.support_position.levels_mm", "400"][..],
        ),
        (
            "unknown",
            "[errors.support_stiffness]\ncv = 0.1\ncov = 0.1\n",
            &["cov"][..],
        ),
        (
            "filtered",
            "[errors.support_stiffness]\ncv = 0.1\n[limits]\nindicators = \"filtered\"\n",
            &["limits.indicators", "raw"][..],
        ),
    ] {
        assert_study_refused(tag, "tolerance", &format!("{SHORT}{body}"), must);
    }
}

#[test]
fn methods_that_do_not_fit_the_errors_are_refused() {
    let d = tmpdir("mf-method");
    let study = d.join("s.toml");
    std::fs::write(
        &study,
        format!("name = \"t\"\n{SHORT}[errors.support_stiffness]\ncv = 0.1\n"),
    )
    .unwrap();
    let out = d.join("out");
    let (s, o) = (study.to_str().unwrap(), out.to_str().unwrap());
    assert_refused(
        "exact",
        &["tolerance", s, "--method", "exact", "--out", o],
        &["--method exact", "multifidelity"],
    );
    assert_refused(
        "frontier",
        &["tolerance", s, "--frontier", "--out", o],
        &["--frontier"],
    );
    assert_refused(
        "no-errors",
        &[
            "tolerance",
            PAPER_STUDY,
            "--method",
            "multifidelity",
            "--out",
            o,
        ],
        &["--method multifidelity", "has none"],
    );
    assert!(!out.exists());
    std::fs::remove_dir_all(&d).unwrap();
}

// What: the commands and options that do not take stiffness or position errors. Setup: the
// short study with stiffness cv 10 %. Goal: each is refused with exit 2, naming the option or
// key, and leaves no output folder; `check` refuses what the runs refuse.
#[test]
fn other_commands_refuse_other_errors() {
    let body = format!("{SHORT}[errors.support_stiffness]\ncv = 0.1\n");
    for (tag, extra, must) in [
        (
            "mc-surrogate",
            &["--method", "surrogate"][..],
            "--method surrogate",
        ),
        ("mc-resume", &["--resume"][..], "--resume"),
        ("mc-rare", &["--rare-events"][..], "--rare-events"),
        ("mc-inputs", &["--inputs"][..], "--inputs"),
    ] {
        let d = tmpdir(tag);
        let study = d.join("s.toml");
        std::fs::write(&study, format!("name = \"t\"\n{body}")).unwrap();
        let out = d.join("out");
        let mut args = vec![
            "montecarlo",
            study.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend(extra);
        assert_refused(tag, &args, &[must]);
        assert!(!out.exists(), "{tag}");
        std::fs::remove_dir_all(&d).unwrap();
    }
    assert_study_refused(
        "spans",
        "spans",
        "[errors.support_stiffness]\ncv = 0.1\n[spans]\nspan_m = [8.0]\n",
        &["errors.support_stiffness"],
    );
    let d = tmpdir("check-collapse");
    let study = d.join("s.toml");
    std::fs::write(
        &study,
        format!("name = \"t\"\n{SHORT}[errors.flange_position]\nsigma_mm = 200.0\n"),
    )
    .unwrap();
    assert_refused(
        "check",
        &["check", study.to_str().unwrap()],
        &["errors.flange_position.sigma_mm"],
    );
    std::fs::remove_dir_all(&d).unwrap();
}
