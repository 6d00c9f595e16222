//! Orchestration: the only module that touches both files and physics. Reads study and offset
//! files, runs the pure layers, writes results.

pub mod asbuilt;
mod bars;
pub mod check;
pub mod montecarlo;
pub mod offsets_file;
pub mod report;
mod run;
pub mod run_dir;
mod section_files;
pub mod spans;
pub mod tolerance;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::Serialize;

pub(crate) use self::bars::progress_bar;
use crate::report::figures;
use crate::report::files::{ensure_writable_dir, write_atomic};
pub(crate) use crate::results::{INDICATOR_UNITS, Units, finite, offset_mm, units};
use crate::sim::filter::filtfilt;
use crate::sim::{Indicators, SimError, Simulator};
use crate::study::{Study, StudyError};
use crate::tolerance::ToleranceError;

pub use offsets_file::{OffsetsFile, read_offsets_file};

/// Errors at the edge of the tool. `BadInput` maps to exit code 2.
#[derive(Debug, thiserror::Error)]
pub enum AppError {
    /// The user's input is wrong (study file, offsets file, options, output folder).
    #[error("{0}")]
    BadInput(String),
    /// A key of the study file is wrong (found while building the model or the layouts);
    /// [`in_file`](Self::in_file) names the file. Maps to exit code 2.
    #[error("{0}")]
    Study(String),
    /// Something failed while running (e.g. a disk filled up).
    #[error("{0}")]
    Failed(String),
    /// The question has no answer (e.g. no σ ≥ 0 meets a limit). Maps to exit code 3.
    #[error("{0}")]
    NoAnswer(String),
}

impl AppError {
    /// Process exit code: 2 for bad input, 3 for no answer, 1 otherwise.
    pub fn exit_code(&self) -> i32 {
        match self {
            AppError::BadInput(_) | AppError::Study(_) => 2,
            AppError::NoAnswer(_) => 3,
            AppError::Failed(_) => 1,
        }
    }
}

impl AppError {
    /// Names the study file `path` in an error about one of its keys.
    pub fn in_file(self, path: &Path) -> Self {
        match self {
            AppError::Study(m) => AppError::BadInput(format!("{}: {m}", path.display())),
            e => e,
        }
    }
}

impl From<StudyError> for AppError {
    fn from(e: StudyError) -> Self {
        AppError::Study(e.to_string())
    }
}

impl From<ToleranceError> for AppError {
    fn from(e: ToleranceError) -> Self {
        AppError::NoAnswer(e.to_string())
    }
}

impl From<finite::NonFinite> for AppError {
    fn from(e: finite::NonFinite) -> Self {
        AppError::Failed(e.to_string())
    }
}

impl From<SimError> for AppError {
    fn from(e: SimError) -> Self {
        if e.is_numerical() {
            AppError::Failed(e.to_string())
        } else {
            AppError::Study(e.to_string())
        }
    }
}

/// Reads, parses and validates a study file.
pub fn load_study(path: &Path) -> Result<Study, AppError> {
    let text = std::fs::read_to_string(path).map_err(|e| {
        AppError::BadInput(format!("cannot read study file {}: {e}", path.display()))
    })?;
    let study = Study::from_toml(&text)
        .map_err(|e| AppError::BadInput(format!("{}: {e}", path.display())))?;
    study
        .validate()
        .map_err(|e| AppError::BadInput(format!("{}: {e}", path.display())))?;
    Ok(study)
}

/// Result of `ocrtol simulate` (indicators.json, and the `--json` output).
#[derive(Debug, Clone, Serialize)]
pub struct SimulateReport {
    /// Version of this file's format.
    pub format_version: u32,
    /// ocrtol version that produced it.
    pub tool_version: String,
    /// Command line that produced it.
    pub command_line: String,
    /// Field name → unit.
    pub units: Units,
    /// Window indicators.
    #[serde(flatten)]
    pub indicators: Indicators,
    /// Time steps integrated.
    pub steps: usize,
    /// Wall time of the whole command's computation [s].
    pub elapsed_s: f64,
    /// Wall time to assemble the model and its modal basis or factorisation [s].
    pub build_s: f64,
    /// Wall time of the time integration [s].
    pub run_s: f64,
    /// Rail modes kept (modal solver).
    pub modes: Option<usize>,
    /// Window [m].
    pub window_m: (f64, f64),
}

/// Runs one simulation and optionally writes its outputs to `out`. Refuses (exit code 2)
/// to replace a study.resolved.toml there that another command's result belongs to and that
/// records a different resolved study, unless `force`. With `progress`, a bar of the time
/// steps on stderr (drawn only when stderr is a terminal).
pub fn simulate(
    study: &Study,
    offsets: Option<OffsetsFile>,
    out: Option<&Path>,
    force: bool,
    progress: bool,
) -> Result<SimulateReport, AppError> {
    let t0 = Instant::now();
    let sim = Simulator::new(&study.model())?;
    let (offsets, source) = match offsets {
        Some(f) => (section_offsets(&sim, &f)?, Some(f.path)),
        None => (vec![0.0; sim.supports()], None),
    };
    let _lock = match out {
        Some(dir) => {
            ensure_writable_dir(dir)
                .map_err(|e| AppError::BadInput(format!("output folder {}: {e}", dir.display())))?;
            let lock = run_dir::lock(dir)?;
            run_dir::check_record(dir, "simulate", &study_hash(study, Some(&sim)), force)?;
            Some(lock)
        }
        None => None,
    };
    let build_s = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let bars = bars::Bars::new(progress);
    let trace = sim.simulate_offsets_observed(&offsets, Some(&bars));
    let run_s = t1.elapsed().as_secs_f64();
    let filtered = filtfilt(&sim.filter, &trace.force);
    let ind = sim.indicators_filtered(&trace.force, &filtered);
    let mut u = units(INDICATOR_UNITS);
    u.extend(units(&[
        ("steps", "-"),
        ("format_version", "-"),
        ("elapsed_s", "s"),
        ("build_s", "s"),
        ("run_s", "s"),
        ("modes", "-"),
        ("window_m", "m"),
    ]));
    let report = SimulateReport {
        format_version: 1,
        tool_version: TOOL_VERSION.into(),
        command_line: command_line(),
        units: u,
        indicators: ind,
        steps: sim.steps,
        elapsed_s: t0.elapsed().as_secs_f64(),
        build_s,
        run_s,
        modes: sim.modes(),
        window_m: sim.window,
    };
    finite::check("the indicators", &report)?;
    if let Some(dir) = out {
        write_simulation(
            dir,
            study,
            &sim,
            &offsets,
            source.as_deref(),
            &trace.force,
            &filtered,
            &trace.head,
            &trace.rail,
            &report,
        )?;
    }
    Ok(report)
}

/// The offsets [m] of file `f` for the section of `sim`, checked as the simulator checks them.
fn section_offsets(sim: &Simulator, f: &OffsetsFile) -> Result<Vec<f64>, AppError> {
    let offsets = f.parse(&sim.rail.section.support_x)?.offsets_m;
    sim.check_offsets(&offsets)
        .map_err(|e| AppError::BadInput(format!("offsets file {}: {e}", f.path)))?;
    Ok(offsets)
}

pub(crate) fn io_fail(path: &Path) -> impl Fn(std::io::Error) -> AppError + '_ {
    move |e| AppError::Failed(format!("cannot write {}: {e}", path.display()))
}

#[allow(clippy::too_many_arguments)]
fn write_simulation(
    dir: &Path,
    study: &Study,
    sim: &Simulator,
    offsets: &[f64],
    source: Option<&str>,
    force: &[f64],
    filtered: &[f64],
    head: &[f64],
    rail: &[f64],
    report: &SimulateReport,
) -> Result<(), AppError> {
    let mut csv = String::from("t_s,x_m,force_n,filtered_force_n,head_height_m,rail_height_m\n");
    for n in 0..force.len() {
        csv.push_str(&format!(
            "{:.6},{:.6},{:.9},{:.9},{:.9e},{:.9e}\n",
            sim.time(n),
            sim.position(n),
            force[n],
            filtered[n],
            head[n],
            rail[n]
        ));
    }
    let p = dir.join("contact_force.csv");
    write_atomic(&p, csv.as_bytes()).map_err(io_fail(&p))?;
    let x: Vec<f64> = (0..force.len()).map(|n| sim.position(n)).collect();
    let largest = offsets.iter().fold(0.0f64, |m, v| m.max(v.abs())) * 1e3;
    let which = match source {
        None => "nominal section".to_string(),
        Some(f) => {
            let name = Path::new(f)
                .file_name()
                .map_or(f.to_string(), |n| n.to_string_lossy().into_owned());
            format!("offsets of {name} (largest |δ| {largest:.1} mm)")
        }
    };
    let svg = figures::nominal_force(
        &x,
        force,
        filtered,
        sim.window,
        &[],
        &format!("{}: contact force, {which}", study.name),
    )
    .map_err(AppError::Failed)?;
    let p = dir.join("contact_force.svg");
    write_atomic(&p, svg.as_bytes()).map_err(io_fail(&p))?;
    let u = sim.static_rail(offsets);
    let w_mm: Vec<f64> = sim.rail.node_w(&u).iter().map(|w| w * 1e3).collect();
    let zeros = vec![0.0; offsets.len()];
    let w0_mm: Vec<f64> = sim
        .rail
        .node_w(&sim.static_rail(&zeros))
        .iter()
        .map(|w| w * 1e3)
        .collect();
    let sec = &sim.rail.section;
    let h_mm: Vec<f64> = sec
        .support_height
        .iter()
        .zip(offsets)
        .map(|(a, b)| (a + b) * 1e3)
        .collect();
    let mut shapes = vec![figures::Profile {
        label: "nominal".into(),
        colour: 0,
        rail_mm: w0_mm,
        supports_mm: sec.support_height.iter().map(|h| h * 1e3).collect(),
    }];
    if source.is_some() {
        shapes.push(figures::Profile {
            label: "with the offsets".into(),
            colour: 3,
            rail_mm: w_mm,
            supports_mm: h_mm,
        });
    }
    let svg = figures::profiles(
        &sim.rail.mesh.node_x,
        &sec.support_x,
        &shapes,
        Some(sim.window),
        &format!("{}: static equilibrium, {which}", study.name),
    )
    .map_err(AppError::Failed)?;
    let p = dir.join("static_profile.svg");
    write_atomic(&p, svg.as_bytes()).map_err(io_fail(&p))?;
    write_resolved_study(dir, study, Some(sim))?;
    let mut text = format!(
        "# Support height offsets [mm] this simulation applied, one line per support from support \
         0 ({}),\n# in the format of --offsets-mm: `ocrtol simulate study.resolved.toml \
         --offsets-mm {OFFSETS}` reruns it.\n",
        source.map_or("the nominal section: all zero".to_string(), |f| format!(
            "read from {f}"
        ))
    );
    for v in offsets {
        let _ = writeln!(text, "{}", offset_mm(*v));
    }
    let p = dir.join(OFFSETS);
    write_atomic(&p, text.as_bytes()).map_err(io_fail(&p))?;
    let p = dir.join("indicators.json");
    write_json(&p, report)?;
    Ok(())
}

/// The copy of the offsets that `simulate --out` writes.
const OFFSETS: &str = "offsets_mm.txt";

/// The study with `--samples` applied (≥ 1), validated.
pub(crate) fn with_samples(study: &Study, samples: Option<usize>) -> Result<Study, AppError> {
    let mut s = study.clone();
    if let Some(n) = samples {
        if n == 0 {
            return Err(AppError::BadInput(
                "--samples = 0: must be at least 1".into(),
            ));
        }
        s.errors.samples = n;
    }
    s.validate()?;
    Ok(s)
}

/// Version of this tool, as result files record it.
pub(crate) const TOOL_VERSION: &str = env!("CARGO_PKG_VERSION");

/// The command line of this process as one string (arguments with spaces, quotes or shell
/// characters in single quotes), recorded in every result folder.
pub fn command_line() -> String {
    std::env::args()
        .map(|a| {
            let plain = !a.is_empty()
                && a.chars().all(|c| {
                    c.is_ascii_alphanumeric() || "-_./=,:+@%".contains(c) || !c.is_ascii()
                });
            if plain {
                a
            } else {
                format!("'{}'", a.replace('\'', "'\\''"))
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// The values `[derived]` of study.resolved.toml holds: what the tool derived from the study.
#[derive(Debug, Clone, Serialize)]
struct Derived {
    tool_version: &'static str,
    command_line: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    supports: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    section_length_m: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    x_start_m: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    x_end_m: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    run_in_m: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    window_start_m: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    window_end_m: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    window_records: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    steps: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    solver: Option<&'static str>,
    #[serde(skip_serializing_if = "Option::is_none")]
    modal_modes: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    modal_cutoff_hz: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    highest_mode_hz: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    note: Option<&'static str>,
}

/// Where the `[derived]` part of study.resolved.toml starts (the end of the study's TOML).
pub(crate) const DERIVED_MARK: &str = "\n# Derived by ocrtol";

/// The `[derived]` table (with its comment) of a study, from its simulator where there is one.
fn derived_toml(study: &Study, sim: Option<&Simulator>) -> String {
    let d = match sim {
        Some(sim) => Derived {
            tool_version: TOOL_VERSION,
            command_line: command_line(),
            supports: Some(sim.supports()),
            section_length_m: sim.rail.section.support_x.last().copied(),
            x_start_m: Some(sim.x_start),
            x_end_m: Some(sim.x_end),
            run_in_m: Some(sim.run_in),
            window_start_m: Some(sim.window.0),
            window_end_m: Some(sim.window.1),
            window_records: Some(sim.window_steps.len()),
            steps: Some(sim.steps),
            solver: Some(if sim.modes().is_some() {
                "modal"
            } else {
                "banded"
            }),
            modal_modes: sim.modes(),
            modal_cutoff_hz: sim.modes().map(|_| study.run.modal_cutoff_hz),
            highest_mode_hz: sim.highest_mode_hz(),
            note: None,
        },
        None => Derived {
            tool_version: TOOL_VERSION,
            command_line: command_line(),
            supports: None,
            section_length_m: None,
            x_start_m: None,
            x_end_m: None,
            run_in_m: None,
            window_start_m: None,
            window_end_m: None,
            window_records: None,
            steps: None,
            solver: None,
            modal_modes: None,
            modal_cutoff_hz: None,
            highest_mode_hz: None,
            note: Some("each layout's derived values are in spans.json"),
        },
    };
    let mut t = toml::Table::new();
    t.insert(
        "derived".into(),
        toml::Value::try_from(&d).expect("derived values serialise"),
    );
    format!(
        "{DERIVED_MARK} from the study above, for reading: ignored when this file is read\n\
         # back (the tool derives them afresh).\n{}",
        toml::to_string(&t).expect("derived values serialise")
    )
}

/// Writes study.resolved.toml into `dir`: every default written out, the start position and
/// run-in that `sim` derived as keys of `[run]`, and a `[derived]` table with the other derived
/// values (window, steps, modes, …), the tool version and the command line. Reading it back
/// gives the same study (the `[derived]` table is ignored).
pub(crate) fn write_resolved_study(
    dir: &Path,
    study: &Study,
    sim: Option<&Simulator>,
) -> Result<(), AppError> {
    let study = resolved(study, sim);
    let p = dir.join("study.resolved.toml");
    let header = format!(
        "# Study {} fully resolved by ocrtol {} (every default written out).\n# Command: {}\n",
        study.name,
        TOOL_VERSION,
        command_line().replace('\n', " ")
    );
    let text = header + &study.to_toml() + &derived_toml(&study, sim);
    write_atomic(&p, text.as_bytes()).map_err(io_fail(&p))
}

/// The study as study.resolved.toml writes it: the start position and run-in that `sim`
/// derived written out.
fn resolved(study: &Study, sim: Option<&Simulator>) -> Study {
    let mut study = study.clone();
    if let Some(sim) = sim {
        study.run.x_start_m = Some(sim.x_start);
        study.run.run_in_m = Some(sim.run_in);
    }
    study
}

/// A fingerprint of the whole resolved study (every table, defaults and derived start written
/// out, options such as `--samples` applied; not the `[derived]` table, not the command line):
/// FNV-1a (64 bit) of the TOML that study.resolved.toml holds, as 16 hex digits. Result files
/// carry it as `study_hash`: a run refuses to replace the finished result of a different one,
/// and `--resume` continues only a run of the same one.
pub(crate) fn study_hash(study: &Study, sim: Option<&Simulator>) -> String {
    run_dir::fnv_hex(&resolved(study, sim).to_toml())
}

/// Writes `value` as pretty JSON to `path` (atomically) after checking that it holds no NaN or
/// infinite number (exit code 1 naming the field otherwise).
pub(crate) fn write_json<T: Serialize>(path: &Path, value: &T) -> Result<(), AppError> {
    let name = path
        .file_name()
        .map_or(String::new(), |n| n.to_string_lossy().into_owned());
    finite::check(&name, value)?;
    let json = serde_json::to_string_pretty(value)
        .map_err(|e| AppError::Failed(format!("cannot serialise {name}: {e}")))?;
    write_atomic(path, json.as_bytes()).map_err(io_fail(path))
}

/// A fingerprint of the physics of a study (every table a simulation depends on, defaults and
/// derived start written out; not the name, the errors or the limits): FNV-1a (64 bit) of its
/// TOML, as 16 hex digits. Result files carry it so a report can refuse to mix runs of
/// different sections, pantographs or speeds.
/// Of the model as resolved for `sim` (start position and run-in written out), so a rerun of
/// study.resolved.toml has the same hash as the run that wrote it.
pub(crate) fn model_hash(study: &Study, sim: &Simulator) -> String {
    let text =
        toml::to_string(&resolved(study, Some(sim)).model()).expect("model settings serialise");
    run_dir::fnv_hex(&text)
}

/// Removes `names` from `dir` where present (results of an earlier run).
pub(crate) fn remove_stale(dir: &Path, names: &[&str]) -> Result<(), AppError> {
    for n in names {
        let p = dir.join(n);
        match std::fs::remove_file(&p) {
            Ok(()) => {}
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => {
                return Err(AppError::Failed(format!(
                    "cannot remove the earlier result {}: {e}",
                    p.display()
                )));
            }
        }
    }
    Ok(())
}

/// Default output folder of a study: `reports/<name>/`.
pub fn default_out(study: &Study) -> PathBuf {
    PathBuf::from("reports").join(&study.name)
}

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

/// `ocrtol simulate`: runs one section, prints its indicators (table or JSON).
pub fn simulate_command(a: &crate::cli::SimulateArgs, quiet: bool) -> Result<(), AppError> {
    let s = load_study(&a.study)?;
    let offsets = a.offsets_mm.as_deref().map(read_offsets_file).transpose()?;
    let r = simulate(&s, offsets, a.out.as_deref(), a.force, !a.json && !quiet)?;
    if a.json {
        print_json(&r);
    } else if !quiet {
        print!("{}", indicator_table(&r));
        if let Some(d) = &a.out {
            println!("wrote {}", d.display());
        }
    }
    Ok(())
}

/// Prints `value` as one JSON object on stdout.
fn print_json<T: Serialize>(value: &T) {
    println!(
        "{}",
        serde_json::to_string(value).expect("result serialises")
    );
}

/// Sets the worker threads of the run (`--threads`).
fn set_threads(threads: Option<usize>) -> Result<(), AppError> {
    if let Some(t) = threads {
        if t == 0 {
            return Err(AppError::BadInput(
                "--threads = 0: must be at least 1".into(),
            ));
        }
        rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build_global()
            .map_err(|e| AppError::Failed(e.to_string()))?;
    }
    Ok(())
}

/// The report at the end of a command that writes results, unless `--no-report`.
fn report_unless(a: &crate::cli::RunArgs, quiet: bool, dir: &Path) -> Result<(), AppError> {
    if !a.no_report {
        let rep = report::report(dir)?;
        if !(a.json || quiet) {
            println!("report: {}", rep.page.display());
        }
    }
    Ok(())
}
