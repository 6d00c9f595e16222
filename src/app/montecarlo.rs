//! `ocrtol montecarlo`: every σ of the study with N samples each, results in a folder.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use super::section_files::{write_examples, write_section_files};
use super::{AppError, progress_bar, remove_stale, write_resolved_study};
use crate::progress::Observe;
use crate::report::files::write_atomic;
use crate::report::text::montecarlo::summary_table;
use crate::results::montecarlo::*;
use crate::sim::Simulator;
use crate::study::{ErrorSettings, Study};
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

fn check_options(study: &Study, o: &McOptions) -> Result<Study, AppError> {
    let mut s = super::with_samples(study, o.samples)?;
    if let Some(list) = &o.sigma_mm {
        for &v in list {
            // The same range as `errors.sigma_mm` (src/study/errors.rs), checked here so the
            // error names the option, not the study file.
            if !(v.is_finite() && (0.0..=1000.0).contains(&v)) {
                return Err(AppError::BadInput(format!(
                    "--sigma-mm = {} mm: every σ must be a finite number in [0, 1000] mm",
                    option_number(v)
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

/// A number of the command line as an error message shows it: short (`1e300`, not 301 digits).
fn option_number(v: f64) -> String {
    if v != 0.0 && v.is_finite() && !(1e-4..1e7).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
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

/// The finished cases of an interrupted run in `work` that `--resume` can continue: the
/// progress file when it belongs to `identity`, else why not.
fn resumable(work: &Path, identity: &super::run_dir::Identity) -> Result<McProgress, String> {
    let p = work.join(PROGRESS);
    let bytes = std::fs::read(&p).map_err(|_| {
        format!(
            "there is no interrupted montecarlo run to resume ({} is missing)",
            p.display()
        )
    })?;
    let prog: McProgress = serde_json::from_slice(&bytes)
        .map_err(|e| format!("{} cannot be read ({e})", p.display()))?;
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
    errors: &ErrorSettings,
    n: usize,
    nominal_std: f64,
) -> Result<Vec<CaseSummary>, String> {
    let (sb, eb) = prog
        .cases
        .last()
        .map_or((None, 0), |c| (Some(c.samples_bytes), c.exact_bytes));
    let cut = |name: &str, len: u64| -> Result<(), String> {
        let f = std::fs::OpenOptions::new()
            .write(true)
            .open(work.join(name))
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
    let draw_std = crate::stats::sampling::draw_std(errors.distribution, errors.truncation_sigmas);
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
            offset_std_mm: c.sigma_mm * draw_std,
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
        (AppError::Failed(m) | AppError::NoAnswer(m), Some((work, identity))) => {
            match resumable(&work, &identity) {
                Ok(p) if !p.cases.is_empty() => {
                    let note = format!(
                        "{m}. The {} finished σ case{} of this run {} kept in {}: rerun the same \
                         command with --resume to continue from {}",
                        p.cases.len(),
                        if p.cases.len() == 1 { "" } else { "s" },
                        if p.cases.len() == 1 { "is" } else { "are" },
                        work.display(),
                        if p.cases.len() == 1 { "it" } else { "them" },
                    );
                    if matches!(e, AppError::Failed(_)) {
                        AppError::Failed(note)
                    } else {
                        AppError::NoAnswer(note)
                    }
                }
                _ => e,
            }
        }
        _ => e,
    })
}

/// [`montecarlo`]; sets `taken` to the temporary folder and the run's identity once it has
/// taken the output folder.
fn run(
    study: &Study,
    o: &McOptions,
    taken: &mut Option<(PathBuf, super::run_dir::Identity)>,
) -> Result<(McSummary, PathBuf), AppError> {
    let t0 = Instant::now();
    let study = check_options(study, o)?;
    let n = study.errors.samples;
    super::run_dir::check_memory(
        "this Monte Carlo",
        super::run_dir::samples_key(o.samples),
        n,
        MC_BYTES_PER_SAMPLE,
    )?;
    let sim = Simulator::new(&study.model())?;
    let dir = o.out.clone().unwrap_or_else(|| super::default_out(&study));
    let identity: super::run_dir::Identity = vec![
        ("study_hash", super::study_hash(&study, Some(&sim)).into()),
        (
            "method",
            serde_json::to_value(o.method).expect("method serialises"),
        ),
    ];
    // A failed run keeps its finished cases (the progress file) for --resume.
    let rd = super::run_dir::take(&dir, "montecarlo", SUMMARY, &identity, o.force, o.resume)?
        .keep_when_holding(PROGRESS);
    let work = rd.work.clone();
    *taken = Some((work.clone(), identity.clone()));
    let prog = if o.resume {
        match resumable(&work, &identity) {
            Ok(p) => Some(p),
            Err(why) if o.force => {
                if o.progress {
                    eprintln!("--resume: {why}; starting afresh (--force)");
                }
                None
            }
            Err(why) => {
                return Err(AppError::BadInput(format!(
                    "--resume: {why}. Run without --resume, or add --force to start afresh"
                )));
            }
        }
    } else {
        None
    };

    let nominal_trace = sim.simulate_offsets(&vec![0.0; sim.supports()]);
    let nominal = sim.indicators(&nominal_trace.force);
    super::finite::check("the nominal indicators", &nominal)?;
    let sur = AffineSurrogate::build(&sim);
    let study_hash = identity[0].1.as_str().unwrap_or_default().to_string();
    let model_hash = super::model_hash(&study, &sim);
    let mut summary = McSummary {
        header: super::run::header(&study, &study_hash, Some(&model_hash), summary_units()),
        distribution: study.errors.distribution,
        truncation_sigmas: study.errors.truncation_sigmas,
        seed: study.errors.seed,
        method: o.method,
        complete: false,
        nominal,
        surrogate: SurrogateInfo {
            free_supports: sur.free_supports(),
            build_s: sur.build_s,
            modes: sim.modes(),
        },
        cases: Vec::new(),
        elapsed_s: 0.0,
    };
    let mut prog = match prog {
        Some(p) => match restore(&work, &p, &study.errors, n, nominal.std) {
            Ok(cases) => {
                summary.cases = cases;
                p
            }
            Err(why) if o.force => {
                if o.progress {
                    eprintln!("--resume: {why}; starting afresh (--force)");
                }
                super::run_dir::reset(&work)?;
                McProgress {
                    study_hash: summary.header.study_hash.clone(),
                    method: identity[1].1.clone(),
                    cases: Vec::new(),
                }
            }
            Err(why) => {
                return Err(AppError::BadInput(format!(
                    "--resume: the interrupted run in {} cannot be continued: {why}. Add --force \
                     to start afresh",
                    work.display()
                )));
            }
        },
        None => {
            super::run_dir::reset(&work)?;
            McProgress {
                study_hash: summary.header.study_hash.clone(),
                method: identity[1].1.clone(),
                cases: Vec::new(),
            }
        }
    };
    write_resolved_study(&work, &study, Some(&sim))?;

    let open = |name: &str, fresh: bool| -> Result<std::io::BufWriter<std::fs::File>, AppError> {
        let p = work.join(name);
        let f = if fresh {
            std::fs::File::create(&p)
        } else {
            std::fs::OpenOptions::new().append(true).open(&p)
        };
        f.map(std::io::BufWriter::new).map_err(super::io_fail(&p))
    };
    let fresh = prog.cases.is_empty();
    let mut samples_w = open(SAMPLES_RUNNING, fresh)?;
    let mut exact_w = open(EXACT_RUNNING, fresh)?;
    if fresh {
        let p = work.join(SAMPLES_RUNNING);
        writeln!(samples_w, "{SAMPLES_HEADER}").map_err(super::io_fail(&p))?;
    }
    let done = prog.cases.len();
    let todo = &study.errors.sigma_mm[done..];
    let bars = super::bars::Bars::new(o.progress);
    for &sigma in todo {
        bars.start(&format!("σ = {sigma} mm"), n);
        let case = run_case(&sur, &study.errors, sigma, n, o.method, &bars);
        bars.finish();
        check_case(&case)?;
        summary.cases.push(summarize(&case, nominal.std));
        let flush =
            |w: &mut std::io::BufWriter<std::fs::File>,
             rows: &dyn Fn(&mut std::io::BufWriter<std::fs::File>) -> std::io::Result<()>,
             name: &str|
             -> Result<u64, AppError> {
                let p = work.join(name);
                rows(w)
                    .and_then(|()| w.flush())
                    .and_then(|()| w.get_ref().sync_data())
                    .and_then(|()| w.get_ref().metadata())
                    .map(|m| m.len())
                    .map_err(super::io_fail(&p))
            };
        let samples_bytes = flush(
            &mut samples_w,
            &|w| write_sample_rows(w, &case),
            SAMPLES_RUNNING,
        )?;
        let exact_bytes = flush(&mut exact_w, &|w| write_exact_rows(w, &case), EXACT_RUNNING)?;
        drop(case);
        prog.cases.push(ProgressCase {
            sigma_mm: sigma,
            elapsed_s: summary.cases.last().map_or(0.0, |c| c.elapsed_s),
            samples_bytes,
            exact_bytes,
        });
        summary.elapsed_s = t0.elapsed().as_secs_f64();
        super::write_json(&work.join(SUMMARY_RUNNING), &summary)?;
        let p = work.join(PROGRESS);
        let text = serde_json::to_string_pretty(&prog).expect("progress serialises");
        write_atomic(&p, text.as_bytes()).map_err(super::io_fail(&p))?;
    }
    drop(samples_w);
    drop(exact_w);
    if let Some(n_is) = o.rare_events {
        let l = &study.limits;
        let events = StudyEvents::new(
            &sur,
            l.max_force_n,
            l.min_force_n,
            l.indicators == crate::study::JudgedIndicators::Filtered,
        );
        let bar = progress_bar(summary.cases.len() as u64, "σ cases", o.progress);
        bar.set_message("rare events (importance sampling)");
        for c in &mut summary.cases {
            c.rare = Some(events.case(c.sigma_mm * 1e-3, n_is, study.errors.seed));
            bar.inc(1);
        }
        bar.finish_and_clear();
        summary.header.units.extend(rare_units());
    }
    summary.complete = true;
    summary.elapsed_s = t0.elapsed().as_secs_f64();
    super::finite::check(SUMMARY, &summary)?;
    write_section_files(&work, &sim, &sur)?;
    write_examples(&work, &sim, &sur, &study.errors, &study.errors.sigma_mm)?;
    if o.inputs {
        let p = work.join(INPUTS);
        let tmp = crate::report::files::partial_name(&p);
        std::fs::File::create(&tmp)
            .map(std::io::BufWriter::new)
            .and_then(|mut w| {
                write_inputs_csv(&mut w, &sur, &study.errors, &study.errors.sigma_mm, n)?;
                w.flush()
            })
            .and_then(|()| std::fs::rename(&tmp, &p))
            .map_err(super::io_fail(&p))?;
    }
    let p = work.join(SAMPLES);
    std::fs::rename(work.join(SAMPLES_RUNNING), &p).map_err(super::io_fail(&p))?;
    remove_stale(&work, &[SUMMARY_RUNNING, EXACT_RUNNING, PROGRESS])?;
    super::write_json(&work.join(SUMMARY), &summary)?;
    rd.finish(
        SUMMARY,
        &[SAMPLES, INPUTS, SAMPLES_RUNNING, SUMMARY_RUNNING],
    )?;
    Ok((summary, dir))
}

/// `ocrtol montecarlo`: runs, prints the summary (table or JSON), writes the report.
pub fn command(a: &crate::cli::MontecarloArgs, quiet: bool) -> Result<(), AppError> {
    super::set_threads(a.run.threads)?;
    let s = super::load_study(&a.study)?;
    let opts = McOptions {
        force: a.run.force,
        resume: a.resume,
        rare_events: a.rare_events.then_some(a.is_samples),
        samples: a.samples,
        sigma_mm: a.sigma_mm.clone(),
        method: a.method,
        out: a.run.out.clone(),
        progress: !a.run.json && !quiet,
        inputs: a.inputs,
    };
    let (summary, dir) = montecarlo(&s, &opts)?;
    if a.run.json {
        super::print_json(&summary);
    } else if !quiet {
        print!("{}", summary_table(&summary));
        println!("wrote {}", dir.display());
    }
    super::report_unless(&a.run, quiet, &dir)
}
