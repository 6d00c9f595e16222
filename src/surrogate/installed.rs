//! The high-fidelity side of the multi-fidelity Monte Carlo: one sample's installed section
//! (its stiffnesses and positions, `errors::assembly`) simulated directly. The installed
//! section is still linear in its support heights, so one bilateral run of two lanes (the
//! installed section at its design heights, and the response to the sample's height direction
//! w) gives its force a(t) + σ·h(t) for every σ exactly while it keeps contact: the first
//! touches and window moments along σ are then closed forms, as for the affine map. Where a
//! σ asked for loses contact, the penalty model is simulated at that σ.

use super::affine::AffineSurrogate;
use super::directional::{AffineMoments, Levels, Touches, along_series};
use crate::errors::assembly::AssemblyErrors;
use crate::model::ElementLibrary;
use crate::sim::run::LaneInputs;
use crate::sim::{ContactLaw, Indicators, SimError, Simulator};

/// One sample simulated directly: its installed simulator and its series along σ.
pub struct Installed {
    /// The simulator of the installed section.
    pub sim: Simulator,
    /// The height direction w of the free supports [m per unit σ].
    pub w: Vec<f64>,
    /// First touches along σ of a + σ·h.
    pub touches: Touches,
    /// Raw window moments along σ.
    pub moments: AffineMoments,
}

impl Installed {
    /// Simulates the installed section of `theta` with height direction `w` (two bilateral
    /// lanes), judged as `sur` judges the nominal section.
    pub fn new(
        sur: &AffineSurrogate,
        errors: &AssemblyErrors,
        theta: &[f64],
        w: Vec<f64>,
        levels: Levels,
        lib: &ElementLibrary,
    ) -> Result<Self, SimError> {
        let sim = sur.sim.installed(&errors.section(theta), lib)?;
        let ndof = sim.rail.ndof();
        let base = sim.static_rail(&vec![0.0; sim.supports()]);
        let mut dir = sim.rail.support_load(&sur.full_offsets(&w));
        sim.k_factor.solve_in_place(&mut dir);
        let mut profile = vec![0.0; 2 * ndof];
        for i in 0..ndof {
            profile[2 * i] = base[i];
            profile[2 * i + 1] = dir[i];
        }
        let (trace, _) = sim.run_lanes(&LaneInputs {
            profile: &profile,
            uplift: &[1.0, 0.0],
            law: ContactLaw::Bilateral,
            from: None,
            snapshot_every: 0,
            last: sim.steps,
        });
        let (a, h) = (trace.force_of(0), trace.force_of(1));
        let (touches, moments) = along_series(
            &a,
            &h,
            sim.window_steps.clone(),
            sim.law_from(),
            sur.relevant,
            levels,
        );
        Ok(Self {
            sim,
            w,
            touches,
            moments,
        })
    }

    /// The first σ at which the sample's force touches zero where the window can feel it
    /// (inside it, or outside it before the window end plus the filter's settle distance).
    pub fn affine_until(&self) -> f64 {
        self.touches.loss_window.min(self.touches.loss_outside)
    }

    /// Window indicators at σ [m] by a penalty simulation of the installed section at σ·w
    /// (what a σ at or beyond [`affine_until`](Self::affine_until) needs; below it the
    /// closed forms of `moments` are exact).
    pub fn simulate_at(&self, sigma: f64, sur: &AffineSurrogate) -> Indicators {
        let off: Vec<f64> = self.w.iter().map(|v| v * sigma).collect();
        let t = self.sim.simulate_offsets(&sur.full_offsets(&off));
        self.sim.indicators(&t.force)
    }
}
