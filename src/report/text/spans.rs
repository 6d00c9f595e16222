//! The answer of `ocrtol spans` as the terminal shows it.

use std::fmt::Write as _;

use super::count;
use crate::layout::Source;
use crate::results::spans::{BestReport, LayoutReport, SpansReport};
use crate::study::spans::OptMethod;

fn cell(v: Option<f64>, digits: usize) -> String {
    v.map_or("–".into(), |x| format!("{x:.digits$}"))
}

/// Human-readable answer.
pub fn spans_table(r: &SpansReport) -> String {
    let mut t = format!(
        "study {}: {} ({} distinct), {} each (seed {}), {} indicators\n",
        r.header.study,
        count(r.layouts.len() as u64, "layout"),
        r.distinct_layouts,
        count(r.samples as u64, "sample"),
        r.seed,
        r.indicators
    );
    if crate::errors::is_structured(&r.error_model) {
        let _ = writeln!(
            t,
            "error model: {}; σ* is its σ, T is ±T_abs from the design height (k·σ*·the largest \
             scale of a support's offset); ±T_adj: `ocrtol tolerance` on a layout \
             (--write-layouts)",
            r.error_model
        );
    }
    let keys = param_keys(r);
    column_heads(&keys, &mut t);
    for l in &r.layouts {
        let _ = writeln!(t, "{}", layout_line(l, &keys));
    }
    if let Some(b) = &r.best {
        best_lines(r, b, &keys, &mut t);
    }
    t.push_str(&super::design_chart::chart_lines(r));
    footer(r, &mut t);
    t
}

/// The parameter keys of the layouts, in first-seen order.
fn param_keys(r: &SpansReport) -> Vec<String> {
    let mut k: Vec<String> = Vec::new();
    for l in &r.layouts {
        for p in l.parameters.keys() {
            if !k.contains(p) {
                k.push(p.clone());
            }
        }
    }
    k
}

/// The two header lines of the table: names and units.
fn column_heads(keys: &[String], t: &mut String) {
    let mut head = format!(
        "{:>6} {:>7} {:>8} {:>8}",
        "span", "speed", "supports", "section"
    );
    let mut units = format!("{:>6} {:>7} {:>8} {:>8}", "[m]", "[km/h]", "[-]", "[m]");
    for k in keys {
        let w = k.len().max(10);
        let _ = write!(head, " {k:>w$}");
        let _ = write!(units, " {:>w$}", "");
    }
    let _ = write!(
        head,
        " {:>6} {:>8} {:>8} {:>8} {:>8} {:>8}  active limit",
        "sag", "nom.std", "nom.max", "nom.min", "σ*", "T"
    );
    let _ = write!(
        units,
        " {:>6} {:>8} {:>8} {:>8} {:>8} {:>8}",
        "[mm]", "[N]", "[N]", "[N]", "[mm]", "[±mm]"
    );
    let _ = writeln!(t, "{head}");
    let _ = writeln!(t, "{units}");
}

/// One layout's row.
fn layout_line(l: &LayoutReport, keys: &[String]) -> String {
    let mut s = format!(
        "{:>6.2} {:>7.1} {:>8} {:>8.1}",
        l.span_m, l.speed_kmh, l.n_supports, l.section_m
    );
    for k in keys {
        let w = k.len().max(10);
        let _ = write!(
            s,
            " {:>w$}",
            l.parameters.get(k).map_or("–".into(), |v| format!("{v}"))
        );
    }
    let _ = write!(
        s,
        " {:>6.2} {:>8.3} {:>8.2} {:>8.2} {:>8} {:>8}  {}",
        l.static_sag_mm,
        l.nominal.std,
        l.nominal.max,
        l.nominal.min,
        cell(l.sigma_star_mm, 3),
        cell(l.tolerance_mm, 2),
        match (&l.active_limit, &l.no_answer) {
            (Some(a), _) => a.clone(),
            (None, Some(w)) => format!("none: {w}"),
            _ => String::new(),
        }
    );
    s
}

/// The optimum: its grid point, bracket, best value and warnings.
fn best_lines(r: &SpansReport, b: &BestReport, keys: &[String], t: &mut String) {
    let _ = writeln!(
        t,
        "optimum of {} over {} in [{}, {}] ({}): best grid point {} = {}, {}",
        b.objective.as_str(),
        b.parameter,
        b.range[0],
        b.range[1],
        match b.method {
            OptMethod::Brent => "argmin Brent",
            OptMethod::GoldenSection => "argmin golden-section search",
        },
        b.parameter,
        r.layouts[b.grid_best].span_m_or(&b.parameter),
        if b.evaluations == 0 && b.termination.is_some() {
            "no bracket (a grid neighbour is missing on one side)".to_string()
        } else {
            format!(
                "bracket [{}, {}]{}",
                b.bracket[0],
                b.bracket[1],
                b.fixed_counts.map_or(String::new(), |(n, w)| format!(
                    ", {n} regular spans and a {w}-span window held fixed"
                ))
            )
        }
    );
    let _ = writeln!(t, "{}", layout_line(&b.layout, keys));
    let _ = writeln!(
        t,
        "best {} = {} ({}, {} refinement evaluations{}); every candidate is in candidates.csv",
        b.parameter,
        b.value,
        match b.source {
            Source::Grid => "the grid point itself",
            Source::Refinement => "found by the refinement",
        },
        b.evaluations,
        b.termination
            .as_deref()
            .map_or(String::new(), |s| if b.evaluations == 0 {
                format!("; refinement {s}")
            } else {
                format!(", argmin: {s}")
            })
    );
    if b.at_grid_edge {
        let at_range_end =
            [b.range[0], b.range[1]].contains(&r.layouts[b.grid_best].span_m_or(&b.parameter));
        let _ = writeln!(
            t,
            "warning: the best grid point lies at an end of the {}: the objective still improves towards it, so the optimum may lie beyond; widen the {}",
            if at_range_end { "range" } else { "grid" },
            if at_range_end {
                "range and the grid"
            } else {
                "grid"
            }
        );
    }
    let _ = writeln!(t, "note: {}", b.note);
}

/// Time and what was built once.
fn footer(r: &SpansReport, t: &mut String) {
    let per = r.layouts_s / r.distinct_layouts.max(1) as f64;
    let _ = writeln!(
        t,
        "time: layouts {:.1} s ({:.1} s per layout, in parallel), refinement {:.1} s, total {:.1} s",
        r.layouts_s, per, r.refinement_s, r.elapsed_s
    );
    let _ = writeln!(
        t,
        "built once for all layouts: {} distinct element matrices, {} filter{}",
        r.shared_elements,
        r.shared_filters,
        if r.shared_filters == 1 { "" } else { "s" }
    );
}

impl LayoutReport {
    fn span_m_or(&self, p: &str) -> f64 {
        match p {
            "span_m" => self.span_m,
            "speed_kmh" => self.speed_kmh,
            k => self.parameters.get(k).copied().unwrap_or(f64::NAN),
        }
    }
}
