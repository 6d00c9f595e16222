//! The section data a report draws beside the statistics, written by `montecarlo` and
//! `tolerance` into their results folder so that `ocrtol report` computes no physics:
//! - `nominal_force.csv`: the nominal contact force along the section, raw and filtered;
//! - `sensitivity.csv`: per support with an offset (not the end supports) its position, nominal
//!   height and the window RMS of its column of the affine map;
//!
//! and, by `montecarlo` only, for one example section (sample 0) per σ of the run:
//! - `profiles.csv`: the static equilibrium of the rail, nominal and per example;
//! - `example_offsets.csv`: the support offsets of each example.

use std::fmt::Write as _;
use std::path::Path;

use super::{AppError, io_fail};
use crate::errors::ErrorModel;
use crate::report::files::write_atomic;
use crate::results::csv_format::{count, flag, force_n, length_m, length_mm};
use crate::sim::Simulator;
use crate::sim::filter::filtfilt;
use crate::surrogate::AffineSurrogate;

/// File names.
pub(crate) const NOMINAL_FORCE: &str = "nominal_force.csv";
pub(crate) const SENSITIVITY: &str = "sensitivity.csv";
pub(crate) const PROFILES: &str = "profiles.csv";
pub(crate) const EXAMPLES: &str = "example_offsets.csv";

/// Column name of the example section at σ [mm].
pub(crate) fn sigma_column(prefix: &str, sigma_mm: f64, unit: &str) -> String {
    format!("{prefix}_sigma_{}mm_{unit}", length_mm(sigma_mm))
}

/// Writes `nominal_force.csv` and `sensitivity.csv`.
pub(crate) fn write_section_files(
    dir: &Path,
    sim: &Simulator,
    sur: &AffineSurrogate,
) -> Result<(), AppError> {
    let zeros = vec![0.0; sim.supports()];
    let trace = sim.simulate_offsets(&zeros);
    let filtered = filtfilt(&sim.filter, &trace.force);
    let (w0, w1) = sim.window;
    let mut csv = String::from("x_m,force_n,filtered_force_n,in_window\n");
    for (n, (&f, &ff)) in trace.force.iter().zip(&filtered).enumerate() {
        let x = sim.position(n);
        let _ = writeln!(
            csv,
            "{},{},{},{}",
            length_m(x),
            force_n(f),
            force_n(ff),
            flag(x >= w0 && x <= w1)
        );
    }
    let p = dir.join(NOMINAL_FORCE);
    write_atomic(&p, csv.as_bytes()).map_err(io_fail(&p))?;

    // one row per support with an offset: the end supports are held at their nominal height,
    // so the affine map has no column for them
    let sec = &sim.rail.section;
    let rms = sur.window_rms_sensitivity();
    let mut csv = String::from("support,x_m,nominal_height_mm,sensitivity_rms_n_per_mm\n");
    for (&j, r) in sur.free_indices().iter().zip(&rms) {
        let _ = writeln!(
            csv,
            "{},{},{},{}",
            count(j),
            length_m(sec.support_x[j]),
            length_mm(sec.support_height[j] * 1e3),
            force_n(r * 1e-3)
        );
    }
    let p = dir.join(SENSITIVITY);
    write_atomic(&p, csv.as_bytes()).map_err(io_fail(&p))?;
    Ok(())
}

/// Writes `profiles.csv` and `example_offsets.csv` for sample 0 of `model` at `sigmas_mm`.
pub(crate) fn write_examples(
    dir: &Path,
    sim: &Simulator,
    sur: &AffineSurrogate,
    model: &ErrorModel,
    sigmas_mm: &[f64],
) -> Result<(), AppError> {
    let zeros = vec![0.0; sim.supports()];
    let z = model.unit_offsets(0);
    let examples: Vec<Vec<f64>> = sigmas_mm
        .iter()
        .map(|&s| sur.full_offsets(&z.iter().map(|v| v * s * 1e-3).collect::<Vec<_>>()))
        .collect();
    let node_mm = |off: &[f64]| -> Vec<f64> {
        let u = sim.static_rail(off);
        sim.rail.node_w(&u).iter().map(|w| w * 1e3).collect()
    };
    let nominal = node_mm(&zeros);
    let rails: Vec<Vec<f64>> = examples.iter().map(|o| node_mm(o)).collect();
    let mut csv = String::from("x_m,nominal_rail_mm");
    for &s in sigmas_mm {
        let _ = write!(csv, ",{}", sigma_column("rail", s, "mm"));
    }
    csv.push('\n');
    for (i, &x) in sim.rail.mesh.node_x.iter().enumerate() {
        let _ = write!(csv, "{},{}", length_m(x), length_mm(nominal[i]));
        for r in &rails {
            let _ = write!(csv, ",{}", length_mm(r[i]));
        }
        csv.push('\n');
    }
    let p = dir.join(PROFILES);
    write_atomic(&p, csv.as_bytes()).map_err(io_fail(&p))?;

    let sec = &sim.rail.section;
    let mut csv = String::from("support,x_m,nominal_height_mm");
    for &s in sigmas_mm {
        let _ = write!(csv, ",{}", sigma_column("offset", s, "mm"));
    }
    csv.push('\n');
    for j in 0..sim.supports() {
        let _ = write!(
            csv,
            "{},{},{}",
            count(j),
            length_m(sec.support_x[j]),
            length_mm(sec.support_height[j] * 1e3)
        );
        for e in &examples {
            let _ = write!(csv, ",{}", length_mm(e[j] * 1e3));
        }
        csv.push('\n');
    }
    let p = dir.join(EXAMPLES);
    write_atomic(&p, csv.as_bytes()).map_err(io_fail(&p))?;
    Ok(())
}
