//! The rows of the affine map over a batch of offset vectors, h(r, b) = base(r) + G(r, :)·D(:, b),
//! computed in blocks of records as one dense matrix product each (faer), so the batch kernels
//! of the Monte Carlo, the first touches and the thresholds run at matrix-product speed.

use faer::linalg::matmul::matmul;
use faer::{Accum, MatMut, MatRef, Par};

/// Records per matrix product: the block (batch × records) stays in the L2 cache.
const BLOCK: usize = 256;

/// A batch of offset vectors laid out `[k][b]` (one row per free support, one column per
/// sample), and the buffer its row blocks are computed in.
pub(crate) struct Batch {
    nb: usize,
    nk: usize,
    /// D, `[k][b]`: column-major as the nb × nk matrix Dᵀ.
    d: Vec<f64>,
    /// One block of rows, `[r][b]`: column-major as nb × BLOCK.
    buf: Vec<f64>,
}

impl Batch {
    /// The batch of vectors `ds` (each of length `nk`).
    pub(crate) fn new(ds: &[Vec<f64>], nk: usize) -> Self {
        let nb = ds.len();
        let mut d = vec![0.0; nk * nb];
        for (b, v) in ds.iter().enumerate() {
            assert_eq!(v.len(), nk, "one value per free support");
            for k in 0..nk {
                d[k * nb + b] = v[k];
            }
        }
        Self {
            nb,
            nk,
            d,
            buf: vec![0.0; nb * BLOCK],
        }
    }

    /// Calls `f(r, row)` for every record r of `rows` in order, with row[b] = base(r) +
    /// Σₖ g[r][k]·D[k][b]; `g` is laid out `[r][k]` (row `r` at `g[r·nk..(r+1)·nk]`, so it reads
    /// as the column-major nk × records matrix Gᵀ).
    pub(crate) fn for_each_row(
        &mut self,
        g: &[f64],
        rows: std::ops::Range<usize>,
        base: impl Fn(usize) -> f64,
        mut f: impl FnMut(usize, &[f64]),
    ) {
        let (nb, nk) = (self.nb, self.nk);
        if nb == 0 {
            return;
        }
        let dt = MatRef::from_column_major_slice(&self.d, nb, nk);
        let mut r0 = rows.start;
        while r0 < rows.end {
            let r1 = (r0 + BLOCK).min(rows.end);
            let len = r1 - r0;
            let out = &mut self.buf[..nb * len];
            let gt = MatRef::from_column_major_slice(&g[r0 * nk..r1 * nk], nk, len);
            matmul(
                MatMut::from_column_major_slice_mut(out, nb, len),
                Accum::Replace,
                dt,
                gt,
                1.0,
                Par::Seq,
            );
            for j in 0..len {
                let row = &mut out[j * nb..(j + 1) * nb];
                let b0 = base(r0 + j);
                row.iter_mut().for_each(|x| *x += b0);
                f(r0 + j, row);
            }
            r0 = r1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Against the plain triple loop, across a block boundary and with an odd batch.
    #[test]
    fn rows_equal_the_plain_product() {
        let (nk, records, nb) = (5, 2 * BLOCK + 17, 3);
        let g: Vec<f64> = (0..records * nk)
            .map(|i| ((i * 7919) % 101) as f64 / 13.0 - 3.0)
            .collect();
        let ds: Vec<Vec<f64>> = (0..nb)
            .map(|b| (0..nk).map(|k| (b * nk + k) as f64 * 0.25 - 1.0).collect())
            .collect();
        let base = |r: usize| 100.0 + r as f64;
        let mut batch = Batch::new(&ds, nk);
        let mut seen = 0;
        batch.for_each_row(&g, 3..records, base, |r, row| {
            assert_eq!(r, 3 + seen);
            seen += 1;
            for (b, &x) in row.iter().enumerate() {
                let want = base(r) + (0..nk).map(|k| g[r * nk + k] * ds[b][k]).sum::<f64>();
                // 5 products of numbers ≤ 10 in magnitude: a few ulps of 100
                assert!((x - want).abs() < 1e-12, "r {r} b {b}: {x} vs {want}");
            }
        });
        assert_eq!(seen, records - 3);
    }
}
