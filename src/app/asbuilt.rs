//! `ocrtol asbuilt`: the verdict of a surveyed section and, with `--plan`, the fewest support
//! corrections that make it pass, checked by direct simulation of the corrected section.
//! Results (with `--out DIR`): plan.csv, surveyed_force.svg, corrected_force.svg,
//! study.resolved.toml, verdict.json (last).

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::Serialize;

use super::read_offsets_file;
use super::{AppError, TOOL_VERSION, Units, command_line, io_fail, offset_mm, units};
use crate::plan::{
    self, Contribution, LimitCheck, Margins, PlanOutcome, PlanSettings, SectionLimits,
    SolverReport, Verdict,
};
use crate::report::figures;
use crate::report::files::write_atomic;
use crate::sim::filter::filtfilt;
use crate::sim::{Indicators, Simulator};
use crate::study::Study;
use crate::study::offsets::SupportOffsets;
use crate::surrogate::{AffineSurrogate, SampleMethod};

/// The finished result of `asbuilt --out`: written last.
pub const VERDICT: &str = "verdict.json";
/// The plan, one row per support.
pub const PLAN_CSV: &str = "plan.csv";
/// The predicted and direct indicators of a plan must agree to this [N] (in contact the map is
/// exact; the direct run differs only by round-off, ~1e-9 N).
pub const AGREE_N: f64 = 1e-6;
/// Supports listed as the largest contributors.
const TOP: usize = 5;

/// Options of `ocrtol asbuilt`.
#[derive(Debug, Clone)]
pub struct AsbuiltOptions {
    /// The survey file.
    pub survey: PathBuf,
    /// Whether to plan corrections.
    pub plan: bool,
    /// How to plan them.
    pub settings: PlanSettings,
    /// Results folder (None: no files).
    pub out: Option<PathBuf>,
    /// Replace a different study's result in `out`.
    pub force: bool,
}

/// One limit judged, as verdict.json writes it.
#[derive(Debug, Clone, Serialize)]
pub struct Judged {
    /// The section's value [N].
    pub value: f64,
    /// The limit [N].
    pub limit: f64,
    /// How far inside the limit [N] (> 0 passes).
    pub margin: f64,
    /// Whether it passes.
    pub pass: bool,
    /// The study key of the limit.
    pub key: &'static str,
    /// The limit in words.
    pub describe: String,
}

fn judged(checks: &[LimitCheck]) -> BTreeMap<&'static str, Judged> {
    checks
        .iter()
        .map(|c| {
            (
                c.name,
                Judged {
                    value: c.value,
                    limit: c.limit,
                    margin: c.margin,
                    pass: c.pass,
                    key: c.key,
                    describe: c.describe.clone(),
                },
            )
        })
        .collect()
}

/// One support's row of a plan.
#[derive(Debug, Clone, Serialize)]
pub struct Adjustment {
    /// Support index (from 0).
    pub support: usize,
    /// Its position [m].
    pub x_m: f64,
    /// Surveyed offset [mm].
    pub measured_mm: f64,
    /// Correction to apply [mm] (raise: +).
    pub adjust_mm: f64,
    /// Offset after the correction [mm].
    pub corrected_mm: f64,
}

/// A support's share of the deviation, as written.
#[derive(Debug, Clone, Serialize)]
pub struct Share {
    /// Support index (from 0).
    pub support: usize,
    /// Its position [m].
    pub x_m: f64,
    /// Surveyed offset [mm].
    pub offset_mm: f64,
    /// Share of the deviation from the nominal window force (shares add up to 1).
    pub share: f64,
}

/// The plan part of verdict.json.
#[derive(Debug, Clone, Serialize)]
pub struct PlanReport {
    /// Whether corrections within the bounds meet every limit (on the affine map).
    pub feasible: bool,
    /// Why not, when not.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub why: Option<String>,
    /// Smallest window std the bounds allow [N], when infeasible with a std limit.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub smallest_std_n: Option<f64>,
    /// Supports corrected (|adjust| ≥ 0.001 mm), in support order.
    pub adjustments: Vec<Adjustment>,
    /// Σ |adjust| [mm].
    pub total_adjust_mm: f64,
    /// Margins kept from each limit [N].
    pub margins: Margins,
    /// How the plan was chosen.
    pub settings: PlanSettings,
    /// Indicators the affine map predicts for the corrected section.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub predicted: Option<Indicators>,
    /// Indicators of the direct nonlinear simulation of the corrected section.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub direct: Option<Indicators>,
    /// The limits judged on the direct run.
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    pub direct_verdict: BTreeMap<&'static str, Judged>,
    /// Largest |predicted − direct| over the force indicators [N].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_difference_n: Option<f64>,
    /// Whether the plan is valid: the direct run passes every limit and agrees with the
    /// prediction to 1e-6 N.
    pub valid: bool,
    /// What clarabel did.
    pub solver: SolverReport,
}

/// verdict.json, and the `--json` output.
#[derive(Debug, Clone, Serialize)]
pub struct AsbuiltReport {
    /// Version of this file's format.
    pub format_version: u32,
    /// ocrtol version that produced it.
    pub tool_version: String,
    /// Command line that produced it.
    pub command_line: String,
    /// Field name → unit.
    pub units: Units,
    /// Study name.
    pub study: String,
    /// Fingerprint of the resolved study.
    pub study_hash: String,
    /// The survey file as given.
    pub survey: String,
    /// Fingerprint of the surveyed offsets.
    pub survey_hash: String,
    /// Every limit judged on the surveyed section.
    pub verdict: BTreeMap<&'static str, Judged>,
    /// Whether the surveyed section passes every limit.
    pub pass: bool,
    /// How its indicators were obtained.
    pub method: SampleMethod,
    /// Its window indicators.
    pub indicators: Indicators,
    /// The supports contributing most to the deviation from nominal (largest share first).
    pub contributions: Vec<Share>,
    /// The plan (with `--plan`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub plan: Option<PlanReport>,
    /// Wall time to build the model and the affine map [s].
    pub build_s: f64,
    /// Wall time of the whole command [s].
    pub elapsed_s: f64,
}

/// What `asbuilt` found: the report and whether the plan needs exit code 3 (infeasible) or 1
/// (not confirmed by the direct run).
pub struct AsbuiltOutcome {
    /// The report.
    pub report: AsbuiltReport,
    /// The folder written, if any.
    pub out: Option<PathBuf>,
}

/// The largest |a − b| over the force indicators of two sections [N].
fn max_difference(a: &Indicators, b: &Indicators) -> f64 {
    [
        (a.max, b.max),
        (a.min, b.min),
        (a.mean, b.mean),
        (a.std, b.std),
        (a.filtered_max, b.filtered_max),
        (a.filtered_min, b.filtered_min),
        (a.filtered_mean, b.filtered_mean),
        (a.filtered_std, b.filtered_std),
    ]
    .iter()
    .map(|(x, y)| (x - y).abs())
    .fold(0.0, f64::max)
}

/// Runs the verdict (and the plan).
pub fn asbuilt(study: &Study, o: &AsbuiltOptions) -> Result<AsbuiltOutcome, AppError> {
    let t0 = Instant::now();
    o.settings
        .validate()
        .map_err(|e| AppError::BadInput(e.to_string()))?;
    let file = read_offsets_file(&o.survey)?;
    let sim = Simulator::new(&study.model())?;
    let survey = file.parse(&sim.rail.section.support_x)?;
    let study_hash = super::study_hash(study, Some(&sim));
    let survey_hash = survey_hash(&survey);
    let rd = match &o.out {
        Some(dir) => {
            if dir.is_dir() {
                super::run_dir::check_record(dir, "asbuilt", &study_hash, o.force)?;
            }
            let identity: super::run_dir::Identity = vec![
                ("study_hash", study_hash.clone().into()),
                ("survey_hash", survey_hash.clone().into()),
            ];
            Some(super::run_dir::take(
                dir, "asbuilt", VERDICT, &identity, o.force, false,
            )?)
        }
        None => None,
    };
    let sur = AffineSurrogate::build(&sim);
    let build_s = t0.elapsed().as_secs_f64();
    let free = sur.free_indices().to_vec();
    let d: Vec<f64> = free.iter().map(|&s| survey.offsets_m[s]).collect();
    let limits = SectionLimits::from_study(&study.limits);
    let v = plan::verdict(&sur, &limits, &d);
    let shares = plan::contributions(&sur, limits.filtered, &d);
    let x = &sim.rail.section.support_x;
    let (plan_report, corrected_force) = if o.plan {
        let (p, f) = plan_and_check(&sim, &sur, &limits, &survey, &d, &v, &o.settings)?;
        (Some(p), f)
    } else {
        (None, None)
    };
    let mut u = units(super::INDICATOR_UNITS);
    u.extend(units(&[
        ("format_version", "-"),
        ("value", "N"),
        ("limit", "N"),
        ("margin", "N"),
        ("share", "-"),
        ("support", "-"),
        ("x_m", "m"),
        ("offset_mm", "mm"),
        ("measured_mm", "mm"),
        ("adjust_mm", "mm"),
        ("corrected_mm", "mm"),
        ("total_adjust_mm", "mm"),
        ("smallest_std_n", "N"),
        ("max_difference_n", "N"),
        ("loss_n", "N"),
        ("std_n", "N"),
        ("max_n", "N"),
        ("min_n", "N"),
        ("margin_n", "N"),
        ("max_adjust_mm", "mm"),
        ("max_supports", "-"),
        ("iterations", "-"),
        ("solve_s", "s"),
        ("solves", "-"),
        ("active_records", "-"),
        ("records", "-"),
        ("build_s", "s"),
        ("elapsed_s", "s"),
    ]));
    let mut report = AsbuiltReport {
        format_version: 1,
        tool_version: TOOL_VERSION.into(),
        command_line: command_line(),
        units: u,
        study: study.name.clone(),
        study_hash,
        survey: o.survey.display().to_string(),
        survey_hash,
        verdict: judged(&v.checks),
        pass: v.pass,
        method: v.method,
        indicators: v.indicators,
        contributions: shares
            .iter()
            .take(TOP)
            .map(|c: &Contribution| Share {
                support: c.support,
                x_m: x[c.support],
                offset_mm: c.offset_m * 1e3,
                share: c.share,
            })
            .collect(),
        plan: plan_report,
        build_s,
        elapsed_s: 0.0,
    };
    report.elapsed_s = t0.elapsed().as_secs_f64();
    super::finite::check("the as-built result", &report)?;
    if let Some(rd) = &rd {
        write_results(
            &rd.work,
            study,
            &sim,
            &survey,
            corrected_force.as_deref(),
            &report,
        )?;
        rd.finish(VERDICT, &[PLAN_CSV, "corrected_force.svg"])?;
    }
    Ok(AsbuiltOutcome {
        report,
        out: o.out.clone(),
    })
}

fn survey_hash(s: &SupportOffsets) -> String {
    let text: String = s.offsets_m.iter().map(|v| format!("{v:e}\n")).collect();
    super::run_dir::fnv_hex(&text)
}

fn plan_and_check(
    sim: &Simulator,
    sur: &AffineSurrogate,
    limits: &SectionLimits,
    survey: &SupportOffsets,
    d: &[f64],
    v: &Verdict,
    settings: &PlanSettings,
) -> Result<(PlanReport, Option<Vec<f64>>), AppError> {
    let nominal = sur.evaluate(&vec![0.0; d.len()]).indicators;
    let margins = Margins::new(limits, settings.margin_n, &nominal);
    let empty = |solver: SolverReport| PlanReport {
        feasible: true,
        why: None,
        smallest_std_n: None,
        adjustments: Vec::new(),
        total_adjust_mm: 0.0,
        margins,
        settings: settings.clone(),
        predicted: None,
        direct: None,
        direct_verdict: BTreeMap::new(),
        max_difference_n: None,
        valid: true,
        solver,
    };
    if v.pass {
        // nothing to correct: a plan is for a failing section
        return Ok((
            empty(SolverReport {
                status: "not run: the section passes".into(),
                iterations: 0,
                solve_s: 0.0,
                solves: 0,
                active_records: 0,
                records: 0,
            }),
            None,
        ));
    }
    let outcome = plan::plan(sur, limits, &margins, d, settings).map_err(|e| match e {
        plan::PlanError::Invalid { .. } => AppError::BadInput(e.to_string()),
        plan::PlanError::Solver { .. } => AppError::Failed(format!("the plan: {e}")),
    })?;
    let p = match outcome {
        PlanOutcome::Infeasible {
            why,
            smallest_std_n,
            solver,
        } => {
            let mut r = empty(solver);
            r.feasible = false;
            r.valid = false;
            r.why = Some(why);
            r.smallest_std_n = smallest_std_n;
            return Ok((r, None));
        }
        PlanOutcome::Planned(p) => p,
    };
    let free = sur.free_indices();
    let x = &sim.rail.section.support_x;
    let corrected_d: Vec<f64> = d.iter().zip(&p.adjust_m).map(|(a, b)| a + b).collect();
    let adjustments: Vec<Adjustment> = free
        .iter()
        .zip(&p.adjust_m)
        .filter(|(_, a)| **a != 0.0)
        .map(|(&s, &a)| Adjustment {
            support: s,
            x_m: x[s],
            measured_mm: survey.offsets_m[s] * 1e3,
            adjust_mm: a * 1e3,
            corrected_mm: (survey.offsets_m[s] + a) * 1e3,
        })
        .collect();
    let predicted = sur.evaluate(&corrected_d).indicators;
    let full = sur.full_offsets(&corrected_d);
    let t = sim.simulate_offsets(&full);
    let direct = sim.indicators_filtered(&t.force, &filtfilt(&sim.filter, &t.force));
    let dv = limits.check(&direct);
    let diff = max_difference(&predicted, &direct);
    let report = PlanReport {
        feasible: true,
        why: None,
        smallest_std_n: None,
        total_adjust_mm: p.total_m * 1e3,
        adjustments,
        margins,
        settings: settings.clone(),
        predicted: Some(predicted),
        direct: Some(direct),
        valid: dv.iter().all(|c| c.pass) && diff <= AGREE_N,
        direct_verdict: judged(&dv),
        max_difference_n: Some(diff),
        solver: p.solver,
    };
    Ok((report, Some(t.force)))
}

/// The corrected offsets of every support [m] (the survey where the plan has no row).
fn corrected_offsets(survey: &SupportOffsets, plan: &PlanReport) -> Vec<f64> {
    let mut c = survey.offsets_m.clone();
    for a in &plan.adjustments {
        c[a.support] = a.corrected_mm * 1e-3;
    }
    c
}

fn write_results(
    dir: &Path,
    study: &Study,
    sim: &Simulator,
    survey: &SupportOffsets,
    corrected_force: Option<&[f64]>,
    r: &AsbuiltReport,
) -> Result<(), AppError> {
    super::write_resolved_study(dir, study, Some(sim))?;
    let x: Vec<f64> = (0..=sim.steps).map(|n| sim.position(n)).collect();
    let limits = SectionLimits::from_study(&study.limits);
    // short labels: the legend is one row (the title says raw or filtered)
    let judged = if limits.filtered {
        "; limits on the filtered force"
    } else {
        ""
    };
    let mut lines: Vec<(String, f64)> = Vec::new();
    if let Some(m) = limits.max_force_n {
        lines.push((format!("max < {m} N"), m));
    }
    if let Some(m) = limits.min_force_n {
        lines.push((format!("min > {m} N"), m));
    }
    // the simulated force along the whole run (the affine prediction is the force only up to
    // the window end plus the settle distance; after it, e.g. at the rail's end, it goes
    // negative where the head leaves the rail)
    let curve = |force: &[f64], name: &str, what: &str| -> Result<(), AppError> {
        let filtered = filtfilt(&sim.filter, force);
        let svg = figures::nominal_force(
            &x,
            force,
            &filtered,
            sim.window,
            &lines,
            &format!("{}: contact force, {what}{judged}", study.name),
        )
        .map_err(AppError::Failed)?;
        let p = dir.join(name);
        write_atomic(&p, svg.as_bytes()).map_err(io_fail(&p))
    };
    let surveyed = sim.simulate_offsets(&survey.offsets_m).force;
    curve(&surveyed, "surveyed_force.svg", "as surveyed")?;
    if let Some(p) = r.plan.as_ref().filter(|p| p.feasible) {
        let c = corrected_offsets(survey, p);
        // the corrected section's direct check (the survey itself when nothing is corrected)
        curve(
            corrected_force.unwrap_or(&surveyed),
            "corrected_force.svg",
            "corrected by the plan",
        )?;
        let mut csv = String::from("support,x_m,measured_mm,adjust_mm,corrected_mm\n");
        for s in 0..c.len() {
            let m = survey.offsets_m[s];
            let _ = writeln!(
                csv,
                "{s},{:.3},{},{},{}",
                sim.rail.section.support_x[s],
                offset_mm(m),
                offset_mm(c[s] - m),
                offset_mm(c[s])
            );
        }
        let path = dir.join(PLAN_CSV);
        write_atomic(&path, csv.as_bytes()).map_err(io_fail(&path))?;
    }
    let json = serde_json::to_string_pretty(r).expect("report serialises");
    let path = dir.join(VERDICT);
    write_atomic(&path, json.as_bytes()).map_err(io_fail(&path))
}

/// The terminal text of a result.
pub fn asbuilt_text(r: &AsbuiltReport) -> String {
    let mut s = String::new();
    let how = match r.method {
        SampleMethod::Surrogate => "exact affine prediction (contact held)",
        SampleMethod::Direct => "direct simulation (the prediction loses contact)",
    };
    let _ = writeln!(s, "as-built verdict of {} ({}), {how}", r.survey, r.study);
    let _ = writeln!(
        s,
        "{:<60} {:>11} {:>11} {:>11}  result",
        "limit", "value [N]", "limit [N]", "margin [N]"
    );
    let order = ["loss", "std", "max", "min"];
    let row = |s: &mut String, j: &Judged| {
        let _ = writeln!(
            s,
            "{:<60} {:>11.3} {:>11.3} {:>11.3}  {}",
            j.describe,
            j.value,
            j.limit,
            j.margin,
            if j.pass { "pass" } else { "FAIL" }
        );
    };
    for k in order {
        if let Some(j) = r.verdict.get(k) {
            row(&mut s, j);
        }
    }
    let failed: Vec<&str> = order
        .iter()
        .copied()
        .filter(|k| r.verdict.get(k).is_some_and(|j| !j.pass))
        .collect();
    if r.pass {
        let _ = writeln!(s, "verdict: PASS (every limit met)");
    } else {
        let _ = writeln!(s, "verdict: FAIL ({})", failed.join(", "));
    }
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

fn plan_text(s: &mut String, p: &PlanReport, limits: &BTreeMap<&'static str, Judged>) {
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
    .filter(|(k, _, _)| limits.contains_key(k))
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
        "{:>8} {:>9} {:>14} {:>12} {:>15}",
        "support", "x [m]", "measured [mm]", "adjust [mm]", "corrected [mm]"
    );
    for a in &p.adjustments {
        let _ = writeln!(
            s,
            "{:>8} {:>9.2} {:>14.2} {:>+12.2} {:>15.2}",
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

/// `ocrtol asbuilt`: judges (and plans), prints the verdict (tables or JSON); exit code 3 when
/// no plan exists, 1 when the direct simulation does not confirm it.
pub fn command(a: &crate::cli::AsbuiltArgs, quiet: bool) -> Result<(), AppError> {
    let s = super::load_study(&a.study)?;
    let opts = AsbuiltOptions {
        survey: a.offsets_mm.clone(),
        plan: a.plan,
        settings: crate::plan::PlanSettings {
            margin_n: a.margin,
            max_adjust_mm: a.max_adjust_mm,
            max_supports: a.max_supports,
        },
        out: a.out.clone(),
        force: a.force,
    };
    let r = asbuilt(&s, &opts)?;
    if a.json {
        super::print_json(&r.report);
    } else if !quiet {
        print!("{}", asbuilt_text(&r.report));
        if let Some(d) = &r.out {
            println!("wrote {}", d.display());
        }
    }
    match &r.report.plan {
        Some(p) if !p.feasible => Err(AppError::NoAnswer(format!(
            "no plan: {}",
            p.why.as_deref().unwrap_or("infeasible")
        ))),
        Some(p) if !p.valid => Err(AppError::Failed(
            "the plan is not confirmed by the direct simulation of the corrected section (see \
             the table above)"
                .into(),
        )),
        _ => Ok(()),
    }
}
