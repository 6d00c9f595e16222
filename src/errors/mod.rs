//! Error models of the support heights: every one is δ = σ·A·z, z ~ the study's standardised
//! draws, for a fixed matrix A (docs/model.md, "Error models"):
//! - independent: A = I;
//! - exponential correlation of length ℓ: A = L, L Lᵀ = C (`exponential`);
//! - a long-wave part of ratio r and length ℓ′: A = [S, r·L′] on z = (z, z′), so cov = σ²(SSᵀ + r²C′);
//! - support classes: every row of A scaled by its class's ρ (`classes`).
//!
//! The affine map then gives F = F_nom + σ·(G A) z, so the exact per-sample thresholds, the
//! half-spaces of the rare events and every plan carry over with G replaced by G·A. Sample i
//! draws z from its own stream (seed, i); the first n draws are the independent model's, so
//! r = 0 or ℓ → 0 reproduce it bit for bit. Pure: no files, no terminal.

pub mod assembly;
pub mod classes;
mod exponential;
pub mod fit;
mod spec;

use std::borrow::Cow;

use faer::linalg::matmul::matmul;
use faer::{Accum, MatMut, MatRef, Par};

pub use classes::{OTHER, SupportClass};
pub use exponential::correlation as exponential_correlation;
pub use spec::{ClassSpec, Specification};

use crate::model::{ModelError, Section};
use crate::stats::sampling::{draw_std, standard_draws};
use crate::study::{Correlation, ErrorSettings};

/// How [`ErrorModel::describe`] names the paper case (independent, no long-wave part, no
/// classes): `error_model` in tolerance.json and spans.json.
pub const INDEPENDENT: &str = "independent";

/// Whether an `error_model` text names a structured model (empty: a file written before the
/// field existed, which held independent errors).
pub fn is_structured(error_model: &str) -> bool {
    !error_model.is_empty() && error_model != INDEPENDENT
}

/// The error model of one section: its settings, the positions of its free supports, and A.
#[derive(Debug, Clone)]
pub struct ErrorModel {
    settings: ErrorSettings,
    /// Support numbers of the free supports (from 0 at the section start).
    support: Vec<usize>,
    /// Their positions [m].
    x: Vec<f64>,
    /// The resolved classes (empty without `[[errors.classes]]`).
    classes: Vec<SupportClass>,
    /// Draws per sample (columns of A).
    m: usize,
    /// A, free supports × m, row-major; `None` is the identity (independent, no classes).
    a: Option<Vec<f64>>,
}

impl ErrorModel {
    /// The model of `settings` on `section`; the error names the class key whose members do not
    /// fit the section.
    pub fn new(settings: &ErrorSettings, section: &Section) -> Result<Self, ModelError> {
        let support: Vec<usize> = section.free_supports().collect();
        let x = support.iter().map(|&k| section.support_x[k]).collect();
        let classes = classes::resolve(&settings.classes, section)?;
        if settings.allocation.is_some() && classes.len() < 2 {
            return Err(crate::model::invalid(
                "errors.classes",
                format!("{} class", classes.len()),
                "[errors.allocation] shares σ between at least two classes: the listed ones and \
                 \"other\" (the supports in none); here every interior support is in one class",
            ));
        }
        let mut model = ErrorModel {
            settings: settings.clone(),
            support,
            x,
            classes,
            m: 0,
            a: None,
        };
        model.rebuild();
        Ok(model)
    }

    /// The settings it was built from.
    pub fn settings(&self) -> &ErrorSettings {
        &self.settings
    }

    /// Free supports (rows of A).
    pub fn free_supports(&self) -> usize {
        self.x.len()
    }

    /// Positions of the free supports [m].
    pub fn positions(&self) -> &[f64] {
        &self.x
    }

    /// Support numbers of the free supports.
    pub fn support_numbers(&self) -> &[usize] {
        &self.support
    }

    /// Standardised draws per sample (columns of A).
    pub fn draws(&self) -> usize {
        self.m
    }

    /// Whether A is the identity (independent offsets, no classes).
    pub fn is_identity(&self) -> bool {
        self.a.is_none()
    }

    /// The resolved support classes.
    pub fn classes(&self) -> &[SupportClass] {
        &self.classes
    }

    /// The same model drawing from another master seed.
    pub fn with_seed(&self, seed: u64) -> Self {
        let mut m = self.clone();
        m.settings.seed = seed;
        m
    }

    /// The same model with long-wave ratio `r` (a model without `[errors.long_wave]` keeps none).
    pub fn with_long_wave_ratio(&self, r: f64) -> Self {
        match &self.settings.long_wave {
            Some(l) => self.with_long_wave(r, l.correlation_length_m),
            None => self.clone(),
        }
    }

    /// The same model with a long-wave part of ratio `r` and correlation length `ell` [m].
    pub fn with_long_wave(&self, r: f64, ell: f64) -> Self {
        let mut m = self.clone();
        let frontier_ratios = m
            .settings
            .long_wave
            .take()
            .map_or_else(|| vec![0.0], |l| l.frontier_ratios);
        m.settings.long_wave = Some(crate::study::LongWaveSettings {
            sigma_ratio: r,
            correlation_length_m: ell,
            frontier_ratios,
        });
        m.rebuild();
        m
    }

    /// The same model with class ratios `ratios` (one per resolved class, in order).
    pub fn with_class_ratios(&self, ratios: &[f64]) -> Self {
        assert_eq!(ratios.len(), self.classes.len(), "one ratio per class");
        let mut m = self.clone();
        for (c, &r) in m.classes.iter_mut().zip(ratios) {
            c.sigma_ratio = r;
        }
        m.rebuild();
        m
    }

    /// Unit offsets w = A z of sample `i` (offsets δ = σ·w of the free supports).
    pub fn unit_offsets(&self, i: usize) -> Vec<f64> {
        let e = &self.settings;
        let z = standard_draws(
            e.seed,
            i as u64,
            self.m,
            e.distribution,
            e.truncation_sigmas,
        );
        self.apply(&z)
    }

    /// w = A z for standardised draws `z` (length [`draws`](Self::draws)).
    pub fn apply(&self, z: &[f64]) -> Vec<f64> {
        match &self.a {
            None => z.to_vec(),
            Some(a) => a
                .chunks_exact(self.m)
                .map(|row| row.iter().zip(z).map(|(p, q)| p * q).sum())
                .collect(),
        }
    }

    /// G·A for rows `g` laid out `[row][k]` over the free supports: the same rows over the draws
    /// z, laid out `[row][j]` (borrowed when A is the identity).
    pub fn rows_over_draws<'g>(&self, g: &'g [f64]) -> Cow<'g, [f64]> {
        let Some(a) = &self.a else {
            return Cow::Borrowed(g);
        };
        let (nk, m) = (self.free_supports(), self.m);
        let rows = g.len() / nk;
        let mut out = vec![0.0; rows * m];
        // row-major R × nk is column-major nk × R: out (m × R) = Aᵀ (m × nk) · Gᵀ (nk × R)
        let gt = MatRef::from_column_major_slice(g, nk, rows);
        let at = MatRef::from_column_major_slice(a, m, nk);
        let dst = MatMut::from_column_major_slice_mut(&mut out, m, rows);
        matmul(dst, Accum::Replace, at, gt, 1.0, Par::Seq);
        Cow::Owned(out)
    }

    /// Unit covariance A·Aᵀ·v (v the variance of one draw), free supports × free supports.
    pub fn covariance(&self) -> Vec<f64> {
        let n = self.free_supports();
        let v = self.draw_variance();
        let mut c = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                c[i * n + j] = v * self.row_dot(i, j);
            }
        }
        c
    }

    /// Std of each free support's offset per unit σ.
    pub fn marginal_std(&self) -> Vec<f64> {
        let v = self.draw_variance();
        (0..self.free_supports())
            .map(|i| (v * self.row_dot(i, i)).sqrt())
            .collect()
    }

    /// The model in words, e.g. `independent`, `exponential correlation, ℓ = 16 m`,
    /// `short-wave σ + long-wave 3 × σ (ℓ = 50 m)`, with `; 2 support classes` when it has them.
    pub fn describe(&self) -> String {
        let e = &self.settings;
        let mut s = match (e.correlation, e.correlation_length_m) {
            (Correlation::Exponential, Some(l)) => {
                format!("exponential correlation, ℓ = {} m", crate::units::short(l))
            }
            _ => INDEPENDENT.to_string(),
        };
        if let Some(l) = &e.long_wave {
            s = format!(
                "{} short-wave σ + long-wave {} × σ (ℓ = {} m)",
                s,
                crate::units::short(l.sigma_ratio),
                crate::units::short(l.correlation_length_m)
            );
        }
        if !self.classes.is_empty() {
            s = format!("{s}; {} support classes", self.classes.len());
        }
        s
    }

    /// The largest norm of a row of A: the offset of that support is σ·(this)·(one standardised
    /// draw) in distribution (1 for independent errors, √(1 + r²) with a long-wave part, the
    /// largest ρ with classes).
    pub fn largest_scale(&self) -> f64 {
        (0..self.free_supports())
            .map(|i| self.row_dot(i, i).sqrt())
            .fold(0.0, f64::max)
    }

    /// The largest std of one free support's offset per unit σ.
    pub fn largest_std(&self) -> f64 {
        self.marginal_std().into_iter().fold(0.0, f64::max)
    }

    /// Std of δᵢ − δᵢ₋₁ per unit σ for each pair of adjacent free supports (i = 1 … n − 1).
    pub fn adjacent_std(&self) -> Vec<f64> {
        let v = self.draw_variance();
        (1..self.free_supports())
            .map(|i| {
                let d =
                    self.row_dot(i, i) + self.row_dot(i - 1, i - 1) - 2.0 * self.row_dot(i, i - 1);
                (v * d.max(0.0)).sqrt()
            })
            .collect()
    }

    /// Variance of one standardised draw.
    pub(crate) fn draw_variance(&self) -> f64 {
        let e = &self.settings;
        draw_std(e.distribution, e.truncation_sigmas).powi(2)
    }

    /// Row i of A · row j of A.
    fn row_dot(&self, i: usize, j: usize) -> f64 {
        match &self.a {
            None => f64::from(u8::from(i == j)),
            Some(a) => {
                let m = self.m;
                let (ri, rj) = (&a[i * m..(i + 1) * m], &a[j * m..(j + 1) * m]);
                ri.iter().zip(rj).map(|(p, q)| p * q).sum()
            }
        }
    }

    /// Builds A from the settings and the classes' ratios.
    fn rebuild(&mut self) {
        let n = self.free_supports();
        let e = &self.settings;
        let short = match (e.correlation, e.correlation_length_m) {
            (Correlation::Exponential, Some(ell)) => Some(exponential::factor(&self.x, ell)),
            _ => None,
        };
        let long = e.long_wave.as_ref().map(|l| {
            (
                l.sigma_ratio,
                exponential::factor(&self.x, l.correlation_length_m),
            )
        });
        let ratio = self.row_ratios();
        if short.is_none() && long.is_none() && ratio.iter().all(|&r| r == 1.0) {
            self.m = n;
            self.a = None;
            return;
        }
        let m = if long.is_some() { 2 * n } else { n };
        let mut a = vec![0.0; n * m];
        for i in 0..n {
            for j in 0..n {
                let s = match &short {
                    Some(l) => l[i * n + j],
                    None => f64::from(u8::from(i == j)),
                };
                a[i * m + j] = ratio[i] * s;
                if let Some((r, l)) = &long {
                    a[i * m + n + j] = ratio[i] * r * l[i * n + j];
                }
            }
        }
        self.m = m;
        self.a = Some(a);
    }

    /// ρ of every free support (1 without classes).
    fn row_ratios(&self) -> Vec<f64> {
        let mut r = vec![1.0; self.free_supports()];
        for c in &self.classes {
            for &k in &c.supports {
                if let Ok(i) = self.support.binary_search(&k) {
                    r[i] = c.sigma_ratio;
                }
            }
        }
        r
    }
}

#[cfg(test)]
mod tests;
