//! The design chart of `ocrtol spans` as the terminal shows it: per span the highest speed at
//! which the installers' σ is admissible, and per speed the admissible spans.

use std::fmt::Write as _;

use crate::layout::chart::{ROOT_TOL_KMH, Reach};
use crate::results::spans::{ChartEntryReport, SpansReport, SpeedSpansReport};
use crate::units::short;

/// The chart's table and the admissible spans per speed (empty without a chart).
pub fn chart_lines(r: &SpansReport) -> String {
    let mut t = String::new();
    if r.design_chart.is_empty() {
        return t;
    }
    let _ = writeln!(
        t,
        "design chart: the highest speed at which σ* ≥ the achievable σ (root of σ*(v) − σ by \
         argmin Brent to {ROOT_TOL_KMH} km/h)"
    );
    let _ = writeln!(
        t,
        "{:>6} {:>6} {:>12} {:>9} {:>11} {:>8}  active limit",
        "σ", "span", "v_max", "σ* there", "supports", "sag"
    );
    let _ = writeln!(
        t,
        "{:>6} {:>6} {:>12} {:>9} {:>11} {:>8}",
        "[mm]", "[m]", "[km/h]", "[mm]", "[1/km]", "[mm]"
    );
    for e in &r.design_chart {
        let _ = writeln!(t, "{}", entry_line(e));
    }
    for s in &r.admissible_spans {
        let _ = writeln!(t, "{}", admissible_line(s));
    }
    let _ = writeln!(
        t,
        "time: design chart {:.1} s, {} layouts evaluated by the root searches",
        r.chart_s, r.chart_evaluations
    );
    t
}

/// v_max as the table shows it: the root, or which side of the evaluated speeds it lies on.
pub fn v_max_cell(e: &ChartEntryReport) -> String {
    let end = |pick: fn(&[f64]) -> Option<&f64>| pick(&e.speeds_kmh).map_or(0.0, |v| *v);
    match e.reach {
        Reach::Root => e.v_max_kmh.map_or("–".into(), |v| format!("{v:.1}")),
        Reach::EverySpeed => format!("> {}", short(end(<[f64]>::last))),
        Reach::NoSpeed => format!("< {}", short(end(<[f64]>::first))),
    }
}

fn entry_line(e: &ChartEntryReport) -> String {
    let mut span = format!("{:.2}", e.span_m);
    for (k, v) in &e.parameters {
        span.push_str(&format!(" {k}={}", short(*v)));
    }
    format!(
        "{:>6} {:>6} {:>12} {:>9} {:>11.1} {:>8.2}  {}",
        trimmed(e.achievable_sigma_mm),
        span,
        v_max_cell(e),
        e.sigma_star_mm.map_or("–".into(), |s| format!("{s:.3}")),
        e.supports_per_km,
        e.static_sag_mm,
        match (&e.active_limit, e.sag_ok) {
            (Some(a), false) => format!("{a}: not admissible at any speed"),
            (Some(a), true) => a.clone(),
            (None, _) => "–".into(),
        }
    )
}

/// A value to at most three decimals, trailing zeros dropped (10, 3.5, 7.25).
pub fn trimmed(v: f64) -> String {
    crate::units::trimmed(v, 3)
}

fn list(v: &[f64]) -> String {
    v.iter().map(|x| short(*x)).collect::<Vec<_>>().join(", ")
}

/// "admissible spans at 130 km/h for σ = 10 mm: 8, 9 m (of 7, 8, 9 m)": the terminal's line and
/// the report's list item.
pub fn admissible_line(s: &SpeedSpansReport) -> String {
    let mut at = format!("{} km/h", short(s.speed_kmh));
    for (k, v) in &s.parameters {
        at.push_str(&format!(", {k} = {}", short(*v)));
    }
    format!(
        "admissible spans at {at} for σ = {} mm: {} (of {} m)",
        trimmed(s.achievable_sigma_mm),
        if s.admissible_m.is_empty() {
            "none".to_string()
        } else {
            format!("{} m", list(&s.admissible_m))
        },
        list(&s.spans_m)
    )
}
