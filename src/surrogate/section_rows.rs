//! The rows of the affine map that a section-level constraint reads: the raw force over the
//! records that decide contact, and the raw or filtered force over the window. The as-built
//! plan builds its linear and cone constraints from them (`plan`).

use super::affine::AffineSurrogate;

/// A block of consecutive records of the affine map: force(r) = nominal[i] + g[i]·δ at record
/// `first + i`, with `g` laid out `[i][k]` over the free supports.
#[derive(Debug, Clone, Copy)]
pub struct AffineRows<'a> {
    /// Record of the first row.
    pub first: usize,
    /// Nominal force at each row [N].
    pub nominal: &'a [f64],
    /// Sensitivities [N/m], `[row][k]`.
    pub g: &'a [f64],
    /// Free supports (columns of `g`).
    pub nk: usize,
}

impl AffineRows<'_> {
    /// Number of rows.
    pub fn len(&self) -> usize {
        self.nominal.len()
    }

    /// Whether there are no rows.
    pub fn is_empty(&self) -> bool {
        self.nominal.is_empty()
    }

    /// Sensitivities of row `i` [N/m], one per free support.
    pub fn row(&self, i: usize) -> &[f64] {
        &self.g[i * self.nk..(i + 1) * self.nk]
    }

    /// Force of row `i` [N] at offsets `d` of the free supports [m].
    pub fn force(&self, i: usize, d: &[f64]) -> f64 {
        self.nominal[i] + self.row(i).iter().zip(d).map(|(a, b)| a * b).sum::<f64>()
    }
}

impl AffineSurrogate<'_> {
    /// The raw force at the records where contact decides whether the prediction is the
    /// simulation: from the first record the contact law acts to the window end plus the
    /// filter's settle distance. A section whose force stays > 0 at all of them keeps contact,
    /// and its window indicators are exactly the affine ones.
    pub fn contact_rows(&self) -> AffineRows<'_> {
        let nk = self.free.len();
        let first = self.sim.law_from().min(self.relevant);
        AffineRows {
            first,
            nominal: &self.f_nom[first..self.relevant],
            g: &self.g[first * nk..self.relevant * nk],
            nk,
        }
    }

    /// The window force, raw or filtered (20 Hz zero-phase filter of the whole series).
    pub fn window_rows(&self, filtered: bool) -> AffineRows<'_> {
        let nk = self.free.len();
        let win = self.sim.window_steps.clone();
        if filtered {
            AffineRows {
                first: win.start,
                nominal: &self.ff_nom,
                g: &self.gf,
                nk,
            }
        } else {
            AffineRows {
                first: win.start,
                nominal: &self.f_nom[win.clone()],
                g: &self.g[win.start * nk..win.end * nk],
                nk,
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::sim::Simulator;
    use crate::surrogate::AffineSurrogate;

    /// The rows reproduce the surrogate's own prediction and indicators on a short section.
    #[test]
    fn rows_reproduce_the_prediction() {
        let m = crate::surrogate::short_test_settings();
        let sim = Simulator::new(&m).unwrap();
        let sur = AffineSurrogate::build(&sim);
        let d: Vec<f64> = (0..sur.free_supports())
            .map(|k| (k as f64 - 2.5) * 1e-3)
            .collect();
        let mut full = vec![0.0; sim.steps + 1];
        sur.predict(&d, &mut full);
        let c = sur.contact_rows();
        for i in 0..c.len() {
            // the same sum in the same order: bit-identical
            assert_eq!(c.force(i, &d), full[c.first + i]);
        }
        let ind = sur.evaluate(&d).indicators;
        let w = sur.window_rows(false);
        let raw: Vec<f64> = (0..w.len()).map(|i| w.force(i, &d)).collect();
        let (mx, mn, _, _) = crate::sim::indicators::moments(&raw);
        assert_eq!((mx, mn), (ind.max, ind.min));
        let f = sur.window_rows(true);
        let filt: Vec<f64> = (0..f.len()).map(|i| f.force(i, &d)).collect();
        let (fmx, _, fmean, _) = crate::sim::indicators::moments(&filt);
        // the surrogate accumulates shifted sums in another order: round-off of 100 N
        assert!(
            (fmx - ind.filtered_max).abs() < 1e-9,
            "{fmx} vs {}",
            ind.filtered_max
        );
        assert!((fmean - ind.filtered_mean).abs() < 1e-9);
    }
}
