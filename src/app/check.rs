//! `ocrtol check`: validates a study without running it (the model is built, nothing is
//! simulated) and estimates the run time of each command.

use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

use crate::layout;
use crate::sim::{Simulator, Solver};
use crate::study::Study;

use super::AppError;

/// The measured figures the estimates scale (docs/performance.md, this 2-core machine, quiet).
mod measured {
    /// Time steps of the paper case the figures below were measured on.
    pub const STEPS: f64 = 19_551.0;
    /// Supports of the paper case (the surrogate runs one lane per free support).
    pub const SUPPORTS: f64 = 50.0;
    /// One simulation's time loop + indicators [s] (`cargo bench -p ocrtol-benches --bench simulate`).
    pub const TIME_LOOP_S: f64 = 0.0338;
    /// Surrogate build of the paper case [s] (`montecarlo` bench, one 49-lane run).
    pub const SURROGATE_S: f64 = 0.6;
    /// Monte Carlo through the surrogate per sample and σ, 2 threads [s] (3.5 s for 4 × 10 000
    /// samples, surrogate build included, with the direct fallbacks at σ = 10 mm).
    pub const MC_SAMPLE_S: f64 = 0.065e-3;
    /// `tolerance` per sample: exact thresholds, direct resolution and the confirmation Monte
    /// Carlo (4.7 s for 10 000 samples, model and surrogate included) [s].
    pub const TOL_SAMPLE_S: f64 = 0.40e-3;
    /// `spans`, one layout of the table [s] of wall time, layouts two at a time: fixed part
    /// and per sample (47.4 s for the 12 distinct layouts of studies/span-whatif.toml at 10 000
    /// samples, 3.9 s per layout).
    pub const LAYOUT_S: (f64, f64) = (0.4, 0.35e-3);
    /// `spans`, one refinement evaluation [s] of wall time, one at a time (each its own
    /// threshold phase on both cores; about 7 s at 10 000 samples near 8 m).
    pub const EVALUATION_S: (f64, f64) = (0.8, 0.62e-3);
    /// `asbuilt --plan` beyond the model build: surrogate, verdict, the SOCP (30 ms) and the
    /// direct check of the corrected section (`cargo bench -p ocrtol-benches --bench asbuilt`: 0.91 s in all with
    /// the builds) [s].
    pub const ASBUILT_PLAN_S: f64 = 0.1;
}

/// What `check` found: the derived values and the estimates.
#[derive(Debug, Clone)]
pub struct CheckReport {
    /// The study with every default and the derived start, run-in and window written out.
    pub resolved: Study,
    /// Supports (counted from 0 in messages).
    pub supports: usize,
    /// Flanges of the section.
    pub flanges: usize,
    /// Plausibility warnings ([`Study::warnings`]).
    pub warnings: Vec<String>,
    /// Section length [m].
    pub section_m: f64,
    /// Start of the contact point [m].
    pub x_start_m: f64,
    /// Run-in before which a loss does not count for `loss_any` [m].
    pub run_in_m: f64,
    /// Window [m].
    pub window_m: (f64, f64),
    /// Time steps of one simulation.
    pub steps: usize,
    /// Records in the window.
    pub window_records: usize,
    /// Modal solver: (modes kept, cut-off [Hz], highest kept eigenfrequency [Hz]).
    pub modes: Option<(usize, f64, f64)>,
    /// Layouts of `[spans]` and refinement evaluations at most (None without `[spans]`).
    pub layouts: Option<(usize, usize)>,
    /// Wall time of the model build [s] (measured now).
    pub build_s: f64,
    /// Wall time of checking the layouts of `[spans]` and building their models [s] (None
    /// without `[spans]`).
    pub layouts_s: Option<f64>,
    /// Estimated wall time per command [s]: (command, seconds, what it covers).
    pub estimates: Vec<(&'static str, f64, String)>,
}

/// Validates `study` (read from `path`), builds its model and estimates each command's time.
pub fn check(study: &Study) -> Result<CheckReport, AppError> {
    // the layouts first: their keys are checked before any model is built, then every
    // distinct layout's model is built as `spans` builds it
    let t_layouts = Instant::now();
    let layouts = match &study.spans {
        Some(s) => Some((
            layout::check(study)?,
            s.optimise.as_ref().map_or(0, |o| o.max_evaluations),
            chart_searches(study, s),
        )),
        None => None,
    };
    let layouts_s = layouts.map(|_| t_layouts.elapsed().as_secs_f64());
    let t0 = Instant::now();
    let sim = Simulator::new(&study.model())?;
    // the classes resolved on the section: an empty class or an allocation without two classes
    // is refused here, as in every run
    crate::errors::ErrorModel::new(&study.errors, &sim.rail.section)
        .map_err(crate::sim::SimError::from)?;
    // stiffness and position errors against the section and the limits, as every run refuses them
    super::run::assembly_errors(study, &sim.rail.section)?;
    let build_s = t0.elapsed().as_secs_f64();
    let mut resolved = study.clone();
    resolved.run.x_start_m = Some(sim.x_start);
    resolved.run.run_in_m = Some(sim.run_in);
    let modes = match (sim.modes(), sim.highest_mode_hz()) {
        (Some(m), Some(f)) if study.run.solver == Solver::Modal => {
            Some((m, study.run.modal_cutoff_hz, f))
        }
        _ => None,
    };
    let steps_scale = sim.steps as f64 / measured::STEPS;
    let lanes_scale = steps_scale * sim.supports() as f64 / measured::SUPPORTS;
    let n = study.errors.samples as f64;
    let sigmas = study.errors.sigma_mm.len();
    let mut estimates = vec![
        (
            "simulate",
            build_s + measured::TIME_LOOP_S * steps_scale,
            "one section".to_string(),
        ),
        (
            "montecarlo",
            build_s
                + measured::SURROGATE_S * lanes_scale
                + measured::MC_SAMPLE_S * steps_scale * n * sigmas as f64,
            format!("{sigmas} σ × {} samples, surrogate", study.errors.samples),
        ),
        (
            "tolerance",
            build_s
                + measured::SURROGATE_S * lanes_scale
                + measured::TOL_SAMPLE_S * steps_scale * n,
            format!("{} samples + the confirmation at σ*", study.errors.samples),
        ),
        (
            "asbuilt",
            build_s
                + measured::SURROGATE_S * lanes_scale
                + measured::ASBUILT_PLAN_S
                + measured::TIME_LOOP_S * steps_scale,
            "verdict and plan of one surveyed section, with its direct check".to_string(),
        ),
    ];
    if let Some((k, evals, searches)) = layouts {
        let (a, b) = measured::LAYOUT_S;
        let (c, d) = measured::EVALUATION_S;
        let roots = searches * layout::chart::TYPICAL_EVALUATIONS;
        estimates.push((
            "spans",
            k as f64 * (a + b * n) * steps_scale
                + (evals + roots) as f64 * (c + d * n) * steps_scale,
            format!(
                "{k} layouts × {} samples + up to {evals} refinement evaluations{}",
                study.errors.samples,
                if searches == 0 {
                    String::new()
                } else {
                    format!(
                        " + about {roots} design-chart evaluations ({})",
                        if searches == 1 {
                            "1 root search".to_string()
                        } else {
                            format!("{searches} root searches")
                        }
                    )
                }
            ),
        ));
    }
    Ok(CheckReport {
        resolved,
        supports: sim.supports(),
        flanges: sim.rail.section.flange_x.len(),
        warnings: study.warnings(),
        section_m: sim.rail.section.length(),
        x_start_m: sim.x_start,
        run_in_m: sim.run_in,
        window_m: sim.window,
        steps: sim.steps,
        window_records: sim.window_steps.len(),
        modes,
        layouts: layouts.map(|(k, e, _)| (k, e)),
        build_s,
        layouts_s,
        estimates,
    })
}

/// Root searches the design chart may run (0 without `achievable_sigma_mm`).
fn chart_searches(study: &Study, s: &crate::study::spans::SpansSettings) -> usize {
    let x = s.achievable_sigma().len();
    if x == 0 {
        return 0;
    }
    layout::cases(study, s).map_or(0, |c| layout::chart::possible_searches(&c, x))
}

/// The text `ocrtol check` prints: the derived values and estimates as `#` comments, then the
/// resolved study, so the whole output is a study file.
pub fn check_text(path: &Path, r: &CheckReport) -> String {
    let s = &r.resolved;
    let mut t = String::new();
    let _ = writeln!(
        t,
        "# {}: study {} is valid (model built in {:.2} s; nothing run)",
        path.display(),
        s.name,
        r.build_s
    );
    let _ = writeln!(
        t,
        "# section {:.3} m, {} supports (counted from 0: 0–{}), {} flanges",
        r.section_m,
        r.supports,
        r.supports - 1,
        r.flanges
    );
    let _ = writeln!(
        t,
        "# start x_start_m = {:.3} m, run_in_m = {:.3} m; window start_m = {:.3} m, end_m = {:.3} m ({} records)",
        r.x_start_m, r.run_in_m, r.window_m.0, r.window_m.1, r.window_records
    );
    let _ = writeln!(
        t,
        "# {} time steps of {} ms at {} km/h",
        r.steps, s.run.dt_ms, s.run.speed_kmh
    );
    match r.modes {
        Some((m, cut, top)) => {
            let _ = writeln!(
                t,
                "# modal solver: {m} rail modes below the {cut} Hz cut-off (highest kept {top:.1} Hz)"
            );
        }
        None => {
            let _ = writeln!(t, "# banded solver (no modal basis)");
        }
    }
    if let Some((k, evals)) = r.layouts {
        let _ = writeln!(
            t,
            "# [spans]: {k} layouts (every distinct layout's model built in {:.2} s, nothing \
             run), up to {evals} refinement evaluations (their layouts lie between grid points \
             and are built only by the run)",
            r.layouts_s.unwrap_or(0.0)
        );
    }
    let _ = writeln!(
        t,
        "# estimated wall time (an estimate: docs/performance.md figures of a quiet 2-core machine scaled by \
         steps, supports and samples; load and cores change it by 2× and more):"
    );
    for (cmd, secs, what) in &r.estimates {
        let _ = writeln!(t, "#   {cmd:<11} ~{}  ({what})", human(*secs));
    }
    let _ = writeln!(
        t,
        "# resolved study (every default written out, x_start_m and run_in_m derived):"
    );
    t.push_str(&s.to_toml());
    t
}

fn human(s: f64) -> String {
    if s < 1.0 {
        format!("{:.2} s", s)
    } else if s < 120.0 {
        format!("{:.0} s", s.max(1.0))
    } else {
        format!("{:.0} min", s / 60.0)
    }
}

/// `ocrtol check`: validates the study and prints what it resolves to; its plausibility
/// warnings go to stderr, with `--quiet` too.
pub fn command(study: &Path, quiet: bool) -> Result<(), AppError> {
    let s = super::load_study(study)?;
    let r = check(&s)?;
    for w in &r.warnings {
        eprintln!("warning: {}: {w}", study.display());
    }
    if !quiet {
        print!("{}", check_text(study, &r));
    }
    Ok(())
}
