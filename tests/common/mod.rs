//! Helpers shared by the command-line tests.
#![allow(dead_code)]

use std::path::PathBuf;
use std::process::Command;

/// A fresh empty folder under the system temp dir, unique per test process and tag.
pub fn tmpdir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ocrtol-test-{}-{tag}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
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
