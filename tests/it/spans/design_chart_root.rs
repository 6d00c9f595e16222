//! Source: issue 21, "Design chart in `ocrtol spans`" and its done-when: "at each v_max,
//! `ocrtol tolerance` on the written layout study gives σ* within 2 % of 10 mm (or the chart says
//! the root lies outside the grid); supports/km and static sag are in layouts.csv".
//! Setup: the paper limits (contact loss judged by importance sampling, as `tolerance` does) on
//! spans of 7 and 8 m × 110 and 150 km/h, 300 samples per layout; achievable σ of 0.001 mm (met
//! at every speed), 10 mm (a crossing on both spans: σ* falls from 13–19 mm at 110 km/h to 5–6 mm
//! at 150 km/h here) and 1000 mm (met at none); `max_static_sag_mm = 3` (7 m spans sag 2.1 mm
//! under their own weight, 8 m spans 3.7 mm); `--write-layouts`.
//! Goal: each entry says on which side the root lies, or finds it: σ* at v_max at least 10 mm
//! and within 2 % of it (the root search stops within 0.1 km/h, where σ* moves by about
//! 0.04 mm; the next speed evaluated above v_max fails, at most 0.1 km/h higher), every trial
//! inside its bracket; `tolerance` on the written root study gives the chart's σ* to 1e-9 (one
//! engine, the same samples); the 8 m span is marked inadmissible by its sag and left out of the
//! admissible spans; layouts.csv holds supports per km (1000 / L) and the sag; `check` accepts
//! every written layout study. (`scripts/validate spans::design_chart` runs the paper-scale
//! version: studies/span-design-chart.toml at 10 000 samples.)

use crate::common::{run, run_json, study_with};
use serde_json::Value;
use std::path::Path;

const STUDY: &str = r#"
[run]
speed_kmh = 130.0
start = "static-contact"
dt_ms = 0.5
[window]
filter_cutoff_hz = 20.0
[errors]
samples = 10000
seed = 20240611
[limits]
std_max_ratio = 0.3
std_exceed_prob = 0.05
p_loss_max = 0.01
max_static_sag_mm = 3.0
[spans]
span_m = [7.0, 8.0]
speed_kmh = [110.0, 150.0]
achievable_sigma_mm = [0.001, 10.0, 1000.0]
"#;

fn entries(v: &Value, sigma: f64) -> Vec<&Value> {
    v["design_chart"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|e| e["achievable_sigma_mm"].as_f64() == Some(sigma))
        .collect()
}

/// σ* of `ocrtol tolerance` on a written layout study [mm].
fn tolerance_sigma(study: &Path, dir: &Path) -> f64 {
    let out = dir.join(study.file_stem().unwrap());
    let (code, v, err) = run_json(&[
        "tolerance",
        study.to_str().unwrap(),
        "--samples",
        "300",
        "--out",
        out.to_str().unwrap(),
        "--no-report",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    v["sigma_star_mm"].as_f64().unwrap()
}

#[test]
fn design_chart_root_meets_the_achievable_sigma() {
    let (d, study) = study_with("chart", STUDY);
    let (out, layouts) = (d.join("out"), d.join("layouts"));
    let (code, v, err) = run_json(&[
        "spans",
        study.to_str().unwrap(),
        "--samples",
        "300",
        "--out",
        out.to_str().unwrap(),
        "--no-report",
        "--json",
        "--write-layouts",
        layouts.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    for e in entries(&v, 0.001) {
        assert_eq!(e["reach"], "every-speed", "{e}");
        assert!(
            e["v_max_kmh"].is_null()
                && e["note"]
                    .as_str()
                    .unwrap()
                    .contains("150 km/h: v_max lies above"),
            "{e}"
        );
    }
    for e in entries(&v, 1000.0) {
        assert_eq!(e["reach"], "no-speed", "{e}");
        assert!(e["note"].as_str().unwrap().contains("below"), "{e}");
    }
    let roots = entries(&v, 10.0);
    assert_eq!(roots.len(), 2);
    for e in &roots {
        assert_eq!(e["reach"], "root", "{e}");
        let vmax = e["v_max_kmh"].as_f64().unwrap();
        assert!(vmax > 110.0 && vmax < 150.0, "{e}");
        let s = e["sigma_star_mm"].as_f64().unwrap();
        // on the admissible side, within 2 % (the search stops within 0.1 km/h)
        assert!((10.0..10.2).contains(&s), "σ* {s} mm at v_max: {e}");
        let [at, fails] = [0, 1].map(|i| e["crossing_kmh"][i].as_f64().unwrap());
        assert_eq!(at, vmax);
        assert!(fails > vmax && fails - vmax <= 0.1 + 1e-9, "{e}");
        let trials = e["trials"].as_array().unwrap();
        assert_eq!(trials.len() as u64, e["evaluations"].as_u64().unwrap());
        assert!(!trials.is_empty());
        for t in trials {
            let speed = t[0].as_f64().unwrap();
            assert!(speed > 110.0 && speed < 150.0, "{t}");
        }
        let span = e["span_m"].as_f64().unwrap();
        let file = layouts.join(format!(
            "span-{span}m-vmax-{}kmh-sigma-10mm.toml",
            format!("{vmax:.3}")
                .trim_end_matches('0')
                .trim_end_matches('.')
        ));
        let from_tolerance = tolerance_sigma(&file, &d);
        assert!(
            ((from_tolerance - s) / s).abs() < 1e-9,
            "{}: tolerance {from_tolerance} mm, chart {s} mm",
            file.display()
        );
    }
    let eight = roots.iter().find(|e| e["span_m"] == 8.0).unwrap();
    assert_eq!(eight["sag_ok"], false);
    assert_eq!(eight["active_limit"], "limits.max_static_sag_mm");
    let seven = roots.iter().find(|e| e["span_m"] == 7.0).unwrap();
    assert_eq!(seven["sag_ok"], true);
    let at_110: Vec<&Value> = v["admissible_spans"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|a| a["achievable_sigma_mm"] == 10.0 && a["speed_kmh"] == 110.0)
        .collect();
    assert_eq!(at_110.len(), 1);
    assert_eq!(at_110[0]["spans_m"], serde_json::json!([7.0, 8.0]));
    assert_eq!(at_110[0]["admissible_m"], serde_json::json!([7.0]));
    assert_eq!(v["chart_evaluations"].as_u64().unwrap(), {
        roots
            .iter()
            .map(|e| e["evaluations"].as_u64().unwrap())
            .sum::<u64>()
    });
    csv_holds_sag_and_supports(&out.join("layouts.csv"));
    written_studies_pass_check(&layouts);
}

fn csv_holds_sag_and_supports(path: &Path) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| head.iter().position(|h| *h == n).unwrap();
    let (span, per_km, sag) = (col("span_m"), col("supports_per_km"), col("static_sag_mm"));
    for l in lines {
        let c: Vec<f64> = l
            .split(',')
            .map(|x| x.parse().unwrap_or(f64::NAN))
            .collect();
        assert!((c[per_km] - 1000.0 / c[span]).abs() < 1e-6, "{l}"); // 6 decimals
        let expect = if c[span] == 7.0 { 1.0..3.0 } else { 3.0..5.0 };
        assert!(expect.contains(&c[sag]), "{l}");
    }
}

fn written_studies_pass_check(dir: &Path) {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names.len(), 6, "{names:?}"); // 4 grid layouts, 2 roots
    for n in ["span-7m-110kmh.toml", "span-8m-150kmh.toml"] {
        assert!(names.iter().any(|x| x == n), "{n} not in {names:?}");
    }
    for n in &names {
        let (code, _, err) = run(&["check", dir.join(n).to_str().unwrap()]);
        assert_eq!(code, 0, "{n}: {err}");
    }
}
