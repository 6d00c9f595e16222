//! Plausibility bounds of the study file's numeric keys (issue 20): each key's physically
//! plausible range, generous enough for every bundled study and span grid, tight enough that no
//! value inside it overflows or breaks a factorisation. The per-table checks (`validate` of each
//! settings table) say what the model needs mathematically (finite, > 0, ordered); these say what
//! a study can mean. Both run in [`Study::validate`](super::Study::validate), so `check` and
//! every run refuse the same values. docs/reference/study-file.md lists each bound next to its
//! key.

use crate::model::{ModelError, invalid};
use crate::units::short;

/// The plausible range of one key, both ends included.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bound {
    /// The key as written in a study file, without indices (`pantograph.masses_kg`).
    pub key: &'static str,
    /// Smallest plausible value, in the key's unit.
    pub lo: f64,
    /// Largest plausible value, in the key's unit.
    pub hi: f64,
    /// The key's unit as messages write it.
    pub unit: &'static str,
    /// Why the range is what it is.
    pub why: &'static str,
}

const fn b(key: &'static str, lo: f64, hi: f64, unit: &'static str, why: &'static str) -> Bound {
    Bound {
        key,
        lo,
        hi,
        unit,
        why,
    }
}

const SPAN: (f64, f64, &str) = (
    0.1,
    100.0,
    "rigid-rail spans are 5-12 m, catenary spans at most about 80 m",
);

/// The bounds, one per key. A key of a list (`masses_kg`) bounds each entry; a key of
/// `[spans]` given as a range bounds its `from` and `to`.
pub const BOUNDS: &[Bound] = &[
    b("section.spans_m", SPAN.0, SPAN.1, "m", SPAN.2),
    b("section.regular_span_m", SPAN.0, SPAN.1, "m", SPAN.2),
    b("section.end_spans_m", SPAN.0, SPAN.1, "m", SPAN.2),
    b(
        "section.flange_offset_m",
        0.0,
        100.0,
        "m",
        "a flange lies within its span (at most 100 m)",
    ),
    b(
        "section.flange_min_span_m",
        0.1,
        1000.0,
        "m",
        "1000 m, longer than any span, already drops every flange",
    ),
    b(
        "section.support_stiffness_n_per_m",
        1e3,
        1e10,
        "N/m",
        "rigid-rail supports are 1e5-1e7 N/m; 1e3 N/m lets an 8 m span sag 0.5 m, 1e10 N/m is rigid",
    ),
    b(
        "section.stagger_mm",
        0.0,
        1000.0,
        "mm",
        "pantograph heads are 1.5-2 m wide",
    ),
    b(
        "rail.area_m2",
        1e-5,
        0.1,
        "m²",
        "conductor rails are 1.5e-3-3e-3 m², a contact wire 1e-4 m²",
    ),
    b(
        "rail.density_kg_m3",
        100.0,
        3e4,
        "kg/m³",
        "aluminium 2700, copper 8960; the densest metal is 22 600 kg/m³",
    ),
    b(
        "rail.youngs_modulus_pa",
        1e8,
        1e12,
        "Pa",
        "from polymers (1e9 Pa) to diamond (1.2e12 Pa); aluminium 6.9e10, steel 2.1e11",
    ),
    b(
        "rail.second_moment_m4",
        1e-10,
        1e-2,
        "m⁴",
        "conductor rails are 1e-6-1e-5 m⁴, a contact wire 1e-9 m⁴",
    ),
    b(
        "rail.shear_factor",
        0.01,
        1e9,
        "",
        "κ is 0.5 for a hollow rail, 5/6 for a rectangle; large values give the Euler-Bernoulli beam",
    ),
    b(
        "rail.element_length_m",
        1e-3,
        10.0,
        "m",
        "below 1 mm an element is 100× shorter than the rail is deep",
    ),
    b(
        "rail.gravity_m_s2",
        0.0,
        100.0,
        "m/s²",
        "0 switches gravity off, the earth's is 9.81 m/s²",
    ),
    b(
        "flange.mass_kg",
        0.0,
        1000.0,
        "kg",
        "a bolted rail joint weighs a few kg",
    ),
    b(
        "flange.rotary_inertia_kg_m2",
        0.0,
        100.0,
        "kg m²",
        "a bolted rail joint has about 2e-3 kg m²",
    ),
    b(
        "damping.alpha_per_s",
        0.0,
        1000.0,
        "1/s",
        "1000 1/s damps a 1 Hz rail mode 80× critically",
    ),
    b(
        "damping.beta_s",
        0.0,
        0.1,
        "s",
        "0.1 s damps a 150 Hz rail mode 47× critically",
    ),
    b(
        "pantograph.masses_kg",
        1e-3,
        1e4,
        "kg",
        "a pantograph stage weighs 1-20 kg",
    ),
    b(
        "pantograph.stiffness_n_per_m",
        1e-3,
        1e7,
        "N/m",
        "pantograph stages are 1-1e5 N/m",
    ),
    b(
        "pantograph.damping_ns_per_m",
        0.0,
        1e5,
        "N s/m",
        "pantograph dampers are 0-100 N s/m",
    ),
    b(
        "pantograph.uplift_n",
        1.0,
        1000.0,
        "N",
        "static uplift forces are 50-200 N",
    ),
    b(
        "contact.stiffness_n_per_m",
        1e3,
        1e8,
        "N/m",
        "penalty stiffnesses are 5e4-1e6 N/m",
    ),
    b(
        "run.modal_cutoff_hz",
        1.0,
        1e4,
        "Hz",
        "the window filter passes 20 Hz; above 1e4 Hz no element resolves a mode",
    ),
    b(
        "window.filter_cutoff_hz",
        0.1,
        1e6,
        "Hz",
        "EN 50317 filters at 20 Hz; below 0.1 Hz the filter passes only the mean",
    ),
    b(
        "limits.std_max_n",
        1e-3,
        1e4,
        "N",
        "contact forces are below 1000 N, their std far below",
    ),
    b(
        "limits.max_force_n",
        1e-3,
        1e5,
        "N",
        "contact forces are below 1000 N",
    ),
    b(
        "limits.min_force_n",
        0.0,
        1e5,
        "N",
        "contact forces are below 1000 N",
    ),
    b(
        "limits.k_tolerance",
        0.1,
        10.0,
        "",
        "tolerances are specified as ±1σ to ±6σ",
    ),
    b(
        "limits.max_static_sag_mm",
        1e-3,
        1e3,
        "mm",
        "rigid-rail spans sag a few millimetres under their own weight",
    ),
    b("spans.span_m", SPAN.0, SPAN.1, "m", SPAN.2),
    b(
        "spans.achievable_sigma_mm",
        1e-3,
        1e3,
        "mm",
        "installers set supports to within 1-30 mm; σ* is searched up to 1000 mm",
    ),
    b("spans.cases.span_m", SPAN.0, SPAN.1, "m", SPAN.2),
    b(
        "spans.regular_length_m",
        1.0,
        1e5,
        "m",
        "sections are 0.1-10 km long",
    ),
    b(
        "spans.window_length_m",
        1.0,
        1e5,
        "m",
        "sections are 0.1-10 km long",
    ),
];

/// The bound of `key` (without indices), if it has one.
pub fn bound(key: &str) -> Option<&'static Bound> {
    BOUNDS.iter().find(|b| b.key == key)
}

/// Refuses the first number of `study` outside its key's bound, naming the key (with its index),
/// the value, the range and its reason.
pub fn check(study: &super::Study) -> Result<(), ModelError> {
    let value = toml::Value::try_from(study).expect("a study serialises");
    walk(&value, &mut Vec::new(), &mut String::new())
}

fn walk(v: &toml::Value, path: &mut Vec<String>, key: &mut String) -> Result<(), ModelError> {
    match v {
        toml::Value::Table(t) => {
            for (k, x) in t {
                if path.len() == 1 && path[0] == "spans" && k == "parameters" {
                    continue; // checked as each layout's own key
                }
                let len = key.len();
                if !key.is_empty() {
                    key.push('.');
                }
                key.push_str(k);
                path.push(k.clone());
                walk(x, path, key)?;
                path.pop();
                key.truncate(len);
            }
            Ok(())
        }
        toml::Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                let len = key.len();
                key.push_str(&format!("[{i}]"));
                walk(x, path, key)?;
                key.truncate(len);
            }
            Ok(())
        }
        toml::Value::Float(x) => leaf(path, key, *x),
        _ => Ok(()),
    }
}

/// Checks one number at `path` (written `key`): a range's `from` and `to` take their key's bound.
fn leaf(path: &[String], key: &str, x: f64) -> Result<(), ModelError> {
    let generic = match path.last().map(String::as_str) {
        Some("from" | "to") => path[..path.len() - 1].join("."),
        _ => path.join("."),
    };
    match bound(&generic) {
        Some(b) if !(x >= b.lo && x <= b.hi) => Err(invalid(
            key,
            x,
            &format!(
                "outside the plausible range: use {} … {}{}{} ({}; docs/reference/study-file.md)",
                short(b.lo),
                short(b.hi),
                if b.unit.is_empty() { "" } else { " " },
                b.unit,
                b.why
            ),
        )),
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::Study;

    // What: the bounds against the default study. Goal: every default lies inside its bound,
    // and every bound names a key the default study writes (no typo in the table).
    #[test]
    fn defaults_lie_inside_and_every_bound_names_a_key() {
        let s = Study::default();
        check(&s).unwrap();
        let mut with_spans = s.clone();
        with_spans.spans = Some(Default::default());
        let text = with_spans.to_toml();
        for b in BOUNDS {
            let last = b.key.rsplit('.').next().unwrap();
            assert!(
                text.contains(&format!("{last} ="))
                    || b.key.contains("spans")
                    || b.key.starts_with("limits."),
                "{} is not a key of the study",
                b.key
            );
            assert!(b.lo <= b.hi, "{}", b.key);
        }
    }

    // What: issue 20's panicking head mass. Goal: refused naming the indexed key, echoed short.
    #[test]
    fn huge_head_mass_is_named_short() {
        let mut s = Study::default();
        s.pantograph.masses_kg[0] = 1e308;
        let e = check(&s).unwrap_err().to_string();
        assert!(
            e.starts_with(
                "pantograph.masses_kg[0] = 1e308: outside the plausible range: use 0.001 … 10000 kg"
            ),
            "{e}"
        );
    }
}
