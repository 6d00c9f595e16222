//! The summary of `ocrtol montecarlo` as the terminal shows it.

use std::fmt::Write as _;

use crate::results::montecarlo::McSummary;
use crate::surrogate::montecarlo::CaseSummary;

/// Human-readable table of a summary.
pub fn summary_table(s: &McSummary) -> String {
    let mut t = format!(
        "study {}: nominal window std {:.3} N, max {:.2} N, min {:.2} N\n",
        s.header.study, s.nominal.std, s.nominal.max, s.nominal.min
    );
    if s.cases.iter().any(|c| c.offset_std_mm != c.sigma_mm) {
        let _ = writeln!(
            t,
            "offsets {} (±{} σ): their standard deviation is the column offset std, not σ",
            serde_json::to_value(s.distribution)
                .ok()
                .and_then(|v| v.as_str().map(str::to_string))
                .unwrap_or_default(),
            s.truncation_sigmas
        );
    }
    let row = |t: &mut String, c: [&str; 11]| {
        let _ = writeln!(
            t,
            "{:>9} {:>10} {:>8} {:>7} {:>11} {:>11} {:>11} {:>9} {:>19} {:>10} {:>8}",
            c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7], c[8], c[9], c[10]
        );
    };
    row(
        &mut t,
        [
            "σ [mm]",
            "offset std",
            "samples",
            "direct",
            "std mean",
            "max p95",
            "min p05",
            "p_loss",
            "95 % CI",
            "p_loss_any",
            "time",
        ],
    );
    row(
        &mut t,
        [
            "", "[mm]", "", "", "[N]", "[N]", "[N]", "[-]", "[-]", "[-]", "[s]",
        ],
    );
    for c in &s.cases {
        row(
            &mut t,
            [
                &format!("{}", c.sigma_mm),
                &format!("{:.4}", c.offset_std_mm),
                &format!("{}", c.samples),
                &format!("{}", c.direct_samples),
                &format!("{:.3}", c.std.mean),
                &format!("{:.2}", c.max.p95),
                &format!("{:.2}", c.min.p05),
                &format!("{:.4}", c.p_loss),
                &format!("[{:.4}, {:.4}]", c.p_loss_ci.0, c.p_loss_ci.1),
                &format!("{:.4}", c.p_loss_any),
                &format!("{:.2}", c.elapsed_s),
            ],
        );
    }
    if s.cases.iter().any(|c| c.rare.is_some()) {
        t.push_str(&rare_table(&s.cases));
    }
    let _ = writeln!(
        t,
        "total {:.1} s (surrogate build {:.2} s)",
        s.elapsed_s, s.surrogate.build_s
    );
    t
}

/// The rare-event lines of the table: P(loss) by importance sampling beside its bounds and the
/// plain Monte Carlo estimate.
fn rare_table(cases: &[CaseSummary]) -> String {
    let mut t = String::from(
        "contact loss in the window on the affine map, importance sampling (normal errors):\n",
    );
    let _ = writeln!(
        t,
        "{:>9} {:>12} {:>10} {:>25} {:>25} {:>9} {:>8} {:>7}",
        "σ [mm]",
        "p_loss_is",
        "std error",
        "95 % CI",
        "bounds [max P_t, ΣP_t]",
        "p_loss MC",
        "draws",
        "time"
    );
    for c in cases {
        let Some(r) = &c.rare else { continue };
        let e = &r.p_loss_is;
        let _ = writeln!(
            t,
            "{:>9} {:>12.4e} {:>10.2e} {:>25} {:>25} {:>9.4} {:>8} {:>6.2}s",
            c.sigma_mm,
            e.estimate,
            e.std_error,
            format!("[{:.3e}, {:.3e}]", e.ci.0, e.ci.1),
            format!("[{:.3e}, {:.3e}]", r.p_loss_bounds.0, r.p_loss_bounds.1),
            c.p_loss,
            r.is_samples,
            r.is_s
        );
        for (name, est, b) in [
            ("max", r.p_max_is, r.p_max_bounds),
            ("min", r.p_min_is, r.p_min_bounds),
        ] {
            if let (Some(e), Some(b)) = (est, b) {
                let _ = writeln!(
                    t,
                    "{:>9} {name}: {:.4e} ± {:.2e} (95 % CI [{:.3e}, {:.3e}], bounds [{:.3e}, {:.3e}])",
                    "", e.estimate, e.std_error, e.ci.0, e.ci.1, b.0, b.1
                );
            }
        }
        if r.is_touch_before_range > 0 {
            let _ = writeln!(
                t,
                "{:>9} run-in check: {} of {} draws also touch zero before the window (not part of the event)",
                "", r.is_touch_before_range, r.is_samples
            );
        }
    }
    t
}

/// The multi-fidelity Monte Carlo as the terminal shows it: per σ the mean window std, the mean
/// force and each limit's exceedance probability, with their evidence.
pub fn mf_table(f: &crate::results::montecarlo_mf::McMfFile) -> String {
    use std::fmt::Write as _;
    let b = &f.body;
    let mut t = format!(
        "study {}: heights plus {}; {} per σ, {} simulated directly ({}{})\n",
        f.header.study,
        b.errors,
        b.samples,
        b.direct,
        if b.method == "direct" {
            "every sample".to_string()
        } else {
            format!(
                "multi-fidelity, low-fidelity model of {} tangents; rounds {:?}",
                b.tangent_parameters, b.rounds
            )
        },
        if b.direct_capped {
            "; the cap, a limit is still undecided"
        } else {
            ""
        }
    );
    for e in &b.estimates {
        let s = &e.mean_std_n;
        let _ = writeln!(
            t,
            "σ = {:.3} mm: mean window std {:.4} ± {:.4} N (ρ {:.4}, worth {:.0} direct samples, {:.1}×), \
             mean force {:.3} ± {:.3} N; {} direct sample{} lost contact",
            e.sigma * 1e3,
            s.estimate,
            s.se,
            s.rho,
            s.direct_equivalent,
            s.variance_reduction(e.direct),
            e.mean_force_n.estimate,
            e.mean_force_n.se,
            e.penalty_runs,
            if e.penalty_runs == 1 { "" } else { "s" }
        );
        for (key, p, upper) in &e.exceedance {
            let _ = writeln!(
                t,
                "    {key:<22} P = {:.4} ± {:.4}, upper bound {:.4} (ρ {}, {:.1}×)",
                p.estimate,
                p.se,
                upper,
                super::tolerance::rho(p.rho, u64::from(p.direct_mean > 0.0)),
                p.variance_reduction(e.direct)
            );
        }
    }
    t
}
