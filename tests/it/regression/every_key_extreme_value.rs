//! Regression: absurd study values panicked or were accepted (issue 20, rows 4 and 5):
//! `[pantograph] masses_kg = [1e308, 4.63, 4.8]` exited 101 "pantograph effective matrix is
//! SPD"; `gravity_m_s2`, `uplift_n`, `k_tolerance` … at 1e308 passed `check` and diverged in
//! the run; six keys at 1e308 gave "singular or not positive definite" without naming the key.
//! Setup: a small study (13 supports, a 3-span window, a `[spans]` table on a 48 m regular
//! length, every optional limit and key written), each of its numeric keys (every list entry,
//! every optional key) set in turn to NaN, ±inf, 0, −1, 1e308 and 1e-308 (integer keys to 0,
//! −1 and i64::MAX), through `ocrtol check` as a process; each value that `check` passes
//! through `ocrtol simulate` as well.
//! Goal: `check` exits 2 naming the key, or 0; never 101 (a panic), 134 (an abort) nor past the
//! timeout (a hang); a value `check` passes simulates with exit 0. The whole test within 60 s
//! on the loaded 2-core machine (the CI budget; measured in docs/verification.md).

use std::io::Read;
use std::path::Path;
use std::process::{Command, Stdio};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use crate::common::tmpdir;

/// The base study: small enough that `check` builds its model in about 10 ms, with every
/// optional key written so that the walk below finds it.
const BASE: &str = r#"
format = 1
name = "t"
[section]
supports = 13
[run]
x_start_m = 9.0
run_in_m = 8.0
[window]
spans = 3
start_m = 17.0
end_m = 41.0
[limits]
std_max_n = 30.0
std_exceed_prob = 0.05
max_force_n = 300.0
max_exceed_prob = 0.05
min_force_n = 1.0
min_exceed_prob = 0.05
[spans]
span_m = [8.0, 9.0]
speed_kmh = [130.0]
parameters = { "damping.beta_s" = [2e-4] }
regular_length_m = 48.0
window_length_m = 24.0
cases = [{ span_m = 8.0, speed_kmh = 110.0 }]
[spans.optimise]
range = [8.0, 9.0]
tolerance = 0.02
max_evaluations = 8
"#;

/// Keys a value may be refused under another key's name: (key, the key named instead).
const RELATED: &[(&str, &str)] = &[
    // the start must not lie after the window start
    ("window.start_m", "run.x_start_m"),
    // a layout of [spans] is named by its layout
    ("spans.regular_length_m", "spans.span_m"),
    ("spans.window_length_m", "spans.span_m"),
];

/// Each numeric leaf of `v` as (its path, is it an integer).
fn leaves(v: &toml::Value, out: &mut Vec<(Vec<String>, bool)>, path: Vec<String>) {
    match v {
        toml::Value::Table(t) => {
            for (k, x) in t {
                let mut p = path.clone();
                p.push(k.clone());
                leaves(x, out, p);
            }
        }
        toml::Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                let mut p = path.clone();
                p.push(i.to_string());
                leaves(x, out, p);
            }
        }
        toml::Value::Float(_) => out.push((path, false)),
        toml::Value::Integer(_) => out.push((path, true)),
        _ => {}
    }
}

/// The value at `path` of `t` replaced by `x`.
fn set(t: &mut toml::Value, path: &[String], x: toml::Value) {
    let mut cur = t;
    for p in path {
        cur = match cur {
            toml::Value::Table(m) => m.get_mut(p).unwrap(),
            toml::Value::Array(a) => &mut a[p.parse::<usize>().unwrap()],
            _ => unreachable!(),
        };
    }
    *cur = x;
}

/// The dotted key of `path` with indices (`pantograph.masses_kg[0]`) and without.
fn key_of(path: &[String]) -> (String, String) {
    let (mut full, mut bare) = (String::new(), String::new());
    for p in path {
        if p.parse::<usize>().is_ok() {
            full.push_str(&format!("[{p}]"));
        } else {
            let p = if p.contains('.') {
                format!("{p:?}")
            } else {
                p.clone()
            };
            for s in [&mut full, &mut bare] {
                if !s.is_empty() {
                    s.push('.');
                }
                s.push_str(&p);
            }
        }
    }
    (full, bare)
}

/// Runs `ocrtol args` with a timeout: (exit code, stderr); code −1 on a timeout (killed).
fn run_timed(args: &[&str], timeout: Duration) -> (i32, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_ocrtol"))
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break Some(s);
        }
        if t0.elapsed() > timeout {
            child.kill().unwrap();
            child.wait().unwrap();
            break None;
        }
        std::thread::sleep(Duration::from_millis(2));
    };
    let mut err = String::new();
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut err)
        .unwrap();
    (status.and_then(|s| s.code()).unwrap_or(-1), err)
}

/// One case: the study with `path` set to `x`, through `check` (and `simulate` if it passes).
/// Returns what is wrong with it, if anything.
fn case(
    dir: &Path,
    n: usize,
    base: &toml::Value,
    path: &[String],
    x: toml::Value,
) -> Option<String> {
    let (full, bare) = key_of(path);
    let shown = match x {
        toml::Value::Float(f) => ocrtol::units::short(f),
        _ => x.to_string(),
    };
    let mut v = base.clone();
    set(&mut v, path, x);
    let study = dir.join(format!("s{n}.toml"));
    std::fs::write(&study, toml::to_string(&v).unwrap()).unwrap();
    let s = study.to_str().unwrap();
    let limit = Duration::from_secs(30);
    let (code, err) = run_timed(&["check", s, "--quiet"], limit);
    let what = format!("{full} = {shown}");
    let named = err.contains(&full)
        || err.contains(&bare)
        || RELATED
            .iter()
            .any(|(k, other)| *k == bare && err.contains(other))
        || (bare.starts_with("spans.") && err.contains("layout span_m"));
    match code {
        0 => {}
        2 if named || err.contains("line ") => return None,
        2 => return Some(format!("{what}: check exit 2 without the key: {err}")),
        c => return Some(format!("{what}: check exit {c}: {err}")),
    }
    if bare.starts_with("spans.") || bare.starts_with("limits.") || bare.starts_with("errors.") {
        return None; // not read by simulate
    }
    let (code, err) = run_timed(&["simulate", s, "--quiet"], limit);
    (code != 0).then(|| format!("{what}: check passed, simulate exit {code}: {err}"))
}

#[test]
fn every_numeric_key_at_extreme_values_is_refused_by_name_or_runs() {
    let t0 = Instant::now();
    let d = tmpdir("every-key");
    // the resolved base: every default written out
    let resolved = ocrtol::study::Study::from_toml(BASE).unwrap().to_toml();
    let mut all = Vec::new();
    leaves(&toml::from_str(&resolved).unwrap(), &mut all, Vec::new());
    assert!(all.len() > 70, "only {} numeric keys", all.len());
    let floats = [
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        0.0,
        -1.0,
        1e308,
        1e-308,
    ];
    let mut cases = Vec::new();
    for (p, int) in &all {
        if *int {
            for i in [0, -1, i64::MAX] {
                cases.push((p.clone(), toml::Value::Integer(i)));
            }
        } else {
            for x in floats {
                cases.push((p.clone(), toml::Value::Float(x)));
            }
        }
    }
    let next = AtomicUsize::new(0);
    let bad = Mutex::new(Vec::new());
    let base = toml::from_str::<toml::Value>(&resolved).unwrap();
    std::thread::scope(|s| {
        for _ in 0..2 {
            s.spawn(|| {
                loop {
                    let n = next.fetch_add(1, Ordering::Relaxed);
                    let Some((p, x)) = cases.get(n) else { break };
                    if let Some(e) = case(&d, n, &base, p, x.clone()) {
                        bad.lock().unwrap().push(e);
                    }
                }
            });
        }
    });
    let bad = bad.into_inner().unwrap();
    let secs = t0.elapsed().as_secs_f64();
    eprintln!("{} cases of {} keys in {secs:.1} s", cases.len(), all.len());
    assert!(
        bad.is_empty(),
        "{} of {} cases:\n{}",
        bad.len(),
        cases.len(),
        bad.join("\n")
    );
    assert!(secs < 60.0, "took {secs:.1} s");
    std::fs::remove_dir_all(&d).unwrap();
}
