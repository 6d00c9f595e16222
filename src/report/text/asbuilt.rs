//! The verdict of `ocrtol asbuilt` as the terminal shows it.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use crate::plan::AGREE_N;
use crate::results::asbuilt::{AsbuiltReport, Judged, PlanReport};
use crate::surrogate::SampleMethod;

/// The terminal text of a result.
pub fn asbuilt_text(r: &AsbuiltReport) -> String {
    let mut s = String::new();
    let how = match r.method {
        SampleMethod::Surrogate => "exact affine prediction (contact held)",
        SampleMethod::Direct => "direct simulation (the prediction loses contact)",
    };
    let _ = writeln!(
        s,
        "as-built verdict of {} ({}), {how}",
        r.survey, r.header.study
    );
    verdict_table(&mut s, &r.verdict);
    if !r.contributions.is_empty() {
        let _ = writeln!(
            s,
            "supports contributing most to the deviation from the nominal force:"
        );
        for c in &r.contributions {
            let _ = writeln!(
                s,
                "  support {:>2} at {:>7.2} m, offset {:>+8.2} mm: {:>5.1} %",
                c.support,
                c.x_m,
                c.offset_mm,
                100.0 * c.share
            );
        }
    }
    if let Some(p) = &r.plan {
        plan_text(&mut s, p, &r.verdict);
    }
    s
}

/// Each limit judged (value, limit, margin, pass/fail), contact loss first, and the verdict:
/// PASS when every limit passes, else FAIL naming the limits that fail.
pub(crate) fn verdict_table(s: &mut String, verdict: &BTreeMap<String, Judged>) {
    let _ = writeln!(
        s,
        "{:<60} {:>11} {:>11} {:>11}  result",
        "limit", "value [N]", "limit [N]", "margin [N]"
    );
    let order = ["loss", "std", "max", "min"];
    for j in order.iter().filter_map(|k| verdict.get(*k)) {
        let _ = writeln!(
            s,
            "{:<60} {:>11.3} {:>11.3} {:>11.3}  {}",
            j.describe,
            j.value,
            j.limit,
            j.margin,
            if j.pass { "pass" } else { "FAIL" }
        );
    }
    let failed: Vec<&str> = order
        .iter()
        .copied()
        .filter(|k| verdict.get(*k).is_some_and(|j| !j.pass))
        .collect();
    if failed.is_empty() {
        let _ = writeln!(s, "verdict: PASS (every limit met)");
    } else {
        let _ = writeln!(s, "verdict: FAIL ({})", failed.join(", "));
    }
}

fn plan_text(s: &mut String, p: &PlanReport, limits: &BTreeMap<String, Judged>) {
    let sv = &p.solver;
    if sv.solves == 0 {
        let _ = writeln!(s, "plan: none needed, the section passes");
        return;
    }
    let _ = writeln!(
        s,
        "plan: clarabel {} ({} iterations in {} programme{}, {:.3} s solve time; {} of {} force \
         records active)",
        sv.status,
        sv.iterations,
        sv.solves,
        if sv.solves == 1 { "" } else { "s" },
        sv.solve_s,
        sv.active_records,
        sv.records
    );
    if !p.feasible {
        let _ = writeln!(s, "plan: INFEASIBLE: {}", p.why.as_deref().unwrap_or("?"));
        if let Some(x) = p.smallest_std_n {
            let _ = writeln!(
                s,
                "the smallest window std that corrections within ±{} mm allow{}: {x:.3} N",
                p.settings.max_adjust_mm,
                if p.settings.max_supports.is_some() {
                    " on the supports the re-weighting chose"
                } else {
                    ""
                }
            );
        }
        return;
    }
    let m = &p.margins;
    let margins: Vec<String> = [
        ("loss", "contact", m.loss_n),
        ("std", "std", m.std_n),
        ("max", "max", m.max_n),
        ("min", "min", m.min_n),
    ]
    .iter()
    .filter(|(k, _, _)| limits.contains_key(*k))
    .map(|(_, name, v)| format!("{name} {v:.3} N"))
    .collect();
    let _ = writeln!(
        s,
        "{} support{} to correct, total {:.2} mm (margins kept: {})",
        p.adjustments.len(),
        if p.adjustments.len() == 1 { "" } else { "s" },
        p.total_adjust_mm,
        margins.join(", ")
    );
    let _ = writeln!(
        s,
        "{:>8} {:>9} {:>14} {:>34} {:>15}",
        "support", "x [m]", "measured [mm]", "adjust [mm], + raises the support", "corrected [mm]"
    );
    for a in &p.adjustments {
        let _ = writeln!(
            s,
            "{:>8} {:>9.2} {:>14.2} {:>+34.2} {:>15.2}",
            a.support, a.x_m, a.measured_mm, a.adjust_mm, a.corrected_mm
        );
    }
    if let (Some(pr), Some(d)) = (&p.predicted, &p.direct) {
        let _ = writeln!(
            s,
            "corrected section, plan's prediction against direct simulation:"
        );
        let _ = writeln!(
            s,
            "{:<16} {:>12} {:>12} {:>10}",
            "indicator", "plan [N]", "direct [N]", "|diff| [N]"
        );
        for (name, a, b) in [
            ("max", pr.max, d.max),
            ("min", pr.min, d.min),
            ("mean", pr.mean, d.mean),
            ("std", pr.std, d.std),
            ("filtered max", pr.filtered_max, d.filtered_max),
            ("filtered min", pr.filtered_min, d.filtered_min),
            ("filtered std", pr.filtered_std, d.filtered_std),
        ] {
            let _ = writeln!(s, "{name:<16} {a:>12.6} {b:>12.6} {:>10.1e}", (a - b).abs());
        }
        let _ = writeln!(
            s,
            "plan {}: the direct run {} every limit; prediction and direct agree to {:.1e} N \
             (required {AGREE_N:.0e} N)",
            if p.valid { "VALID" } else { "NOT VALID" },
            if p.direct_verdict.values().all(|j| j.pass) {
                "passes"
            } else {
                "does NOT pass"
            },
            p.max_difference_n.unwrap_or(f64::NAN)
        );
    }
}
