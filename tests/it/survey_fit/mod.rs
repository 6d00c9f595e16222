//! survey_fit: `ocrtol errors-fit` (issue 22, item 5). The fit recovers known parameters from
//! synthetic surveys within its intervals, the intervals cover near 95 % over repeated
//! synthetic sets, the bundled surveys are the generator's output, and the command runs on them.

mod bundled;
mod cli;
mod coverage;

use ocrtol::errors::fit::Params;

/// The true parameters of the synthetic surveys (studies/surveys/README.md): σ = 4 mm,
/// σ_l = 12 mm, ℓ = 50 m.
pub const TRUTH: Params = Params {
    sigma_m: 4e-3,
    long_wave_sigma_m: 12e-3,
    correlation_length_m: 50.0,
};

/// Survey resolution of the synthetic surveys [m].
pub const RESOLUTION_M: f64 = 1e-3;

/// Interior support positions [m] of the paper section (the default `[section]`: 50 supports,
/// 8 m spans, 1-3-5 m end spans).
pub fn paper_interior_x() -> Vec<f64> {
    let s = ocrtol::model::Section::new(&ocrtol::model::SectionSettings::default()).unwrap();
    s.support_x[1..s.supports() - 1].to_vec()
}
