//! F(t; δ) = F_nom(t) + g(t)·δ while the head stays in contact (docs/model.md, "The property the
//! tool rests on"). The rail, supports and pantograph are linear and the offsets δ enter only
//! through the static rail profile under the contact point, so one lock-step run of the *bilateral*
//! contact model (F = k_p·gap, negative allowed) with 1 + (free supports) lanes gives F_nom and
//! every column of g at once. For a sample whose prediction stays > 0 at every record, the penalty
//! model takes the same path (the max(0, ·) never acts), so the prediction *is* the simulation. Any
//! other sample loses contact for certain at its first non-positive record; it is simulated
//! directly with the penalty model, resumed from the stored state (nominal state + sensitivity
//! states · δ) at the last snapshot before that record.

use super::rows::Batch;
use serde::Serialize;

use crate::sim::filter::FiltFiltWorkspace;
use crate::sim::indicators::Indicators;
use crate::sim::run::LaneInputs;
use crate::sim::{ContactLaw, Simulator, Snapshot};

/// How a sample's indicators were obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SampleMethod {
    /// From the affine prediction (exact: contact never lost).
    Surrogate,
    /// Direct nonlinear simulation (from a stored state, or from the start).
    Direct,
}

impl SampleMethod {
    /// Name written to samples.csv.
    pub fn as_str(&self) -> &'static str {
        match self {
            SampleMethod::Surrogate => "surrogate",
            SampleMethod::Direct => "direct",
        }
    }
}

/// Indicators of one sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SampleResult {
    /// Window indicators.
    pub indicators: Indicators,
    /// How they were obtained.
    pub method: SampleMethod,
}

/// The affine map of one prepared simulator.
pub struct AffineSurrogate<'a> {
    pub(super) sim: &'a Simulator,
    /// Supports that receive offsets (all but the two ends).
    pub(super) free: Vec<usize>,
    pub(super) records: usize,
    /// Records that can move the window indicators: up to the window end plus the filter's
    /// settle distance ([`FILTER_REACH_EPS`]); a predicted loss at or after it does not send a
    /// sample to direct simulation.
    pub(super) relevant: usize,
    /// Nominal (bilateral) force at every record [N].
    pub(super) f_nom: Vec<f64>,
    /// Sensitivities [N/m], layout `[record][k]` over the free supports.
    pub(super) g: Vec<f64>,
    /// Filtered nominal force over the window records [N].
    pub(super) ff_nom: Vec<f64>,
    /// Filtered sensitivities over the window records [N/m], `[w][k]`.
    pub(super) gf: Vec<f64>,
    snapshots: Vec<Snapshot>,
    /// Wall time of the build [s].
    pub build_s: f64,
}

/// Running max, min, and shifted sums of a series (shifted by a constant close to its mean, so
/// that the variance does not cancel).
#[derive(Debug, Clone, Copy)]
struct Moments {
    max: f64,
    min: f64,
    n: usize,
    s1: f64,
    s2: f64,
}

impl Moments {
    fn new() -> Self {
        Self {
            max: f64::NEG_INFINITY,
            min: f64::INFINITY,
            n: 0,
            s1: 0.0,
            s2: 0.0,
        }
    }
    #[inline]
    fn push(&mut self, f: f64, shift: f64) {
        self.max = self.max.max(f);
        self.min = self.min.min(f);
        let y = f - shift;
        self.n += 1;
        self.s1 += y;
        self.s2 += y * y;
    }
    /// (max, min, mean, population std).
    fn finish(&self, shift: f64) -> (f64, f64, f64, f64) {
        let n = self.n as f64;
        let m = self.s1 / n;
        (
            self.max,
            self.min,
            shift + m,
            (self.s2 / n - m * m).max(0.0).sqrt(),
        )
    }
}

/// Records between stored states for the direct fallback.
const SNAPSHOT_EVERY: usize = 200;

/// Bound on how far a change of the force after the settle distance may move a filtered window
/// value, per newton of change (below the round-off of the filter itself, ~1e-11 relative).
pub const FILTER_REACH_EPS: f64 = 1e-15;

impl<'a> AffineSurrogate<'a> {
    /// Runs the nominal and sensitivity lanes of `sim` and stores the map.
    pub fn build(sim: &'a Simulator) -> Self {
        let t0 = std::time::Instant::now();
        let free: Vec<usize> = sim.rail.section.free_supports().collect();
        let lanes = 1 + free.len();
        let ndof = sim.rail.ndof();
        let mut profile = vec![0.0; ndof * lanes];
        let nominal = sim.static_rail(&vec![0.0; sim.supports()]);
        for i in 0..ndof {
            profile[i * lanes] = nominal[i];
        }
        for (k, &s) in free.iter().enumerate() {
            let inf = sim.support_influence(s);
            for i in 0..ndof {
                profile[i * lanes + 1 + k] = inf[i];
            }
        }
        let mut uplift = vec![0.0; lanes];
        uplift[0] = 1.0;
        let (trace, snapshots) = sim.run_lanes(&LaneInputs {
            profile: &profile,
            uplift: &uplift,
            law: ContactLaw::Bilateral,
            from: None,
            snapshot_every: SNAPSHOT_EVERY,
            last: sim.steps,
        });
        let records = sim.steps + 1;
        let nk = free.len();
        let mut f_nom = Vec::with_capacity(records);
        let mut g = Vec::with_capacity(records * nk);
        for rec in trace.force.chunks_exact(lanes) {
            f_nom.push(rec[0]);
            g.extend_from_slice(&rec[1..]);
        }
        // Filter every lane over the whole series (the filter is linear), keep the window.
        let win = sim.window_steps.clone();
        let nw = win.len();
        let mut ws = FiltFiltWorkspace::new(&sim.filter, records);
        let mut col = vec![0.0; records];
        let mut out = vec![0.0; records];
        ws.apply(&f_nom, &mut out);
        let ff_nom = out[win.clone()].to_vec();
        let mut gf = vec![0.0; nw * nk];
        for k in 0..nk {
            for r in 0..records {
                col[r] = g[r * nk + k];
            }
            ws.apply(&col, &mut out);
            for (w, r) in win.clone().enumerate() {
                gf[w * nk + k] = out[r];
            }
        }
        let relevant = sim
            .filter
            .settle_samples(FILTER_REACH_EPS, records)
            .map_or(records, |m| (win.end + m).min(records));
        Self {
            sim,
            free,
            records,
            relevant,
            f_nom,
            g,
            ff_nom,
            gf,
            snapshots,
            build_s: t0.elapsed().as_secs_f64(),
        }
    }

    /// Number of supports that receive offsets.
    pub fn free_supports(&self) -> usize {
        self.free.len()
    }

    /// Indices (among all supports, from 0 at the start of the section) of the supports that
    /// receive offsets, in the order of the offset vectors.
    pub fn free_indices(&self) -> &[usize] {
        &self.free
    }

    /// Root mean square over the window records of each free support's column of the affine
    /// map [N/m]: how strongly a unit offset of that support moves the window force.
    pub fn window_rms_sensitivity(&self) -> Vec<f64> {
        let nk = self.free.len();
        let win = self.sim.window_steps.clone();
        let mut acc = vec![0.0; nk];
        for r in win.clone() {
            for (a, g) in acc.iter_mut().zip(&self.g[r * nk..(r + 1) * nk]) {
                *a += g * g;
            }
        }
        acc.iter().map(|a| (a / win.len() as f64).sqrt()).collect()
    }

    /// Records 0..n whose predicted contact decides between prediction and direct simulation
    /// (window end plus the filter's settle distance, at most every record).
    pub fn relevant_records(&self) -> usize {
        self.relevant
    }

    /// Predicted force at every record for offsets `d` of the free supports [m].
    pub fn predict(&self, d: &[f64], out: &mut [f64]) {
        let nk = self.free.len();
        for (r, o) in out.iter_mut().enumerate() {
            let row = &self.g[r * nk..(r + 1) * nk];
            *o = self.f_nom[r] + row.iter().zip(d).map(|(a, b)| a * b).sum::<f64>();
        }
    }

    /// Indicators of one sample with offsets `d` of the free supports [m]: from the prediction
    /// when it keeps contact at every relevant record (from the start to the window end plus
    /// the filter's settle distance), else by direct simulation from the last stored
    /// state before the first predicted loss.
    pub fn evaluate(&self, d: &[f64]) -> SampleResult {
        self.evaluate_batch(&[d.to_vec()]).remove(0)
    }

    /// [`evaluate`](Self::evaluate) for a batch of samples: the prediction of all of them is one
    /// matrix product g·[δ₁ … δ_B], row by row while the window statistics are accumulated, so
    /// no full series is stored for samples that keep contact.
    pub fn evaluate_batch(&self, ds: &[Vec<f64>]) -> Vec<SampleResult> {
        self.evaluate_batch_in(ds, 1)
    }

    /// [`evaluate_batch`](Self::evaluate_batch) with the samples that need direct simulation run
    /// as lanes of shared runs, up to `lanes` per run (grouped by the stored state they resume
    /// from; each group resumes from the earliest of its members' states, where every member
    /// still follows its prediction). Lanes do not interact: a lane's indicators differ from
    /// its own run's only by round-off (the start state is combined at another record).
    pub fn evaluate_lanes(&self, ds: &[Vec<f64>], lanes: usize) -> Vec<SampleResult> {
        self.evaluate_batch_in(ds, lanes.max(1))
    }

    fn evaluate_batch_in(&self, ds: &[Vec<f64>], lanes: usize) -> Vec<SampleResult> {
        let nb = ds.len();
        let nk = self.free.len();
        let mut batch = Batch::new(ds, nk);
        let win = self.sim.window_steps.clone();
        // Raw force over the relevant records: first non-positive record and window moments.
        let shift = self.f_nom[win.clone()].iter().sum::<f64>() / win.len() as f64;
        let mut raw = vec![Moments::new(); nb];
        let mut first_loss = vec![usize::MAX; nb];
        let lf = self.sim.law_from();
        batch.for_each_row(
            &self.g,
            0..self.relevant,
            |r| self.f_nom[r],
            |r, row| {
                let in_win = win.contains(&r);
                for (b, &f) in row.iter().enumerate() {
                    if f <= 0.0 && r >= lf && first_loss[b] == usize::MAX {
                        first_loss[b] = r;
                    }
                    if in_win {
                        raw[b].push(f, shift);
                    }
                }
            },
        );
        // Filtered force over the window.
        let fshift = self.ff_nom.iter().sum::<f64>() / self.ff_nom.len() as f64;
        let mut filt = vec![Moments::new(); nb];
        batch.for_each_row(
            &self.gf,
            0..win.len(),
            |w| self.ff_nom[w],
            |_, row| {
                for (m, &f) in filt.iter_mut().zip(row) {
                    m.push(f, fshift);
                }
            },
        );
        if lanes > 1 {
            return self.assemble_lanes(ds, &raw, &filt, shift, fshift, &first_loss, lanes);
        }
        let mut work = Vec::new();
        (0..nb)
            .map(|b| {
                if first_loss[b] == usize::MAX {
                    SampleResult {
                        indicators: Indicators::from_moments(
                            raw[b].finish(shift),
                            filt[b].finish(fshift),
                            0.0,
                            false,
                        ),
                        method: SampleMethod::Surrogate,
                    }
                } else {
                    work.resize(self.records, 0.0);
                    self.predict(&ds[b], &mut work);
                    SampleResult {
                        indicators: self.direct_from(&ds[b], first_loss[b], &mut work),
                        method: SampleMethod::Direct,
                    }
                }
            })
            .collect()
    }

    /// Full offsets vector (all supports) of free-support offsets `d`.
    pub fn full_offsets(&self, d: &[f64]) -> Vec<f64> {
        let mut off = vec![0.0; self.sim.supports()];
        for (k, &s) in self.free.iter().enumerate() {
            off[s] = d[k];
        }
        off
    }

    /// Results of a scanned batch, the direct samples run `lanes` at a time.
    #[allow(clippy::too_many_arguments)]
    fn assemble_lanes(
        &self,
        ds: &[Vec<f64>],
        raw: &[Moments],
        filt: &[Moments],
        shift: f64,
        fshift: f64,
        first_loss: &[usize],
        lanes: usize,
    ) -> Vec<SampleResult> {
        let mut out: Vec<Option<SampleResult>> = (0..ds.len())
            .map(|b| {
                (first_loss[b] == usize::MAX).then(|| SampleResult {
                    indicators: Indicators::from_moments(
                        raw[b].finish(shift),
                        filt[b].finish(fshift),
                        0.0,
                        false,
                    ),
                    method: SampleMethod::Surrogate,
                })
            })
            .collect();
        // the direct samples by the stored state they resume from (none: from the start)
        let resume = |b: usize| self.snapshots.iter().rposition(|s| s.step < first_loss[b]);
        let mut direct: Vec<usize> = (0..ds.len())
            .filter(|&b| first_loss[b] != usize::MAX)
            .collect();
        direct.sort_by_key(|&b| (resume(b), b));
        for group in direct.chunks(lanes) {
            let from = group.iter().map(|&b| resume(b)).min().flatten();
            let ind = self.direct_lanes(group.iter().map(|&b| ds[b].as_slice()), from);
            for (&b, i) in group.iter().zip(ind) {
                out[b] = Some(SampleResult {
                    indicators: i,
                    method: SampleMethod::Direct,
                });
            }
        }
        out.into_iter()
            .map(|r| r.expect("every sample assembled"))
            .collect()
    }

    /// Direct simulation of several samples as lanes of one run, resumed from stored state
    /// `from` (None: from the start), at or before every sample's first predicted loss.
    fn direct_lanes<'d>(
        &self,
        ds: impl Iterator<Item = &'d [f64]>,
        from: Option<usize>,
    ) -> Vec<Indicators> {
        let sim = self.sim;
        let ds: Vec<&[f64]> = ds.collect();
        let r = ds.len();
        let ndof = sim.rail.ndof();
        let mut profile = vec![0.0; ndof * r];
        for (l, d) in ds.iter().enumerate() {
            let p = sim.static_rail(&self.full_offsets(d));
            for i in 0..ndof {
                profile[i * r + l] = p[i];
            }
        }
        // the stored state of each lane, interleaved to the layout [k][lane]
        let start = from.map(|k| {
            let s = &self.snapshots[k];
            let one: Vec<Snapshot> = ds
                .iter()
                .map(|d| {
                    let mut w = Vec::with_capacity(1 + d.len());
                    w.push(1.0);
                    w.extend_from_slice(d);
                    s.combine(&w)
                })
                .collect();
            let len = one[0].data.len();
            let mut data = vec![0.0; len * r];
            for (l, o) in one.iter().enumerate() {
                for i in 0..len {
                    data[i * r + l] = o.data[i];
                }
            }
            Snapshot {
                step: s.step,
                lanes: r,
                data,
            }
        });
        let (trace, _) = sim.run_lanes(&LaneInputs {
            profile: &profile,
            uplift: &vec![1.0; r],
            law: ContactLaw::Penalty,
            from: start.as_ref(),
            snapshot_every: 0,
            last: self.relevant.saturating_sub(1).min(sim.steps),
        });
        let mut work = vec![0.0; self.records];
        ds.iter()
            .enumerate()
            .map(|(l, d)| {
                self.predict(d, &mut work);
                let f = trace.force_of(l);
                work[trace.first..trace.first + f.len()].copy_from_slice(&f);
                sim.indicators(&work)
            })
            .collect()
    }

    fn direct_from(&self, d: &[f64], first_loss: usize, predicted: &mut [f64]) -> Indicators {
        let sim = self.sim;
        let off = self.full_offsets(d);
        let profile = sim.static_rail(&off);
        // Latest snapshot at or before the last record still in contact.
        let snap = self.snapshots.iter().rev().find(|s| s.step < first_loss);
        let start = snap.map(|s| {
            let mut w = Vec::with_capacity(1 + d.len());
            w.push(1.0);
            w.extend_from_slice(d);
            s.combine(&w)
        });
        let (trace, _) = sim.run_lanes(&LaneInputs {
            profile: &profile,
            uplift: &[1.0],
            law: ContactLaw::Penalty,
            from: start.as_ref(),
            snapshot_every: 0,
            // Records after the relevant ones cannot move the window indicators (the filter's
            // settle distance): they keep the prediction.
            last: self.relevant.saturating_sub(1).min(sim.steps),
        });
        // Records before the resume point are the prediction (identical: contact held).
        predicted[trace.first..trace.first + trace.force.len()].copy_from_slice(&trace.force);
        sim.indicators(predicted)
    }

    /// Direct nonlinear simulation from the start (for validation), offsets `d` of the free supports.
    pub fn direct(&self, d: &[f64]) -> Indicators {
        let t = self.sim.simulate_offsets(&self.full_offsets(d));
        self.sim.indicators(&t.force)
    }
}
