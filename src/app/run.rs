//! The run context every modelling command builds once: the validated study with the command
//! line's overrides, the simulator, the nominal indicators, the study's fingerprints and the
//! taken output folder (locked, with its temporary folder and the resolved study written into
//! it); the affine surrogate borrows the simulator, so it is built from the run
//! ([`Run::surrogate`]) once per command.

use crate::errors::ErrorModel;
use crate::errors::assembly::{AssemblyErrors, Levels};
use std::path::PathBuf;

use super::run_dir::{self, Identity, Keep, RunDir, Want};
use super::{AppError, command_line, default_out, model_hash, write_resolved_study};
use crate::progress::Observe;
use crate::results::resolved::{fnv_hex, resolved_body};
use crate::results::{ResultHeader, Units};
use crate::sim::{Indicators, Simulator, Start};
use crate::study::Study;
use crate::surrogate::AffineSurrogate;
use crate::tolerance::Context;

/// What a command asks of its run folder.
pub(crate) struct RunSpec {
    /// The command (`tolerance`, `montecarlo`, …): names its temporary folder.
    pub command: &'static str,
    /// Its finished result (the file written last).
    pub result: &'static str,
    /// The run in words for the memory check ("this tolerance run").
    pub what: &'static str,
    /// Memory per sample [B] (all copies held at once counted in).
    pub bytes_per_sample: u64,
    /// `--samples`, when given.
    pub samples: Option<usize>,
    /// `--out`, when given (else the study's default folder).
    pub out: Option<PathBuf>,
    /// `--force`.
    pub force: bool,
    /// Keep the temporary folder's content (`--resume`).
    pub resume: bool,
    /// What else must match for a rerun to replace a finished result (e.g. the method).
    pub identity: Identity,
    /// What a failed or interrupted run keeps of its temporary folder (what `--resume`
    /// continues from).
    pub keep: Option<Keep>,
    /// Write the report once the result is in, still holding the folder.
    pub report: bool,
}

/// The identity of a run of the study with hash `study_hash` for `spec`: the study hash, then
/// what `spec` adds.
pub(crate) fn identity(study_hash: &str, spec: &RunSpec) -> Identity {
    let mut identity: Identity = vec![("study_hash", study_hash.into())];
    identity.extend(spec.identity.iter().cloned());
    identity
}

/// The study with `--samples` applied and the memory it needs checked.
pub(crate) fn prepare(study: &Study, spec: &RunSpec) -> Result<Study, AppError> {
    let study = super::with_samples(study, spec.samples)?;
    run_dir::check_memory(
        spec.what,
        run_dir::samples_key(spec.samples),
        study.errors.samples,
        spec.bytes_per_sample,
    )?;
    Ok(study)
}

/// Takes the output folder of `spec` for `study` (whose run starts at `start`, where one
/// model), checking the folder's recorded study before any work ([`run_dir::take`]). Returns
/// the folder and the study hash; the caller writes the resolved study into its temporary
/// folder.
pub(crate) fn take_folder(
    study: &Study,
    start: Option<Start>,
    spec: &RunSpec,
) -> Result<(RunDir, String), AppError> {
    let dir = spec.out.clone().unwrap_or_else(|| default_out(study));
    let body = resolved_body(study, start);
    let hash = fnv_hex(&body);
    let rd = run_dir::take(
        &dir,
        Want {
            command: spec.command,
            json: spec.result,
            study: Some(&body),
            identity: &identity(&hash, spec),
            force: spec.force,
            resume: spec.resume,
            keep: spec.keep.clone(),
            report: spec.report,
        },
    )?;
    Ok((rd, hash))
}

/// The study's stiffness and position errors on `section` (None when it has none at a level
/// above 0), refused with the key named where the section cannot take them or the limits
/// judge filtered indicators (the multi-fidelity method judges the raw force).
pub(crate) fn assembly_errors(
    study: &Study,
    section: &crate::model::Section,
) -> Result<Option<AssemblyErrors>, AppError> {
    if !study.errors.has_assembly_errors() {
        return Ok(None);
    }
    if study.limits.indicators == crate::study::JudgedIndicators::Filtered {
        return Err(AppError::BadInput(
            "limits.indicators = \"filtered\": with stiffness or position errors the limits \
             judge the raw force (the multi-fidelity method has no filtered indicators): use \
             \"raw\""
                .into(),
        ));
    }
    let a = AssemblyErrors::new(&study.errors, section).map_err(crate::sim::SimError::from)?;
    for (key, levels) in table_levels(study) {
        a.check_levels(levels)
            .map_err(|e| AppError::BadInput(format!("{key}: {e}")))?;
    }
    Ok(Some(a))
}

/// The levels of the table rows that the study lists explicitly (the default levels that a
/// section cannot take are left out of the table instead).
fn table_levels(study: &Study) -> Vec<(&'static str, Levels)> {
    let base = Levels::of(&study.errors);
    let mut out = Vec::new();
    for (key, p, is_support) in [
        (
            "errors.support_position.levels_mm",
            &study.errors.support_position,
            true,
        ),
        (
            "errors.flange_position.levels_mm",
            &study.errors.flange_position,
            false,
        ),
    ] {
        for l in p.iter().flat_map(|p| p.levels_mm.iter().flatten()) {
            let lv = if is_support {
                Levels {
                    support_sigma: l * 1e-3,
                    ..base
                }
            } else {
                Levels {
                    flange_sigma: l * 1e-3,
                    ..base
                }
            };
            out.push((key, lv));
        }
    }
    out
}

/// One section's run: everything a modelling command needs, built once.
pub(crate) struct Run {
    /// The validated study with the overrides applied.
    pub study: Study,
    /// Its simulator.
    pub sim: Simulator,
    /// The error model on its section (δ = σ·A·z).
    pub model: ErrorModel,
    /// The errors that change the system matrices (stiffness, positions), when the study has
    /// any at a level > 0.
    pub assembly: Option<AssemblyErrors>,
    /// Window indicators of the nominal section.
    pub nominal: Indicators,
    /// Fingerprint of the resolved study.
    pub study_hash: String,
    /// Fingerprint of its physics.
    pub model_hash: String,
    /// The taken output folder.
    pub folder: RunDir,
}

impl Run {
    /// Builds the run of `study` for `spec`, reporting the phase "model".
    pub(crate) fn new(study: &Study, spec: &RunSpec, obs: &dyn Observe) -> Result<Run, AppError> {
        let study = prepare(study, spec)?;
        // the error model on the section, before the folder is taken: a class that does not fit
        // the section is refused with nothing written
        let section =
            crate::model::Section::new(&study.section).map_err(crate::sim::SimError::from)?;
        let model = ErrorModel::new(&study.errors, &section).map_err(crate::sim::SimError::from)?;
        let assembly = assembly_errors(&study, &section)?;
        let start = crate::sim::start(&study.model())?;
        let (folder, study_hash) = take_folder(&study, Some(start), spec)?;
        obs.start("model", 0);
        let sim = Simulator::new(&study.model())?;
        debug_assert_eq!(sim.start(), start);
        if !spec.resume {
            write_resolved_study(&folder.work, &study, Some(&sim))?;
        }
        let nominal = sim.indicators(&sim.simulate_offsets(&vec![0.0; sim.supports()]).force);
        obs.finish();
        Ok(Run {
            model_hash: model_hash(&study, &sim),
            study,
            sim,
            model,
            assembly,
            nominal,
            study_hash,
            folder,
        })
    }

    /// The exact affine map of the run's section, reporting the phase "surrogate".
    pub(crate) fn surrogate(&self, obs: &dyn Observe) -> AffineSurrogate<'_> {
        obs.start("surrogate", 0);
        let s = AffineSurrogate::build(&self.sim);
        obs.finish();
        s
    }

    /// What the tolerance engine works on, with the run's surrogate `sur`.
    pub(crate) fn context<'a>(&'a self, sur: &'a AffineSurrogate<'a>) -> Context<'a> {
        Context {
            surrogate: sur,
            nominal: &self.nominal,
            model: &self.model,
            limits: &self.study.limits,
        }
    }

    /// The header of this run's result file, with `units`.
    pub(crate) fn header(&self, units: Units) -> ResultHeader {
        header(&self.study, &self.study_hash, Some(&self.model_hash), units)
    }

    /// The output folder (where the results end up).
    pub(crate) fn dir(&self) -> PathBuf {
        self.folder.dir.clone()
    }
}

/// The layout version of the result files: 2 since issue 21 (`sigma_ref_mm` and the std fits
/// per mm in tolerance.json, the verdict in indicators.json, the CSV columns and formats of
/// `results::csv_format`); 1 before.
pub(crate) const FORMAT_VERSION: u32 = 2;

/// A result header of `study`.
pub(crate) fn header(
    study: &Study,
    study_hash: &str,
    model_hash: Option<&str>,
    units: Units,
) -> ResultHeader {
    ResultHeader {
        format_version: FORMAT_VERSION,
        model_hash: model_hash.map(str::to_string),
        study_hash: study_hash.into(),
        study: study.name.clone(),
        tool_version: super::TOOL_VERSION.into(),
        command_line: command_line(),
        units,
    }
}
