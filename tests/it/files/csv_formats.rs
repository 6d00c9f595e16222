//! Source: issue 21, part 4 (result files a downstream user reads without the docs).
//! Setup: `montecarlo --inputs` (20 samples at σ = 2 and 30 mm), `tolerance` (60 samples, exact
//! method, `p_loss_max = 0.5` so that no importance sampling runs) and `simulate --out` of the paper study, each into its own folder.
//! Goal: every column of every CSV file they write is named with its unit (`_n`, `_m`, `_mm`,
//! `_s`, `_n_per_mm`) or is one of the documented unitless kinds (count, flag, probability,
//! method), and each kind is written in its one format (docs/reference/result-files.md, "CSV
//! numbers"); no cell is blank but where a column says so; `sensitivity.csv` has a number in
//! every cell; thresholds.csv names its columns for what they hold.

use std::path::Path;

use crate::common::{PAPER_STUDY, mc_args, paper_study_with, run, tmpdir};

/// What a column holds, by its name.
#[derive(Debug, PartialEq)]
enum Kind {
    Force,
    Metres,
    Millimetres,
    Seconds,
    Probability,
    Count,
    Flag,
    Word,
}

fn kind(col: &str) -> Option<Kind> {
    const PROBABILITY: &[&str] = &["_estimate", "_upper_bound", "_limit", "_fit", "_fraction"];
    Some(match col {
        "sample" | "support" => Kind::Count,
        c if c.ends_with("_failing") => Kind::Count,
        "method" => Kind::Word,
        "contact_loss" | "loss_any" | "in_window" | "exact" => Kind::Flag,
        c if c.ends_with("_fit_model_based") => Kind::Flag,
        c if c.ends_with("_n") || c.ends_with("_n_per_mm") => Kind::Force,
        c if c.ends_with("_mm") => Kind::Millimetres,
        c if c.ends_with("_m") => Kind::Metres,
        c if c.ends_with("_s") => Kind::Seconds,
        c if PROBABILITY.iter().any(|p| c.ends_with(p)) => Kind::Probability,
        _ => return None,
    })
}

/// Whether `cell` is written as a value of kind `k` is.
fn formatted(k: &Kind, cell: &str) -> bool {
    let decimals = |s: &str, n: usize| {
        s.trim_start_matches('-')
            .split_once('.')
            .is_some_and(|(i, d)| {
                !i.is_empty() && d.len() == n && d.bytes().all(|b| b.is_ascii_digit())
            })
    };
    match k {
        Kind::Force => decimals(cell, 9) || cell == "inf",
        Kind::Metres | Kind::Seconds => decimals(cell, 6),
        Kind::Millimetres => {
            cell == "inf"
                || (cell.parse::<f64>().is_ok()
                    && !cell.contains('e')
                    && cell
                        .split_once('.')
                        .is_none_or(|(_, d)| d.len() <= 12 && !d.ends_with('0')))
        }
        Kind::Probability => cell
            .split_once('e')
            .is_some_and(|(m, e)| decimals(m, 6) && e.parse::<i32>().is_ok()),
        Kind::Count => cell.parse::<u64>().is_ok(),
        Kind::Flag => cell == "true" || cell == "false",
        Kind::Word => !cell.is_empty() && cell.bytes().all(|b| b.is_ascii_lowercase() || b == b'-'),
    }
}

/// Columns whose cells may be empty (documented: no loss, no fit).
fn may_be_empty(col: &str) -> bool {
    col == "first_loss_x_m" || col.ends_with("_fit") || col.ends_with("_fit_n")
}

/// Checks every CSV file of `dir`; returns the names checked.
fn check_folder(dir: &Path) -> Vec<String> {
    let mut names = Vec::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_none_or(|x| x != "csv") {
            continue;
        }
        let name = p.file_name().unwrap().to_string_lossy().to_string();
        let text = std::fs::read_to_string(&p).unwrap();
        let mut lines = text.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let kinds: Vec<Kind> = header
            .iter()
            .map(|c| kind(c).unwrap_or_else(|| panic!("{name}: column {c} names no unit or kind")))
            .collect();
        for (i, l) in lines.enumerate() {
            let cells: Vec<&str> = l.split(',').collect();
            assert_eq!(cells.len(), header.len(), "{name} line {}", i + 2);
            for ((c, k), cell) in header.iter().zip(&kinds).zip(&cells) {
                if cell.is_empty() {
                    assert!(may_be_empty(c), "{name} line {}: {c} is blank", i + 2);
                } else {
                    assert!(
                        formatted(k, cell),
                        "{name} line {}: {c} = {cell:?} is not a {k:?}",
                        i + 2
                    );
                }
            }
        }
        names.push(name);
    }
    names.sort();
    names
}

#[test]
fn every_csv_column_has_its_unit_and_format() {
    let d = tmpdir("csv-formats");
    let (mc, tol, sim) = (d.join("mc"), d.join("tol"), d.join("sim"));
    let mut args = mc_args(mc.to_str().unwrap(), "20", "2, 30");
    args.push("--inputs");
    let (code, _, err) = run(&args);
    assert_eq!(code, 0, "{err}");
    let t = tol.to_str().unwrap();
    // p_loss_max = 0.5, which 60 samples certify: the default 0.01 would be judged by importance
    // sampling (about 15 s of CPU), whose files are the same
    let loose = paper_study_with(&d, "loose.toml", "p_loss_max = 0.01", "p_loss_max = 0.5");
    let (code, _, err) = run(&[
        "-q",
        "tolerance",
        loose.to_str().unwrap(),
        "--samples",
        "60",
        "--no-report",
        "--out",
        t,
    ]);
    assert_eq!(code, 0, "{err}");
    let (code, _, err) = run(&[
        "-q",
        "simulate",
        PAPER_STUDY,
        "--out",
        sim.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");

    let checked = [&mc, &tol, &sim].map(|f| check_folder(f)).concat();
    for f in [
        "samples.csv",
        "inputs.csv",
        "profiles.csv",
        "example_offsets.csv",
        "thresholds.csv",
        "curves.csv",
        "nominal_force.csv",
        "sensitivity.csv",
        "contact_force.csv",
    ] {
        assert!(
            checked.iter().any(|c| c == f),
            "{f} not written: {checked:?}"
        );
    }
    let thr = std::fs::read_to_string(tol.join("thresholds.csv")).unwrap();
    assert_eq!(
        thr.lines().next().unwrap(),
        "sample,sigma_first_fail_loss_mm,sigma_first_fail_std_mm,sigma_affine_valid_until_mm,method"
    );
    // sensitivity.csv: the 48 supports with offsets, a number in every cell
    let sens = std::fs::read_to_string(tol.join("sensitivity.csv")).unwrap();
    let rows: Vec<&str> = sens.lines().skip(1).collect();
    assert_eq!(rows.len(), 48, "{sens}");
    assert!(
        rows.iter()
            .all(|r| r.split(',').all(|c| c.parse::<f64>().is_ok())),
        "{sens}"
    );
    assert!(
        rows[0].starts_with("1,") && rows[47].starts_with("48,"),
        "{sens}"
    );
    // tolerance.json: sigma_ref in mm, as its name says
    let v: serde_json::Value =
        serde_json::from_slice(&std::fs::read(tol.join("tolerance.json")).unwrap()).unwrap();
    assert_eq!(v["units"]["sigma_ref_mm"], "mm");
    let text = v.to_string();
    assert!(!text.contains("\"sigma_ref\""), "{text:.300}");
    let star = v["sigma_star_mm"].as_f64().unwrap();
    for c in v["fits"]["criteria"].as_array().unwrap() {
        if let Some(r) = c["fit"]["sigma_ref_mm"].as_f64() {
            assert!(
                r > 0.1 * star && r < 10.0 * star,
                "σ_ref {r} mm vs σ* {star} mm"
            );
        }
    }
    // the std quantile fit in σ [mm]: its coefficients give curves.csv's fitted column
    let c: Vec<f64> = v["fits"]["std_p95"]["fit"]["coefficients"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    let curves = std::fs::read_to_string(tol.join("curves.csv")).unwrap();
    let head: Vec<&str> = curves.lines().next().unwrap().split(',').collect();
    let (s, f) = (0, head.iter().position(|h| *h == "std_p95_fit_n").unwrap());
    let last: Vec<f64> = curves
        .lines()
        .last()
        .unwrap()
        .split(',')
        .map(|x| x.parse().unwrap_or(f64::NAN))
        .collect();
    let sigma = last[s];
    let want = c[0] + c[1] * sigma + c[2] * sigma * sigma;
    assert!(
        (last[f] - want).abs() < 1e-6,
        "{} vs {want} at σ {sigma} mm",
        last[f]
    );
    std::fs::remove_dir_all(&d).unwrap();
}
