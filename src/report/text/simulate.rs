//! The indicators of `ocrtol simulate` as the terminal shows them.

use super::asbuilt::verdict_table;
use crate::results::simulate::SimulateReport;

/// Human-readable table of indicators.
pub fn indicator_table(r: &SimulateReport) -> String {
    let i = &r.indicators;
    let mut s = format!(
        "window {:.1}–{:.1} m, {} steps\n",
        r.window_m.0, r.window_m.1, r.steps
    );
    s.push_str(&format!(
        "{:<28}{:>12}{:>12}\n",
        "contact force", "raw", "filtered"
    ));
    for (name, a, b) in [
        ("max [N]", i.max, i.filtered_max),
        ("min [N]", i.min, i.filtered_min),
        ("mean [N]", i.mean, i.filtered_mean),
        ("std [N]", i.std, i.filtered_std),
    ] {
        s.push_str(&format!("{name:<28}{a:>12.3}{b:>12.3}\n"));
    }
    s.push_str(&format!(
        "{:<28}{:>12.3}\n",
        "statistical max (m+3s) [N]", i.stat_max
    ));
    s.push_str(&format!(
        "{:<28}{:>12.3}\n",
        "statistical min (m-3s) [N]", i.stat_min
    ));
    s.push_str(&format!(
        "{:<28}{:>12}\n",
        "contact loss in window",
        if i.contact_loss { "yes" } else { "no" }
    ));
    s.push_str(&format!(
        "{:<28}{:>12.4}\n",
        "time without contact [-]", i.loss_time_fraction
    ));
    match &r.verdict {
        Some(v) => {
            s.push_str("the study's [limits] judged on this section:\n");
            verdict_table(&mut s, v);
        }
        None => s.push_str("no verdict: the study sets no std, max or min force limit\n"),
    }
    s.push_str(&format!(
        "computed in {:.3} s (model {:.3} s{}, time loop {:.3} s)\n",
        r.elapsed_s,
        r.build_s,
        r.modes
            .map_or(String::new(), |m| format!(", {m} rail modes")),
        r.run_s
    ));
    s
}
