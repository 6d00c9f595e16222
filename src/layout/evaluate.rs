//! One layout end to end: the model, the nominal indicators, the affine surrogate and σ* with
//! its active limit from the tolerance engine ([`design`], as `ocrtol tolerance` runs it,
//! importance sampling for a tight `p_loss_max` included; without the confirmation Monte Carlo
//! and the fits, which do not change σ*).

use crate::errors::ErrorModel;
use std::time::Instant;

use serde::Serialize;

use crate::progress::Silent;
use crate::sim::{SharedParts, SimError, Simulator};
use crate::study::Study;
use crate::study::spans::Objective;
use crate::surrogate::AffineSurrogate;
use crate::tolerance::{Context, Criteria, DesignSettings, design};

/// Judged nominal window indicators [N] (raw or filtered, as `[limits]` judges them).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
pub struct Nominal {
    /// Window max [N].
    pub max: f64,
    /// Window min [N].
    pub min: f64,
    /// Window mean [N].
    pub mean: f64,
    /// Window std [N].
    pub std: f64,
}

/// What one layout gives.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Outcome {
    /// Nominal indicators.
    pub nominal: Nominal,
    /// Whether the nominal section loses contact in the window.
    pub nominal_contact_loss: bool,
    /// Largest static sag of the rail between adjacent supports from their chord [m]
    /// ([`Simulator::static_sag`]).
    pub static_sag_m: f64,
    /// Largest admissible σ [mm], None when no σ is admissible.
    pub sigma_star_mm: Option<f64>,
    /// The tolerance to specify ±k·σ* [mm].
    pub tolerance_mm: Option<f64>,
    /// Study key of the binding limit.
    pub active_limit: Option<String>,
    /// Why no σ is admissible (the exit-3 message of `ocrtol tolerance`).
    pub no_answer: Option<String>,
    /// Samples whose thresholds needed direct simulation.
    pub direct_samples: usize,
    /// Wall time of model, surrogate and σ* [s] (not reproducible; left out of comparisons).
    pub elapsed_s: f64,
}

impl Outcome {
    /// The value the refinement minimises: −σ* [mm] (0 without an admissible σ) or the nominal
    /// std [N].
    pub fn cost(&self, o: Objective) -> f64 {
        match o {
            Objective::SigmaStar => -self.sigma_star_mm.unwrap_or(0.0),
            Objective::NominalStd => self.nominal.std,
        }
    }
}

/// Evaluates the validated study of one layout (`errors.samples` samples, its seed).
pub fn evaluate(study: &Study) -> Result<Outcome, SimError> {
    evaluate_with(study, &SharedParts::new())
}

/// [`evaluate`] with the element matrices and the filter taken from `parts` (the same outcome).
pub fn evaluate_with(study: &Study, parts: &SharedParts) -> Result<Outcome, SimError> {
    let t0 = Instant::now();
    let sim = Simulator::with_shared(&study.model(), parts)?;
    let criteria = Criteria::new(&study.limits);
    let ind = sim.indicators(&sim.simulate_offsets(&vec![0.0; sim.supports()]).force);
    let (mean, std, max, min) = criteria.judged(&ind);
    let sur = AffineSurrogate::build(&sim);
    let model = ErrorModel::new(&study.errors, &sim.rail.section)?;
    let ctx = Context {
        surrogate: &sur,
        nominal: &ind,
        model: &model,
        limits: &study.limits,
    };
    let r = design(&ctx, &DesignSettings::layout(), &Silent);
    let (sigma_star_mm, tolerance_mm, active_limit, no_answer, direct_samples) = match r {
        Ok(d) => (
            Some(d.sigma_star * 1e3),
            Some(d.tolerance * 1e3),
            Some(d.active_limit),
            None,
            d.direct_samples,
        ),
        Err(e) => (None, None, None, Some(e.to_string()), 0),
    };
    Ok(Outcome {
        nominal: Nominal {
            max,
            min,
            mean,
            std,
        },
        nominal_contact_loss: ind.contact_loss,
        static_sag_m: sim.static_sag(),
        sigma_star_mm,
        tolerance_mm,
        active_limit,
        no_answer,
        direct_samples,
        elapsed_s: t0.elapsed().as_secs_f64(),
    })
}
