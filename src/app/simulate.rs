//! `ocrtol simulate`: one section (nominal, or with the offsets of a file); with `--out`, its
//! time series, figures, the offsets applied, study.resolved.toml and indicators.json.

use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

use super::bars::Bars;
use super::run_dir;
use super::{
    AppError, INDICATOR_UNITS, OffsetsFile, io_fail, model_hash, offset_mm, print_json,
    read_offsets_file, units, write_json, write_resolved_study,
};
use crate::plan::SectionLimits;
use crate::report::figures;
use crate::report::files::write_atomic;
use crate::report::text::simulate::indicator_table;
use crate::results::asbuilt::judged;
use crate::results::csv_format::{force_n, length_m, length_mm, time_s};
use crate::results::simulate::SimulateReport;
use crate::sim::Simulator;
use crate::sim::filter::filtfilt;
use crate::study::Study;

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
    // the model and the offsets first (bad offsets leave no folder), then the folder's checks
    // before the run
    let sim = Simulator::new(&study.model())?;
    let (offsets, source) = match offsets {
        Some(f) => (section_offsets(&sim, &f)?, Some(f.path)),
        None => (vec![0.0; sim.supports()], None),
    };
    let body = crate::results::resolved::resolved_body(study, Some(sim.start()));
    let hash = crate::results::resolved::fnv_hex(&body);
    let rd = match out {
        Some(dir) => Some(run_dir::take(
            dir,
            run_dir::Want {
                command: "simulate",
                json: INDICATORS,
                study: Some(&body),
                identity: &Vec::new(),
                force,
                resume: false,
                keep: None,
                report: false,
            },
        )?),
        None => None,
    };
    let build_s = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let bars = Bars::new(progress);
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
    let limits = SectionLimits::from_study(&study.limits);
    let verdict = limits.any().then(|| judged(&limits.check(&ind)));
    if verdict.is_some() {
        u.extend(units(&[("value", "N"), ("limit", "N"), ("margin", "N")]));
    }
    let report = SimulateReport {
        header: super::run::header(study, &hash, Some(&model_hash(study, &sim)), u),
        indicators: ind,
        steps: sim.steps,
        elapsed_s: t0.elapsed().as_secs_f64(),
        build_s,
        run_s,
        modes: sim.modes(),
        window_m: sim.window,
        pass: verdict.as_ref().map(|v| v.values().all(|j| j.pass)),
        verdict,
    };
    crate::results::finite::check("the indicators", &report)?;
    if let Some(rd) = &rd {
        write_simulation(
            &rd.work,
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
        rd.finish(INDICATORS, &[])?;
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
    let mut csv = String::from("t_s,x_m,force_n,filtered_force_n,head_height_mm,rail_height_mm\n");
    for n in 0..force.len() {
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{}",
            time_s(sim.time(n)),
            length_m(sim.position(n)),
            force_n(force[n]),
            force_n(filtered[n]),
            length_mm(head[n] * 1e3),
            length_mm(rail[n] * 1e3)
        );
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
    let p = dir.join(INDICATORS);
    write_json(&p, report)?;
    Ok(())
}

/// The result file of `simulate --out`, written last.
const INDICATORS: &str = "indicators.json";

/// The copy of the offsets that `simulate --out` writes.
const OFFSETS: &str = "offsets_mm.txt";

/// `ocrtol simulate`: runs one section, prints its indicators (table or JSON).
pub fn command(a: &crate::cli::SimulateArgs, quiet: bool) -> Result<(), AppError> {
    let s = super::load_study_warned(&a.study)?;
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
