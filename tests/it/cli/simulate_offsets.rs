//! Source: issue 19 (one offsets parser serving `simulate` and `asbuilt`).
//! Setup: `ocrtol simulate --out` on the paper study with the same offsets of its 50 supports
//! (a fixed pseudo-random sequence within ±5 mm, ends 0) written three ways: one number per
//! line, a `support,offset_mm` CSV and an `x_m,offset_mm` CSV, both CSVs with their rows in
//! reverse order, comments and blank lines between, the positions off by 3 cm.
//! Goal: `simulate` accepts all three (it read only the first before) and they give the same
//! indicators.json numbers and the same offsets_mm.txt; that copy holds the offsets written,
//! so none of the three was read as the nominal section.

use std::path::Path;

use crate::common::{PAPER_STUDY, run, tmpdir};

/// The offsets [mm] of the 50 supports: multiples of 0.1 mm within ±5 mm, the ends 0.
fn offsets_mm() -> Vec<f64> {
    let mut v = vec![0.0; 50];
    let mut s: u64 = 271828;
    for x in v.iter_mut().take(49).skip(1) {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        *x = ((s >> 33) % 101) as f64 / 10.0 - 5.0;
    }
    v
}

/// The support positions [m] of the paper section.
fn support_x() -> Vec<f64> {
    let text = std::fs::read_to_string(PAPER_STUDY).unwrap();
    let study = ocrtol::study::Study::from_toml(&text).unwrap();
    ocrtol::model::Section::new(&study.section)
        .unwrap()
        .support_x
}

/// A CSV of the offsets under `header`, rows in reverse order, a key per support from `key`.
fn csv(header: &str, key: impl Fn(usize) -> String) -> String {
    let mut t = format!("# a survey\n{header}\n");
    for (s, v) in offsets_mm().iter().enumerate().rev() {
        t.push_str(&format!("{},{v} # support {s}\n", key(s)));
        if s % 10 == 0 {
            t.push_str("\n# ---\n");
        }
    }
    t
}

/// `simulate --offsets-mm DIR/name --out DIR/name.out` of `text`: (indicators.json, the
/// offsets_mm.txt values).
fn simulate(d: &Path, name: &str, text: &str) -> (serde_json::Value, Vec<f64>) {
    let file = d.join(name);
    std::fs::write(&file, text).unwrap();
    let out = d.join(format!("{name}.out"));
    let (code, _, err) = run(&[
        "simulate",
        PAPER_STUDY,
        "--offsets-mm",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(code, 0, "{name}: {err}");
    let ind = std::fs::read_to_string(out.join("indicators.json")).unwrap();
    let copy = std::fs::read_to_string(out.join("offsets_mm.txt")).unwrap();
    let values = copy
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| l.parse().unwrap())
        .collect();
    (serde_json::from_str(&ind).unwrap(), values)
}

#[test]
fn csv_surveys_give_the_numbers_of_the_plain_file() {
    let d = tmpdir("simulate-csv");
    let v = offsets_mm();
    assert!(v.iter().filter(|x| **x != 0.0).count() > 40, "{v:?}");
    let plain: String = v.iter().map(|x| format!("{x}\n")).collect();
    let x = support_x();
    assert_eq!(x.len(), 50);
    let (a, copy) = simulate(&d, "plain.txt", &format!("# offsets [mm]\n\n{plain}"));
    for (s, (c, w)) in copy.iter().zip(&v).enumerate() {
        assert!(
            (c - w).abs() < 1e-9,
            "support {s}: {c} applied, {w} written"
        );
    }
    let forms = [
        ("support.csv", csv("support,offset_mm", |s| s.to_string())),
        (
            "x.csv",
            csv("x_m,offset_mm", |s| format!("{}", x[s] - 0.03)),
        ),
    ];
    for (name, text) in forms {
        let (b, copy_b) = simulate(&d, name, &text);
        assert_eq!(copy_b, copy, "{name}: other offsets applied");
        let obj = a.as_object().unwrap();
        for (k, va) in obj {
            if !matches!(
                k.as_str(),
                "command_line" | "elapsed_s" | "build_s" | "run_s"
            ) {
                assert_eq!(&b[k], va, "{name}: {k}");
            }
        }
        assert_eq!(b.as_object().unwrap().len(), obj.len(), "{name}");
    }
    std::fs::remove_dir_all(&d).unwrap();
}
