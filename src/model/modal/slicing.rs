//! Spectrum slicing by Sturm counts: intervals of the λ = ω² axis that each hold one eigenvalue
//! (or one tight cluster) of (K, M), narrow enough that a shift at their midpoint makes inverse
//! iteration converge fast. Only as many counts as that needs: no eigenvalue is bisected to
//! full precision (inverse iteration and the Rayleigh quotient do that far cheaper).

use super::super::ModelError;
use super::super::band::SymBand;

/// Relative width [-] below which an interval holding two or more eigenvalues stops being
/// split: its eigenvalues form a cluster, solved together by block inverse iteration and
/// Rayleigh–Ritz (M-orthonormal whatever their spacing). Above it, eigenvalues are isolated
/// and each is refined by Rayleigh-quotient iteration on its own.
pub(super) const CLUSTER_WIDTH: f64 = 1e-6;

/// Separation ratio [-]: an interval's half-width is at most this fraction of the distance
/// from its midpoint to the nearest other eigenvalue's interval, so inverse iteration shifted
/// to the midpoint reduces every unwanted component by at least this factor per solve.
pub(super) const SEPARATION: f64 = 0.01;

/// Counts computed in one multi-shift sweep (SIMD lanes).
const LANES: usize = 8;

/// Most refinement passes (each halves the widest intervals): far more than the ~50 that
/// take an interval from the cut-off to the precision floor.
const MAX_PASSES: usize = 200;

/// An interval [lo, hi) of λ [rad²/s²] with its Sturm counts: the eigenvalues of indices
/// `below_lo..below_hi` (increasing order, from 0) lie in it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Slice {
    /// Lower end [rad²/s²].
    pub lo: f64,
    /// Upper end [rad²/s²].
    pub hi: f64,
    /// Number of eigenvalues below `lo`.
    pub below_lo: usize,
    /// Number of eigenvalues below `hi`.
    pub below_hi: usize,
}

impl Slice {
    /// Number of eigenvalues inside.
    pub fn count(&self) -> usize {
        self.below_hi - self.below_lo
    }

    /// Width [rad²/s²].
    pub fn width(&self) -> f64 {
        self.hi - self.lo
    }

    /// Midpoint [rad²/s²].
    pub fn mid(&self) -> f64 {
        0.5 * (self.lo + self.hi)
    }

    /// Where to split: geometric mean while the interval spans more than a factor 4 (the
    /// spectrum is spread over decades), arithmetic mean below.
    fn split_point(&self) -> f64 {
        if self.lo <= 0.0 {
            self.hi / 16.0
        } else if self.hi > 4.0 * self.lo {
            (self.lo * self.hi).sqrt()
        } else {
            self.mid()
        }
    }
}

/// Sturm count (eigenvalues of (K, M) below σ) for each shift of `sigma`, `LANES` at a time.
/// A shift that hits a zero pivot exactly is nudged by ±1e-12 relative; the shift actually
/// used is returned with its count.
pub(super) fn counts(
    k: &SymBand,
    m: &SymBand,
    sigma: &[f64],
) -> Result<Vec<(f64, usize)>, ModelError> {
    let mut out = Vec::with_capacity(sigma.len());
    for chunk in sigma.chunks(LANES) {
        let lanes: [f64; LANES] = std::array::from_fn(|w| chunk[w.min(chunk.len() - 1)]);
        let c = k.inertia_shifted_multi(m, &lanes);
        for (w, &s) in chunk.iter().enumerate() {
            out.push(match c[w] {
                Some(c) => (s, c),
                None => nudged_count(k, m, s)?,
            });
        }
    }
    Ok(out)
}

/// One Sturm count at σ, nudged by ±1e-12 relative if σ gives an exactly zero pivot.
fn nudged_count(k: &SymBand, m: &SymBand, sigma: f64) -> Result<(f64, usize), ModelError> {
    [1e-12, -1e-12]
        .iter()
        .map(|e| sigma * (1.0 + e))
        .find_map(|s| k.inertia_shifted(m, s).map(|c| (s, c)))
        .ok_or(ModelError::Singular {
            what: "shifted rail",
        })
}

/// Slices of the eigenvalues of indices `0..wanted`, increasing, each holding one eigenvalue
/// or a cluster narrower than [`CLUSTER_WIDTH`], and each [`SEPARATION`]-separated from its
/// neighbours, including the first eigenvalue not wanted (index `wanted`, if it exists).
/// `top` [rad²/s²] must have at least `wanted` eigenvalues below it; `n` is the order of the
/// problem. K must be positive definite (no eigenvalue at or below 0).
pub(super) fn isolate(
    k: &SymBand,
    m: &SymBand,
    wanted: usize,
    top: f64,
    n: usize,
) -> Result<Vec<Slice>, ModelError> {
    if wanted == 0 {
        return Ok(Vec::new());
    }
    // Extend the top until it also holds the first unwanted eigenvalue (the upper neighbour).
    let (mut top, mut below_top) = counts(k, m, &[top])?[0];
    let mut doublings = 0;
    while below_top <= wanted && below_top < n && doublings < 64 {
        (top, below_top) = counts(k, m, &[2.0 * top])?[0];
        doublings += 1;
    }
    // Indices 0..need are localised: the wanted ones and the neighbour above them.
    let need = (wanted + 1).min(below_top);
    let mut slices = vec![Slice {
        lo: 0.0,
        hi: top,
        below_lo: 0,
        below_hi: below_top,
    }];
    for _ in 0..MAX_PASSES {
        let split: Vec<usize> = (0..slices.len())
            .filter(|&i| needs_split(&slices, i))
            .collect();
        if split.is_empty() {
            break;
        }
        let points: Vec<f64> = split.iter().map(|&i| slices[i].split_point()).collect();
        let found = counts(k, m, &points)?;
        let mut next = Vec::with_capacity(slices.len() + split.len());
        let mut it = split.iter().zip(&found).peekable();
        for (i, s) in slices.iter().enumerate() {
            match it.peek() {
                Some(&(&j, &(x, c))) if j == i => {
                    it.next();
                    next.push(Slice {
                        hi: x,
                        below_hi: c,
                        ..*s
                    });
                    next.push(Slice {
                        lo: x,
                        below_lo: c,
                        ..*s
                    });
                }
                _ => next.push(*s),
            }
        }
        // Keep the slices that hold a needed eigenvalue.
        next.retain(|s| s.count() > 0 && s.below_lo < need);
        slices = next;
    }
    slices.retain(|s| s.below_lo < wanted);
    Ok(slices)
}

/// Whether slice `i` of the sorted, non-empty `slices` must be split: it holds several
/// eigenvalues and is wider than a cluster, or it is not [`SEPARATION`]-separated from the
/// neighbouring slices. Never below the precision floor (a width of 8 rounding units).
fn needs_split(slices: &[Slice], i: usize) -> bool {
    let s = &slices[i];
    if s.width() <= 8.0 * f64::EPSILON * s.hi {
        return false;
    }
    if s.count() >= 2 && s.width() > CLUSTER_WIDTH * s.hi {
        return true;
    }
    let mid = s.mid();
    let left = i
        .checked_sub(1)
        .map_or(f64::INFINITY, |j| mid - slices[j].hi);
    let right = slices.get(i + 1).map_or(f64::INFINITY, |r| r.lo - mid);
    0.5 * s.width() > SEPARATION * left.min(right)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Diagonal pencil (diag(λ), I) of order `lam.len()`, kd = 3.
    fn diagonal(lam: &[f64]) -> (SymBand, SymBand) {
        let mut k = SymBand::zeros(lam.len(), 3);
        let mut m = SymBand::zeros(lam.len(), 3);
        for (i, &l) in lam.iter().enumerate() {
            k.add(i, i, l);
            m.add(i, i, 1.0);
        }
        (k, m)
    }

    #[test]
    fn slices_isolate_and_separate_known_eigenvalues() {
        // Source: definition of the slices. Setup: a diagonal pencil with known eigenvalues,
        // including a pair 1e-3 apart (relative), an exact double eigenvalue and one just above
        // the wanted ones. Goal: every wanted index lies in exactly one slice, each slice holds
        // its eigenvalues, is single or narrower than CLUSTER_WIDTH, and is SEPARATION-separated
        // from every other eigenvalue (checked against the exact values).
        let lam = [1.0, 2.0, 2.002, 5.0, 5.0, 9.0, 9.000_1, 30.0];
        let (k, m) = diagonal(&lam);
        let wanted = 7;
        let s = isolate(&k, &m, wanted, 9.5, lam.len()).unwrap();
        let mut next = 0;
        for sl in &s {
            assert_eq!(sl.below_lo, next, "slices cover the indices in order");
            next = sl.below_hi;
            for &l in &lam[sl.below_lo..sl.below_hi] {
                assert!(sl.lo <= l && l < sl.hi, "{l} in {sl:?}");
            }
            assert!(
                sl.count() == 1 || sl.width() <= CLUSTER_WIDTH * sl.hi,
                "{sl:?}"
            );
            for (j, &l) in lam.iter().enumerate() {
                if !(sl.below_lo..sl.below_hi).contains(&j) && lam[j] != lam[sl.below_lo] {
                    assert!(
                        0.5 * sl.width() <= SEPARATION * (l - sl.mid()).abs(),
                        "{sl:?}"
                    );
                }
            }
        }
        assert!(next >= wanted);
        let double = s.iter().find(|sl| sl.below_lo == 3).unwrap();
        assert_eq!(double.count(), 2, "the double eigenvalue is one cluster");
    }
}
