//! The page's "Study" box, before any result: the section, speed, pantograph, error model,
//! samples and every `[limits]` key with its value and meaning, from study.resolved.toml (the
//! resolved study, every key explicit) and the sample counts of the result files. Every number
//! carries its file and key (`data-src`, `data-key` as a JSON pointer into the TOML).

use std::fmt::Write as _;

use crate::report::html::esc;
use crate::report::inputs::Results;
use crate::study::{Distribution, JudgedIndicators, LimitSettings, Study};

const SRC: &str = "study.resolved.toml";

/// `v` of study.resolved.toml's `key` (a JSON pointer, e.g. `/run/speed_kmh`) in a sentence,
/// at full precision.
fn val(key: &str, v: impl std::fmt::Display) -> String {
    format!("<span data-src=\"{SRC}\" data-key=\"{key}\">{v}</span>")
}

/// The values of the list at `key`, joined by ", ".
fn vals(key: &str, v: &[f64]) -> String {
    let each: Vec<String> = v
        .iter()
        .enumerate()
        .map(|(i, x)| val(&format!("{key}/{i}"), *x))
        .collect();
    each.join(", ")
}

/// The word a setting is written as in the study file (`static-contact`, `raw`).
fn word<T: serde::Serialize>(v: &T) -> String {
    serde_json::to_value(v)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_default()
}

/// A number of the study's `[derived]` table, in a sentence.
fn derived(s: &Study, name: &str) -> Option<String> {
    let v = s.derived.as_ref()?.get(name)?;
    let key = format!("/derived/{name}");
    match v {
        toml::Value::Float(x) => Some(val(&key, x)),
        toml::Value::Integer(i) => Some(val(&key, i)),
        _ => None,
    }
}

/// The box; without study.resolved.toml, a sentence that says so.
pub(super) fn section(r: &Results) -> String {
    let mut h = String::from("<section class=\"study\" id=\"study\">\n<h2>Study</h2>\n");
    match &r.study {
        Some(s) => {
            h.push_str("<table>\n");
            for (what, text) in settings(s, r) {
                let _ = writeln!(h, "<tr><th>{what}</th><td>{text}</td></tr>");
            }
            h.push_str("</table>\n");
            limits_table(s, &mut h);
        }
        None => h.push_str(
            "<p>study.resolved.toml is not in the folder: the report does not know the study's \
             settings.</p>\n",
        ),
    }
    h.push_str("</section>\n");
    h
}

/// (what, HTML) of each row: section, speed, pantograph, error model, samples.
fn settings(s: &Study, r: &Results) -> Vec<(&'static str, String)> {
    let p = &s.pantograph;
    let mut rows = vec![
        ("section", section_text(s)),
        ("window", window_text(s)),
        ("speed", speed_text(s)),
        (
            "pantograph",
            format!(
                "three masses {} kg (head, middle, frame); stiffnesses {} N/m; dampings {} N s/m; \
                 static uplift {} N",
                vals("/pantograph/masses_kg", &p.masses_kg),
                vals("/pantograph/stiffness_n_per_m", &p.stiffness_n_per_m),
                vals("/pantograph/damping_ns_per_m", &p.damping_ns_per_m),
                val("/pantograph/uplift_n", p.uplift_n),
            ),
        ),
        ("error model", errors_text(s)),
        ("samples", samples_text(s, r)),
    ];
    if s.spans.is_some() {
        rows.insert(
            0,
            (
                "span study",
                "each layout of <code>[spans]</code> has its own section, window and speed \
                 (Span layouts below; spans.json); the rows here are the study's base keys"
                    .into(),
            ),
        );
    }
    rows
}

fn section_text(s: &Study) -> String {
    let c = &s.section;
    let layout = match &c.spans_m {
        Some(spans) => {
            let (lo, hi) = spans
                .iter()
                .fold((f64::INFINITY, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
            format!(
                "{} explicit spans of {lo}–{hi} m (section.spans_m)",
                spans.len()
            )
        }
        None => format!(
            "{} supports; end spans {} m at each end, regular spans {} m",
            val("/section/supports", c.supports),
            vals("/section/end_spans_m", &c.end_spans_m),
            val("/section/regular_span_m", c.regular_span_m),
        ),
    };
    let length = derived(s, "section_length_m")
        .map(|l| format!("; {l} m long"))
        .unwrap_or_default();
    format!(
        "{layout}{length}; support stiffness {} N/m; the two end supports {} mm higher",
        val(
            "/section/support_stiffness_n_per_m",
            c.support_stiffness_n_per_m
        ),
        val("/section/end_height_offset_mm", c.end_height_offset_mm),
    )
}

fn window_text(s: &Study) -> String {
    let w = &s.window;
    let which = match (w.start_m, w.end_m) {
        (Some(a), Some(b)) => format!(
            "{}–{} m (window.start_m, end_m)",
            val("/window/start_m", a),
            val("/window/end_m", b)
        ),
        _ => format!("the central {} spans", val("/window/spans", w.spans)),
    };
    let at = match (derived(s, "window_start_m"), derived(s, "window_end_m")) {
        (Some(a), Some(b)) if w.start_m.is_none() => format!(", {a}–{b} m"),
        _ => String::new(),
    };
    format!(
        "{which}{at}; filtered indicators low-pass at {} Hz",
        val("/window/filter_cutoff_hz", w.filter_cutoff_hz)
    )
}

fn speed_text(s: &Study) -> String {
    let start = word(&s.run.start);
    let at = derived(s, "x_start_m")
        .map(|x| format!(" at x = {x} m"))
        .unwrap_or_default();
    format!(
        "{} km/h, constant; {} start{at}",
        val("/run/speed_kmh", s.run.speed_kmh),
        esc(&start)
    )
}

fn errors_text(s: &Study) -> String {
    let e = &s.errors;
    let t = val("/errors/truncation_sigmas", e.truncation_sigmas);
    let dist = match e.distribution {
        Distribution::Normal => "normal (not truncated)".to_string(),
        Distribution::TruncatedNormal => format!("normal truncated at ±{t} σ"),
        Distribution::Uniform => format!("uniform on ±{t} σ"),
    };
    let mut t = format!(
        "support height offsets δ = σ·A·z, z {dist}, {}, none at the two end supports; σ = {} mm",
        structure_text(e),
        vals("/errors/sigma_mm", &e.sigma_mm)
    );
    if e.has_assembly_errors() {
        let lv = crate::errors::assembly::Levels::of(e);
        t.push_str(&format!(
            "; beside the heights {} (each interior support and flange its own normal draw, \
             clamped at ±4 std; judged by multi-fidelity Monte Carlo)",
            esc(&crate::tolerance::multifidelity::describe(lv))
        ));
    }
    t
}

/// The error structure in words: A = I (independent), a correlation, a long-wave part, classes.
fn structure_text(e: &crate::study::ErrorSettings) -> String {
    let mut parts = Vec::new();
    if let Some(l) = e.correlation_length_m {
        parts.push(format!(
            "exponentially correlated between supports (ℓ = {} m)",
            crate::units::short(l)
        ));
    }
    if let Some(l) = &e.long_wave {
        parts.push(format!(
            "a short-wave part of std σ plus a long-wave part of std {} × σ (ℓ = {} m)",
            crate::units::short(l.sigma_ratio),
            crate::units::short(l.correlation_length_m)
        ));
    }
    if !e.classes.is_empty() {
        let names: Vec<String> = e
            .classes
            .iter()
            .map(|c| {
                format!(
                    "{} ρ = {}",
                    esc(&c.name),
                    crate::units::short(c.sigma_ratio)
                )
            })
            .collect();
        parts.push(format!(
            "support classes ({}; the rest ρ = 1)",
            names.join(", ")
        ));
    }
    if parts.is_empty() {
        "A = I: independent per support".into()
    } else {
        parts.join("; ")
    }
}

/// The study's samples and seed, and the counts the result files hold (a command's
/// `--samples` overrides the study's).
fn samples_text(s: &Study, r: &Results) -> String {
    let mut t = format!(
        "{} per σ (errors.samples), seed {}",
        val("/errors/samples", s.errors.samples),
        val("/errors/seed", s.errors.seed)
    );
    let json = |src: &str, key: &str, v: usize| {
        format!("<span data-src=\"{src}\" data-key=\"{key}\">{v}</span>")
    };
    let mut held = Vec::new();
    if let Some(m) = &r.mc
        && let Some(c) = m.summary.cases.first()
    {
        held.push(format!(
            "Monte Carlo {} per σ (summary.json)",
            json("summary.json", "/cases/0/samples", c.samples)
        ));
    }
    if let Some(tol) = &r.tol {
        held.push(format!(
            "tolerance {} (tolerance.json)",
            json("tolerance.json", "/samples", tol.file.design.samples)
        ));
    }
    if let Some(sp) = &r.spans {
        held.push(format!(
            "{} per layout (spans.json)",
            json("spans.json", "/samples", sp.samples)
        ));
    }
    if !held.is_empty() {
        let _ = write!(t, "; the results hold {}", held.join(", "));
    }
    let _ = write!(
        t,
        "; one-sided confidence {}",
        val("/limits/confidence", s.limits.confidence)
    );
    t
}

/// One `[limits]` key: its name, its value (None: not set; the word of `indicators` is in
/// its meaning) and what it means, in words.
struct Limit {
    key: &'static str,
    value: Option<f64>,
    meaning: String,
}

/// Every key of `[limits]`, set or not, in the order of the study file's reference.
fn limits(l: &LimitSettings, filter_hz: f64) -> Vec<Limit> {
    let row = |key, value, meaning: String| Limit {
        key,
        value,
        meaning,
    };
    let judged = match l.indicators {
        JudgedIndicators::Raw => "raw".to_string(),
        JudgedIndicators::Filtered => format!("{filter_hz} Hz low-pass filtered"),
    };
    let p_std = l.std_exceed_prob_or_default();
    let some_std = l.std_max_ratio.is_some() || l.std_max_n.is_some();
    vec![
        row(
            "indicators",
            None,
            format!(
                "the std and force limits judge the {judged} window contact force; contact loss \
                 is always judged on the raw force"
            ),
        ),
        row(
            "std_max_ratio",
            l.std_max_ratio,
            l.std_max_ratio.map_or("not set: no ratio std limit".into(), |r| {
                format!(
                    "a section fails when its window std exceeds {r} × its own window mean force \
                     (EN 50367: 0.3)"
                )
            }),
        ),
        row(
            "std_max_n",
            l.std_max_n,
            l.std_max_n.map_or("not set: no absolute std limit".into(), |n| {
                format!("a section fails when its window std exceeds {n} N")
            }),
        ),
        row(
            "std_exceed_prob",
            l.std_exceed_prob,
            match (some_std, l.std_exceed_prob) {
                (true, Some(p)) => format!(
                    "admissible probability {p} that a section fails its std limit"
                ),
                (true, None) => format!(
                    "not set: the admissible probability of failing the std limit is the \
                     default {p_std}"
                ),
                (false, _) => "not set: there is no std limit".into(),
            },
        ),
        row(
            "p_loss_max",
            Some(l.p_loss_max),
            format!(
                "admissible probability {} that a section loses contact in the window (raw force \
                 ≤ 0 N at a window record)",
                l.p_loss_max
            ),
        ),
        force_row("max_force_n", l.max_force_n, "max force reaches", "above"),
        prob_row("max_exceed_prob", l.max_exceed_prob, "max_force_n"),
        force_row("min_force_n", l.min_force_n, "min force falls to", "below"),
        prob_row("min_exceed_prob", l.min_exceed_prob, "min_force_n"),
        row(
            "confidence",
            Some(l.confidence),
            format!(
                "σ is admissible when the one-sided upper Clopper–Pearson bound at confidence {} \
                 of every limit's exceedance probability is within its admissible probability",
                l.confidence
            ),
        ),
        row(
            "k_tolerance",
            Some(l.k_tolerance),
            format!(
                "the tolerance to specify is ±{} × σ* for independent errors, σ* the largest \
                 admissible σ (× the largest scale of a support's offset for a structured error \
                 model)",
                l.k_tolerance
            ),
        ),
        row(
            "max_static_sag_mm",
            l.max_static_sag_mm,
            l.max_static_sag_mm.map_or(
                "not set: no limit on the rail's static sag".into(),
                |m| {
                    format!(
                        "a span layout is not admissible when the rail sags more than {m} mm under                          its own weight between two adjacent supports (judged by spans only)"
                    )
                },
            ),
        ),
    ]
}

fn force_row(key: &'static str, v: Option<f64>, verb: &str, side: &str) -> Limit {
    Limit {
        key,
        value: v,
        meaning: v.map_or(format!("not set: no window force limit {side}"), |f| {
            format!("a section fails when its window {verb} {f} N")
        }),
    }
}

fn prob_row(key: &'static str, v: Option<f64>, of: &str) -> Limit {
    Limit {
        key,
        value: v,
        meaning: v.map_or(format!("not set (it belongs to {of})"), |p| {
            format!("admissible probability {p} that a section fails {of}")
        }),
    }
}

/// The table of every `[limits]` key.
fn limits_table(s: &Study, h: &mut String) {
    h.push_str(
        "<h3>Limits (<code>[limits]</code>)</h3>\n<table class=\"limits\">\n<colgroup><col class=\"key\">\
         <col class=\"value\"><col></colgroup>\n<tr><th>key</th><th>value</th><th>meaning</th></tr>\n",
    );
    for l in limits(&s.limits, s.window.filter_cutoff_hz) {
        let value = match l.value {
            Some(v) => format!(
                "<td class=\"num\" data-src=\"{SRC}\" data-key=\"/limits/{}\">{v}</td>",
                l.key
            ),
            None if l.key == "indicators" => {
                format!("<td><code>{}</code></td>", esc(&word(&s.limits.indicators)))
            }
            None => "<td>–</td>".into(),
        };
        let _ = writeln!(
            h,
            "<tr><td><code>limits.{}</code></td>{value}<td>{}</td></tr>",
            l.key,
            esc(&l.meaning)
        );
    }
    h.push_str("</table>\n");
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_limits_key_has_a_row() {
        let all = LimitSettings {
            std_max_ratio: Some(0.3),
            std_max_n: Some(30.0),
            std_exceed_prob: Some(0.05),
            max_force_n: Some(200.0),
            max_exceed_prob: Some(0.01),
            min_force_n: Some(10.0),
            min_exceed_prob: Some(0.01),
            max_static_sag_mm: Some(5.0),
            ..Default::default()
        };
        let keys: Vec<&str> = limits(&all, 20.0).iter().map(|l| l.key).collect();
        let table = toml::Table::try_from(&all).unwrap();
        for k in table.keys() {
            assert!(keys.contains(&k.as_str()), "limits.{k} has no row");
        }
        assert_eq!(keys.len(), table.len());
    }
}
