//! Source: issue 21's done-when: "A span study over L = 7, 8, 9 m × v = 110, 130, 150 km/h with
//! `achievable_sigma_mm = 10` reports v_max for each L; at each v_max, `ocrtol tolerance` on the
//! written layout study gives σ* within 2 % of 10 mm (or the chart says the root lies outside the
//! grid)".
//! Setup: studies/span-design-chart.toml as shipped (10 000 samples per layout, paper limits),
//! `--write-layouts`; then `ocrtol tolerance` (its own defaults: the confirmation Monte Carlo
//! and the fits included) on every written root study.
//! Goal: every span has an entry with a root or a side; at each root `tolerance` gives σ* within
//! 2 % of 10 mm. Paper scale (about 4 min on 2 cores): `scripts/validate design_chart_paper`;
//! CI's `spans::design_chart_root` proves the same on 300 samples.

use crate::common::{run_json, tmpdir};

#[test]
#[ignore = "paper scale (about 4 min): scripts/validate design_chart_paper"]
fn design_chart_paper_scale_roots_hold_in_tolerance() {
    let d = tmpdir("chart-paper");
    let study = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/studies/span-design-chart.toml"
    );
    let layouts = d.join("layouts");
    let (code, v, err) = run_json(&[
        "spans",
        study,
        "--out",
        d.join("out").to_str().unwrap(),
        "--no-report",
        "--json",
        "--write-layouts",
        layouts.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let chart = v["design_chart"].as_array().unwrap();
    assert_eq!(chart.len(), 3, "one entry per span");
    eprintln!(
        "chart: {} evaluations in {:.1} s; layouts {:.1} s",
        v["chart_evaluations"], v["chart_s"], v["layouts_s"]
    );
    for e in chart {
        eprintln!("{}", e["note"]);
        if e["reach"] != "root" {
            assert!(e["note"].as_str().unwrap().contains("v_max lies"), "{e}");
            continue;
        }
        let vmax = e["v_max_kmh"].as_f64().unwrap();
        let name = format!(
            "span-{}m-vmax-{}kmh-sigma-10mm.toml",
            e["span_m"].as_f64().unwrap(),
            format!("{vmax:.3}")
                .trim_end_matches('0')
                .trim_end_matches('.')
        );
        let file = layouts.join(&name);
        let (code, t, err) = run_json(&[
            "tolerance",
            file.to_str().unwrap(),
            "--out",
            d.join(&name).to_str().unwrap(),
            "--no-report",
            "--json",
        ]);
        assert_eq!(code, 0, "{name}: {err}");
        let s = t["sigma_star_mm"].as_f64().unwrap();
        eprintln!("{name}: tolerance σ* = {s} mm");
        assert!((10.0..10.2).contains(&s), "{name}: σ* {s} mm");
    }
}
