//! Symmetric banded matrices (lower band stored row by row) and their LDLᵀ factorisation.
//!
//! The rail's stiffness, mass and damping matrices couple each degree of freedom only with the
//! three following ones (two-node beam elements with two DOFs per node), so a half-bandwidth
//! `kd = 3` band holds them exactly. No dense n×n matrix is ever formed.
//!
//! The factorisation is hand-written because no Rust crate offers what the solvers need: a
//! banded LDLᵀ of a symmetric *indefinite* matrix (K − σM for a shift σ inside the spectrum)
//! whose pivots give the Sylvester inertia (the Sturm count of eigenvalues below σ), plus the
//! band of the inverse (Takahashi). faer and nalgebra factor dense or general sparse matrices
//! (Cholesky, LU, Bunch–Kaufman LDLᵀ with pivoting, which destroys the band and the inertia
//! read-out); LAPACK's banded `dpbtrf` is Cholesky, positive definite only. Without pivoting,
//! a kd = 3 LDLᵀ costs O(n) and never leaves the band.

/// Symmetric band matrix: `data[i * (kd + 1) + d] = A[i][i - d]` for `d = 0..=kd`.
#[derive(Debug, Clone, PartialEq)]
pub struct SymBand {
    n: usize,
    kd: usize,
    data: Vec<f64>,
}

impl SymBand {
    /// Zero matrix of order `n` and half-bandwidth `kd`.
    pub fn zeros(n: usize, kd: usize) -> Self {
        Self {
            n,
            kd,
            data: vec![0.0; n * (kd + 1)],
        }
    }

    /// Order of the matrix.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Half-bandwidth.
    pub fn kd(&self) -> usize {
        self.kd
    }

    /// Entry A[i][j] (zero outside the band).
    pub fn get(&self, i: usize, j: usize) -> f64 {
        let (i, j) = if i >= j { (i, j) } else { (j, i) };
        let d = i - j;
        if d > self.kd {
            0.0
        } else {
            self.data[i * (self.kd + 1) + d]
        }
    }

    /// Adds `v` to A[i][j] (and, by symmetry, A[j][i]). Panics outside the band.
    pub fn add(&mut self, i: usize, j: usize, v: f64) {
        let (i, j) = if i >= j { (i, j) } else { (j, i) };
        let d = i - j;
        assert!(d <= self.kd, "entry ({i},{j}) outside the band");
        self.data[i * (self.kd + 1) + d] += v;
    }

    /// Adds a dense symmetric block `blk` (row-major, m×m) on the consecutive DOFs starting at `first`.
    pub fn add_block(&mut self, first: usize, m: usize, blk: &[f64]) {
        for r in 0..m {
            for c in 0..=r {
                self.add(first + r, first + c, blk[r * m + c]);
            }
        }
    }

    /// `self = a * self + b * other` (same shape).
    pub fn combine(&self, a: f64, other: &SymBand, b: f64) -> SymBand {
        assert_eq!(self.n, other.n);
        assert_eq!(self.kd, other.kd);
        SymBand {
            n: self.n,
            kd: self.kd,
            data: self
                .data
                .iter()
                .zip(&other.data)
                .map(|(x, y)| a * x + b * y)
                .collect(),
        }
    }

    /// y = A x.
    pub fn mul_vec(&self, x: &[f64], y: &mut [f64]) {
        let (n, kd) = (self.n, self.kd);
        debug_assert!(x.len() == n && y.len() == n);
        y.iter_mut().for_each(|v| *v = 0.0);
        for i in 0..n {
            let row = &self.data[i * (kd + 1)..(i + 1) * (kd + 1)];
            let mut s = row[0] * x[i];
            for d in 1..=kd.min(i) {
                let a = row[d];
                s += a * x[i - d];
                y[i - d] += a * x[i];
            }
            y[i] += s;
        }
    }

    /// Y = A X for `r` vectors stored row-major (`x[i * r + j]`).
    pub fn mul_multi(&self, x: &[f64], r: usize, y: &mut [f64]) {
        if r == 1 {
            return self.mul_vec(x, y);
        }
        let (n, kd) = (self.n, self.kd);
        debug_assert!(x.len() == n * r && y.len() == n * r);
        y.iter_mut().for_each(|v| *v = 0.0);
        for i in 0..n {
            let row = &self.data[i * (kd + 1)..(i + 1) * (kd + 1)];
            let xi = &x[i * r..(i + 1) * r];
            {
                let yi = &mut y[i * r..(i + 1) * r];
                for (a, b) in yi.iter_mut().zip(xi) {
                    *a += row[0] * b;
                }
            }
            for d in 1..=kd.min(i) {
                let a = row[d];
                let j = i - d;
                let (lo, hi) = y.split_at_mut(i * r);
                let yj = &mut lo[j * r..(j + 1) * r];
                let yi = &mut hi[..r];
                let xj = &x[j * r..(j + 1) * r];
                for k in 0..r {
                    yi[k] += a * xj[k];
                    yj[k] += a * xi[k];
                }
            }
        }
    }

    /// Y = A X for `W` vectors interleaved by lane (`x[i * W + w]`, as in [`LanesLdlt`]),
    /// half-bandwidth 3: each row gathers its seven band entries (no scatter), so the lanes
    /// run in SIMD.
    pub fn mul_lanes<const W: usize>(&self, x: &[f64], y: &mut [f64]) {
        assert_eq!(self.kd, 3);
        let n = self.n;
        let (xr, xrest) = x.as_chunks::<W>();
        let (yr, yrest) = y.as_chunks_mut::<W>();
        assert!(xr.len() == n && yr.len() == n && xrest.is_empty() && yrest.is_empty());
        let (a, _) = self.data.as_chunks::<4>();
        let edge = |i: usize| {
            let mut acc = [0.0; W];
            for j in i.saturating_sub(3)..(i + 4).min(n) {
                let v = if j <= i { a[i][i - j] } else { a[j][j - i] };
                for w in 0..W {
                    acc[w] += v * xr[j][w];
                }
            }
            acc
        };
        if n < 7 {
            for i in 0..n {
                yr[i] = edge(i);
            }
            return;
        }
        for i in (0..3).chain(n - 3..n) {
            yr[i] = edge(i);
        }
        for i in 3..n - 3 {
            let (c0, c1, c2, c3) = (a[i][0], a[i][1], a[i][2], a[i][3]);
            let (u1, u2, u3) = (a[i + 1][1], a[i + 2][2], a[i + 3][3]);
            let [xm3, xm2, xm1, x0, xp1, xp2, xp3] = [
                &xr[i - 3],
                &xr[i - 2],
                &xr[i - 1],
                &xr[i],
                &xr[i + 1],
                &xr[i + 2],
                &xr[i + 3],
            ];
            let y = &mut yr[i];
            for w in 0..W {
                y[w] = c0 * x0[w]
                    + (c1 * xm1[w] + u1 * xp1[w])
                    + (c2 * xm2[w] + u2 * xp2[w])
                    + (c3 * xm3[w] + u3 * xp3[w]);
            }
        }
    }

    /// Quadratic form xᵀ A x.
    pub fn quad(&self, x: &[f64]) -> f64 {
        let mut y = vec![0.0; self.n];
        self.mul_vec(x, &mut y);
        x.iter().zip(&y).map(|(a, b)| a * b).sum()
    }

    /// Number of negative pivots of the LDLᵀ factorisation of `self − σ·other` (Sylvester's law
    /// of inertia: the number of generalised eigenvalues below σ), computed row by row without
    /// storing the factor. `None` if a pivot is exactly zero or not finite.
    pub fn inertia_shifted(&self, other: &SymBand, sigma: f64) -> Option<usize> {
        assert!(self.kd == 3 && other.kd == 3 && other.n == self.n);
        // Row i of L: e1 = L[i][i-1], e2 = L[i][i-2], e3 = L[i][i-3]. Kept from earlier rows:
        // pivots d1 = D[i-1], d2 = D[i-2], d3 = D[i-3]; p1 = L[i-1][i-2], p2 = L[i-1][i-3],
        // q1 = L[i-2][i-3]. Rows before the first are zero with unit pivots.
        let (mut d1, mut d2, mut d3) = (1.0f64, 1.0f64, 1.0f64);
        let (mut p1, mut p2, mut q1) = (0.0f64, 0.0f64, 0.0f64);
        let mut neg = 0;
        for (a, b) in self.data.chunks_exact(4).zip(other.data.chunks_exact(4)) {
            let a3 = a[3] - sigma * b[3];
            let a2 = a[2] - sigma * b[2];
            let a1 = a[1] - sigma * b[1];
            let e3 = a3 / d3;
            let e2 = (a2 - e3 * d3 * q1) / d2;
            let e1 = (a1 - e3 * d3 * p2 - e2 * d2 * p1) / d1;
            let d = a[0] - sigma * b[0] - e3 * e3 * d3 - e2 * e2 * d2 - e1 * e1 * d1;
            if d == 0.0 || !d.is_finite() {
                return None;
            }
            neg += usize::from(d < 0.0);
            q1 = p1;
            p1 = e1;
            p2 = e2;
            d3 = d2;
            d2 = d1;
            d1 = d;
        }
        Some(neg)
    }

    /// Sturm counts of `self − σ·other` for `W` shifts at once: entry `w` is
    /// [`inertia_shifted`](Self::inertia_shifted) at `sigma[w]` (up to the rounding of a
    /// reciprocal pivot instead of a division). The `W` recurrences are independent, so the
    /// loop over them runs in SIMD lanes and overlaps the latency of each row's pivot: W counts
    /// cost little more than one. `None` in a lane whose pivot is exactly zero or not finite.
    pub fn inertia_shifted_multi<const W: usize>(
        &self,
        other: &SymBand,
        sigma: &[f64; W],
    ) -> [Option<usize>; W] {
        assert!(self.kd == 3 && other.kd == 3 && other.n == self.n);
        // Same recurrence as `inertia_shifted`, per lane, with g_k = e_k d_k (the row of D Lᵀ)
        // and reciprocal pivots r_k = 1 / d_k.
        let (mut r1, mut r2, mut r3) = ([1.0f64; W], [1.0f64; W], [1.0f64; W]);
        let (mut p1, mut p2, mut q1) = ([0.0f64; W], [0.0f64; W], [0.0f64; W]);
        let mut neg = [0usize; W];
        let mut bad = [false; W];
        for (a, b) in self.data.chunks_exact(4).zip(other.data.chunks_exact(4)) {
            for w in 0..W {
                let s = sigma[w];
                let g3 = a[3] - s * b[3];
                let g2 = a[2] - s * b[2] - g3 * q1[w];
                let g1 = a[1] - s * b[1] - g3 * p2[w] - g2 * p1[w];
                let (e3, e2, e1) = (g3 * r3[w], g2 * r2[w], g1 * r1[w]);
                let d = a[0] - s * b[0] - g3 * e3 - g2 * e2 - g1 * e1;
                bad[w] |= d == 0.0 || !d.is_finite();
                neg[w] += usize::from(d < 0.0);
                q1[w] = p1[w];
                p1[w] = e1;
                p2[w] = e2;
                r3[w] = r2[w];
                r2[w] = r1[w];
                r1[w] = 1.0 / d;
            }
        }
        std::array::from_fn(|w| (!bad[w]).then_some(neg[w]))
    }

    /// LDLᵀ factorisation of `self − σ·other` for half-bandwidth 3, without forming the
    /// shifted matrix: the same factor as `self.combine(1.0, other, -sigma).ldlt()` up to
    /// rounding (reciprocal pivots), about four times faster. `None` if a pivot is exactly zero
    /// or not finite.
    pub fn ldlt_shifted(&self, other: &SymBand, sigma: f64) -> Option<BandLdlt> {
        assert!(self.kd == 3 && other.kd == 3 && other.n == self.n);
        let n = self.n;
        let mut l = vec![0.0; n * 4];
        let mut dpiv = vec![0.0; n];
        let mut inv_d = vec![0.0; n];
        let (mut r1, mut r2, mut r3) = (1.0f64, 1.0f64, 1.0f64);
        let (mut p1, mut p2, mut q1) = (0.0f64, 0.0f64, 0.0f64);
        for (i, (a, b)) in self
            .data
            .chunks_exact(4)
            .zip(other.data.chunks_exact(4))
            .enumerate()
        {
            let g3 = a[3] - sigma * b[3];
            let g2 = a[2] - sigma * b[2] - g3 * q1;
            let g1 = a[1] - sigma * b[1] - g3 * p2 - g2 * p1;
            let (e3, e2, e1) = (g3 * r3, g2 * r2, g1 * r1);
            let d = a[0] - sigma * b[0] - g3 * e3 - g2 * e2 - g1 * e1;
            if d == 0.0 || !d.is_finite() {
                return None;
            }
            l[i * 4 + 1] = e1;
            l[i * 4 + 2] = e2;
            l[i * 4 + 3] = e3;
            dpiv[i] = d;
            q1 = p1;
            p1 = e1;
            p2 = e2;
            r3 = r2;
            r2 = r1;
            r1 = 1.0 / d;
            inv_d[i] = r1;
        }
        Some(BandLdlt {
            n,
            kd: 3,
            l,
            d: dpiv,
            inv_d,
        })
    }

    /// LDLᵀ factorisation without pivoting. Returns `None` if a pivot is zero or not finite.
    pub fn ldlt(&self) -> Option<BandLdlt> {
        let (n, kd) = (self.n, self.kd);
        let w = kd + 1;
        // l[i*w + d] = L[i][i-d] for d >= 1; d[i] pivots.
        let mut l = vec![0.0; n * w];
        let mut dpiv = vec![0.0; n];
        for i in 0..n {
            let j0 = i.saturating_sub(kd);
            for j in j0..i {
                // L[i][j] = (A[i][j] - sum_{k=max(j0, j-kd)}^{j-1} L[i][k] D[k] L[j][k]) / D[j]
                let mut s = self.data[i * w + (i - j)];
                let k0 = j0.max(j.saturating_sub(kd));
                for k in k0..j {
                    s -= l[i * w + (i - k)] * dpiv[k] * l[j * w + (j - k)];
                }
                l[i * w + (i - j)] = s / dpiv[j];
            }
            let mut s = self.data[i * w];
            for k in j0..i {
                let lik = l[i * w + (i - k)];
                s -= lik * lik * dpiv[k];
            }
            if s == 0.0 || !s.is_finite() {
                return None;
            }
            dpiv[i] = s;
        }
        let inv_d = dpiv.iter().map(|d| 1.0 / d).collect();
        Some(BandLdlt {
            n,
            kd,
            l,
            d: dpiv,
            inv_d,
        })
    }
}

/// `W` independent LDLᵀ factors of `K − σ_w M` (half-bandwidth 3), one per SIMD lane, from
/// [`SymBand::ldlt_shifted_lanes`]. Their row recurrences are independent, so factoring or
/// solving `W` shifts at once costs about as much as one (each alone is bound by the latency
/// of the pivot chain, not by arithmetic).
#[derive(Debug, Clone)]
pub struct LanesLdlt<const W: usize> {
    /// Row i: L[i][i−1], L[i][i−2], L[i][i−3] per lane.
    l: Vec<[[f64; W]; 3]>,
    /// Reciprocal pivots 1 / D[i] per lane.
    inv_d: Vec<[f64; W]>,
    /// Number of negative pivots per lane (Sturm count below σ_w).
    negative: [usize; W],
}

impl SymBand {
    /// The `W` factors of `self − σ_w·other` (kd = 3) and, per lane, whether the factorisation
    /// succeeded (no exactly zero or non-finite pivot). A failed lane holds garbage.
    pub fn ldlt_shifted_lanes<const W: usize>(
        &self,
        other: &SymBand,
        sigma: &[f64; W],
    ) -> (LanesLdlt<W>, [bool; W]) {
        let mut f = LanesLdlt::new(self.n);
        let ok = f.factor(self, other, sigma);
        (f, ok)
    }
}

impl<const W: usize> LanesLdlt<W> {
    /// Storage for factors of order `n` (all zero until [`factor`](Self::factor)).
    pub fn new(n: usize) -> Self {
        Self {
            l: vec![[[0.0; W]; 3]; n],
            inv_d: vec![[0.0; W]; n],
            negative: [0; W],
        }
    }

    /// Overwrites the factors with those of `k − σ_w·m` (kd = 3, order `self.n()`); returns,
    /// per lane, whether the factorisation succeeded (no exactly zero or non-finite pivot).
    pub fn factor(&mut self, k: &SymBand, m: &SymBand, sigma: &[f64; W]) -> [bool; W] {
        assert!(k.kd == 3 && m.kd == 3 && m.n == k.n && k.n == self.n());
        let (mut r1, mut r2, mut r3) = ([1.0f64; W], [1.0f64; W], [1.0f64; W]);
        let (mut p1, mut p2, mut q1) = ([0.0f64; W], [0.0f64; W], [0.0f64; W]);
        let mut negative = [0usize; W];
        let mut ok = [true; W];
        let rows = k.data.chunks_exact(4).zip(m.data.chunks_exact(4));
        for ((a, b), (l, inv_d)) in rows.zip(self.l.iter_mut().zip(self.inv_d.iter_mut())) {
            // Lane-wise arithmetic only inside the loop (so that it vectorises); the state
            // shifts as whole arrays after it.
            let (mut e1, mut e2, mut e3, mut d) = ([0.0; W], [0.0; W], [0.0; W], [0.0; W]);
            for w in 0..W {
                let s = sigma[w];
                let g3 = a[3] - s * b[3];
                let g2 = a[2] - s * b[2] - g3 * q1[w];
                let g1 = a[1] - s * b[1] - g3 * p2[w] - g2 * p1[w];
                (e3[w], e2[w], e1[w]) = (g3 * r3[w], g2 * r2[w], g1 * r1[w]);
                d[w] = a[0] - s * b[0] - g3 * e3[w] - g2 * e2[w] - g1 * e1[w];
            }
            for w in 0..W {
                ok[w] &= d[w] != 0.0 && d[w].is_finite();
                negative[w] += usize::from(d[w] < 0.0);
            }
            (q1, p1, p2) = (p1, e1, e2);
            (r3, r2) = (r2, r1);
            for w in 0..W {
                r1[w] = 1.0 / d[w];
            }
            *l = [e1, e2, e3];
            *inv_d = r1;
        }
        self.negative = negative;
        ok
    }

    /// Order.
    pub fn n(&self) -> usize {
        self.inv_d.len()
    }

    /// Sturm count (negative pivots) of each lane.
    pub fn negative_pivots(&self) -> [usize; W] {
        self.negative
    }

    /// Solves (K − σ_w M) x_w = b_w in place for every lane w, with `x` interleaved by lane:
    /// `x[i * W + w]` is entry i of lane w's vector.
    pub fn solve_in_place(&self, x: &mut [f64]) {
        let n = self.n();
        let (rows, rest) = x.as_chunks_mut::<W>();
        assert!(rows.len() == n && rest.is_empty());
        // Forward: L y = b. The nearest row enters last: only one multiply-add per row is on
        // the chain of dependent rows.
        for i in 1..n {
            let li = &self.l[i];
            let mut acc = rows[i];
            for d in (1..=3.min(i)).rev() {
                let xj = rows[i - d];
                for w in 0..W {
                    acc[w] -= li[d - 1][w] * xj[w];
                }
            }
            rows[i] = acc;
        }
        // Diagonal, then backward: Lᵀ x = D⁻¹ y, the nearest row last again.
        for i in (0..n).rev() {
            let mut acc = rows[i];
            for w in 0..W {
                acc[w] *= self.inv_d[i][w];
            }
            for d in (1..=3.min(n - 1 - i)).rev() {
                let (ld, xk) = (&self.l[i + d][d - 1], rows[i + d]);
                for w in 0..W {
                    acc[w] -= ld[w] * xk[w];
                }
            }
            rows[i] = acc;
        }
    }
}

/// LDLᵀ factor of a [`SymBand`].
#[derive(Debug, Clone)]
pub struct BandLdlt {
    n: usize,
    kd: usize,
    l: Vec<f64>,
    d: Vec<f64>,
    inv_d: Vec<f64>,
}

impl BandLdlt {
    /// Order.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Number of negative pivots (Sylvester inertia: eigenvalues below the shift).
    pub fn negative_pivots(&self) -> usize {
        self.d.iter().filter(|&&d| d < 0.0).count()
    }

    /// Solves A x = b in place.
    pub fn solve_in_place(&self, x: &mut [f64]) {
        let (n, kd) = (self.n, self.kd);
        let w = kd + 1;
        debug_assert_eq!(x.len(), n);
        for i in 0..n {
            let mut s = x[i];
            for d in 1..=kd.min(i) {
                s -= self.l[i * w + d] * x[i - d];
            }
            x[i] = s;
        }
        for i in 0..n {
            x[i] *= self.inv_d[i];
        }
        for i in (0..n).rev() {
            let mut s = x[i];
            for d in 1..=kd.min(n - 1 - i) {
                s -= self.l[(i + d) * w + d] * x[i + d];
            }
            x[i] = s;
        }
    }

    /// Solves A X = B in place for `r` right-hand sides stored row-major (`x[i * r + j]`).
    pub fn solve_multi_in_place(&self, x: &mut [f64], r: usize) {
        if r == 1 {
            return self.solve_in_place(x);
        }
        let (n, kd) = (self.n, self.kd);
        let w = kd + 1;
        debug_assert_eq!(x.len(), n * r);
        for i in 1..n {
            let (head, tail) = x.split_at_mut(i * r);
            let xi = &mut tail[..r];
            for d in 1..=kd.min(i) {
                let lij = self.l[i * w + d];
                let xj = &head[(i - d) * r..(i - d + 1) * r];
                for (a, b) in xi.iter_mut().zip(xj) {
                    *a -= lij * b;
                }
            }
        }
        for i in 0..n {
            let s = self.inv_d[i];
            x[i * r..(i + 1) * r].iter_mut().for_each(|v| *v *= s);
        }
        for i in (0..n.saturating_sub(1)).rev() {
            let (head, tail) = x.split_at_mut((i + 1) * r);
            let xi = &mut head[i * r..];
            for d in 1..=kd.min(n - 1 - i) {
                let lji = self.l[(i + d) * w + d];
                let xj = &tail[(d - 1) * r..d * r];
                for (a, b) in xi.iter_mut().zip(xj) {
                    *a -= lji * b;
                }
            }
        }
    }

    /// Entries of A⁻¹ inside the band (Takahashi's recurrence), in the same layout as
    /// [`SymBand`]: `z.get(i, j)` = (A⁻¹)[i][j] for |i − j| ≤ kd.
    pub fn selected_inverse(&self) -> SymBand {
        let (n, kd) = (self.n, self.kd);
        let w = kd + 1;
        let mut z = SymBand::zeros(n, kd);
        // (A^-1) = D^-1 L^-1 + (I - L^T) A^-1  =>  for i descending:
        //   Z[j][i] = - sum_{k=i+1}^{i+kd} L[k][i] Z[j][k]   (j = i+1..i+kd)
        //   Z[i][i] = 1/D[i] - sum_{k=i+1}^{i+kd} L[k][i] Z[k][i]
        for i in (0..n).rev() {
            let kmax = kd.min(n - 1 - i);
            for dj in (1..=kmax).rev() {
                let j = i + dj;
                let mut s = 0.0;
                for dk in 1..=kmax {
                    let k = i + dk;
                    s -= self.l[k * w + dk] * z.get(j, k);
                }
                z.data[j * w + dj] = s;
            }
            let mut s = self.inv_d[i];
            for dk in 1..=kmax {
                let k = i + dk;
                s -= self.l[k * w + dk] * z.get(k, i);
            }
            z.data[i * w] = s;
        }
        z
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn test_matrix(n: usize) -> SymBand {
        let mut a = SymBand::zeros(n, 3);
        for i in 0..n {
            a.add(i, i, 10.0 + i as f64 * 0.1);
            if i >= 1 {
                a.add(i, i - 1, -2.0 + 0.01 * i as f64);
            }
            if i >= 2 {
                a.add(i, i - 2, 0.5);
            }
            if i >= 3 {
                a.add(i, i - 3, -0.25);
            }
        }
        a
    }

    fn dense(a: &SymBand) -> Vec<Vec<f64>> {
        (0..a.n())
            .map(|i| (0..a.n()).map(|j| a.get(i, j)).collect())
            .collect()
    }

    #[test]
    fn solve_matches_matrix_product() {
        // Residual of a well-conditioned system: rounding only, 1e-12 relative.
        let a = test_matrix(40);
        let f = a.ldlt().unwrap();
        let x_true: Vec<f64> = (0..40).map(|i| (i as f64 * 0.37).sin()).collect();
        let mut b = vec![0.0; 40];
        a.mul_vec(&x_true, &mut b);
        let mut x = b.clone();
        f.solve_in_place(&mut x);
        for (p, q) in x.iter().zip(&x_true) {
            assert!((p - q).abs() < 1e-12, "{p} vs {q}");
        }
    }

    #[test]
    fn multi_rhs_equals_single() {
        let a = test_matrix(25);
        let f = a.ldlt().unwrap();
        let r = 3;
        let b: Vec<f64> = (0..25 * r).map(|k| ((k * 7 % 11) as f64) - 5.0).collect();
        let mut xm = b.clone();
        f.solve_multi_in_place(&mut xm, r);
        for j in 0..r {
            let mut xs: Vec<f64> = (0..25).map(|i| b[i * r + j]).collect();
            f.solve_in_place(&mut xs);
            for i in 0..25 {
                assert!((xs[i] - xm[i * r + j]).abs() < 1e-13);
            }
        }
    }

    #[test]
    fn multi_matvec_equals_single() {
        let a = test_matrix(12);
        let r = 2;
        let x: Vec<f64> = (0..12 * r).map(|k| (k as f64).cos()).collect();
        let mut ym = vec![0.0; 12 * r];
        a.mul_multi(&x, r, &mut ym);
        for j in 0..r {
            let xs: Vec<f64> = (0..12).map(|i| x[i * r + j]).collect();
            let mut ys = vec![0.0; 12];
            a.mul_vec(&xs, &mut ys);
            for i in 0..12 {
                assert!((ys[i] - ym[i * r + j]).abs() < 1e-13);
            }
        }
    }

    #[test]
    fn lane_matvec_equals_multi_matvec() {
        // Same products as `mul_multi` up to the order of the additions: 1e-13 absolute on
        // entries of size ~10.
        let a = test_matrix(12);
        let x: Vec<f64> = (0..12 * 4).map(|k| (k as f64).cos()).collect();
        let (mut y1, mut y2) = (vec![0.0; 48], vec![0.0; 48]);
        a.mul_multi(&x, 4, &mut y1);
        a.mul_lanes::<4>(&x, &mut y2);
        for (p, q) in y1.iter().zip(&y2) {
            assert!((p - q).abs() < 1e-13);
        }
    }

    #[test]
    fn selected_inverse_matches_columns_of_inverse() {
        let a = test_matrix(30);
        let f = a.ldlt().unwrap();
        let z = f.selected_inverse();
        for j in 0..30 {
            let mut e = vec![0.0; 30];
            e[j] = 1.0;
            f.solve_in_place(&mut e);
            for i in j.saturating_sub(3)..(j + 4).min(30) {
                assert!((z.get(i, j) - e[i]).abs() < 1e-14, "({i},{j})");
            }
        }
    }

    fn identity(n: usize) -> SymBand {
        let mut eye = SymBand::zeros(n, 3);
        for i in 0..n {
            eye.add(i, i, 1.0);
        }
        eye
    }

    #[test]
    fn multi_shift_inertia_equals_single() {
        // Source: Sylvester's law of inertia. Setup: the 20×20 test matrix against the identity,
        // eight shifts spread over and beyond its spectrum (diagonal 10..12, off-diagonals ≈ 2.7
        // in sum). Goal: each lane of the multi-shift count equals the one-shift count (the
        // shifts are not within rounding of an eigenvalue, so the counts are exact).
        let t = test_matrix(20);
        let eye = identity(20);
        let sigmas = [0.0, 5.0, 7.5, 9.0, 10.5, 11.0, 14.0, 20.0];
        let multi = t.inertia_shifted_multi(&eye, &sigmas);
        for (s, c) in sigmas.iter().zip(multi) {
            assert_eq!(c, t.inertia_shifted(&eye, *s), "σ = {s}");
        }
    }

    #[test]
    fn shifted_ldlt_equals_ldlt_of_combined_matrix() {
        // Setup: the 40×40 test matrix minus σ·B, B a second band matrix, σ inside the spectrum
        // (indefinite). Goal: the specialised factor solves the same system as the generic one;
        // tolerance 1e-10 relative: the shifted matrix has condition number ~1e2, and the two
        // factors differ only by the rounding of reciprocal pivots.
        let a = test_matrix(40);
        let b = test_matrix(40).combine(0.1, &identity(40), 1.0);
        let sigma = 4.5;
        let generic = a.combine(1.0, &b, -sigma).ldlt().unwrap();
        let special = a.ldlt_shifted(&b, sigma).unwrap();
        assert_eq!(generic.negative_pivots(), special.negative_pivots());
        assert!(
            special.negative_pivots() > 0,
            "the shift must make it indefinite"
        );
        let rhs: Vec<f64> = (0..40).map(|i| (i as f64 * 0.7).cos()).collect();
        let (mut x, mut y) = (rhs.clone(), rhs.clone());
        generic.solve_in_place(&mut x);
        special.solve_in_place(&mut y);
        let scale = x.iter().fold(0.0f64, |s, v| s.max(v.abs()));
        for (p, q) in x.iter().zip(&y) {
            assert!((p - q).abs() <= 1e-10 * scale, "{p} vs {q}");
        }
    }

    #[test]
    fn lane_factors_equal_single_factors() {
        // Setup: the 40×40 test matrix minus σ_w·B for four shifts (definite and indefinite),
        // one right-hand side per lane. Goal: each lane solves like the one-shift factor and
        // counts the same negative pivots; tolerance 1e-12 relative: the two use the same
        // recurrence and the same reciprocal pivots, so only the order of subtractions in the
        // solve differs (condition number of the shifted matrices ≤ 1e2).
        let a = test_matrix(40);
        let b = test_matrix(40).combine(0.1, &identity(40), 1.0);
        let sigmas = [0.0, 0.5, 4.5, 6.0];
        let (lanes, ok) = a.ldlt_shifted_lanes(&b, &sigmas);
        assert_eq!(ok, [true; 4]);
        let mut x: Vec<f64> = (0..40 * 4).map(|k| ((k * 7 % 11) as f64) - 5.0).collect();
        let rhs = x.clone();
        lanes.solve_in_place(&mut x);
        for (w, &s) in sigmas.iter().enumerate() {
            let f = a.ldlt_shifted(&b, s).unwrap();
            assert_eq!(lanes.negative_pivots()[w], f.negative_pivots(), "σ = {s}");
            let mut y: Vec<f64> = (0..40).map(|i| rhs[i * 4 + w]).collect();
            f.solve_in_place(&mut y);
            let scale = y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for i in 0..40 {
                assert!(
                    (y[i] - x[i * 4 + w]).abs() <= 1e-12 * scale,
                    "σ = {s}, row {i}"
                );
            }
        }
    }

    #[test]
    fn inertia_counts_negative_eigenvalues() {
        // diag(1..n) shifted by 4.5 has four negative eigenvalues.
        let mut a = SymBand::zeros(8, 3);
        for i in 0..8 {
            a.add(i, i, i as f64 + 1.0 - 4.5);
        }
        assert_eq!(a.ldlt().unwrap().negative_pivots(), 4);
        let t = test_matrix(20);
        let mut eye = SymBand::zeros(20, 3);
        for i in 0..20 {
            eye.add(i, i, 1.0);
        }
        for sigma in [0.0, 5.0, 9.0, 11.0, 14.0] {
            let direct = t
                .combine(1.0, &eye, -sigma)
                .ldlt()
                .unwrap()
                .negative_pivots();
            assert_eq!(t.inertia_shifted(&eye, sigma), Some(direct), "σ = {sigma}");
        }
        let d = dense(&test_matrix(5));
        assert_eq!(d[4][1], -0.25);
    }
}
