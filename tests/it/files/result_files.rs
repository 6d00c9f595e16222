//! Source: issue 11, items 1, 2, 4 and 5 (result files a user can trust and reuse).
//! Setup: `ocrtol montecarlo --inputs` on the paper study (300 samples at σ = 3.5 and 25 mm, the
//! latter losing contact in most samples), on the same study with `uniform` and
//! `truncated-normal` offsets, on its own study.resolved.toml, and `ocrtol simulate --out`.
//! Goal: (1) samples.csv has every per-sample indicator with unit-suffixed headers, and its
//! columns reproduce summary.json's distributions and fractions (p_loss = mean of contact_loss,
//! p_loss_any = mean of loss_any, …); first_loss_x_m is set exactly when loss_any is true and
//! lies in the judged range; summary.json's `units` map names every number in it; the terminal
//! table shows p_loss_any. (2) inputs.csv holds the offsets actually applied: its rows in the
//! order of samples.csv, end supports 0, the standard deviation of the interior columns equal to
//! offset_std_mm within sampling error, and `simulate` with one row's offsets reproduces that
//! row's indicators. (4) study.resolved.toml holds the derived values and reruns to a
//! byte-identical samples.csv; `simulate --out` writes a resolved study and the offsets, which
//! rerun to the same indicators. (5) offset_std_mm is σ for `normal`, σ·T/√3 for `uniform` and
//! σ·0.98658 for `truncated-normal` at T = 3, and the sampled offsets have that std.

use crate::common::{assert_units_cover, run, tmpdir};

use std::collections::HashMap;
use std::path::Path;

use crate::common::PAPER_STUDY as STUDY;

const SAMPLES_COLUMNS: &[&str] = &[
    "sigma_mm",
    "sample",
    "max_n",
    "min_n",
    "mean_n",
    "std_n",
    "filtered_max_n",
    "filtered_min_n",
    "filtered_mean_n",
    "filtered_std_n",
    "stat_max_n",
    "stat_min_n",
    "contact_loss",
    "loss_any",
    "loss_time_fraction",
    "first_loss_x_m",
    "method",
];

/// A CSV of ours: header and rows of fields.
struct Csv {
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl Csv {
    fn read(p: &Path) -> Self {
        let text = std::fs::read_to_string(p).unwrap();
        let mut lines = text.lines();
        let header: Vec<String> = lines
            .next()
            .unwrap()
            .split(',')
            .map(str::to_string)
            .collect();
        let rows: Vec<Vec<String>> = lines
            .map(|l| l.split(',').map(str::to_string).collect())
            .collect();
        for r in &rows {
            assert_eq!(r.len(), header.len(), "{}", p.display());
        }
        Self { header, rows }
    }
    fn col(&self, name: &str) -> usize {
        self.header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("no column {name} in {:?}", self.header))
    }
    /// Column `name` of the rows with sigma_mm = `sigma` (as written).
    fn get(&self, sigma: &str, name: &str) -> Vec<String> {
        let (s, c) = (self.col("sigma_mm"), self.col(name));
        self.rows
            .iter()
            .filter(|r| r[s] == sigma)
            .map(|r| r[c].clone())
            .collect()
    }
    fn num(&self, sigma: &str, name: &str) -> Vec<f64> {
        self.get(sigma, name)
            .iter()
            .map(|f| f.parse().unwrap())
            .collect()
    }
    fn flag(&self, sigma: &str, name: &str) -> Vec<bool> {
        self.get(sigma, name)
            .iter()
            .map(|f| match f.as_str() {
                "true" => true,
                "false" => false,
                _ => panic!("{name}: {f:?} is not a flag"),
            })
            .collect()
    }
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

fn pop_std(v: &[f64]) -> f64 {
    let m = mean(v);
    (v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / v.len() as f64).sqrt()
}

/// Linear-interpolation quantile (numpy's default), as summary.json uses.
fn quantile(v: &[f64], q: f64) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let h = q * (s.len() - 1) as f64;
    let (lo, hi) = (h.floor() as usize, h.ceil() as usize);
    s[lo] + (h - lo as f64) * (s[hi] - s[lo])
}

fn read_json(p: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(p).unwrap()).unwrap()
}

/// Value of `key = …` in the `[derived]` table of a resolved study.
fn derived(toml: &str, key: &str) -> String {
    let table = toml
        .split("\n[derived]\n")
        .nth(1)
        .expect("a [derived] table");
    table
        .lines()
        .find_map(|l| l.strip_prefix(&format!("{key} = ")))
        .unwrap_or_else(|| panic!("no {key} in [derived]"))
        .to_string()
}

#[test]
fn samples_and_inputs_reproduce_the_summary() {
    let d = tmpdir("results");
    let out = d.join("mc");
    let o = out.to_str().unwrap();
    let (code, stdout, err) = run(&[
        "montecarlo",
        STUDY,
        "--samples",
        "300",
        "--sigma-mm",
        "3.5, 25",
        "--inputs",
        "--no-report",
        "--out",
        o,
    ]);
    assert_eq!(code, 0, "{err}");
    // the terminal table: p_loss_any beside p_loss, and the offsets' std
    let head = stdout.lines().nth(1).unwrap();
    assert!(
        head.contains("p_loss") && head.contains("p_loss_any") && head.contains("offset std"),
        "{stdout}"
    );

    let csv = Csv::read(&out.join("samples.csv"));
    assert_eq!(csv.header, SAMPLES_COLUMNS);
    let summary = read_json(&out.join("summary.json"));
    assert_units_cover(&summary, "summary.json");
    assert_eq!(summary["units"]["first_loss_x_m"], "m");
    assert_eq!(summary["units"]["offset_std_mm"], "mm");
    assert!(
        summary["command_line"]
            .as_str()
            .unwrap()
            .contains("montecarlo")
    );
    let toml = std::fs::read_to_string(out.join("study.resolved.toml")).unwrap();
    let x_start: f64 = derived(&toml, "x_start_m").parse().unwrap();
    let run_in: f64 = derived(&toml, "run_in_m").parse().unwrap();
    let w0: f64 = derived(&toml, "window_start_m").parse().unwrap();
    let w1: f64 = derived(&toml, "window_end_m").parse().unwrap();
    assert_eq!((x_start, run_in, w0, w1), (9.0, 8.0, 81.0, 281.0));
    assert_eq!(derived(&toml, "modal_modes"), "255");
    assert_eq!(derived(&toml, "modal_cutoff_hz"), "150.0");
    assert_eq!(
        derived(&toml, "tool_version"),
        format!("\"{}\"", env!("CARGO_PKG_VERSION"))
    );

    let mut losses = 0;
    for case in summary["cases"].as_array().unwrap() {
        let sigma = format!("{}", case["sigma_mm"].as_f64().unwrap());
        let n = case["samples"].as_u64().unwrap() as usize;
        assert_eq!(csv.get(&sigma, "sample").len(), n);
        // every distribution of summary.json from the columns (9 decimals in the CSV)
        for (key, col) in [("max", "max_n"), ("min", "min_n"), ("std", "std_n")] {
            let v = csv.num(&sigma, col);
            let dist = &case[key];
            for (stat, got) in [
                ("mean", mean(&v)),
                ("min", v.iter().cloned().fold(f64::INFINITY, f64::min)),
                ("max", v.iter().cloned().fold(f64::NEG_INFINITY, f64::max)),
                ("p05", quantile(&v, 0.05)),
                ("p50", quantile(&v, 0.5)),
                ("p95", quantile(&v, 0.95)),
            ] {
                let want = dist[stat].as_f64().unwrap();
                assert!(
                    (got - want).abs() < 1e-8,
                    "σ {sigma}: {key}.{stat} {want} vs {got} from samples.csv"
                );
            }
        }
        let range: Vec<f64> = csv
            .num(&sigma, "max_n")
            .iter()
            .zip(csv.num(&sigma, "min_n"))
            .map(|(a, b)| a - b)
            .collect();
        assert!((mean(&range) - case["range"]["mean"].as_f64().unwrap()).abs() < 2e-8);
        let frac = |f: &[bool]| f.iter().filter(|&&b| b).count() as f64 / f.len() as f64;
        let lost = csv.flag(&sigma, "contact_loss");
        let any = csv.flag(&sigma, "loss_any");
        assert_eq!(frac(&lost), case["p_loss"].as_f64().unwrap(), "σ {sigma}");
        assert_eq!(
            frac(&any),
            case["p_loss_any"].as_f64().unwrap(),
            "σ {sigma}"
        );
        let direct = csv
            .get(&sigma, "method")
            .iter()
            .filter(|m| *m == "direct")
            .count();
        assert_eq!(direct as u64, case["direct_samples"].as_u64().unwrap());
        let nominal_std = summary["nominal"]["std"].as_f64().unwrap();
        let below = csv
            .num(&sigma, "std_n")
            .iter()
            .filter(|&&s| s < nominal_std * (1.0 - 1e-9))
            .count() as f64
            / n as f64;
        assert_eq!(below, case["frac_std_below_nominal"].as_f64().unwrap());
        // stat_max / stat_min are mean ± 3 std of the raw force
        let (m, s) = (csv.num(&sigma, "mean_n"), csv.num(&sigma, "std_n"));
        let (hi, lo) = (csv.num(&sigma, "stat_max_n"), csv.num(&sigma, "stat_min_n"));
        for i in 0..n {
            assert!((hi[i] - (m[i] + 3.0 * s[i])).abs() < 1e-8);
            assert!((lo[i] - (m[i] - 3.0 * s[i])).abs() < 1e-8);
        }
        // filtered_mean is close to the raw mean (the filter keeps DC)
        for (f, r) in csv.num(&sigma, "filtered_mean_n").iter().zip(&m) {
            assert!((f - r).abs() < 1.0, "filtered mean {f} vs raw {r}");
        }
        // first_loss_x_m: present exactly with loss_any, in the judged range, and in the
        // window whenever contact is lost there
        for (i, x) in csv.get(&sigma, "first_loss_x_m").iter().enumerate() {
            assert_eq!(!x.is_empty(), any[i], "σ {sigma} sample {i}: {x:?}");
            if let Ok(x) = x.parse::<f64>() {
                losses += 1;
                assert!(
                    x >= (x_start + run_in).min(w0) - 1e-9 && x <= w1 + 1e-9,
                    "σ {sigma} sample {i}: first loss at {x} m"
                );
            }
        }
        for i in 0..n {
            assert!(!lost[i] || any[i], "contact_loss without loss_any");
        }
        assert_eq!(case["offset_std_mm"], case["sigma_mm"], "normal offsets");
    }
    assert!(
        losses > 100,
        "σ = 25 mm should lose contact often: {losses}"
    );

    // inputs.csv: the offsets applied, in the rows of samples.csv
    let inputs = Csv::read(&out.join("inputs.csv"));
    let mut want = vec!["sigma_mm".to_string(), "sample".into()];
    want.extend((0..50).map(|k| format!("d{k:02}_mm")));
    assert_eq!(inputs.header, want);
    assert_eq!(inputs.rows.len(), csv.rows.len());
    for (a, b) in inputs.rows.iter().zip(&csv.rows) {
        assert_eq!(a[..2], b[..2], "inputs.csv and samples.csv rows differ");
    }
    for case in summary["cases"].as_array().unwrap() {
        let sigma = format!("{}", case["sigma_mm"].as_f64().unwrap());
        assert!(inputs.num(&sigma, "d00_mm").iter().all(|&v| v == 0.0));
        assert!(inputs.num(&sigma, "d49_mm").iter().all(|&v| v == 0.0));
        let all: Vec<f64> = (1..49)
            .flat_map(|k| inputs.num(&sigma, &format!("d{k:02}_mm")))
            .collect();
        // 14 400 draws: the std's relative standard error is 1/√28 800 ≈ 0.6 %
        let sd = pop_std(&all);
        let want = case["offset_std_mm"].as_f64().unwrap();
        assert!(
            (sd / want - 1.0).abs() < 0.03,
            "σ {sigma}: std {sd} vs {want}"
        );
    }
    // one surrogate and one direct row of σ = 25 mm, simulated from inputs.csv's offsets
    let methods = csv.get("25", "method");
    let picks = [
        methods.iter().position(|m| m == "surrogate").unwrap(),
        methods.iter().position(|m| m == "direct").unwrap(),
    ];
    for i in picks {
        let row = inputs
            .rows
            .iter()
            .find(|r| r[0] == "25" && r[1] == i.to_string())
            .unwrap();
        let file = d.join(format!("row{i}.txt"));
        std::fs::write(&file, row[2..].join("\n")).unwrap();
        let (code, stdout, err) = run(&[
            "simulate",
            STUDY,
            "--json",
            "--offsets-mm",
            file.to_str().unwrap(),
        ]);
        assert_eq!(code, 0, "{err}");
        let v: serde_json::Value = serde_json::from_str(stdout.trim()).unwrap();
        for (key, col) in [("max", "max_n"), ("min", "min_n"), ("std", "std_n")] {
            let a = v[key].as_f64().unwrap();
            let b = csv.num("25", col)[i];
            assert!((a - b).abs() < 1e-6, "sample {i} {key}: {a} vs {b}");
        }
        assert_eq!(
            v["loss_any"].as_bool().unwrap(),
            csv.flag("25", "loss_any")[i]
        );
        let x = &csv.get("25", "first_loss_x_m")[i];
        match v["first_loss_x_m"].as_f64() {
            Some(a) => assert!((a - x.parse::<f64>().unwrap()).abs() < 1e-6),
            None => assert!(x.is_empty()),
        }
    }

    // rerunning the resolved study gives the same samples
    let again = d.join("again");
    let (code, _, err) = run(&[
        "montecarlo",
        out.join("study.resolved.toml").to_str().unwrap(),
        "--samples",
        "300",
        "--sigma-mm",
        "3.5,25",
        "--no-report",
        "--out",
        again.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(
        std::fs::read(out.join("samples.csv")).unwrap(),
        std::fs::read(again.join("samples.csv")).unwrap(),
        "the resolved study does not reproduce samples.csv"
    );
    // regression: the rerun's model_hash differed (the resolved file writes the start and the
    // run-in out), so `report` refused to read both runs' results together
    let hash = |dir: &std::path::Path| {
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap())
                .unwrap();
        (v["model_hash"].clone(), v["study_hash"].clone())
    };
    assert_eq!(hash(&out), hash(&again), "hashes of the rerun differ");
    assert!(
        !again.join("inputs.csv").exists(),
        "inputs.csv without --inputs"
    );
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn offset_std_of_uniform_and_truncated_normal() {
    let d = tmpdir("offset-std");
    let base = std::fs::read_to_string(STUDY).unwrap();
    let want: HashMap<&str, f64> =
        [("uniform", 3f64.sqrt()), ("truncated-normal", 0.986_578_39)].into();
    for (dist, ratio) in want {
        // the bundled study's [errors] table with another distribution
        let text = base.replace(
            "distribution = \"normal\"",
            &format!("distribution = \"{dist}\""),
        );
        assert_ne!(text, base, "the bundled study sets no distribution");
        let study = d.join(format!("{dist}.toml"));
        std::fs::write(&study, text).unwrap();
        let out = d.join(dist);
        let (code, stdout, err) = run(&[
            "montecarlo",
            study.to_str().unwrap(),
            "--samples",
            "300",
            "--sigma-mm",
            "2",
            "--inputs",
            "--no-report",
            "--json",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_eq!(code, 0, "{err}");
        let v: serde_json::Value = serde_json::from_str(stdout.trim()).unwrap();
        assert_eq!(v["distribution"], dist);
        let got = v["cases"][0]["offset_std_mm"].as_f64().unwrap();
        assert!((got - 2.0 * ratio).abs() < 1e-7, "{dist}: {got}");
        let inputs = Csv::read(&out.join("inputs.csv"));
        let all: Vec<f64> = (1..49)
            .flat_map(|k| inputs.num("2", &format!("d{k:02}_mm")))
            .collect();
        assert!(
            all.iter().all(|v| v.abs() <= 6.0 + 1e-9),
            "{dist}: beyond ±3σ"
        );
        let sd = pop_std(&all);
        assert!(
            (sd / got - 1.0).abs() < 0.03,
            "{dist}: sampled std {sd} vs {got}"
        );
    }
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn simulate_out_records_study_and_offsets() {
    let d = tmpdir("simulate-out");
    let offsets = d.join("offsets.txt");
    let mut text = String::from("# a test section\n0\n");
    for k in 1..49 {
        text.push_str(&format!("{}\n", ((k * 7) % 11) as f64 * 0.5 - 2.5));
    }
    text.push_str("0\n");
    std::fs::write(&offsets, text).unwrap();
    let out = d.join("sim");
    let (code, _, err) = run(&[
        "simulate",
        STUDY,
        "--offsets-mm",
        offsets.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let ind = read_json(&out.join("indicators.json"));
    assert_units_cover(&ind, "indicators.json");
    assert_eq!(ind["tool_version"], env!("CARGO_PKG_VERSION"));
    assert!(ind["command_line"].as_str().unwrap().contains("simulate"));
    let toml = std::fs::read_to_string(out.join("study.resolved.toml")).unwrap();
    assert_eq!(derived(&toml, "x_start_m"), "9.0");
    assert_eq!(derived(&toml, "window_start_m"), "81.0");
    assert_eq!(derived(&toml, "steps"), "19551");
    // the copies rerun to the same indicators
    let (code, stdout, err) = run(&[
        "simulate",
        out.join("study.resolved.toml").to_str().unwrap(),
        "--offsets-mm",
        out.join("offsets_mm.txt").to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(stdout.trim()).unwrap();
    for k in ["max", "min", "mean", "std", "filtered_std", "loss_any"] {
        assert_eq!(v[k], ind[k], "{k}");
    }
    std::fs::remove_dir_all(&d).unwrap();
}
