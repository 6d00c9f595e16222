//! `ocrtol montecarlo` with stiffness or position errors: the multi-fidelity Monte Carlo of every
//! σ of the study (`tolerance::multifidelity::mf_montecarlo`), or every sample simulated
//! directly; writes multifidelity.json and the section files. No report page yet.

use std::time::Instant;

use super::bars::Bars;
use super::montecarlo::{McOptions, check_options};
use super::run::{Run, RunSpec};
use super::{AppError, write_json};
use crate::cli::{McMethod, MontecarloArgs};
use crate::results::montecarlo_mf::{MF_RESULT, McMfFile, mf_units};
use crate::study::Study;
use crate::surrogate::Method;
use crate::tolerance::multifidelity::{MfRun, mf_montecarlo};

/// Refuses what the multi-fidelity Monte Carlo does not take, naming the option.
fn refuse(a: &MontecarloArgs) -> Result<bool, AppError> {
    let no = |what: &str| {
        Err(AppError::BadInput(format!(
            "{what}: not built for stiffness or position errors (the multi-fidelity Monte Carlo \
             runs every σ in one go and writes multifidelity.json)"
        )))
    };
    if a.resume {
        return no("--resume");
    }
    if a.rare_events {
        return no("--rare-events");
    }
    if a.inputs {
        return no("--inputs");
    }
    match a.method {
        Some(McMethod::Surrogate) => Err(AppError::BadInput(
            "--method surrogate: the study has stiffness or position errors, which change the \
             system matrices, so the affine map is not the simulation: use --method \
             multifidelity (their default) or --method direct"
                .into(),
        )),
        Some(McMethod::Direct) => Ok(true),
        None | Some(McMethod::Multifidelity) => Ok(false),
    }
}

/// Runs it and prints the answer.
pub(crate) fn command(a: &MontecarloArgs, study: &Study, quiet: bool) -> Result<(), AppError> {
    let t0 = Instant::now();
    let direct_only = refuse(a)?;
    let o = McOptions {
        samples: a.samples,
        sigma_mm: a.sigma_mm.clone(),
        method: Method::Direct,
        out: a.run.out.clone(),
        progress: !a.run.json && !quiet,
        report: false,
        inputs: false,
        force: a.run.force,
        resume: false,
        rare_events: None,
    };
    let study = check_options(study, &o)?;
    let bars = Bars::new(o.progress);
    let method = if direct_only {
        "direct"
    } else {
        "multifidelity"
    };
    let spec = RunSpec {
        command: "montecarlo",
        result: MF_RESULT,
        what: "this multi-fidelity Monte Carlo",
        bytes_per_sample: 400,
        samples: None,
        out: o.out.clone(),
        force: o.force,
        resume: false,
        keep: None,
        report: false,
        identity: vec![("method", method.into())],
    };
    let run = Run::new(&study, &spec, &bars)?;
    let sur = run.surrogate(&bars);
    let ctx = run.context(&sur);
    let errors = run
        .assembly
        .as_ref()
        .expect("the study has assembly errors");
    let m = study.errors.multifidelity_or_default();
    let sigmas: Vec<f64> = study.errors.sigma_mm.iter().map(|s| s * 1e-3).collect();
    let settings = MfRun {
        direct_min: m.direct_min,
        direct_max: m.direct_max,
        table: false,
        direct_only,
    };
    let body = mf_montecarlo(&ctx, errors, &sigmas, settings, &bars)?;
    let file = McMfFile {
        header: run.header(mf_units()),
        body,
        elapsed_s: t0.elapsed().as_secs_f64(),
        phases_s: bars.phases(),
    };
    let work = &run.folder.work;
    super::section_files::write_section_files(work, &run.sim, &sur)?;
    write_json(&work.join(MF_RESULT), &file)?;
    run.folder.finish(MF_RESULT, &[])?;
    if a.run.json {
        super::print_json(&file);
    } else if !quiet {
        print!("{}", crate::report::text::montecarlo::mf_table(&file));
        println!("wrote {}", run.dir().display());
        if !a.run.no_report {
            println!(
                "(no report page for the multi-fidelity Monte Carlo yet: `ocrtol tolerance` on \
                 the study reports the evidence)"
            );
        }
    }
    Ok(())
}
