//! study.resolved.toml (the study with every default and the derived start written out) and
//! the fingerprints result files carry: the study hash and the model hash.

use serde::Serialize;

use crate::sim::{Simulator, Start};
use crate::study::Study;

/// Version of this tool, as result files record it.
pub const TOOL_VERSION: &str = env!("CARGO_PKG_VERSION");

/// FNV-1a (64 bit) of `text` as 16 hex digits.
pub fn fnv_hex(text: &str) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// The values `[derived]` of study.resolved.toml holds: what the tool derived from the study.
#[derive(Debug, Clone, Serialize)]
struct Derived<'a> {
    tool_version: &'static str,
    command_line: &'a str,
    #[serde(skip_serializing_if = "Option::is_none")]
    supports: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    section_length_m: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    x_start_m: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    x_end_m: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    run_in_m: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    window_start_m: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    window_end_m: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    window_records: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    steps: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    solver: Option<&'static str>,
    #[serde(skip_serializing_if = "Option::is_none")]
    modal_modes: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    modal_cutoff_hz: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    highest_mode_hz: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    note: Option<&'static str>,
}

/// Where the `[derived]` part of study.resolved.toml starts (the end of the study's TOML).
pub const DERIVED_MARK: &str = "\n# Derived by ocrtol";

/// The `[derived]` table (with its comment) of a study, from its simulator where there is one.
fn derived_toml(study: &Study, sim: Option<&Simulator>, command_line: &str) -> String {
    let d = match sim {
        Some(sim) => Derived {
            tool_version: TOOL_VERSION,
            command_line,
            supports: Some(sim.supports()),
            section_length_m: sim.rail.section.support_x.last().copied(),
            x_start_m: Some(sim.x_start),
            x_end_m: Some(sim.x_end),
            run_in_m: Some(sim.run_in),
            window_start_m: Some(sim.window.0),
            window_end_m: Some(sim.window.1),
            window_records: Some(sim.window_steps.len()),
            steps: Some(sim.steps),
            solver: Some(if sim.modes().is_some() {
                "modal"
            } else {
                "banded"
            }),
            modal_modes: sim.modes(),
            modal_cutoff_hz: sim.modes().map(|_| study.run.modal_cutoff_hz),
            highest_mode_hz: sim.highest_mode_hz(),
            note: None,
        },
        None => Derived {
            tool_version: TOOL_VERSION,
            command_line,
            supports: None,
            section_length_m: None,
            x_start_m: None,
            x_end_m: None,
            run_in_m: None,
            window_start_m: None,
            window_end_m: None,
            window_records: None,
            steps: None,
            solver: None,
            modal_modes: None,
            modal_cutoff_hz: None,
            highest_mode_hz: None,
            note: Some("each layout's derived values are in spans.json"),
        },
    };
    let mut t = toml::Table::new();
    t.insert(
        "derived".into(),
        toml::Value::try_from(&d).expect("derived values serialise"),
    );
    format!(
        "{DERIVED_MARK} from the study above, for reading: ignored when this file is read\n\
         # back (the tool derives them afresh).\n{}",
        toml::to_string(&t).expect("derived values serialise")
    )
}

/// The text of study.resolved.toml: every default written out, the start position and run-in
/// that `sim` derived as keys of `[run]`, and a `[derived]` table with the other derived values
/// (window, steps, modes, …), the tool version and `command_line`. Reading it back gives the
/// same study (the `[derived]` table is ignored).
pub fn resolved_text(study: &Study, sim: Option<&Simulator>, command_line: &str) -> String {
    let study = resolved(study, sim);
    let header = format!(
        "# Study {} fully resolved by ocrtol {} (every default written out).\n# Command: {}\n",
        study.name,
        TOOL_VERSION,
        command_line.replace('\n', " ")
    );
    header + &study.to_toml() + &derived_toml(&study, sim, command_line)
}

/// The study as study.resolved.toml writes it: the start position and run-in that `sim`
/// derived written out.
fn resolved(study: &Study, sim: Option<&Simulator>) -> Study {
    resolved_at(study, sim.map(Simulator::start))
}

/// The study with the derived `start` (start position and run-in) written out.
fn resolved_at(study: &Study, start: Option<Start>) -> Study {
    let mut study = study.clone();
    if let Some(s) = start {
        study.run.x_start_m = Some(s.x_start);
        study.run.run_in_m = Some(s.run_in);
    }
    study
}

/// The TOML of the resolved study that study.resolved.toml holds (without its header comment
/// and `[derived]` table), with the derived `start` (from [`crate::sim::start`] before the
/// simulator is built: the same values it derives).
pub fn resolved_body(study: &Study, start: Option<Start>) -> String {
    resolved_at(study, start).to_toml()
}

/// A fingerprint of the whole resolved study (every table, defaults and derived start written
/// out, options such as `--samples` applied; not the `[derived]` table, not the command line):
/// FNV-1a (64 bit) of the TOML that study.resolved.toml holds, as 16 hex digits. Result files
/// carry it as `study_hash`: a run refuses to replace the finished result of a different one,
/// and `--resume` continues only a run of the same one.
pub fn study_hash(study: &Study, sim: Option<&Simulator>) -> String {
    fnv_hex(&resolved(study, sim).to_toml())
}

/// The keys in which the resolved study `here` differs from `there` (both TOML as
/// [`resolved_body`] writes them), each as "key: value there, value here" ("none" where a key
/// is absent), in key order.
pub fn study_diff(there: &str, here: &str) -> Vec<String> {
    let (a, b) = (flat(there), flat(here));
    let keys: std::collections::BTreeSet<&String> = a.keys().chain(b.keys()).collect();
    let show = |m: &std::collections::BTreeMap<String, String>, k: &String| {
        m.get(k).cloned().unwrap_or_else(|| "none".into())
    };
    keys.into_iter()
        .filter(|k| a.get(*k) != b.get(*k))
        .map(|k| format!("{k}: {} there, {} for this run", show(&a, k), show(&b, k)))
        .collect()
}

/// The leaves of a TOML document by dotted key, each value written as TOML (unreadable text:
/// one entry "(unreadable)").
fn flat(text: &str) -> std::collections::BTreeMap<String, String> {
    fn walk(prefix: &str, t: &toml::Table, out: &mut std::collections::BTreeMap<String, String>) {
        for (k, v) in t {
            let key = if prefix.is_empty() {
                k.clone()
            } else {
                format!("{prefix}.{k}")
            };
            match v {
                toml::Value::Table(t) => walk(&key, t, out),
                v => {
                    out.insert(key, v.to_string());
                }
            }
        }
    }
    let mut out = std::collections::BTreeMap::new();
    match toml::from_str::<toml::Table>(text) {
        Ok(t) => walk("", &t, &mut out),
        Err(_) => {
            out.insert("(unreadable)".into(), text.len().to_string());
        }
    }
    out
}

/// A fingerprint of the physics of a study (every table a simulation depends on, defaults and
/// derived start written out; not the name, the errors or the limits): FNV-1a (64 bit) of its
/// TOML, as 16 hex digits. Result files carry it so a report can refuse to mix runs of
/// different sections, pantographs or speeds.
/// Of the model as resolved for `sim` (start position and run-in written out), so a rerun of
/// study.resolved.toml has the same hash as the run that wrote it.
pub fn model_hash(study: &Study, sim: &Simulator) -> String {
    let text =
        toml::to_string(&resolved(study, Some(sim)).model()).expect("model settings serialise");
    fnv_hex(&text)
}
