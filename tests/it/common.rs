//! Helpers shared by the command-line tests.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::{AtomicUsize, Ordering};

/// A fresh empty folder under the system temp dir, unique per call: the process id and a
/// counter (every module's tests run in this one process, and two modules may use one tag).
pub fn tmpdir(tag: &str) -> PathBuf {
    static NEXT: AtomicUsize = AtomicUsize::new(0);
    let n = NEXT.fetch_add(1, Ordering::Relaxed);
    let d = std::env::temp_dir().join(format!("ocrtol-test-{}-{n}-{tag}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The bundled paper study (docs/model.md's reference case with the paper's limits).
pub const PAPER_STUDY: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/studies/support-height-errors.toml"
);

/// A fresh folder (see [`tmpdir`]) holding `study.toml` = `name = "t"` followed by `body`:
/// (folder, study file).
pub fn study_with(tag: &str, body: &str) -> (PathBuf, PathBuf) {
    let d = tmpdir(tag);
    let study = d.join("study.toml");
    std::fs::write(&study, format!("name = \"t\"\n{body}\n")).unwrap();
    (d, study)
}

/// Writes `DIR/name`: the paper study with its line `from` replaced by `to` (asserted to have
/// happened, so a changed study file cannot turn the test into a copy of the paper study).
pub fn paper_study_with(dir: &Path, name: &str, from: &str, to: &str) -> PathBuf {
    let text = std::fs::read_to_string(PAPER_STUDY).unwrap();
    assert!(text.contains(from), "{from:?} is not in the paper study");
    let study = dir.join(name);
    std::fs::write(&study, text.replace(from, to)).unwrap();
    study
}

/// Runs `ocrtol` with `args` and expects a refusal: exit code 2, nothing on stdout and every
/// text of `must` in stderr, which is returned.
pub fn assert_refused(tag: &str, args: &[&str], must: &[&str]) -> String {
    let (code, stdout, stderr) = run(args);
    assert_eq!(code, 2, "{tag}: exit code {code}, stderr {stderr}");
    assert!(stdout.is_empty(), "{tag}: {stdout}");
    for m in must {
        assert!(stderr.contains(m), "{tag}: {m:?} not in {stderr:?}");
    }
    stderr
}

/// `ocrtol CMD study.toml --samples 20 --out DIR/out` on a study of `body` (see [`study_with`])
/// is refused (see [`assert_refused`]) and leaves no output folder behind.
pub fn assert_study_refused(tag: &str, cmd: &str, body: &str, must: &[&str]) {
    let (d, study) = study_with(tag, body);
    let out = d.join("out");
    let args = [
        cmd,
        study.to_str().unwrap(),
        "--samples",
        "20",
        "--out",
        out.to_str().unwrap(),
    ];
    assert_refused(tag, &args, must);
    assert!(!out.exists(), "{tag}: output folder left behind");
    std::fs::remove_dir_all(&d).unwrap();
}

/// Runs `ocrtol` with `args` and parses its stdout as JSON: (exit code, value, stderr).
pub fn run_json(args: &[&str]) -> (i32, serde_json::Value, String) {
    let (code, out, err) = run(args);
    let v = serde_json::from_str(&out).unwrap_or_else(|e| panic!("{e}: {out} / {err}"));
    (code, v, err)
}

/// The reference model on a section of two 8 m spans (3 supports, so one free support), the
/// start at the first support and the window over the middle 8 m (4 to 12 m): the section whose
/// loss probability has a closed form in one normal offset.
pub fn one_free_support() -> ocrtol::sim::ModelSettings {
    let mut s = ocrtol::sim::ModelSettings::default();
    s.section.spans_m = Some(vec![8.0, 8.0]);
    s.run.x_start_m = Some(0.0);
    s.window.start_m = Some(4.0);
    s.window.end_m = Some(12.0);
    s
}

/// The arguments of a quiet `montecarlo` of the paper study with `samples` per σ of the list
/// `sigma` into `out`, without the report.
pub fn mc_args<'a>(out: &'a str, samples: &'a str, sigma: &'a str) -> Vec<&'a str> {
    vec![
        "-q",
        "montecarlo",
        PAPER_STUDY,
        "--samples",
        samples,
        "--sigma-mm",
        sigma,
        "--no-report",
        "--out",
        out,
    ]
}

/// Runs the `ocrtol` binary: (exit code, stdout, stderr).
pub fn run(args: &[&str]) -> (i32, String, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_ocrtol"))
        .args(args)
        .output()
        .unwrap();
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

/// Runs the `ocrtol` binary as [`run`] does, killing it after `limit_s` seconds (then
/// panics): for inputs that used to hang or fill the memory.
pub fn run_within(limit_s: u64, args: &[&str]) -> (i32, String, String) {
    use std::process::Stdio;
    let mut child = Command::new(env!("CARGO_BIN_EXE_ocrtol"))
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(limit_s);
    while child.try_wait().unwrap().is_none() {
        if std::time::Instant::now() > deadline {
            child.kill().unwrap();
            child.wait().unwrap();
            panic!("{args:?}: still running after {limit_s} s, killed");
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let o = child.wait_with_output().unwrap();
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

/// Checks that the `units` map of a JSON result file names every number in it: each numeric
/// value's key, or the key of an object or list holding it, must be a key of `units`.
pub fn assert_units_cover(v: &serde_json::Value, file: &str) {
    let units = v["units"]
        .as_object()
        .unwrap_or_else(|| panic!("{file}: no units map"));
    fn walk(
        v: &serde_json::Value,
        path: &mut Vec<String>,
        units: &serde_json::Map<String, serde_json::Value>,
        file: &str,
    ) {
        match v {
            serde_json::Value::Number(_) => {
                assert!(
                    path.iter().any(|k| units.contains_key(k)),
                    "{file}: no unit for the number at {}",
                    path.join("/")
                );
            }
            serde_json::Value::Object(m) => {
                for (k, x) in m {
                    if k == "units" && path.is_empty() {
                        continue;
                    }
                    path.push(k.clone());
                    walk(x, path, units, file);
                    path.pop();
                }
            }
            serde_json::Value::Array(a) => a.iter().for_each(|x| walk(x, path, units, file)),
            _ => {}
        }
    }
    walk(v, &mut Vec::new(), units, file);
    for (k, u) in units {
        assert!(
            u.as_str().is_some_and(|s| !s.is_empty()),
            "{file}: unit of {k} is not a text"
        );
    }
}

/// The tolerance engine on `study` as `ocrtol tolerance` runs it (exact method, every limit,
/// confirmation and fits), without files: its model, nominal section and surrogate built here.
pub fn design_of(study: &ocrtol::study::Study) -> ocrtol::tolerance::Design {
    use ocrtol::tolerance::{Context, DesignSettings, Method, design};
    let sim = ocrtol::sim::Simulator::new(&study.model()).unwrap();
    let nominal = sim.indicators(&sim.simulate_offsets(&vec![0.0; sim.supports()]).force);
    let sur = ocrtol::surrogate::AffineSurrogate::build(&sim);
    let model = ocrtol::errors::ErrorModel::new(&study.errors, &sim.rail.section).unwrap();
    let ctx = Context {
        surrogate: &sur,
        nominal: &nominal,
        model: &model,
        limits: &study.limits,
    };
    design(
        &ctx,
        &DesignSettings::tolerance(Method::Exact),
        &ocrtol::progress::Silent,
    )
    .unwrap()
}
