//! The affine map along one direction of the offsets: with δ = σ·z (common random numbers), a
//! sample's force is F(t; σ) = F_nom(t) + σ·h(t), h = G·z, exactly while it keeps contact. So the
//! σ at which a force level is first reached at some record is a closed form (the *first touch*),
//! and the window mean and variance are a line and a quadratic in σ whose coefficients follow
//! from the window moments of F_nom and G: no time series per σ.

use super::affine::AffineSurrogate;
use super::rows::Batch;

/// First σ ≥ 0 [in units of z] at which `base + σ·slope` reaches zero at some record, over
/// records where `base > 0` stays true at σ = 0; 0 if some `base ≤ 0` already; ∞ if never.
#[inline]
fn touch(acc: &mut f64, base: f64, slope: f64) {
    if base <= 0.0 {
        *acc = 0.0;
    } else if slope < 0.0 {
        let s = base / -slope;
        if s < *acc {
            *acc = s;
        }
    }
}

/// Force levels whose first touch is wanted [N] (None: not asked).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Levels {
    /// Upper force level: first σ at which the window force reaches it from below.
    pub max_n: Option<f64>,
    /// Lower force level: first σ at which the window force reaches it from above.
    pub min_n: Option<f64>,
}

/// First touches of one sample along its direction z, in units of z (σ [m] when z is the
/// standardised draw and δ = σ·z). ∞ where never reached.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Touches {
    /// Raw force reaches 0 at a window record (from the first record the contact law decides).
    pub loss_window: f64,
    /// Raw force reaches 0 at a record outside the window that can still move the window
    /// indicators (from the first law record to the window end plus the filter's settle
    /// distance): beyond this σ the window indicators are no longer affine.
    pub loss_outside: f64,
    /// Raw force reaches 0 at a record before the window (from the first law record): beyond
    /// this σ the raw window indicators are no longer affine. A touch after the window end
    /// cannot move the raw window force (it lies in its future), only the filtered one.
    pub loss_before: f64,
    /// Raw window force reaches `Levels::max_n`.
    pub max: f64,
    /// Raw window force reaches `Levels::min_n`.
    pub min: f64,
    /// Filtered window force reaches `Levels::max_n`.
    pub filtered_max: f64,
    /// Filtered window force reaches `Levels::min_n`.
    pub filtered_min: f64,
}

/// Where a record lies: in the window, before it, or after it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Record {
    Window,
    Before,
    After,
}

impl Record {
    fn of(r: usize, win: &std::ops::Range<usize>) -> Self {
        if win.contains(&r) {
            Record::Window
        } else if r < win.start {
            Record::Before
        } else {
            Record::After
        }
    }
}

impl Touches {
    /// No level reached at any σ (every touch ∞): where the records start.
    pub const NEVER: Touches = Touches {
        loss_window: f64::INFINITY,
        loss_outside: f64::INFINITY,
        loss_before: f64::INFINITY,
        max: f64::INFINITY,
        min: f64::INFINITY,
        filtered_max: f64::INFINITY,
        filtered_min: f64::INFINITY,
    };

    /// Updates the first touches with one record of base force `f` and slope `h` along σ.
    #[inline]
    fn record(&mut self, at: Record, f: f64, h: f64, levels: Levels) {
        if at == Record::Window {
            touch(&mut self.loss_window, f, h);
            if let Some(fx) = levels.max_n {
                touch(&mut self.max, fx - f, -h);
            }
            if let Some(fm) = levels.min_n {
                touch(&mut self.min, f - fm, h);
            }
        } else {
            touch(&mut self.loss_outside, f, h);
            if at == Record::Before {
                touch(&mut self.loss_before, f, h);
            }
        }
    }
}

/// Mean and population variance of a window series that is affine in σ:
/// mean(σ) = m0 + σ·μ, var(σ) = v0 + 2σ·c + σ²·q.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AffineMoments {
    /// Nominal mean [N].
    pub m0: f64,
    /// Slope of the mean [N per unit z].
    pub mu: f64,
    /// Nominal variance [N²].
    pub v0: f64,
    /// Covariance of the nominal series with h [N² per unit z].
    pub c: f64,
    /// Variance of h [N² per unit z²], ≥ 0.
    pub q: f64,
}

impl AffineMoments {
    /// Mean [N] at σ.
    pub fn mean(&self, sigma: f64) -> f64 {
        self.m0 + sigma * self.mu
    }
    /// Population standard deviation [N] at σ.
    pub fn std(&self, sigma: f64) -> f64 {
        (self.v0 + sigma * (2.0 * self.c + sigma * self.q))
            .max(0.0)
            .sqrt()
    }
}

/// Window moments of a series family F_nom + G·z: nominal mean and variance, column means,
/// covariances with the nominal series, and the column covariance matrix.
#[derive(Debug, Clone, PartialEq)]
pub struct WindowMoments {
    m0: f64,
    v0: f64,
    mu: Vec<f64>,
    c: Vec<f64>,
    /// Column covariance, row-major nk × nk.
    q: Vec<f64>,
}

impl WindowMoments {
    /// Moments of `nominal` (n records) and `cols` (layout `[record][k]`, n × nk).
    fn of(nominal: &[f64], cols: &[f64], nk: usize) -> Self {
        let n = nominal.len();
        let nf = n as f64;
        let m0 = nominal.iter().sum::<f64>() / nf;
        let mut mu = vec![0.0; nk];
        for r in 0..n {
            for (m, g) in mu.iter_mut().zip(&cols[r * nk..(r + 1) * nk]) {
                *m += g;
            }
        }
        mu.iter_mut().for_each(|m| *m /= nf);
        let mut v0 = 0.0;
        let mut c = vec![0.0; nk];
        let mut q = vec![0.0; nk * nk];
        let mut dev = vec![0.0; nk];
        for r in 0..n {
            let a = nominal[r] - m0;
            v0 += a * a;
            for k in 0..nk {
                dev[k] = cols[r * nk + k] - mu[k];
                c[k] += a * dev[k];
            }
            for i in 0..nk {
                let di = dev[i];
                let row = &mut q[i * nk..(i + 1) * nk];
                for j in i..nk {
                    row[j] += di * dev[j];
                }
            }
        }
        for i in 0..nk {
            for j in i..nk {
                q[i * nk + j] /= nf;
                q[j * nk + i] = q[i * nk + j];
            }
        }
        c.iter_mut().for_each(|x| *x /= nf);
        Self {
            m0,
            v0: v0 / nf,
            mu,
            c,
            q,
        }
    }

    /// The mean and variance of the series along direction `z` (length nk).
    pub fn along(&self, z: &[f64]) -> AffineMoments {
        let nk = self.mu.len();
        assert_eq!(z.len(), nk, "one value per free support");
        let dot = |a: &[f64]| a.iter().zip(z).map(|(x, y)| x * y).sum::<f64>();
        let mut q = 0.0;
        for i in 0..nk {
            q += z[i] * dot(&self.q[i * nk..(i + 1) * nk]);
        }
        AffineMoments {
            m0: self.m0,
            mu: dot(&self.mu),
            v0: self.v0,
            c: dot(&self.c),
            q: q.max(0.0),
        }
    }
}

impl AffineSurrogate<'_> {
    /// Window moments of the raw force (`filtered = false`) or of the filtered force.
    pub fn window_moments(&self, filtered: bool) -> WindowMoments {
        let nk = self.free.len();
        if filtered {
            WindowMoments::of(&self.ff_nom, &self.gf, nk)
        } else {
            let w = self.sim.window_steps.clone();
            WindowMoments::of(
                &self.f_nom[w.clone()],
                &self.g[w.start * nk..w.end * nk],
                nk,
            )
        }
    }

    /// First touches of every direction in `zs` (each of length nk): one matrix product per
    /// record over the batch, as [`evaluate_batch`](Self::evaluate_batch) does.
    pub fn first_touches(&self, zs: &[Vec<f64>], levels: Levels) -> Vec<Touches> {
        let nb = zs.len();
        let nk = self.free.len();
        let mut batch = Batch::new(zs, nk);
        let mut out = vec![Touches::NEVER; nb];
        let win = self.sim.window_steps.clone();
        let lf = self.sim.law_from();
        // slope only: base 0 gives h(r) = g(r)·z
        batch.for_each_row(
            &self.g,
            lf..self.relevant,
            |_| 0.0,
            |r, row| {
                let f = self.f_nom[r];
                let at = Record::of(r, &win);
                for (o, &h) in out.iter_mut().zip(row) {
                    o.record(at, f, h, levels);
                }
            },
        );
        if levels.max_n.is_some() || levels.min_n.is_some() {
            batch.for_each_row(
                &self.gf,
                0..win.len(),
                |_| 0.0,
                |w, row| {
                    let f = self.ff_nom[w];
                    for (o, &h) in out.iter_mut().zip(row) {
                        if let Some(fx) = levels.max_n {
                            touch(&mut o.filtered_max, fx - f, -h);
                        }
                        if let Some(fm) = levels.min_n {
                            touch(&mut o.filtered_min, f - fm, h);
                        }
                    }
                },
            );
        }
        out
    }
}

/// First touches and raw window moments of one series family a(t) + σ·h(t) over every record
/// (a and h of length `records`), judged as [`AffineSurrogate::first_touches`] and
/// [`AffineSurrogate::window_moments`] judge F_nom + σ·G·z: from record `law_from`, the window
/// `win`, up to record `relevant`. The filtered touches are not computed (∞).
pub fn along_series(
    a: &[f64],
    h: &[f64],
    win: std::ops::Range<usize>,
    law_from: usize,
    relevant: usize,
    levels: Levels,
) -> (Touches, AffineMoments) {
    let mut t = Touches::NEVER;
    for r in law_from..relevant.min(a.len()) {
        t.record(Record::of(r, &win), a[r], h[r], levels);
    }
    (t, series_moments(&a[win.clone()], &h[win]))
}

/// Mean and population variance of a + σ·h over the records given (shifted sums, so that
/// the variance does not cancel).
fn series_moments(a: &[f64], h: &[f64]) -> AffineMoments {
    let n = a.len() as f64;
    let (sa, sh) = (a[0], h[0]);
    let (mut s1a, mut s1h, mut saa, mut sah, mut shh) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for (&x, &y) in a.iter().zip(h) {
        let (x, y) = (x - sa, y - sh);
        s1a += x;
        s1h += y;
        saa += x * x;
        sah += x * y;
        shh += y * y;
    }
    let (ma, mh) = (s1a / n, s1h / n);
    AffineMoments {
        m0: sa + ma,
        mu: sh + mh,
        v0: (saa / n - ma * ma).max(0.0),
        c: sah / n - ma * mh,
        q: (shh / n - mh * mh).max(0.0),
    }
}
