//! Rare-event probabilities on the exact affine map. With δ = σ·z, z ~ N(0, I), a limit is
//! reached at record t where c_t + σ·h_t·z ≤ 0 (contact loss: c_t = F_nom(t), h_t = g(t); max:
//! c_t = max − F_nom(t), h_t = −g(t); min: c_t = F_nom(t) − min, h_t = g(t)), so the event "the
//! affine prediction reaches the limit at some record of the judged range" is a union of
//! half-spaces in z. Each has the closed form P_t = Φ(−c_t / (σ‖h_t‖)); the union lies between
//! max P_t and Σ P_t, and the mixture importance-sampling estimator of Owen, Maximov & Chertkov
//! (2019) ("at least one event") estimates it with bounded relative error: draw t with
//! probability P_t / ΣP, draw z from the standard normal conditioned on half-space t (a
//! one-dimensional truncated normal along h_t, the orthogonal part unchanged), weight
//! ΣP / (number of half-spaces holding z). Pure: no files, no terminal.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution as _, StandardNormal};
use rayon::prelude::*;
use serde::Serialize;

use std::borrow::Cow;

use super::affine::AffineSurrogate;
use super::rows::Batch;
use super::section_rows::AffineRows;
use crate::errors::ErrorModel;
use crate::stats::normal::{inv_phi, phi};
use crate::stats::sampling::standard_draws;
use crate::study::Distribution;

/// IS draws evaluated per matrix product (the batch of the row products).
const CHUNK: usize = 128;

/// Which limit the union is of.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum RareLimit {
    /// Raw force ≤ 0 at a window record (contact loss).
    Loss,
    /// Force ≥ this level [N] at a window record (raw or filtered rows).
    Max(f64),
    /// Force ≤ this level [N] at a window record (raw or filtered rows).
    Min(f64),
}

/// Rows of the affine map over the standardised draws z of an error model (g_t·A), borrowed
/// when A is the identity.
struct DrawRows<'a> {
    /// Record of the first row.
    first: usize,
    /// Nominal force at each row [N].
    nominal: &'a [f64],
    /// g_t·A [N/m], `[row][j]`.
    g: Cow<'a, [f64]>,
    /// Draws (columns).
    m: usize,
}

impl<'a> DrawRows<'a> {
    fn new(rows: AffineRows<'a>, model: &ErrorModel) -> Self {
        DrawRows {
            first: rows.first,
            nominal: rows.nominal,
            g: model.rows_over_draws(rows.g),
            m: model.draws(),
        }
    }

    fn len(&self) -> usize {
        self.nominal.len()
    }

    fn row(&self, i: usize) -> &[f64] {
        &self.g[i * self.m..(i + 1) * self.m]
    }

    fn range(&self, range: std::ops::Range<usize>) -> DrawRows<'a> {
        DrawRows {
            first: self.first + range.start,
            nominal: &self.nominal[range.clone()],
            g: Cow::Owned(self.g[range.start * self.m..range.end * self.m].to_vec()),
            m: self.m,
        }
    }
}

/// The half-spaces of one limit over the judged records: {z : c_t + σ·s·g_t·A·z ≤ 0}, z the
/// standardised draws of the error model (δ = σ·A·z).
pub struct HalfSpaces<'a> {
    rows: DrawRows<'a>,
    /// c_t [N].
    c: Vec<f64>,
    /// s: +1 (loss, min) or −1 (max).
    sign: f64,
    /// ‖g_t‖ [N/m].
    norm: Vec<f64>,
    /// Records before the judged range that decide contact (for the run-in check).
    before: DrawRows<'a>,
}

/// The estimate of one union probability at one σ.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RareEstimate {
    /// σ [mm].
    pub sigma_mm: f64,
    /// Importance-sampling estimate of P(union).
    pub estimate: f64,
    /// Its standard error.
    pub std_error: f64,
    /// 95 % interval estimate ± 1.96 standard errors, clipped to the bounds.
    pub ci: (f64, f64),
    /// [max P_t, min(1, Σ P_t)]: the union's probability lies between them.
    pub bounds: (f64, f64),
    /// IS draws.
    pub samples: usize,
    /// Draws whose prediction reaches zero at a record before the judged range (from the first
    /// record the contact law decides): there the window response is no longer affine, and
    /// the event estimated is the affine one.
    pub touch_before_range: usize,
    /// Smallest and largest weight ΣP / (half-spaces holding z).
    pub weight_range: (f64, f64),
}

/// An estimate as summary.json writes it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
pub struct IsInterval {
    /// Importance-sampling estimate.
    pub estimate: f64,
    /// Its standard error.
    pub std_error: f64,
    /// 95 % interval (estimate ± 1.96 standard errors, clipped to the bounds).
    pub ci: (f64, f64),
}

impl From<&RareEstimate> for IsInterval {
    fn from(r: &RareEstimate) -> Self {
        Self {
            estimate: r.estimate,
            std_error: r.std_error,
            ci: r.ci,
        }
    }
}

/// The rare-event estimates of one σ case (`montecarlo --rare-events`).
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct RareCase {
    /// P(contact loss at a window record) by importance sampling.
    pub p_loss_is: IsInterval,
    /// [max P_t, min(1, Σ P_t)] of the loss half-spaces.
    pub p_loss_bounds: (f64, f64),
    /// P(window force ≥ `limits.max_force_n`), when the study has that limit.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub p_max_is: Option<IsInterval>,
    /// Its bounds.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub p_max_bounds: Option<(f64, f64)>,
    /// P(window force ≤ `limits.min_force_n`), when the study has that limit.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub p_min_is: Option<IsInterval>,
    /// Its bounds.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub p_min_bounds: Option<(f64, f64)>,
    /// IS draws per estimate.
    pub is_samples: usize,
    /// Loss draws whose prediction reaches zero before the window (run-in check).
    pub is_touch_before_range: usize,
    /// Wall time of the estimates [s].
    pub is_s: f64,
}

/// The half-spaces of every limit of a study, built once (‖g_t‖ once, not per σ).
pub struct StudyEvents<'a> {
    loss: HalfSpaces<'a>,
    max: Option<HalfSpaces<'a>>,
    min: Option<HalfSpaces<'a>>,
}

impl<'a> StudyEvents<'a> {
    /// Loss always; max and min when the levels [N] are given.
    pub fn new(
        sur: &'a AffineSurrogate<'a>,
        model: &ErrorModel,
        max_n: Option<f64>,
        min_n: Option<f64>,
        filtered: bool,
    ) -> Self {
        Self {
            loss: HalfSpaces::new(sur, model, RareLimit::Loss, false),
            max: max_n.map(|x| HalfSpaces::new(sur, model, RareLimit::Max(x), filtered)),
            min: min_n.map(|x| HalfSpaces::new(sur, model, RareLimit::Min(x), filtered)),
        }
    }

    /// The loss half-spaces.
    pub fn loss(&self) -> &HalfSpaces<'a> {
        &self.loss
    }

    /// Every estimate at σ [m], `n` draws of `seed`.
    pub fn case(&self, sigma: f64, n: usize, seed: u64) -> RareCase {
        let t0 = std::time::Instant::now();
        let loss = self.loss.estimate(sigma, n, seed);
        let max = self.max.as_ref().map(|h| h.estimate(sigma, n, seed));
        let min = self.min.as_ref().map(|h| h.estimate(sigma, n, seed));
        RareCase {
            p_loss_is: (&loss).into(),
            p_loss_bounds: loss.bounds,
            p_max_is: max.as_ref().map(Into::into),
            p_max_bounds: max.as_ref().map(|r| r.bounds),
            p_min_is: min.as_ref().map(Into::into),
            p_min_bounds: min.as_ref().map(|r| r.bounds),
            is_samples: n,
            is_touch_before_range: loss.touch_before_range,
            is_s: t0.elapsed().as_secs_f64(),
        }
    }
}

impl<'a> HalfSpaces<'a> {
    /// The half-spaces of `limit` over the window records of `sur` (raw force, or the
    /// filtered one for `Max` / `Min` when `filtered`), in the draws of `model`.
    pub fn new(
        sur: &'a AffineSurrogate<'a>,
        model: &ErrorModel,
        limit: RareLimit,
        filtered: bool,
    ) -> Self {
        let (rows, c, sign) = match limit {
            RareLimit::Loss => {
                let r = sur.window_rows(false);
                (r, r.nominal.to_vec(), 1.0)
            }
            RareLimit::Max(x) => {
                let r = sur.window_rows(filtered);
                (r, r.nominal.iter().map(|f| x - f).collect(), -1.0)
            }
            RareLimit::Min(x) => {
                let r = sur.window_rows(filtered);
                (r, r.nominal.iter().map(|f| f - x).collect(), 1.0)
            }
        };
        let rows = DrawRows::new(rows, model);
        let norm = (0..rows.len())
            .map(|i| rows.row(i).iter().map(|g| g * g).sum::<f64>().sqrt())
            .collect();
        let contact = sur.contact_rows();
        let win_start = sur.window_rows(false).first;
        let n_before = win_start.saturating_sub(contact.first).min(contact.len());
        let nk = contact.nk;
        let before = AffineRows {
            first: contact.first,
            nominal: &contact.nominal[..n_before],
            g: &contact.g[..n_before * nk],
            nk,
        };
        Self {
            rows,
            c,
            sign,
            norm,
            before: DrawRows::new(before, model),
        }
    }

    /// The half-spaces of the records `range` (indices into the judged records) only: a
    /// smaller judged range (e.g. one record, whose probability is the closed form P_t).
    pub fn restricted(self, range: std::ops::Range<usize>) -> Self {
        Self {
            rows: self.rows.range(range.clone()),
            c: self.c[range.clone()].to_vec(),
            sign: self.sign,
            norm: self.norm[range].to_vec(),
            before: self.before,
        }
    }

    /// Records (half-spaces).
    pub fn len(&self) -> usize {
        self.c.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.c.is_empty()
    }

    /// P_t at σ [m] for every record.
    pub fn probabilities(&self, sigma: f64) -> Vec<f64> {
        self.c
            .iter()
            .zip(&self.norm)
            .map(|(&c, &n)| {
                if c <= 0.0 {
                    1.0
                } else if n == 0.0 || sigma == 0.0 {
                    0.0
                } else {
                    phi(-c / (sigma * n))
                }
            })
            .collect()
    }

    /// [max P_t, min(1, Σ P_t)] at σ [m].
    pub fn bounds(&self, sigma: f64) -> (f64, f64) {
        let p = self.probabilities(sigma);
        (
            p.iter().copied().fold(0.0, f64::max),
            p.iter().sum::<f64>().min(1.0),
        )
    }

    /// The mixture importance-sampling estimate at σ [m] from `n` draws of `seed` (draw i from
    /// stream i: the same for any thread count, and common random numbers across σ).
    pub fn estimate(&self, sigma: f64, n: usize, seed: u64) -> RareEstimate {
        let p = self.probabilities(sigma);
        let total: f64 = p.iter().sum();
        let lower = p.iter().copied().fold(0.0, f64::max);
        let bounds = (lower, total.min(1.0));
        let done = |estimate: f64, std_error: f64, ci, wr| RareEstimate {
            sigma_mm: sigma * 1e3,
            estimate,
            std_error,
            ci,
            bounds,
            samples: n,
            touch_before_range: 0,
            weight_range: wr,
        };
        if total == 0.0 || n == 0 {
            return done(0.0, 0.0, (0.0, 0.0), (0.0, 0.0));
        }
        if lower >= 1.0 {
            // a record already at the limit in the nominal section: certain
            return done(1.0, 0.0, (1.0, 1.0), (1.0, 1.0));
        }
        let mut cdf = Vec::with_capacity(p.len());
        let mut acc = 0.0;
        for &x in &p {
            acc += x;
            cdf.push(acc);
        }
        let chunks: Vec<(Vec<f64>, usize)> = (0..n.div_ceil(CHUNK))
            .into_par_iter()
            .map(|ci| {
                let ids = ci * CHUNK..((ci + 1) * CHUNK).min(n);
                let zs: Vec<Vec<f64>> = ids
                    .clone()
                    .map(|i| self.draw(&cdf, total, sigma, seed, i as u64))
                    .collect();
                let held = self.count(&zs, sigma);
                let before = self.touch_before(&zs, sigma);
                (
                    held.into_iter().map(|s| total / s.max(1) as f64).collect(),
                    before,
                )
            })
            .collect();
        let w: Vec<f64> = chunks.iter().flat_map(|c| c.0.iter().copied()).collect();
        let before: usize = chunks.iter().map(|c| c.1).sum();
        let nf = n as f64;
        let mean = w.iter().sum::<f64>() / nf;
        let var = if n > 1 {
            w.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (nf - 1.0)
        } else {
            0.0
        };
        let se = (var / nf).sqrt();
        let ci = (
            (mean - 1.96 * se).max(bounds.0),
            (mean + 1.96 * se).min(bounds.1).max(bounds.0),
        );
        let wr = w
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
        let mut r = done(mean, se, ci, wr);
        r.touch_before_range = before;
        r
    }

    /// Draw i: a record t ~ P_t / ΣP, then z ~ N(0, I) conditioned on half-space t.
    fn draw(&self, cdf: &[f64], total: f64, sigma: f64, seed: u64, i: u64) -> Vec<f64> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(i);
        let u: f64 = rng.random::<f64>() * total;
        let t = cdf.partition_point(|&c| c < u).min(cdf.len() - 1);
        let nk = self.rows.m;
        let mut z: Vec<f64> = (0..nk).map(|_| StandardNormal.sample(&mut rng)).collect();
        // unit direction into the half-space: c + σ·s·g·z ≤ 0 ⇔ e·z ≥ τ, e = −s·g/‖g‖
        let g = self.rows.row(t);
        let e: Vec<f64> = g.iter().map(|x| -self.sign * x / self.norm[t]).collect();
        let tau = self.c[t] / (sigma * self.norm[t]);
        // truncated normal on [τ, ∞) by inversion: v = −Φ⁻¹(U·Φ(−τ)), U in (0, 1]
        let uu: f64 = 1.0 - rng.random::<f64>();
        let v = (-inv_phi(uu * phi(-tau))).max(tau);
        let along: f64 = e.iter().zip(&z).map(|(a, b)| a * b).sum();
        for (zk, ek) in z.iter_mut().zip(&e) {
            *zk += (v - along) * ek;
        }
        z
    }

    /// Half-spaces of the judged range holding each z.
    fn count(&self, zs: &[Vec<f64>], sigma: f64) -> Vec<usize> {
        holding(&self.rows, &self.c, self.sign * sigma, zs)
    }

    /// How many of `zs` reach zero force at a record before the judged range.
    fn touch_before(&self, zs: &[Vec<f64>], sigma: f64) -> usize {
        if self.before.len() == 0 {
            return 0;
        }
        holding(&self.before, self.before.nominal, sigma, zs)
            .iter()
            .filter(|&&k| k > 0)
            .count()
    }

    /// Plain Monte Carlo of the same event through the affine map: the fraction of `n`
    /// standard normal draws of `seed` (stream i: the Monte Carlo's own draws) whose prediction
    /// reaches the limit at some record of the judged range.
    pub fn plain(&self, sigma: f64, n: usize, seed: u64) -> (u64, u64) {
        let nk = self.rows.m;
        let hits: u64 = (0..n.div_ceil(CHUNK))
            .into_par_iter()
            .map(|ci| {
                let zs: Vec<Vec<f64>> = (ci * CHUNK..((ci + 1) * CHUNK).min(n))
                    .map(|i| standard_draws(seed, i as u64, nk, Distribution::Normal, 0.0))
                    .collect();
                self.count(&zs, sigma).iter().filter(|&&s| s > 0).count() as u64
            })
            .sum();
        (hits, n as u64)
    }
}

/// For each z of `zs`, the rows i of `rows` with c[i] + s·(g_i·z) ≤ 0 (one batched product).
fn holding(rows: &DrawRows, c: &[f64], s: f64, zs: &[Vec<f64>]) -> Vec<usize> {
    let mut held = vec![0usize; zs.len()];
    let mut batch = Batch::new(zs, rows.m);
    batch.for_each_row(
        &rows.g,
        0..rows.len(),
        |_| 0.0,
        |r, row| {
            for (h, &x) in held.iter_mut().zip(row) {
                if c[r] + s * x <= 0.0 {
                    *h += 1;
                }
            }
        },
    );
    held
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::Simulator;

    /// The draws lie in their half-space, so every weight is finite and at most ΣP.
    #[test]
    fn draws_lie_in_their_half_space() {
        let m = crate::surrogate::short_test_settings();
        let sim = Simulator::new(&m).unwrap();
        let sur = AffineSurrogate::build(&sim);
        let model = ErrorModel::new(&Default::default(), &sim.rail.section).unwrap();
        let h = HalfSpaces::new(&sur, &model, RareLimit::Loss, false);
        let sigma = 5e-3;
        let r = h.estimate(sigma, 500, 7);
        assert!(r.estimate > 0.0);
        assert!(r.weight_range.1 <= r.bounds.1 * (1.0 + 1e-12));
        assert!(
            r.bounds.0 <= r.estimate && r.estimate <= r.bounds.1,
            "{r:?}"
        );
    }
}
