//! A prepared simulator: the assembled model, its factorisations or modal basis, the contact
//! point of every time step, and the filter. Built once per study; immutable and shareable
//! between threads.

use serde::{Deserialize, Serialize};

use super::SimError;
use super::banded::BandedData;
use super::filter::Iir;
use super::indicators::{self, Indicators, LossScope};
use super::modal::ModalData;
use super::newmark::Coeffs;
use super::pantograph::PanStep;
use super::settings::{RunSettings, Solver, StartProcedure, StopAt, WindowSettings};
use super::shared::SharedParts;
use crate::model::band::BandLdlt;
use crate::model::modal::modal_basis;
use crate::model::{
    ContactSettings, ContactShape, DampingSettings, ElementLibrary, FlangeSettings, ModelError,
    Pantograph, PantographSettings, RailModel, RailSettings, Section, SectionSettings, invalid,
};

/// Everything a single simulation depends on (the physical tables of a study file).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ModelSettings {
    /// `[section]`.
    pub section: SectionSettings,
    /// `[rail]`.
    pub rail: RailSettings,
    /// `[flange]`.
    pub flange: FlangeSettings,
    /// `[damping]`.
    pub damping: DampingSettings,
    /// `[pantograph]`.
    pub pantograph: PantographSettings,
    /// `[contact]`.
    pub contact: ContactSettings,
    /// `[run]`.
    pub run: RunSettings,
    /// `[window]`.
    pub window: WindowSettings,
}

/// Rail solver data.
#[derive(Debug, Clone)]
pub(crate) enum Backend {
    Modal(Box<ModalData>),
    Banded(Box<BandedData>),
}

/// Where a run starts and ends and how many time steps it takes: from the settings and the
/// section alone, before anything large is built (the study's budgets judge it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunExtent {
    /// Window [m].
    pub window: (f64, f64),
    /// Start position of the contact point [m].
    pub x_start: f64,
    /// Last position of the contact point [m].
    pub x_end: f64,
    /// Number of time steps, as a float (it may be far beyond any `usize` a run could hold).
    pub steps: f64,
}

/// The [`RunExtent`] of settings `s` on `section` (built from `s.section`); checks the window,
/// the filter against the time step and the start position.
pub fn run_extent(s: &ModelSettings, section: &Section) -> Result<RunExtent, ModelError> {
    let window = s.window.resolve(&section.support_x)?;
    let dt = s.run.dt();
    s.window.validate(dt)?;
    let speed = s.run.speed();
    let len = section.length();
    let x_start = match s.run.x_start_m {
        Some(x) => x,
        None => section.support_x[s.section.end_spans_m.len().min(section.supports() - 1)],
    };
    if !(0.0..len).contains(&x_start) {
        return Err(invalid(
            "run.x_start_m",
            x_start,
            &format!("must lie in [0, {}) m", crate::units::short(len)),
        ));
    }
    if x_start > window.0 {
        return Err(invalid(
            "run.x_start_m",
            x_start,
            &format!(
                "must not lie after the window start {} m",
                crate::units::short(window.0)
            ),
        ));
    }
    let x_end = match s.run.stop_at {
        StopAt::WindowEnd => window.1,
        StopAt::LastSupport => len,
    };
    let steps = ((x_end - x_start) / (speed * dt) - 1e-9).ceil().max(1.0);
    check_run_in_and_ramp(&s.run, len, (x_end - x_start) / speed)?;
    Ok(RunExtent {
        window,
        x_start,
        x_end,
        steps,
    })
}

/// The run-in of settings `s`: `run.run_in_m`, by default the longest span.
fn run_in(s: &ModelSettings) -> f64 {
    match s.run.run_in_m {
        Some(r) => r,
        None => match &s.section.spans_m {
            Some(sp) => sp.iter().copied().fold(0.0, f64::max),
            None => s.section.regular_span_m,
        },
    }
}

/// Where a run starts and how long its run-in is, as the simulator derives them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Start {
    /// Start position of the contact point [m].
    pub x_start: f64,
    /// Run-in after the start [m].
    pub run_in: f64,
}

/// The [`Start`] a simulator of settings `s` derives, from the settings and the section alone
/// (cheap: before the model is built), with the section's and the run's checks.
pub fn start(s: &ModelSettings) -> Result<Start, SimError> {
    s.run.validate()?;
    let section = Section::new(&s.section)?;
    let e = run_extent(s, &section)?;
    Ok(Start {
        x_start: e.x_start,
        run_in: run_in(s),
    })
}

/// Refuses a run-in longer than the section `len` [m] (no loss could count before the window
/// end) and a `ramp` start whose ramp outlasts the run of `duration` [s] (the uplift would never
/// reach F0: every force 0 N at `ramp_s = 1e308`, issue 20).
fn check_run_in_and_ramp(run: &RunSettings, len: f64, duration: f64) -> Result<(), ModelError> {
    if let Some(r) = run.run_in_m
        && r > len
    {
        return Err(invalid(
            "run.run_in_m",
            r,
            &format!(
                "must not exceed the section length {} m",
                crate::units::short(len)
            ),
        ));
    }
    if run.start == StartProcedure::Ramp && run.ramp_s > duration {
        return Err(invalid(
            "run.ramp_s",
            run.ramp_s,
            &format!(
                "the uplift ramp of the ramp start must end within the run, which lasts {} s \
                 (from x_start to the run's end at speed_kmh)",
                crate::units::short((duration * 1e3).round() / 1e3)
            ),
        ));
    }
    Ok(())
}

/// A prepared simulator.
#[derive(Debug, Clone)]
pub struct Simulator {
    /// The assembled rail.
    pub rail: RailModel,
    /// The settings it was built from.
    pub settings: ModelSettings,
    /// Penalty stiffness [N/m].
    pub kp: f64,
    /// Window [m].
    pub window: (f64, f64),
    /// Start position of the contact point [m].
    pub x_start: f64,
    /// Last position of the contact point [m].
    pub x_end: f64,
    /// Speed [m/s].
    pub speed: f64,
    /// Time step [s].
    pub dt: f64,
    /// Number of time steps; records are 0..=steps.
    pub steps: usize,
    /// Records whose contact point lies in the window.
    pub window_steps: std::ops::Range<usize>,
    /// The low-pass filter of the indicators.
    pub filter: Iir,
    pub(crate) shapes: Vec<ContactShape>,
    /// Contact shapes one step before and after x_start (clamped to the section) and the time
    /// [s] between them: the central difference of the static state that gives the moving-load
    /// initial velocity.
    pub(crate) start_stencil: (ContactShape, ContactShape, f64),
    /// Run-in after x_start [m] before which a loss does not count for `loss_any`.
    pub run_in: f64,
    pub(crate) k_factor: BandLdlt,
    pub(crate) backend: Backend,
    pub(crate) pan: PanStep,
    /// Nominal static equilibrium of the rail (no pantograph) [m, rad].
    pub u_static: Vec<f64>,
}

impl Simulator {
    /// Where its run starts and its run-in.
    pub fn start(&self) -> Start {
        Start {
            x_start: self.x_start,
            run_in: self.run_in,
        }
    }

    /// Validates the settings and prepares the model.
    pub fn new(s: &ModelSettings) -> Result<Self, SimError> {
        Self::with_shared(s, &SharedParts::new())
    }

    /// [`Simulator::new`] taking element matrices and the filter from `parts` (built there on
    /// first use): the same simulator bit for bit, for a span study's many layouts.
    pub fn with_shared(s: &ModelSettings, parts: &SharedParts) -> Result<Self, SimError> {
        s.run.validate()?;
        s.pantograph.validate()?;
        s.contact.validate()?;
        let section = Section::new(&s.section)?;
        let RunExtent {
            window,
            x_start,
            x_end,
            steps,
        } = run_extent(s, &section)?;
        let steps = steps as usize;
        let rail =
            RailModel::with_library(&section, &s.rail, &s.flange, &s.damping, &parts.elements)?;
        let dt = s.run.dt();
        let speed = s.run.speed();
        let xs = |n: usize| x_start + speed * dt * n as f64;
        let first = (0..=steps)
            .find(|&n| xs(n) >= window.0 - 1e-9)
            .unwrap_or(steps + 1);
        let last = (0..=steps)
            .rfind(|&n| xs(n) <= window.1 + 1e-9)
            .unwrap_or(0);
        let window_steps = first..(last + 1).max(first);
        if window_steps.is_empty() {
            return Err(invalid("window.end_m", window.1, "the window holds no time step").into());
        }
        let filter = parts
            .filter(s.window.filter_order, s.window.filter_cutoff_hz, 1.0 / dt)
            .map_err(|why| invalid("window.filter_cutoff_hz", s.window.filter_cutoff_hz, &why))?;
        let coeffs = Coeffs::new(s.run.integrator, dt, s.run.hht_alpha);
        let pan = PanStep::new(&Pantograph::new(&s.pantograph), coeffs);
        let RailParts {
            shapes,
            start_stencil,
            k_factor,
            backend,
            u_static,
        } = RailParts::new(&rail, s, x_start, steps)?;
        Ok(Self {
            kp: s.contact.stiffness_n_per_m,
            settings: s.clone(),
            rail,
            window,
            x_start,
            x_end,
            speed,
            dt,
            steps,
            window_steps,
            filter,
            shapes,
            start_stencil,
            run_in: run_in(s),
            k_factor,
            backend,
            pan,
            u_static,
        })
    }

    /// The simulator of the same run (window, start, time steps, filter, pantograph) on the
    /// installed section `section`: this simulator's section with its supports' stiffnesses
    /// changed or its supports and flanges moved along the track (in their order), meshed by
    /// [`Mesh::follow`](crate::model::Mesh::follow) so that the mesh keeps its topology. The
    /// window and the start stay where the nominal section puts them. On the nominal section
    /// itself it equals this simulator bit for bit.
    pub fn installed(&self, section: &Section, lib: &ElementLibrary) -> Result<Self, SimError> {
        let s = &self.settings;
        let mesh = self
            .rail
            .mesh
            .follow(&self.rail.section, section)
            .ok_or_else(|| SimError::Invalid {
                key: "errors".into(),
                value: "moved supports or flanges".into(),
                why: "the installed section must keep the order of its supports and flanges".into(),
            })?;
        let rail = RailModel::on_mesh(section, mesh, &s.rail, &s.flange, &s.damping, lib)?;
        let parts = match RailParts::new(&rail, s, self.x_start, self.steps) {
            // random stiffnesses split the clustered modes of a regular rail, and a mode's
            // residual can exceed the bound measured on regular sections (5.4e-8 against
            // 2.2e-8 seen): such an installed section is simulated by the banded solver, which
            // has no modes to check (the same physics without the modal truncation)
            Err(SimError::Model(
                ModelError::ModeResidual { .. } | ModelError::ModeOutsideSlice { .. },
            )) => {
                let mut banded = s.clone();
                banded.run.solver = Solver::Banded;
                RailParts::new(&rail, &banded, self.x_start, self.steps)?
            }
            r => r?,
        };
        Ok(Self {
            rail,
            shapes: parts.shapes,
            start_stencil: parts.start_stencil,
            k_factor: parts.k_factor,
            backend: parts.backend,
            u_static: parts.u_static,
            settings: self.settings.clone(),
            filter: self.filter.clone(),
            pan: self.pan.clone(),
            window_steps: self.window_steps.clone(),
            ..*self
        })
    }

    /// First record that counts for `loss_any` (contact lost anywhere before the window end):
    /// the first record at or after x_start + `run.run_in_m` (default one regular span), and for
    /// the `ramp` start not before the end of the ramp (t ≥ `ramp_s`). Losses before it belong
    /// to the start procedure, not to the section: during the ramp the force starts at zero by
    /// construction and the uplift is below F0 (on the paper case at 130 km/h the head leaves
    /// the rail at x = 10.9–16.0 m, with less than 20 N of uplift). Losses inside the window
    /// always count (see [`loss_scope`](Self::loss_scope)). A loss before this record that
    /// changes the window response still sends a surrogate sample to direct simulation.
    pub fn loss_from(&self) -> usize {
        let run_in = (self.run_in / (self.speed * self.dt) - 1e-9)
            .ceil()
            .max(0.0) as usize;
        let ramp = match self.settings.run.start {
            StartProcedure::Ramp => {
                (self.settings.run.ramp_s / self.dt - 1e-9).ceil().max(0.0) as usize
            }
            StartProcedure::StaticContact => 0,
        };
        run_in
            .max(ramp)
            .clamp(self.law_from(), self.steps.max(self.law_from()))
    }

    /// First record whose force comes out of the contact law (where max(0, ·) can act):
    /// 1 for the `ramp` start, whose record 0 is set to zero force, 0 otherwise. The surrogate
    /// trusts its prediction only while it stays positive from here on.
    pub fn law_from(&self) -> usize {
        match self.settings.run.start {
            StartProcedure::Ramp => 1,
            StartProcedure::StaticContact => 0,
        }
    }

    /// Records that can count as contact loss: from [`law_from`](Self::law_from) on, and for
    /// `loss_any` from [`loss_from`](Self::loss_from) or the window start, whichever is first.
    pub fn loss_scope(&self) -> LossScope {
        LossScope {
            law_from: self.law_from(),
            any_from: self.loss_from(),
        }
    }

    /// Window indicators of a raw force series of records 0..=steps, filtering it.
    pub fn indicators(&self, force: &[f64]) -> Indicators {
        let mut i = indicators::compute(
            force,
            self.window_steps.clone(),
            self.loss_scope(),
            &self.filter,
        );
        i.first_loss_x_m = self.first_loss_x(force);
        i
    }

    /// Window indicators of a raw force series and its filtered version.
    pub fn indicators_filtered(&self, force: &[f64], filtered: &[f64]) -> Indicators {
        let mut i = indicators::from_series(
            force,
            filtered,
            self.window_steps.clone(),
            self.loss_scope(),
        );
        i.first_loss_x_m = self.first_loss_x(force);
        i
    }

    /// Contact-point position [m] of the first record without contact that `loss_any` judges.
    fn first_loss_x(&self, force: &[f64]) -> Option<f64> {
        indicators::first_loss_record(force, self.window_steps.clone(), self.loss_scope())
            .map(|n| self.position(n))
    }

    /// Highest rail eigenfrequency kept by the modal solver [Hz] (None for the banded solver).
    pub fn highest_mode_hz(&self) -> Option<f64> {
        match &self.backend {
            Backend::Modal(m) => m
                .basis
                .omega2
                .last()
                .map(|w2| w2.sqrt() / (2.0 * std::f64::consts::PI)),
            Backend::Banded(_) => None,
        }
    }

    /// Number of supports.
    pub fn supports(&self) -> usize {
        self.rail.section.supports()
    }

    /// Number of modes of the modal solver (None for the banded solver).
    pub fn modes(&self) -> Option<usize> {
        match &self.backend {
            Backend::Modal(m) => Some(m.basis.modes),
            Backend::Banded(_) => None,
        }
    }

    /// Time [s] of record `n`.
    pub fn time(&self, n: usize) -> f64 {
        self.dt * n as f64
    }

    /// Contact-point position [m] of record `n`.
    pub fn position(&self, n: usize) -> f64 {
        self.x_start + self.speed * self.time(n)
    }

    /// Checks a vector of support offsets [m]: one per support, finite, zero at both ends.
    /// Checks support offsets [m]: one per support, finite, |δ| ≤ 1 m, end supports 0.
    pub fn check_offsets(&self, offsets: &[f64]) -> Result<(), SimError> {
        self.check_offsets_at(offsets).map_err(|(_, e)| e)
    }

    /// [`check_offsets`](Self::check_offsets), with the support (counted from 0) an error is
    /// about (None for a wrong count).
    pub fn check_offsets_at(&self, offsets: &[f64]) -> Result<(), (Option<usize>, SimError)> {
        let n = self.supports();
        if offsets.len() != n {
            return Err((
                None,
                SimError::Invalid {
                    key: "offsets".into(),
                    value: format!("{} values", offsets.len()),
                    why: format!("need one offset per support: {n}"),
                },
            ));
        }
        for (i, &d) in offsets.iter().enumerate() {
            if !d.is_finite() {
                return Err((
                    Some(i),
                    SimError::Invalid {
                        key: format!("offset of support {i} (counted from 0)"),
                        value: d.to_string(),
                        why: "must be a finite number".into(),
                    },
                ));
            }
            if d.abs() > MAX_OFFSET_M {
                return Err((
                    Some(i),
                    SimError::Invalid {
                        key: format!("offset of support {i} (counted from 0)"),
                        value: if d.abs() < 1e4 {
                            format!("{} mm", d * 1e3)
                        } else {
                            format!("{:e} mm", d * 1e3)
                        },
                        why: "must be within ±1000 mm (a support height error, not a survey datum)"
                            .into(),
                    },
                ));
            }
        }
        for i in [0, n - 1] {
            if offsets[i] != 0.0 {
                return Err((
                    Some(i),
                    SimError::Invalid {
                        key: format!("offset of support {i} (end support, counted from 0)"),
                        value: format!("{} mm", offsets[i] * 1e3),
                        why: "the end supports are fixed: must be 0".into(),
                    },
                ));
            }
        }
        Ok(())
    }

    /// Static equilibrium of the rail alone with support height offsets `offsets` [m].
    pub fn static_rail(&self, offsets: &[f64]) -> Vec<f64> {
        let mut f = self.rail.f_gravity.clone();
        let h: Vec<f64> = self
            .rail
            .section
            .support_height
            .iter()
            .zip(offsets)
            .map(|(a, b)| a + b)
            .collect();
        let fh = self.rail.support_load(&h);
        f.iter_mut().zip(&fh).for_each(|(a, b)| *a += b);
        self.k_factor.solve_in_place(&mut f);
        f
    }

    /// Static deflection of the rail per metre of raise of support `s` [m/m].
    pub fn support_influence(&self, s: usize) -> Vec<f64> {
        let mut f = vec![0.0; self.rail.ndof()];
        let (dof, k) = self.rail.support_unit_load(s);
        f[dof] = k;
        self.k_factor.solve_in_place(&mut f);
        f
    }

    /// Support reactions k (h − w) [N] of a static rail displacement `u`.
    pub fn support_reactions(&self, u: &[f64], offsets: &[f64]) -> Vec<f64> {
        let sec = &self.rail.section;
        self.rail
            .mesh
            .support_node
            .iter()
            .enumerate()
            .map(|(s, &node)| {
                sec.stiffness_of(s) * (sec.support_height[s] + offsets[s] - u[2 * node])
            })
            .collect()
    }
}

/// What a simulator derives from its rail model: the contact shape of every record, the
/// start stencil, the static factorisation, the solver data and the static equilibrium.
struct RailParts {
    shapes: Vec<ContactShape>,
    start_stencil: (ContactShape, ContactShape, f64),
    k_factor: BandLdlt,
    backend: Backend,
    u_static: Vec<f64>,
}

impl RailParts {
    fn new(
        rail: &RailModel,
        s: &ModelSettings,
        x_start: f64,
        steps: usize,
    ) -> Result<Self, SimError> {
        let dt = s.run.dt();
        let speed = s.run.speed();
        let len = rail.section.length();
        let mut shapes = Vec::with_capacity(steps + 1);
        let mut hint = 0;
        for n in 0..=steps {
            let x = (x_start + speed * dt * n as f64).min(len);
            let cs = rail.contact_shape(x, hint);
            hint = cs.element;
            shapes.push(cs);
        }
        let h = speed * dt;
        let (x_lo, x_hi) = ((x_start - h).max(0.0), (x_start + h).min(len));
        let start_stencil = (
            rail.contact_shape(x_lo, 0),
            rail.contact_shape(x_hi, 0),
            (x_hi - x_lo) / speed,
        );
        let coeffs = Coeffs::new(s.run.integrator, dt, s.run.hht_alpha);
        let k_factor = rail.k.ldlt().ok_or(ModelError::Singular {
            what: "rail stiffness",
        })?;
        let backend = match s.run.solver {
            Solver::Banded => Backend::Banded(Box::new(BandedData::new(rail, coeffs)?)),
            Solver::Modal => {
                let basis = modal_basis(&rail.k, &rail.m, s.run.modal_cutoff_hz, rail.ndof())?;
                Backend::Modal(Box::new(ModalData::new(basis, rail.rayleigh, coeffs)))
            }
        };
        let mut u_static = rail.f_gravity.clone();
        let fh = rail.support_load(&rail.section.support_height);
        u_static.iter_mut().zip(&fh).for_each(|(a, b)| *a += b);
        k_factor.solve_in_place(&mut u_static);
        Ok(Self {
            shapes,
            start_stencil,
            k_factor,
            backend,
            u_static,
        })
    }
}

/// The largest support offset a section accepts [m] (1000 mm, as the largest σ).
pub const MAX_OFFSET_M: f64 = 1.0;
