//! Settings of one simulation run and of the evaluation window (study-file tables `[run]`
//! and `[window]`), with the docs/model.md defaults.

use serde::{Deserialize, Serialize};

use crate::model::{ModelError, check_positive, invalid};
use crate::units::short;

/// How the pantograph is brought into contact.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum StartProcedure {
    /// Static equilibrium of rail + pantograph + contact at `x_start_m` with the full uplift.
    StaticContact,
    /// Zero contact force at start, uplift rising linearly to its value over `ramp_s`.
    Ramp,
}

/// Initial velocity of the `static-contact` start.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum InitialVelocity {
    /// Every degree of freedom, rail and pantograph, starts with the velocity of the moving-load
    /// state, v·∂u_s/∂x_c (u_s the static rail–pantograph equilibrium with the contact at x_c),
    /// and the consistent acceleration: the start adds no transient of its own.
    MovingLoad,
    /// Everything starts at rest in the static equilibrium (the earlier procedure, for
    /// comparison): the contact point then slides at once along a rail whose slope is not zero.
    Rest,
}

/// Time integrator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Integrator {
    /// Newmark average acceleration (β = 1/4, γ = 1/2).
    Newmark,
    /// Hilber–Hughes–Taylor α method, α = `hht_alpha`.
    Hht,
}

/// How the rail's dynamics are solved.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Solver {
    /// Modal coordinates of the rail below `modal_cutoff_hz` plus the residual static
    /// flexibility of the discarded modes at the contact point.
    Modal,
    /// Full banded finite-element system, factorised once per run (the reference).
    Banded,
}

/// Where a run ends.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum StopAt {
    /// When the contact point leaves the window: nothing later changes the raw indicators; the
    /// filtered ones shift slightly (the backward filter pass starts at the window end).
    WindowEnd,
    /// When the contact point reaches the last support (docs/model.md's procedure, the reference).
    LastSupport,
}

/// One simulation run (study-file table `[run]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RunSettings {
    /// Train speed [km/h], in (0, 600]. Default 130.
    pub speed_kmh: f64,
    /// Start procedure. Default `static-contact`.
    pub start: StartProcedure,
    /// Start position of the contact point [m], in [0, section length). Default: the support
    /// after the end spans (9 m in the paper case).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub x_start_m: Option<f64>,
    /// Initial velocity of the `static-contact` start (the `ramp` start always starts at rest).
    /// Default `moving-load`.
    pub initial_velocity: InitialVelocity,
    /// Run-in distance after `x_start_m` [m], ≥ 0: `loss_any` judges contact losses only from
    /// x_start + run_in to the window end (losses in the window always count). Default: one
    /// regular span (`section.regular_span_m`; the longest span when `spans_m` is given).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub run_in_m: Option<f64>,
    /// Duration of the uplift ramp of the `ramp` start [s], > 0. Default 1.
    pub ramp_s: f64,
    /// Time step [ms], in (0, 10]. Default 0.5.
    pub dt_ms: f64,
    /// Time integrator. Default `newmark`.
    pub integrator: Integrator,
    /// α of HHT, in [−1/3, 0]. Default −0.05.
    pub hht_alpha: f64,
    /// Rail solver. Default `modal`.
    pub solver: Solver,
    /// Highest rail eigenfrequency kept by the modal solver [Hz], > 0. Default 150.
    pub modal_cutoff_hz: f64,
    /// Where the run ends. Default `last-support`.
    pub stop_at: StopAt,
}

impl Default for RunSettings {
    fn default() -> Self {
        Self {
            speed_kmh: 130.0,
            start: StartProcedure::StaticContact,
            x_start_m: None,
            initial_velocity: InitialVelocity::MovingLoad,
            run_in_m: None,
            ramp_s: 1.0,
            dt_ms: 0.5,
            integrator: Integrator::Newmark,
            hht_alpha: -0.05,
            solver: Solver::Modal,
            modal_cutoff_hz: 150.0,
            stop_at: StopAt::LastSupport,
        }
    }
}

impl RunSettings {
    /// Checks every field, naming the first offending key.
    pub fn validate(&self) -> Result<(), ModelError> {
        check_positive("run.speed_kmh", self.speed_kmh)?;
        if self.speed_kmh > 600.0 {
            return Err(invalid(
                "run.speed_kmh",
                self.speed_kmh,
                "must be ≤ 600 km/h",
            ));
        }
        check_positive("run.ramp_s", self.ramp_s)?;
        check_positive("run.dt_ms", self.dt_ms)?;
        if self.dt_ms > 10.0 {
            return Err(invalid("run.dt_ms", self.dt_ms, "must be ≤ 10 ms"));
        }
        if !(-1.0 / 3.0..=0.0).contains(&self.hht_alpha) {
            return Err(invalid(
                "run.hht_alpha",
                self.hht_alpha,
                "must be in [-1/3, 0]",
            ));
        }
        check_positive("run.modal_cutoff_hz", self.modal_cutoff_hz)?;
        if let Some(x) = self.x_start_m
            && !x.is_finite()
        {
            return Err(invalid("run.x_start_m", x, "must be finite"));
        }
        if let Some(x) = self.run_in_m
            && !(x.is_finite() && x >= 0.0)
        {
            return Err(invalid("run.run_in_m", x, "must be a finite length ≥ 0 m"));
        }
        Ok(())
    }

    /// Speed [m/s].
    pub fn speed(&self) -> f64 {
        self.speed_kmh / 3.6
    }

    /// Time step [s].
    pub fn dt(&self) -> f64 {
        self.dt_ms * 1e-3
    }
}

/// Evaluation window and filter (study-file table `[window]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WindowSettings {
    /// Number of central spans forming the window, ≥ 1. Default 25. Ignored if `start_m` and
    /// `end_m` are given.
    pub spans: usize,
    /// Explicit window start [m].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub start_m: Option<f64>,
    /// Explicit window end [m], > `start_m`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub end_m: Option<f64>,
    /// Cut-off of the low-pass filter [Hz], > 0 and below half the sampling rate. Default 20.
    pub filter_cutoff_hz: f64,
    /// Order of the Butterworth filter, 1..=8. Default 4.
    pub filter_order: usize,
}

impl Default for WindowSettings {
    fn default() -> Self {
        Self {
            spans: 25,
            start_m: None,
            end_m: None,
            filter_cutoff_hz: 20.0,
            filter_order: 4,
        }
    }
}

impl WindowSettings {
    /// Window [m] on a section with supports at `support_x`; checks it lies inside.
    pub fn resolve(&self, support_x: &[f64]) -> Result<(f64, f64), ModelError> {
        let len = *support_x.last().unwrap_or(&0.0);
        let (a, b) = match (self.start_m, self.end_m) {
            (Some(a), Some(b)) => (a, b),
            (None, None) => {
                let spans = support_x.len().saturating_sub(1);
                if self.spans == 0 || self.spans > spans {
                    return Err(invalid(
                        "window.spans",
                        self.spans,
                        &format!("must be between 1 and the number of spans ({spans})"),
                    ));
                }
                let first = (spans - self.spans) / 2;
                (support_x[first], support_x[first + self.spans])
            }
            (Some(_), None) => {
                return Err(invalid(
                    "window.end_m",
                    "missing",
                    "give both start_m and end_m",
                ));
            }
            (None, Some(_)) => {
                return Err(invalid(
                    "window.start_m",
                    "missing",
                    "give both start_m and end_m",
                ));
            }
        };
        if !(a.is_finite() && a >= 0.0 && a < len) {
            return Err(invalid(
                "window.start_m",
                a,
                &format!("must lie in [0, {}) m", short(len)),
            ));
        }
        if !(b.is_finite() && b > a && b <= len) {
            return Err(invalid(
                "window.end_m",
                b,
                &format!("must lie in ({}, {}] m", short(a), short(len)),
            ));
        }
        Ok((a, b))
    }

    /// Checks the filter fields.
    pub fn validate(&self, dt: f64) -> Result<(), ModelError> {
        check_positive("window.filter_cutoff_hz", self.filter_cutoff_hz)?;
        if self.filter_cutoff_hz >= 0.5 / dt {
            return Err(invalid(
                "window.filter_cutoff_hz",
                self.filter_cutoff_hz,
                "must be below half the sampling rate 1/(2 dt)",
            ));
        }
        if !(1..=8).contains(&self.filter_order) {
            return Err(invalid(
                "window.filter_order",
                self.filter_order,
                "must be 1..=8",
            ));
        }
        Ok(())
    }
}
