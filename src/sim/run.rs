//! The time loop: static start, Newmark/HHT steps with the contact force resolved exactly
//! inside each step, for one or several lanes in lock-step.
//!
//! Contact status inside a step: with the free (no-contact) prediction of the step, the gap at
//! the contact point is g₀ per lane, and a contact force F changes it to g₀ − c F with the
//! compliance c > 0 of rail, head and residual flexibility. The penalty law F = k_p max(0, g)
//! therefore has the unique solution F = k_p max(0, g₀) / (1 + k_p c): the status is decided by
//! the sign of g₀ and the step is solved with the status it ends with, never carried over.

use super::banded::BandedLanes;
use super::lanes::RailLanes;
use super::modal::ModalLanes;
use super::pantograph::PanLanes;
use super::settings::{InitialVelocity, StartProcedure};
use super::system::{Backend, Simulator};
use crate::model::ContactShape;
use crate::progress::Observe;

/// How often a run reports its progress: at most this many calls per run (every
/// ⌈steps / `PROGRESS_CALLS`⌉ steps, and at the last step).
pub const PROGRESS_CALLS: usize = 200;

/// How the contact force follows from the gap.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ContactLaw {
    /// F = k_p max(0, gap): the physical model.
    Penalty,
    /// F = k_p gap, also when negative: the linear model whose response is affine in the offsets.
    Bilateral,
}

/// A stored state of all lanes at one record, layout `[k][lane]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Snapshot {
    /// Record index.
    pub step: usize,
    /// Number of lanes.
    pub lanes: usize,
    /// Rail state, pantograph state, previous contact force, previous uplift.
    pub data: Vec<f64>,
}

impl Snapshot {
    /// One-lane state Σ wₗ · lane l (exact for a linear run: the state is affine in the inputs).
    pub fn combine(&self, weights: &[f64]) -> Snapshot {
        assert_eq!(weights.len(), self.lanes);
        let data = self
            .data
            .chunks_exact(self.lanes)
            .map(|c| c.iter().zip(weights).map(|(a, b)| a * b).sum())
            .collect();
        Snapshot {
            step: self.step,
            lanes: 1,
            data,
        }
    }
}

/// Time series of one run, layout `[record][lane]`, records `first..=steps`.
#[derive(Debug, Clone, PartialEq)]
pub struct Trace {
    /// Number of lanes.
    pub lanes: usize,
    /// First record held.
    pub first: usize,
    /// Contact force [N].
    pub force: Vec<f64>,
    /// Head height z₁ [m].
    pub head: Vec<f64>,
    /// Rail height at the contact point [m].
    pub rail: Vec<f64>,
}

impl Trace {
    /// Contact force of `lane` over records `first..`.
    pub fn force_of(&self, lane: usize) -> Vec<f64> {
        self.force
            .iter()
            .skip(lane)
            .step_by(self.lanes)
            .copied()
            .collect()
    }
}

/// Inputs of a lane-batched run.
pub struct LaneInputs<'a> {
    /// Static rail displacement of each lane, layout `[dof][lane]` [m, rad].
    pub profile: &'a [f64],
    /// Uplift multiplier of each lane (1 = the pantograph's uplift, 0 = none).
    pub uplift: &'a [f64],
    /// Contact law.
    pub law: ContactLaw,
    /// Start from this snapshot instead of the start procedure.
    pub from: Option<&'a Snapshot>,
    /// Store a snapshot every this many records (0 = never).
    pub snapshot_every: usize,
    /// Stop after this record (≤ steps).
    pub last: usize,
}

impl Simulator {
    /// Uplift [N] at time `t` [s] for a lane with multiplier 1.
    pub fn uplift_at(&self, t: f64) -> f64 {
        let f0 = self.settings.pantograph.uplift_n;
        match self.settings.run.start {
            StartProcedure::StaticContact => f0,
            StartProcedure::Ramp => f0 * (t / self.settings.run.ramp_s).min(1.0),
        }
    }

    /// Runs several lanes in lock-step. Returns the trace and the snapshots taken.
    pub fn run_lanes(&self, inp: &LaneInputs) -> (Trace, Vec<Snapshot>) {
        self.run_lanes_observed(inp, None)
    }

    /// [`run_lanes`](Self::run_lanes) reporting its progress to `progress`: one phase
    /// "time steps" of the run's steps, at most [`PROGRESS_CALLS`] `inc` calls whose counts
    /// add up to the steps (a run of no step reports one empty phase). Without it (None) the
    /// time loop does one test of an empty option per step and nothing else; with it, nothing
    /// is allocated per step. The results are the same bit for bit either way.
    pub fn run_lanes_observed(
        &self,
        inp: &LaneInputs,
        progress: Option<&dyn Observe>,
    ) -> (Trace, Vec<Snapshot>) {
        let r = inp.uplift.len();
        match &self.backend {
            Backend::Modal(d) => self.run_with(ModalLanes::new(d, r), inp, progress),
            Backend::Banded(d) => self.run_with(BandedLanes::new(d, r), inp, progress),
        }
    }

    pub(crate) fn run_with<R: RailLanes>(
        &self,
        mut rail: R,
        inp: &LaneInputs,
        progress: Option<&dyn Observe>,
    ) -> (Trace, Vec<Snapshot>) {
        let r = rail.lanes();
        let kp = self.kp;
        let mut pan = PanLanes::new(&self.pan, r);
        // Stage-spring preload (design uplift) of a lane with uplift multiplier 1.
        let pre = self.settings.pantograph.uplift_n;
        let mut f_prev = vec![0.0; r];
        let mut u_prev = vec![0.0; r];
        let mut d0 = vec![0.0; r];
        let mut fnew = vec![0.0; r];
        let ws = |cs: &ContactShape, l: usize| -> f64 {
            (0..4)
                .map(|k| cs.n[k] * inp.profile[(cs.dof + k) * r + l])
                .sum()
        };
        let law = |g0: f64, c: f64| -> f64 {
            match inp.law {
                ContactLaw::Penalty if g0 <= 0.0 => 0.0,
                _ => kp * g0 / (1.0 + kp * c),
            }
        };
        let first = inp.from.map_or(0, |s| s.step);
        let last = inp.last.min(self.steps);
        let cap = (last + 1 - first) * r;
        let mut trace = Trace {
            lanes: r,
            first,
            force: Vec::with_capacity(cap),
            head: Vec::with_capacity(cap),
            rail: Vec::with_capacity(cap),
        };
        let mut snaps = Vec::new();
        let cs0 = &self.shapes[first];
        match inp.from {
            Some(s) => {
                assert_eq!(s.lanes, r);
                let nr = rail.state_len() * r;
                rail.load(&s.data[..nr]);
                let p = &s.data[nr..];
                // pantograph state stored as [quantity][mass][lane]; held as [lane][mass]
                for (q, dst) in [&mut pan.z, &mut pan.v, &mut pan.a].into_iter().enumerate() {
                    for i in 0..3 {
                        for l in 0..r {
                            dst[3 * l + i] = p[(3 * q + i) * r + l];
                        }
                    }
                }
                f_prev.copy_from_slice(&p[9 * r..10 * r]);
                u_prev.copy_from_slice(&p[10 * r..11 * r]);
                // The rail height at the contact point is not part of the state: the first
                // record of a resumed run carries NaN there (callers hold it from before).
                for l in 0..r {
                    trace.force.push(f_prev[l]);
                    trace.head.push(pan.z[3 * l]);
                    trace.rail.push(f64::NAN);
                }
            }
            None => match self.settings.run.start {
                StartProcedure::StaticContact => {
                    let cr = rail.static_compliance(cs0);
                    let mut head0 = vec![0.0; r];
                    let mut cp = 0.0;
                    for l in 0..r {
                        let u = self.uplift_at(0.0) * inp.uplift[l];
                        let (p0, c) = pan.static_head(u, pre * inp.uplift[l]);
                        (head0[l], cp) = (p0, c);
                        let w = ws(cs0, l);
                        fnew[l] = law(p0 - w, cr + cp);
                        pan.set_static(l, u, pre * inp.uplift[l], fnew[l]);
                        u_prev[l] = u;
                        trace.force.push(fnew[l]);
                        trace.head.push(pan.z[3 * l]);
                        trace.rail.push(w + cr * fnew[l]);
                    }
                    rail.set_static(cs0, &fnew);
                    if self.settings.run.initial_velocity == InitialVelocity::MovingLoad {
                        // Central difference of the static state one step before and after
                        // x_start. A lane in contact (or bilateral) follows the unclamped
                        // static force, so the penalty start of a sample in contact equals
                        // the affine combination of the bilateral lanes exactly; a penalty
                        // lane out of contact keeps force 0 and its static state does not move.
                        let (lo, hi, span_t) = &self.start_stencil;
                        let (c_lo, c_hi) = (rail.static_compliance(lo), rail.static_compliance(hi));
                        let mut f_lo = vec![0.0; r];
                        let mut f_hi = vec![0.0; r];
                        for l in 0..r {
                            if inp.law == ContactLaw::Bilateral || fnew[l] > 0.0 {
                                let stat = |cs: &ContactShape, c: f64| {
                                    kp * (head0[l] - ws(cs, l)) / (1.0 + kp * (c + cp))
                                };
                                f_lo[l] = stat(lo, c_lo);
                                f_hi[l] = stat(hi, c_hi);
                            }
                            pan.set_moving(l, (f_hi[l] - f_lo[l]) / span_t);
                        }
                        rail.set_moving(lo, &f_lo, hi, &f_hi, *span_t);
                    }
                    f_prev.copy_from_slice(&fnew);
                }
                StartProcedure::Ramp => {
                    rail.set_rest();
                    for l in 0..r {
                        let w = ws(cs0, l);
                        pan.set_touching(l, w, pre * inp.uplift[l]);
                        u_prev[l] = 0.0;
                        trace.force.push(0.0);
                        trace.head.push(w);
                        trace.rail.push(w);
                    }
                }
            },
        }
        rail.begin(cs0);
        let take = |n: usize, rail: &R, pan: &PanLanes, f: &[f64], u: &[f64]| -> Snapshot {
            let mut data = Vec::with_capacity((rail.state_len() + 11) * r);
            rail.save(&mut data);
            for x in [&pan.z, &pan.v, &pan.a] {
                for i in 0..3 {
                    data.extend((0..r).map(|l| x[3 * l + i]));
                }
            }
            data.extend_from_slice(f);
            data.extend_from_slice(u);
            Snapshot {
                step: n,
                lanes: r,
                data,
            }
        };
        if inp.snapshot_every > 0 && first.is_multiple_of(inp.snapshot_every) {
            snaps.push(take(first, &rail, &pan, &f_prev, &u_prev));
        }
        let total = last.saturating_sub(first);
        let stride = total.div_ceil(PROGRESS_CALLS).max(1);
        if let Some(p) = progress {
            p.start("time steps", total);
        }
        let mut reported = 0;
        for n in first..last {
            let cs = &self.shapes[n + 1];
            let u1 = self.uplift_at(self.time(n + 1));
            let cr = rail.predict(cs, &f_prev, &mut d0);
            let rho = rail.residual(cs);
            let cp = pan.compliance();
            for l in 0..r {
                let ul = u1 * inp.uplift[l];
                let p0 = pan.predict(l, ul, u_prev[l], f_prev[l], pre * inp.uplift[l]);
                let w = ws(cs, l);
                let f = law(p0 - w - d0[l], cr + cp + rho);
                fnew[l] = f;
                let head = pan.correct(l, f);
                u_prev[l] = ul;
                trace.force.push(f);
                trace.head.push(head);
                trace.rail.push(w + d0[l] + (cr + rho) * f);
            }
            rail.correct(cs, &fnew);
            std::mem::swap(&mut f_prev, &mut fnew);
            if inp.snapshot_every > 0 && (n + 1).is_multiple_of(inp.snapshot_every) {
                snaps.push(take(n + 1, &rail, &pan, &f_prev, &u_prev));
            }
            if let Some(p) = progress {
                let done = n + 1 - first;
                if done.is_multiple_of(stride) || n + 1 == last {
                    p.inc(done - reported);
                    reported = done;
                }
            }
        }
        if let Some(p) = progress {
            p.finish();
        }
        (trace, snaps)
    }

    /// One nonlinear simulation of the section with support offsets `offsets` [m] (one per
    /// support, zero at both ends). Returns the full trace.
    pub fn simulate_offsets(&self, offsets: &[f64]) -> Trace {
        self.simulate_offsets_observed(offsets, None)
    }

    /// [`simulate_offsets`](Self::simulate_offsets) reporting its time steps to `progress` (see [`run_lanes_observed`](Self::run_lanes_observed)); the same
    /// trace bit for bit.
    pub fn simulate_offsets_observed(
        &self,
        offsets: &[f64],
        progress: Option<&dyn Observe>,
    ) -> Trace {
        let profile = self.static_rail(offsets);
        self.run_lanes_observed(
            &LaneInputs {
                profile: &profile,
                uplift: &[1.0],
                law: ContactLaw::Penalty,
                from: None,
                snapshot_every: 0,
                last: self.steps,
            },
            progress,
        )
        .0
    }
}
