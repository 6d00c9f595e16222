//! `ocrtol montecarlo`: every σ of the study with N samples each, results in a folder.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use super::bars::Bars;
use super::run::{Run, RunSpec, identity};
use super::run_dir::{Identity, Keep};
use super::section_files::{write_examples, write_section_files};
use super::{AppError, remove_stale, write_resolved_study};
use crate::progress::{Observe, Silent};
use crate::report::files::write_atomic;
use crate::report::text::montecarlo::summary_table;
use crate::results::montecarlo::*;
use crate::study::Study;
use crate::surrogate::montecarlo::{CaseSummary, summarize};
use crate::surrogate::rare::StudyEvents;
use crate::surrogate::{AffineSurrogate, CaseResult, Method, run_case};

/// Options of the command line that override the study.
#[derive(Debug, Clone)]
pub struct McOptions {
    /// Samples per σ.
    pub samples: Option<usize>,
    /// σ values [mm].
    pub sigma_mm: Option<Vec<f64>>,
    /// Surrogate or direct.
    pub method: Method,
    /// Output folder.
    pub out: Option<PathBuf>,
    /// Show a progress bar on stderr.
    pub progress: bool,
    /// Write the report once the result is in (not `--no-report`).
    pub report: bool,
    /// Also write inputs.csv (the offsets of every sample).
    pub inputs: bool,
    /// Replace the finished result of a different study; start afresh when `resume` cannot
    /// continue.
    pub force: bool,
    /// Continue an interrupted run of the same resolved study from its finished σ cases.
    pub resume: bool,
    /// Importance-sampling draws per σ of the rare-event estimates (None: none).
    pub rare_events: Option<usize>,
}

pub(crate) fn check_options(study: &Study, o: &McOptions) -> Result<Study, AppError> {
    let mut s = super::with_samples(study, o.samples)?;
    if let Some(list) = &o.sigma_mm {
        for &v in list {
            // The same range as `errors.sigma_mm` (src/study/errors.rs), checked here so the
            // error names the option, not the study file.
            if !(v.is_finite() && (0.0..=1000.0).contains(&v)) {
                return Err(AppError::BadInput(format!(
                    "--sigma-mm = {} mm: every σ must be a finite number in [0, 1000] mm",
                    crate::units::short(v)
                )));
            }
        }
        if list.is_empty() {
            return Err(AppError::BadInput("--sigma-mm: give at least one σ".into()));
        }
        s.errors.sigma_mm = list.clone();
    }
    s.validate()?;
    if o.rare_events.is_some() && s.errors.distribution != crate::study::Distribution::Normal {
        return Err(AppError::BadInput(format!(
            "--rare-events: rare-event estimation needs normal support errors (errors.distribution \
             = \"normal\"), the study has {:?}: the importance sampling is exact only for the \
             normal model",
            serde_json::to_value(s.errors.distribution)
                .ok()
                .and_then(|v| v.as_str().map(str::to_string))
                .unwrap_or_default()
        )));
    }
    if o.rare_events == Some(0) {
        return Err(AppError::BadInput(
            "--is-samples = 0: need at least 1 importance-sampling draw".into(),
        ));
    }
    Ok(s)
}

/// Memory a Monte Carlo takes per sample [bytes], measured (docs/performance.md): one σ case is
/// held at a time (its per-sample indicators, twice while the list grows, and the summary's
/// copies); rows are streamed to the files.
pub const MC_BYTES_PER_SAMPLE: u64 = 300;

/// Everything every sample of a case must hold: finite numbers (exit code 1 otherwise).
fn check_case(case: &CaseResult) -> Result<(), AppError> {
    for (i, r) in case.samples.iter().enumerate() {
        if let Some((field, v)) = super::finite::first_non_finite(&r.indicators) {
            return Err(AppError::Failed(format!(
                "σ = {} mm, sample {i}: the window indicator {field} is {v}, not a finite number \
                 (the simulation diverged); nothing was written",
                case.sigma_mm
            )));
        }
    }
    Ok(())
}

/// What the temporary folder `work` of a run of `total` σ cases keeps for `--resume`, in words
/// ("3 of 4 σ cases"); None when it keeps no finished case.
fn kept_cases(work: &Path, total: usize) -> Option<String> {
    let k = read_progress(work).ok()?.cases.len();
    (k > 0).then(|| format!("{k} of {total} σ case{}", if total == 1 { "" } else { "s" }))
}

/// The progress file of an interrupted run in `work`, or why it cannot be read.
fn read_progress(work: &Path) -> Result<McProgress, String> {
    let p = work.join(PROGRESS);
    let bytes = std::fs::read(&p).map_err(|_| {
        format!(
            "there is no interrupted montecarlo run to resume ({} is missing)",
            p.display()
        )
    })?;
    serde_json::from_slice(&bytes).map_err(|e| format!("{} cannot be read ({e})", p.display()))
}

/// The finished cases of an interrupted run in `work` that `--resume` can continue: the
/// progress file when it belongs to `identity`, else why not.
fn resumable(work: &Path, identity: &Identity) -> Result<McProgress, String> {
    let prog = read_progress(work)?;
    let v = serde_json::to_value(&prog).map_err(|e| e.to_string())?;
    if let Some(d) = super::run_dir::differs(&v, identity) {
        return Err(format!(
            "the interrupted run in {} is of a different resolved study or method ({d})",
            work.display()
        ));
    }
    Ok(prog)
}

/// Rebuilds the finished cases of `prog` from the files in `work` (cut back to what the
/// progress file counts): their summaries, exactly as the run computed them.
fn restore(
    work: &Path,
    prog: &McProgress,
    model: &crate::errors::ErrorModel,
    n: usize,
    nominal_std: f64,
) -> Result<Vec<CaseSummary>, String> {
    let (sb, eb) = prog
        .cases
        .last()
        .map_or((None, 0), |c| (Some(c.samples_bytes), c.exact_bytes));
    let cut = |name: &str, len: u64| -> Result<(), String> {
        let f = crate::report::files::open_append(&work.join(name))
            .map_err(|e| format!("{name}: {e}"))?;
        if f.metadata().map_err(|e| e.to_string())?.len() < len {
            return Err(format!("{name} is shorter than its progress file says"));
        }
        f.set_len(len).map_err(|e| format!("{name}: {e}"))
    };
    if let Some(sb) = sb {
        cut(SAMPLES_RUNNING, sb)?;
    }
    cut(EXACT_RUNNING, eb)?;
    let text = std::fs::read_to_string(work.join(EXACT_RUNNING)).map_err(|e| e.to_string())?;
    let mut lines = text.lines();
    let errors = model.settings();
    let largest_std = model.largest_std();
    let mut out = Vec::new();
    for (k, c) in prog.cases.iter().enumerate() {
        if errors.sigma_mm.get(k) != Some(&c.sigma_mm) {
            return Err(format!(
                "case {k} is not σ = {} mm of the study",
                c.sigma_mm
            ));
        }
        let samples = (0..n)
            .map(|_| lines.next().and_then(parse_exact_row))
            .collect::<Option<Vec<_>>>()
            .ok_or_else(|| format!("{EXACT_RUNNING} holds too few or bad rows"))?;
        let case = CaseResult {
            sigma_mm: c.sigma_mm,
            offset_std_mm: c.sigma_mm * largest_std,
            samples,
            elapsed_s: c.elapsed_s,
        };
        out.push(summarize(&case, nominal_std));
    }
    Ok(out)
}

/// Runs the Monte Carlo; writes study.resolved.toml, samples.csv and summary.json (last) to
/// the output folder. The run works in `DIR/.partial-montecarlo/` and moves its files in only
/// at the end, so an earlier result stays intact when it fails or is killed; it refuses
/// (exit 2) to replace the finished result of a different resolved study unless `force`.
/// While it goes, the finished cases are in the temporary folder's samples.in-progress.csv and
/// summary.in-progress.json (`complete: false`), from which `resume` continues.
/// A run that fails (exit code 1 or 3) after finishing σ cases keeps them in the temporary
/// folder and says that `--resume` continues it; otherwise the temporary folder is removed.
pub fn montecarlo(study: &Study, o: &McOptions) -> Result<(McSummary, PathBuf), AppError> {
    let mut taken = None;
    run(study, o, &mut taken).map_err(|e| match (&e, taken) {
        (_, Some((work, identity))) if e.exit_code() != 2 => match resumable(&work, &identity) {
            Ok(p) if !p.cases.is_empty() => {
                let note = format!(
                    "The {} finished σ case{} of this run {} kept in {}: rerun the same \
                         command with --resume to continue from {}",
                    p.cases.len(),
                    if p.cases.len() == 1 { "" } else { "s" },
                    if p.cases.len() == 1 { "is" } else { "are" },
                    work.display(),
                    if p.cases.len() == 1 { "it" } else { "them" },
                );
                AppError::Resumable {
                    source: Box::new(e),
                    note,
                }
            }
            _ => e,
        },
        _ => e,
    })
}

/// [`montecarlo`]; sets `taken` to the temporary folder and the run's identity once it has
/// taken the output folder.
fn run(
    study: &Study,
    o: &McOptions,
    taken: &mut Option<(PathBuf, Identity)>,
) -> Result<(McSummary, PathBuf), AppError> {
    let t0 = Instant::now();
    let study = check_options(study, o)?;
    let bars = Bars::new(o.progress);
    let cases = study.errors.sigma_mm.len();
    let spec = RunSpec {
        command: "montecarlo",
        result: SUMMARY,
        what: "this Monte Carlo",
        bytes_per_sample: MC_BYTES_PER_SAMPLE,
        samples: o.samples,
        out: o.out.clone(),
        force: o.force,
        resume: o.resume,
        identity: vec![(
            "method",
            serde_json::to_value(o.method).expect("method serialises"),
        )],
        // a failed or interrupted run keeps its finished cases (the progress file) for --resume
        keep: Some(Keep {
            file: PROGRESS,
            describe: std::sync::Arc::new(move |w: &Path| kept_cases(w, cases)),
        }),
        report: o.report,
    };
    let run = Run::new(&study, &spec, &Silent)?;
    let work = run.folder.work.clone();
    let id = identity(&run.study_hash, &spec);
    *taken = Some((work.clone(), id.clone()));
    let resume = resume_point(o, &work, &id)?;
    super::finite::check("the nominal indicators", &run.nominal)?;
    let sur = run.surrogate(&Silent);
    let mut summary = McSummary {
        header: run.header(summary_units()),
        distribution: run.study.errors.distribution,
        truncation_sigmas: run.study.errors.truncation_sigmas,
        seed: run.study.errors.seed,
        method: o.method,
        complete: false,
        nominal: run.nominal,
        surrogate: SurrogateInfo {
            free_supports: sur.free_supports(),
            build_s: sur.build_s,
            modes: run.sim.modes(),
        },
        cases: Vec::new(),
        elapsed_s: 0.0,
    };
    let mut prog = restore_or_reset(&run, o, resume, &id, &mut summary)?;
    write_resolved_study(&work, &run.study, Some(&run.sim))?;
    let ctx = Cases {
        run: &run,
        sur: &sur,
        o,
        bars: &bars,
        t0,
    };
    ctx.run_cases(&mut summary, &mut prog)?;
    if let Some(n_is) = o.rare_events {
        ctx.rare_events(n_is, &mut summary);
    }
    summary.complete = true;
    summary.elapsed_s = t0.elapsed().as_secs_f64();
    super::finite::check(SUMMARY, &summary)?;
    ctx.finish(&summary)?;
    Ok((summary, run.dir()))
}

/// With `--resume`, the record of the interrupted run to continue (None: start afresh, with
/// `--force` when it cannot be continued).
fn resume_point(o: &McOptions, work: &Path, id: &Identity) -> Result<Option<McProgress>, AppError> {
    if !o.resume {
        return Ok(None);
    }
    match resumable(work, id) {
        Ok(p) => Ok(Some(p)),
        Err(why) if o.force => {
            if o.progress {
                eprintln!("--resume: {why}; starting afresh (--force)");
            }
            Ok(None)
        }
        Err(why) => Err(AppError::BadInput(format!(
            "--resume: {why}. Run without --resume, or add --force to start afresh"
        ))),
    }
}

/// The finished cases of `resume` restored into `summary`, or an emptied temporary folder
/// and a fresh record.
fn restore_or_reset(
    run: &Run,
    o: &McOptions,
    resume: Option<McProgress>,
    id: &Identity,
    summary: &mut McSummary,
) -> Result<McProgress, AppError> {
    let work = &run.folder.work;
    let fresh = || McProgress {
        study_hash: run.study_hash.clone(),
        method: id[1].1.clone(),
        cases: Vec::new(),
    };
    let Some(p) = resume else {
        super::run_dir::reset(work)?;
        return Ok(fresh());
    };
    let n = run.study.errors.samples;
    match restore(work, &p, &run.model, n, run.nominal.std) {
        Ok(cases) => {
            eprintln!(
                "--resume: {} of {} σ case{} kept from {}; running the rest",
                cases.len(),
                run.study.errors.sigma_mm.len(),
                if run.study.errors.sigma_mm.len() == 1 {
                    ""
                } else {
                    "s"
                },
                work.display()
            );
            summary.cases = cases;
            Ok(p)
        }
        Err(why) if o.force => {
            if o.progress {
                eprintln!("--resume: {why}; starting afresh (--force)");
            }
            super::run_dir::reset(work)?;
            Ok(fresh())
        }
        Err(why) => Err(AppError::BadInput(format!(
            "--resume: the interrupted run in {} cannot be continued: {why}. Add --force to \
             start afresh",
            work.display()
        ))),
    }
}

/// What the σ cases of one run share.
struct Cases<'a> {
    run: &'a Run,
    sur: &'a AffineSurrogate<'a>,
    o: &'a McOptions,
    bars: &'a Bars,
    t0: Instant,
}

/// An open file of the running Monte Carlo, appended to case by case.
struct Running {
    path: PathBuf,
    w: std::io::BufWriter<std::fs::File>,
}

impl Running {
    /// Opens `name` in `work`: created when `fresh`, else appended to.
    fn open(work: &Path, name: &str, fresh: bool) -> Result<Self, AppError> {
        let path = work.join(name);
        let f = if fresh {
            crate::report::files::create_fresh(&path)
        } else {
            crate::report::files::open_append(&path)
        };
        let w = f
            .map(std::io::BufWriter::new)
            .map_err(super::io_fail(&path))?;
        Ok(Running { path, w })
    }

    /// Writes `rows`, flushes them to disk and returns the file's length [B].
    fn append(
        &mut self,
        rows: impl FnOnce(&mut std::io::BufWriter<std::fs::File>) -> std::io::Result<()>,
    ) -> Result<u64, AppError> {
        rows(&mut self.w)
            .and_then(|()| self.w.flush())
            .and_then(|()| self.w.get_ref().sync_data())
            .and_then(|()| self.w.get_ref().metadata())
            .map(|m| m.len())
            .map_err(super::io_fail(&self.path))
    }
}

impl Cases<'_> {
    /// Runs the σ cases not yet in `prog`; after each, its rows are on disk before the record
    /// says it finished.
    fn run_cases(&self, summary: &mut McSummary, prog: &mut McProgress) -> Result<(), AppError> {
        let (study, work) = (&self.run.study, &self.run.folder.work);
        let n = study.errors.samples;
        let fresh = prog.cases.is_empty();
        let mut samples_w = Running::open(work, SAMPLES_RUNNING, fresh)?;
        let mut exact_w = Running::open(work, EXACT_RUNNING, fresh)?;
        if fresh {
            samples_w.append(|w| writeln!(w, "{SAMPLES_HEADER}"))?;
        }
        for &sigma in &study.errors.sigma_mm[prog.cases.len()..] {
            self.bars.start(&format!("σ = {sigma} mm"), n);
            let case = run_case(
                self.sur,
                &self.run.model,
                sigma,
                n,
                self.o.method,
                self.bars,
            );
            self.bars.finish();
            check_case(&case)?;
            summary.cases.push(summarize(&case, self.run.nominal.std));
            let samples_bytes = samples_w.append(|w| write_sample_rows(w, &case))?;
            let exact_bytes = exact_w.append(|w| write_exact_rows(w, &case))?;
            prog.cases.push(ProgressCase {
                sigma_mm: sigma,
                elapsed_s: case.elapsed_s,
                samples_bytes,
                exact_bytes,
            });
            summary.elapsed_s = self.t0.elapsed().as_secs_f64();
            super::write_json(&work.join(SUMMARY_RUNNING), summary)?;
            let p = work.join(PROGRESS);
            let text = serde_json::to_string_pretty(prog).expect("progress serialises");
            write_atomic(&p, text.as_bytes()).map_err(super::io_fail(&p))?;
        }
        Ok(())
    }

    /// The rare-event estimates of every case (`--rare-events`).
    fn rare_events(&self, n_is: usize, summary: &mut McSummary) {
        let study = &self.run.study;
        let l = &study.limits;
        let events = StudyEvents::new(
            self.sur,
            &self.run.model,
            l.max_force_n,
            l.min_force_n,
            l.indicators == crate::study::JudgedIndicators::Filtered,
        );
        self.bars.start("rare events", summary.cases.len());
        for c in &mut summary.cases {
            c.rare = Some(events.case(c.sigma_mm * 1e-3, n_is, study.errors.seed));
            self.bars.inc(1);
        }
        self.bars.finish();
        summary.header.units.extend(rare_units());
    }

    /// Writes the section files, inputs.csv and summary.json and moves them in, summary.json
    /// last.
    fn finish(&self, summary: &McSummary) -> Result<(), AppError> {
        let (study, sim, work) = (&self.run.study, &self.run.sim, &self.run.folder.work);
        write_section_files(work, sim, self.sur)?;
        write_examples(work, sim, self.sur, &self.run.model, &study.errors.sigma_mm)?;
        if self.o.inputs {
            let p = work.join(INPUTS);
            let tmp = crate::report::files::partial_name(&p);
            let n = study.errors.samples;
            crate::report::files::create_fresh(&tmp)
                .map(std::io::BufWriter::new)
                .and_then(|mut w| {
                    write_inputs_csv(&mut w, self.sur, &self.run.model, &study.errors.sigma_mm, n)?;
                    w.flush()
                })
                .and_then(|()| std::fs::rename(&tmp, &p))
                .map_err(super::io_fail(&p))?;
        }
        let p = work.join(SAMPLES);
        std::fs::rename(work.join(SAMPLES_RUNNING), &p).map_err(super::io_fail(&p))?;
        remove_stale(work, &[SUMMARY_RUNNING, EXACT_RUNNING, PROGRESS])?;
        super::write_json(&work.join(SUMMARY), summary)?;
        self.run.folder.finish(
            SUMMARY,
            &[SAMPLES, INPUTS, SAMPLES_RUNNING, SUMMARY_RUNNING],
        )
    }
}

/// `ocrtol montecarlo`: runs, prints the summary (table or JSON), writes the report.
pub fn command(a: &crate::cli::MontecarloArgs, quiet: bool) -> Result<(), AppError> {
    use crate::cli::McMethod;
    super::set_threads(a.run.threads)?;
    let s = super::load_study_warned(&a.study)?;
    if s.errors.has_assembly_errors() {
        return super::montecarlo_mf::command(a, &s, quiet);
    }
    let method = match a.method {
        None | Some(McMethod::Surrogate) => Method::Surrogate,
        Some(McMethod::Direct) => Method::Direct,
        Some(McMethod::Multifidelity) => {
            return Err(AppError::BadInput(
                "--method multifidelity: judges stiffness or position errors \
                 ([errors.support_stiffness], [errors.support_position], \
                 [errors.flange_position] at a level > 0), and the study has none: use \
                 --method surrogate (the default) or direct"
                    .into(),
            ));
        }
    };
    let opts = McOptions {
        force: a.run.force,
        resume: a.resume,
        rare_events: a.rare_events.then_some(a.is_samples),
        samples: a.samples,
        sigma_mm: a.sigma_mm.clone(),
        method,
        out: a.run.out.clone(),
        progress: !a.run.json && !quiet,
        report: !a.run.no_report,
        inputs: a.inputs,
    };
    let (summary, dir) = montecarlo(&s, &opts)?;
    if a.run.json {
        super::print_json(&summary);
    } else if !quiet {
        print!("{}", summary_table(&summary));
        println!("wrote {}", dir.display());
    }
    super::say_report(&a.run, quiet, &dir)
}
