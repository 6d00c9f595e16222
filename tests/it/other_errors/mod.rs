//! Issue 23's errors that change the system matrices (support stiffness, support and flange
//! position): at level 0 they change nothing, the tangent model's remainder is second order,
//! the multi-fidelity estimates agree with plain direct Monte Carlo, and bad levels are refused.

mod commands;
mod mf_against_direct;
mod refused;
mod tangent_second_order;
mod zero_levels;

use ocrtol::errors::ErrorModel;
use ocrtol::errors::assembly::AssemblyErrors;
use ocrtol::model::Section;
use ocrtol::sim::{Indicators, Simulator};
use ocrtol::study::Study;

/// A short study: twelve 8 m spans with flanges, start at the first support, window over the
/// middle 48 m (24–72 m), heights plus `extra` (TOML lines of `[errors.*]` tables).
pub fn short_study(extra: &str) -> Study {
    let text = format!(
        "name = \"short\"\n\
         [section]\nspans_m = [8.0, 8.0, 8.0, 8.0, 8.0, 8.0, 8.0, 8.0, 8.0, 8.0, 8.0, 8.0]\n\
         [run]\nx_start_m = 0.0\n\
         [window]\nstart_m = 24.0\nend_m = 72.0\n\
         [errors]\nsigma_mm = [5.0]\nsamples = 2000\n\
         [limits]\nstd_max_ratio = 0.3\nstd_exceed_prob = 0.05\np_loss_max = 0.01\n{extra}"
    );
    Study::from_toml(&text).unwrap()
}

/// The simulator, height model and assembly errors of `study`.
pub fn parts(study: &Study) -> (Simulator, ErrorModel, AssemblyErrors) {
    let sim = Simulator::new(&study.model()).unwrap();
    let section = Section::new(&study.section).unwrap();
    let model = ErrorModel::new(&study.errors, &section).unwrap();
    let errors = AssemblyErrors::new(&study.errors, &section).unwrap();
    (sim, model, errors)
}

/// Plain direct Monte Carlo of sample `i` at each height σ of `sigmas` [m]: its installed
/// section built anew and simulated with the penalty contact from the start (nothing of the
/// multi-fidelity code).
pub fn direct_sample(
    sim: &Simulator,
    model: &ErrorModel,
    errors: &AssemblyErrors,
    i: usize,
    sigmas: &[f64],
) -> Vec<Indicators> {
    let lib = ocrtol::model::ElementLibrary::new();
    let installed = sim
        .installed(&errors.section(&errors.theta(i as u64)), &lib)
        .unwrap();
    let w = model.unit_offsets(i);
    sigmas
        .iter()
        .map(|&sigma| {
            let mut off = vec![0.0; sim.supports()];
            for (k, s) in model.support_numbers().iter().enumerate() {
                off[*s] = sigma * w[k];
            }
            let t = installed.simulate_offsets(&off);
            installed.indicators(&t.force)
        })
        .collect()
}
