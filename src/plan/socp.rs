//! The adjustment plan as a second-order cone programme on the affine map. With corrections Δ
//! [mm] of the free supports added to the surveyed offsets δ, the force at every record is
//! affine in Δ, so the force limits are linear rows and the window std limit is one cone:
//! ‖C·(F_nom + G(δ + Δ))‖₂ ≤ √n·std_max (C centres over the n window records; the ratio form
//! has the affine mean on the right). The cone is reduced exactly to dimension nk + 2 through a
//! thin QR of C·G = Q·R: ‖r + C·G·Δ‖ = ‖(Qᵀr + R·Δ, ‖r⊥‖)‖. The objective Σ w_j·|Δ_j| (L1)
//! favours few supports. The force rows enter by an active set: solve on a subset (the local
//! extrema of the surveyed force), add every violated record, repeat; the answer then meets
//! every record. clarabel solves each programme.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SecondOrderConeT,
    SolverStatus, SupportedConeT,
};
use faer::Mat;
use serde::Serialize;

use super::limits::{Margins, SectionLimits, StdLimit};
use super::settings::{PlanError, PlanSettings};
use crate::surrogate::{AffineRows, AffineSurrogate};

/// Metres per millimetre: the programme's variables are in mm.
const MM: f64 = 1e-3;
/// Corrections below this [mm] are reported as none (a thousandth of a millimetre, far below
/// any installation's precision and above clarabel's round-off).
pub const ZERO_MM: f64 = 1e-3;
/// A record counts as violated when its force is beyond its bound by more than this [N]
/// (clarabel's feasibility tolerance, 1e-8 relative, on forces of ~100 N; the margins are 1 mN
/// at least, so such a record still meets the limit itself).
const VIOLATION_N: f64 = 1e-6;
/// Active-set passes before giving up (each adds every violated record).
const MAX_PASSES: usize = 30;
/// Re-weighted L1 passes for `max_supports`.
const REWEIGHT_PASSES: usize = 8;
/// ε of the re-weighting w_j = 1 / (|Δ_j| + ε) [mm].
const REWEIGHT_EPS_MM: f64 = 0.1;

/// What clarabel did.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct SolverReport {
    /// Status of the last programme solved.
    pub status: String,
    /// Interior-point iterations over every programme solved.
    pub iterations: u32,
    /// clarabel's solve time over every programme solved [s].
    pub solve_s: f64,
    /// Programmes solved (active-set and re-weighting passes).
    pub solves: usize,
    /// Force records in the last programme.
    pub active_records: usize,
    /// Force records the plan meets (every record of every force limit).
    pub records: usize,
}

/// A plan: the correction of every free support.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Plan {
    /// Correction of each free support [m] (order of the surrogate's free supports); exactly 0
    /// where below [`ZERO_MM`].
    pub adjust_m: Vec<f64>,
    /// Σ |Δ_j| [m].
    pub total_m: f64,
    /// What clarabel did.
    pub solver: SolverReport,
}

/// The answer of [`plan`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub enum PlanOutcome {
    /// Corrections that meet every limit with its margin (on the affine map).
    Planned(Plan),
    /// No correction within the bounds meets every limit.
    Infeasible {
        /// Why, in words.
        why: String,
        /// The smallest window std the correction bounds allow [N] (None without a std limit).
        smallest_std_n: Option<f64>,
        /// What clarabel did.
        solver: SolverReport,
    },
}

/// One force limit over a block of records: force ≤ level (upper) or ≥ level (lower).
struct Family<'a> {
    rows: AffineRows<'a>,
    /// Force at the surveyed offsets [N].
    f0: Vec<f64>,
    level: f64,
    upper: bool,
    active: Vec<bool>,
}

impl<'a> Family<'a> {
    fn new(rows: AffineRows<'a>, d: &[f64], level: f64, upper: bool) -> Self {
        let f0: Vec<f64> = (0..rows.len()).map(|i| rows.force(i, d)).collect();
        // local extrema in the bound's direction (and both ends) start the active set
        let n = f0.len();
        let worse = |a: f64, b: f64| if upper { a >= b } else { a <= b };
        let active = (0..n)
            .map(|i| (i == 0 || worse(f0[i], f0[i - 1])) && (i + 1 == n || worse(f0[i], f0[i + 1])))
            .collect();
        Self {
            rows,
            f0,
            level,
            upper,
            active,
        }
    }
    /// level − force (upper) or force − level (lower) at record i [N]: ≥ 0 meets the bound.
    fn slack(&self, i: usize, delta_mm: &[f64]) -> f64 {
        let f = self.f0[i]
            + MM * self
                .rows
                .row(i)
                .iter()
                .zip(delta_mm)
                .map(|(a, b)| a * b)
                .sum::<f64>();
        if self.upper {
            self.level - f
        } else {
            f - self.level
        }
    }
    /// Adds every violated record; returns how many.
    fn add_violated(&mut self, delta_mm: &[f64]) -> usize {
        let mut added = 0;
        for i in 0..self.f0.len() {
            if !self.active[i] && self.slack(i, delta_mm) < -VIOLATION_N {
                self.active[i] = true;
                added += 1;
            }
        }
        added
    }
}

/// The window std of the corrected section as a cone of dimension nk + 2:
/// std(Δ) = ‖(a + R·Δ, ρ)‖ with Δ in mm.
pub(crate) struct StdCone {
    /// R/√n, row-major nk × nk, upper triangular [N/mm].
    r: Vec<f64>,
    /// Qᵀr/√n [N].
    a: Vec<f64>,
    /// ‖r⊥‖/√n [N].
    rho: f64,
    /// Window mean force at the surveyed offsets [N].
    mean0: f64,
    /// Slope of the window mean [N/mm].
    mu: Vec<f64>,
}

impl StdCone {
    pub(crate) fn new(rows: AffineRows, d: &[f64]) -> Self {
        let (n, nk) = (rows.len(), rows.nk);
        let nf = n as f64;
        let f0: Vec<f64> = (0..n).map(|i| rows.force(i, d)).collect();
        let mean0 = f0.iter().sum::<f64>() / nf;
        let mut mu = vec![0.0; nk];
        for i in 0..n {
            for (m, g) in mu.iter_mut().zip(rows.row(i)) {
                *m += g;
            }
        }
        mu.iter_mut().for_each(|m| *m *= MM / nf);
        let cg = Mat::<f64>::from_fn(n, nk, |i, k| rows.row(i)[k] * MM - mu[k]);
        let qr = cg.qr();
        let q = qr.compute_thin_Q();
        let rm = qr.thin_R();
        let s = nf.sqrt();
        let mut a = vec![0.0; nk];
        for (k, ak) in a.iter_mut().enumerate() {
            *ak = (0..n).map(|i| q[(i, k)] * (f0[i] - mean0)).sum::<f64>();
        }
        let rho2: f64 = (0..n)
            .map(|i| {
                let perp = f0[i] - mean0 - (0..nk).map(|k| q[(i, k)] * a[k]).sum::<f64>();
                perp * perp
            })
            .sum();
        let mut r = vec![0.0; nk * nk];
        for i in 0..nk {
            for j in i..nk {
                r[i * nk + j] = rm[(i, j)] / s;
            }
        }
        Self {
            r,
            a: a.iter().map(|x| x / s).collect(),
            rho: rho2.sqrt() / s,
            mean0,
            mu,
        }
    }

    /// The window std [N] at corrections `delta_mm`.
    #[cfg(test)]
    pub(crate) fn std(&self, delta_mm: &[f64]) -> f64 {
        let nk = self.a.len();
        let mut s = self.rho * self.rho;
        for i in 0..nk {
            let v = self.a[i]
                + (i..nk)
                    .map(|j| self.r[i * nk + j] * delta_mm[j])
                    .sum::<f64>();
            s += v * v;
        }
        s.sqrt()
    }

    /// The window mean [N] at corrections `delta_mm`.
    #[cfg(test)]
    pub(crate) fn mean(&self, delta_mm: &[f64]) -> f64 {
        self.mean0
            + self
                .mu
                .iter()
                .zip(delta_mm)
                .map(|(a, b)| a * b)
                .sum::<f64>()
    }
}

/// Rows of A x + s = b with s ≥ 0 (or in a cone), collected as triplets.
struct Program {
    ncols: usize,
    i: Vec<usize>,
    j: Vec<usize>,
    v: Vec<f64>,
    b: Vec<f64>,
}

impl Program {
    fn new(ncols: usize) -> Self {
        Self {
            ncols,
            i: Vec::new(),
            j: Vec::new(),
            v: Vec::new(),
            b: Vec::new(),
        }
    }
    /// Appends the row Σ coef·x ≤ rhs (as a row of A and b).
    fn row(&mut self, coef: impl IntoIterator<Item = (usize, f64)>, rhs: f64) {
        let r = self.b.len();
        for (j, v) in coef {
            if v != 0.0 {
                self.i.push(r);
                self.j.push(j);
                self.v.push(v);
            }
        }
        self.b.push(rhs);
    }
    fn solve(
        self,
        q: &[f64],
        cones: &[SupportedConeT<f64>],
        report: &mut SolverReport,
    ) -> Result<Option<Vec<f64>>, PlanError> {
        let n = self.ncols;
        let p = CscMatrix::zeros((n, n));
        let a = CscMatrix::new_from_triplets(self.b.len(), n, self.i, self.j, self.v);
        let settings = DefaultSettingsBuilder::<f64>::default()
            .verbose(false)
            .build()
            .expect("clarabel's default settings build");
        let mut solver =
            DefaultSolver::<f64>::new(&p, q, &a, &self.b, cones, settings).map_err(|e| {
                PlanError::Solver {
                    status: format!("{e:?}"),
                    iterations: 0,
                }
            })?;
        solver.solve();
        let s = &solver.solution;
        report.status = format!("{:?}", s.status);
        report.iterations += s.iterations;
        report.solve_s += s.solve_time;
        report.solves += 1;
        match s.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => Ok(Some(s.x.clone())),
            SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => Ok(None),
            st => Err(PlanError::Solver {
                status: format!("{st:?}"),
                iterations: s.iterations,
            }),
        }
    }
}

/// The std limit of the corrected section: std ≤ abs, or std ≤ ratio·mean − margin.
#[derive(Clone, Copy)]
enum StdRhs {
    Abs(f64),
    Ratio { ratio: f64, margin: f64 },
}

/// Everything one L1 programme needs.
struct Problem<'a> {
    families: Vec<Family<'a>>,
    cone: Option<(StdCone, StdRhs)>,
    nk: usize,
}

impl Problem<'_> {
    /// min Σ w_j t_j over x = [Δ; t], |Δ_j| ≤ t_j ≤ bound_j, the active force rows and the std
    /// cone. None: infeasible.
    fn solve_l1(
        &self,
        w: &[f64],
        bound_mm: &[f64],
        report: &mut SolverReport,
    ) -> Result<Option<Vec<f64>>, PlanError> {
        let nk = self.nk;
        let mut p = Program::new(2 * nk);
        for k in 0..nk {
            p.row([(k, 1.0), (nk + k, -1.0)], 0.0);
            p.row([(k, -1.0), (nk + k, -1.0)], 0.0);
            p.row([(nk + k, 1.0)], bound_mm[k]);
        }
        let mut active = 0;
        for f in &self.families {
            let sign = if f.upper { 1.0 } else { -1.0 };
            for i in (0..f.f0.len()).filter(|&i| f.active[i]) {
                active += 1;
                let g = f.rows.row(i);
                // upper: f0 + MM·g·Δ ≤ level; lower: −f0 − MM·g·Δ ≤ −level
                p.row(
                    (0..nk).map(|k| (k, sign * MM * g[k])),
                    sign * (f.level - f.f0[i]),
                );
            }
        }
        let nonneg = p.b.len();
        let mut cones: Vec<SupportedConeT<f64>> = vec![NonnegativeConeT(nonneg)];
        if let Some((c, rhs)) = &self.cone {
            // s = b − A·x in the cone: (t; a + R·Δ; ρ)
            match *rhs {
                StdRhs::Abs(s) => p.row([], s),
                StdRhs::Ratio { ratio, margin } => p.row(
                    (0..nk).map(|k| (k, -ratio * c.mu[k])),
                    ratio * c.mean0 - margin,
                ),
            }
            for i in 0..nk {
                p.row((i..nk).map(|j| (j, -c.r[i * nk + j])), c.a[i]);
            }
            p.row([], c.rho);
            cones.push(SecondOrderConeT(nk + 2));
        }
        report.active_records = active;
        let mut q = vec![0.0; 2 * nk];
        q[nk..].copy_from_slice(w);
        Ok(p.solve(&q, &cones, report)?.map(|x| x[..nk].to_vec()))
    }

    /// [`solve_l1`](Self::solve_l1) with the active set grown until every record meets its
    /// bound.
    fn solve_all(
        &mut self,
        w: &[f64],
        bound_mm: &[f64],
        report: &mut SolverReport,
    ) -> Result<Option<Vec<f64>>, PlanError> {
        for _ in 0..MAX_PASSES {
            let Some(delta) = self.solve_l1(w, bound_mm, report)? else {
                return Ok(None);
            };
            let added: usize = self
                .families
                .iter_mut()
                .map(|f| f.add_violated(&delta))
                .sum();
            if added == 0 {
                return Ok(Some(delta));
            }
        }
        Err(PlanError::Solver {
            status: format!("active set still growing after {MAX_PASSES} passes"),
            iterations: report.iterations,
        })
    }

    /// The smallest window std the bounds allow [N]: min τ with ‖(a + RΔ, ρ)‖ ≤ τ.
    fn smallest_std(
        &self,
        bound_mm: &[f64],
        report: &mut SolverReport,
    ) -> Result<Option<f64>, PlanError> {
        let Some((c, _)) = &self.cone else {
            return Ok(None);
        };
        let nk = self.nk;
        let mut p = Program::new(nk + 1);
        for k in 0..nk {
            p.row([(k, 1.0)], bound_mm[k]);
            p.row([(k, -1.0)], bound_mm[k]);
        }
        let cones = [NonnegativeConeT(2 * nk), SecondOrderConeT(nk + 2)];
        p.row([(nk, -1.0)], 0.0);
        for i in 0..nk {
            p.row((i..nk).map(|j| (j, -c.r[i * nk + j])), c.a[i]);
        }
        p.row([], c.rho);
        let mut q = vec![0.0; nk + 1];
        q[nk] = 1.0;
        Ok(p.solve(&q, &cones, report)?.map(|x| x[nk]))
    }
}

/// The corrections of the free supports that make the section with surveyed offsets `d` [m]
/// meet every limit of `limits` with `margins`, at the least total correction Σ|Δ_j| within
/// ±`settings.max_adjust_mm` (and on at most `settings.max_supports` supports). The end
/// supports are not free and never corrected. Exact on the affine map: the corrected force
/// stays ≥ `margins.loss_n` > 0 at every record that decides contact, so its prediction is
/// its simulation.
pub fn plan(
    sur: &AffineSurrogate,
    limits: &SectionLimits,
    margins: &Margins,
    d: &[f64],
    settings: &PlanSettings,
) -> Result<PlanOutcome, PlanError> {
    settings.validate()?;
    let nk = sur.free_supports();
    let mut families = vec![Family::new(sur.contact_rows(), d, margins.loss_n, false)];
    let window = sur.window_rows(limits.filtered);
    if let Some(x) = limits.max_force_n {
        families.push(Family::new(window, d, x - margins.max_n, true));
    }
    if let Some(x) = limits.min_force_n {
        families.push(Family::new(window, d, x + margins.min_n, false));
    }
    let records = families.iter().map(|f| f.f0.len()).sum();
    let cone = limits.std.map(|s| {
        let rhs = match s {
            StdLimit::Abs(x) => StdRhs::Abs(x - margins.std_n),
            StdLimit::Ratio(r) => StdRhs::Ratio {
                ratio: r,
                margin: margins.std_n,
            },
        };
        (StdCone::new(window, d), rhs)
    });
    let mut prob = Problem { families, cone, nk };
    let mut report = SolverReport {
        status: String::new(),
        iterations: 0,
        solve_s: 0.0,
        solves: 0,
        active_records: 0,
        records,
    };
    let mut bound = vec![settings.max_adjust_mm; nk];
    let ones = vec![1.0; nk];
    let infeasible = |prob: &mut Problem, why: String, bound: &[f64], report: &mut SolverReport| {
        // the status reported stays the plan's (infeasible), not the diagnosis programmes'
        let status = report.status.clone();
        let smallest_std_n = prob.smallest_std(bound, report)?;
        // which limits block: the force rows alone (contact, max, min) within the bounds?
        let mut why = why;
        if prob.cone.is_some() {
            let cone = prob.cone.take();
            let forces = prob.solve_all(&vec![1.0; bound.len()], bound, report)?;
            prob.cone = cone;
            why.push_str(if forces.is_some() {
                ": the force limits alone can be met, the std limit with them cannot"
            } else {
                ": the force limits (contact, max, min) alone cannot be met"
            });
        }
        report.status = status;
        Ok(PlanOutcome::Infeasible {
            why,
            smallest_std_n,
            solver: report.clone(),
        })
    };
    let Some(mut delta) = prob.solve_all(&ones, &bound, &mut report)? else {
        let why = format!(
            "no corrections within ±{} mm meet every limit with its margin",
            settings.max_adjust_mm
        );
        return infeasible(&mut prob, why, &bound, &mut report);
    };
    if let Some(kmax) = settings.max_supports {
        let count = |x: &[f64]| x.iter().filter(|v| v.abs() >= ZERO_MM).count();
        for _ in 0..REWEIGHT_PASSES {
            if count(&delta) <= kmax {
                break;
            }
            let w: Vec<f64> = delta
                .iter()
                .map(|v| REWEIGHT_EPS_MM / (v.abs() + REWEIGHT_EPS_MM))
                .collect();
            // the feasible set is the same; should clarabel still call it infeasible, keep
            // the last answer and choose the supports from it
            match prob.solve_all(&w, &bound, &mut report)? {
                Some(x) => delta = x,
                None => break,
            }
        }
        // the kmax largest corrections stay free; the least total on them
        let mut order: Vec<usize> = (0..nk).collect();
        order.sort_by(|&a, &b| delta[b].abs().total_cmp(&delta[a].abs()).then(a.cmp(&b)));
        for &k in order.iter().skip(kmax) {
            bound[k] = 0.0;
        }
        match prob.solve_all(&ones, &bound, &mut report)? {
            Some(x) => delta = x,
            None => {
                let why = format!(
                    "no corrections of at most {kmax} support{} within ±{} mm found that meet every \
                     limit with its margin (re-weighted L1 choice of the supports)",
                    if kmax == 1 { "" } else { "s" },
                    settings.max_adjust_mm
                );
                return infeasible(&mut prob, why, &bound, &mut report);
            }
        }
    }
    let adjust_m: Vec<f64> = delta
        .iter()
        .map(|&v| if v.abs() < ZERO_MM { 0.0 } else { v * MM })
        .collect();
    Ok(PlanOutcome::Planned(Plan {
        total_m: adjust_m.iter().map(|v| v.abs()).sum(),
        adjust_m,
        solver: report,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::Simulator;

    fn short() -> Simulator {
        let m = crate::surrogate::short_test_settings();
        Simulator::new(&m).unwrap()
    }

    /// The reduced cone gives the window std and mean of the affine prediction at any
    /// correction (raw and filtered), against the moments of the predicted series.
    #[test]
    fn std_cone_equals_the_predicted_window_std() {
        let sim = short();
        let sur = AffineSurrogate::build(&sim);
        let nk = sur.free_supports();
        let d: Vec<f64> = (0..nk).map(|k| (k as f64 - 2.0) * 2e-3).collect();
        let delta: Vec<f64> = (0..nk).map(|k| 1.5 - 0.7 * k as f64).collect();
        let moved: Vec<f64> = d.iter().zip(&delta).map(|(a, b)| a + b * MM).collect();
        for filtered in [false, true] {
            let rows = sur.window_rows(filtered);
            let c = StdCone::new(rows, &d);
            let f: Vec<f64> = (0..rows.len()).map(|i| rows.force(i, &moved)).collect();
            let (_, _, mean, std) = crate::sim::indicators::moments(&f);
            // QR round-off on ~10 N deviations over ~500 records: far below 1e-9 N
            assert!(
                (c.std(&delta) - std).abs() < 1e-9,
                "{} vs {std}",
                c.std(&delta)
            );
            assert!((c.mean(&delta) - mean).abs() < 1e-9);
        }
    }

    /// A section that already meets every limit with its margin needs no correction: the L1
    /// optimum is Δ = 0 (clarabel's answer is below the plan's zero, 0.001 mm, everywhere).
    #[test]
    fn plan_of_a_section_meeting_its_margins_is_empty() {
        let sim = short();
        let sur = AffineSurrogate::build(&sim);
        let nk = sur.free_supports();
        let d: Vec<f64> = (0..nk).map(|k| (k as f64 - 2.0) * 0.5e-3).collect();
        let ind = sur.evaluate(&d).indicators;
        let limits = SectionLimits {
            std: Some(StdLimit::Abs(ind.std + 1.0)),
            max_force_n: Some(ind.max + 1.0),
            min_force_n: Some(ind.min - 1.0),
            filtered: false,
        };
        let margins = Margins::new(&limits, Some(0.5), &ind);
        let PlanOutcome::Planned(p) =
            plan(&sur, &limits, &margins, &d, &PlanSettings::default()).unwrap()
        else {
            panic!("Δ = 0 is feasible");
        };
        assert!(p.adjust_m.iter().all(|&a| a == 0.0), "{:?}", p.adjust_m);
        assert_eq!(p.total_m, 0.0);
        assert_eq!(p.solver.status, "Solved");
    }
}
