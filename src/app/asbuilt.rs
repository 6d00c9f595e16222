//! `ocrtol asbuilt`: the verdict of a surveyed section and, with `--plan`, the fewest support
//! corrections that make it pass, checked by direct simulation of the corrected section.
//! Results (with `--out DIR`): plan.csv, surveyed_force.svg, corrected_force.svg,
//! study.resolved.toml, verdict.json (last).

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use super::read_offsets_file;
use super::run::{RunSpec, take_folder};
use super::{AppError, io_fail, offset_mm};
use crate::plan::{
    self, AGREE_N, Contribution, Margins, PlanOutcome, PlanSettings, SectionLimits, SolverReport,
    Verdict,
};
use crate::report::figures;
use crate::report::files::write_atomic;
use crate::report::text::asbuilt::asbuilt_text;
use crate::results::asbuilt::*;
use crate::results::csv_format::{count, length_m};
use crate::sim::filter::filtfilt;
use crate::sim::{Indicators, Simulator};
use crate::study::Study;
use crate::study::offsets::SupportOffsets;
use crate::surrogate::AffineSurrogate;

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
            let spec = RunSpec {
                command: "asbuilt",
                result: VERDICT,
                what: "this as-built check",
                bytes_per_sample: 0,
                samples: None,
                out: Some(dir.clone()),
                force: o.force,
                resume: false,
                identity: vec![("survey_hash", survey_hash.clone().into())],
                keep: None,
                report: false,
            };
            let (rd, _) = take_folder(study, Some(sim.start()), &spec)?;
            super::write_resolved_study(&rd.work, study, Some(&sim))?;
            Some(rd)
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
    let mut report = AsbuiltReport {
        header: super::run::header(
            study,
            &study_hash,
            Some(&super::model_hash(study, &sim)),
            asbuilt_units(),
        ),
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
    crate::results::resolved::fnv_hex(&text)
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
                "{},{},{},{},{}",
                count(s),
                length_m(sim.rail.section.support_x[s]),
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

/// `ocrtol asbuilt`: judges (and plans), prints the verdict (tables or JSON); exit code 3 when
/// no plan exists, 1 when the direct simulation does not confirm it.
pub fn command(a: &crate::cli::AsbuiltArgs, quiet: bool) -> Result<(), AppError> {
    let s = super::load_study_warned(&a.study)?;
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
        Some(p) if !p.feasible => Err(AppError::NoPlan(
            p.why.as_deref().unwrap_or("infeasible").into(),
        )),
        Some(p) if !p.valid => Err(AppError::Failed(
            "the plan is not confirmed by the direct simulation of the corrected section (see \
             the table above)"
                .into(),
        )),
        _ => Ok(()),
    }
}
