//! Source: the simulator issue's CLI contract.
//! Setup: `ocrtol simulate` on the bundled study, with `--json`, with `--out`, and with an
//! offsets file of zeros.
//! Goal: `--json` prints exactly one JSON object with the required keys; `--out` writes the CSV
//! with its six columns and the two SVG figures; zero offsets give the nominal result.

use std::process::Command;

use crate::common::PAPER_STUDY as STUDY;

fn ocrtol(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_ocrtol"))
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn json_output_is_one_object_with_the_keys() {
    let o = ocrtol(&["simulate", STUDY, "--json"]);
    assert!(o.status.success());
    let text = String::from_utf8(o.stdout).unwrap();
    assert_eq!(text.trim().lines().count(), 1, "{text}");
    let v: serde_json::Value = serde_json::from_str(text.trim()).unwrap();
    for k in [
        "max",
        "min",
        "mean",
        "std",
        "filtered_max",
        "filtered_min",
        "filtered_mean",
        "filtered_std",
        "stat_max",
        "stat_min",
        "contact_loss",
        "loss_time_fraction",
        "steps",
        "elapsed_s",
    ] {
        assert!(v.get(k).is_some(), "missing key {k}");
    }
    let mean = v["mean"].as_f64().unwrap();
    // The mean push equals the uplift to within the frame spring's 1 N/m times its travel.
    assert!((mean - 105.0).abs() < 0.5, "mean {mean}");

    // Zero offsets from a file give the same numbers.
    let dir = std::env::temp_dir().join(format!("ocrtol-sim-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let off = dir.join("zeros.txt");
    std::fs::write(
        &off,
        "# all supports nominal\n".to_string() + &"0\n".repeat(50),
    )
    .unwrap();
    let o2 = ocrtol(&[
        "simulate",
        STUDY,
        "--json",
        "--offsets-mm",
        off.to_str().unwrap(),
    ]);
    assert!(o2.status.success());
    let v2: serde_json::Value = serde_json::from_slice(&o2.stdout).unwrap();
    assert_eq!(v["std"], v2["std"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn out_folder_holds_series_and_figures() {
    let dir = std::env::temp_dir().join(format!("ocrtol-out-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let o = ocrtol(&["simulate", STUDY, "--out", dir.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let table = String::from_utf8(o.stdout).unwrap();
    assert!(table.contains("std [N]") && table.contains("contact loss in window"));
    let csv = std::fs::read_to_string(dir.join("contact_force.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "t_s,x_m,force_n,filtered_force_n,head_height_mm,rail_height_mm"
    );
    let first: Vec<f64> = lines
        .next()
        .unwrap()
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    assert_eq!(first.len(), 6);
    assert_eq!(first[1], 9.0, "starts at the support after the end spans");
    // head above rail by the penalty gap F/k_p at the start (heights in mm)
    assert!((first[4] - first[5] - first[2] / 50e3 * 1e3).abs() < 1e-6);
    // from x = 9 m to the last support at 362 m at 130 km/h: 353 m / (36.11 m/s) / 0.5 ms
    // = 19 551 steps, so records 0..=19 551
    assert_eq!(csv.lines().count(), 19_553, "header + 19 552 records");
    for f in ["contact_force.svg", "static_profile.svg"] {
        let s = std::fs::read_to_string(dir.join(f)).unwrap();
        assert!(
            s.starts_with("<svg") && s.trim_end().ends_with("</svg>"),
            "{f}"
        );
    }
    assert!(!dir.join("contact_force.csv.partial").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}
