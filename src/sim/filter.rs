//! Butterworth low-pass design in second-order sections and zero-phase (forward-backward)
//! filtering, numerically following `scipy.signal.butter(..., output='sos')` and
//! `scipy.signal.sosfiltfilt`.

use std::f64::consts::PI;

/// Highest order accepted by [`butter_lowpass`] (the range checked against scipy; the
/// study itself accepts `filter_order` 1..=8).
pub const MAX_BUTTER_ORDER: usize = 32;

/// Largest accepted |DC gain − 1| of a design (dimensionless). Far below it for the
/// study's filters (orders 1..=8 at 20 Hz, fs ≤ 20 kHz: ≤ 3.2e-12); exceeded for cut-offs
/// that are tiny fractions of the sampling rate, where even the sections round badly
/// (0.1 Hz at fs = 10 kHz: 1.3e-9 to 6e-8 for orders 2..=32).
pub const MAX_DC_GAIN_ERROR: f64 = 1e-9;

/// Digital IIR filter as a cascade of second-order sections, each row laid out like a row of
/// scipy's `sos` array: `[b0, b1, b2, a0, a1, a2]`, a0 == 1, applied first row first.
///
/// `a0 != 1` is tolerated: the row is divided by `a0` before use (scipy would raise).
/// No sections count as the identity filter `[1, 0, 0, 1, 0, 0]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Iir {
    pub sos: Vec<[f64; 6]>,
}

impl Iir {
    /// Sections divided by their a0 (no-op when a0 == 1); the identity when there are none.
    fn normalized(&self) -> Vec<[f64; 6]> {
        if self.sos.is_empty() {
            return vec![[1.0, 0.0, 0.0, 1.0, 0.0, 0.0]];
        }
        self.sos
            .iter()
            .map(|s| s.map(|v| if s[3] == 1.0 { v } else { v / s[3] }))
            .collect()
    }

    /// Gain at zero frequency (dimensionless): the product of the section gains
    /// (b0 + b1 + b2) / (a0 + a1 + a2), summed and multiplied in that order as
    /// `scipy.signal.sosfilt_zi` accumulates them.
    pub fn dc_gain(&self) -> f64 {
        self.normalized().iter().map(section_gain).product()
    }

    /// Samples after which a change of the input can no longer reach the zero-phase output:
    /// the smallest m with ‖h‖₁ · Σ_{n ≥ m} |h[n]| ≤ `eps`, h the impulse response of the
    /// cascade, computed over `horizon` samples. A change Δ of the input at sample r moves
    /// the forward–backward output at sample q ≤ r − m by at most about `eps` · max|Δ| (plus
    /// the same bound for the odd padding at the series end). Returns `None` when h has not
    /// decayed within the first half of the horizon (unstable or very slow filter): then
    /// every sample matters.
    pub fn settle_samples(&self, eps: f64, horizon: usize) -> Option<usize> {
        let sos = self.normalized();
        let mut z = vec![[0.0; 2]; sos.len()];
        let h: Vec<f64> = (0..horizon)
            .map(|k| sosfilt_step(&sos, &mut z, if k == 0 { 1.0 } else { 0.0 }))
            .collect();
        if h.iter().any(|v| !v.is_finite()) {
            return None;
        }
        let l1: f64 = h.iter().map(|v| v.abs()).sum();
        let mut tail = 0.0;
        let mut m = horizon;
        for k in (0..horizon).rev() {
            tail += h[k].abs();
            if l1 * tail > eps {
                break;
            }
            m = k;
        }
        (m <= horizon / 2).then_some(m)
    }
}

/// Section gain at zero frequency, (b0 + b1 + b2) / (a0 + a1 + a2) summed left to right
/// (as numpy sums three numbers).
fn section_gain(s: &[f64; 6]) -> f64 {
    (s[0] + s[1] + s[2]) / (s[3] + s[4] + s[5])
}

/// Minimal complex number for the zpk design path.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Cx(f64, f64);

impl Cx {
    const ZERO: Cx = Cx(0.0, 0.0);

    fn mul(self, o: Cx) -> Cx {
        Cx(self.0 * o.0 - self.1 * o.1, self.0 * o.1 + self.1 * o.0)
    }
    /// Smith's algorithm, as numpy divides complex numbers.
    fn div(self, o: Cx) -> Cx {
        let (Cx(p, q), Cx(r, s)) = (self, o);
        if r.abs() >= s.abs() {
            let rat = s / r;
            let scl = 1.0 / (r + s * rat);
            Cx((p + q * rat) * scl, (q - p * rat) * scl)
        } else {
            let rat = r / s;
            let scl = 1.0 / (s + r * rat);
            Cx((p * rat + q) * scl, (q * rat - p) * scl)
        }
    }
    fn conj(self) -> Cx {
        Cx(self.0, -self.1)
    }
    /// |z| as numpy's `abs` (hypot).
    fn abs(self) -> f64 {
        self.0.hypot(self.1)
    }
    /// numpy's `isreal`: imaginary part exactly zero.
    fn is_real(self) -> bool {
        self.1 == 0.0
    }
    fn dist(self, o: Cx) -> f64 {
        Cx(self.0 - o.0, self.1 - o.1).abs()
    }
}

/// `order`-th order Butterworth low-pass designed like
/// `scipy.signal.butter(order, cutoff_hz, btype='low', fs=sample_rate_hz, output='sos')`:
/// analog prototype poles, pre-warped cutoff, bilinear transform in zpk form, then
/// `zpk2sos` with its default pairing 'nearest' and the gain in the first section.
/// Odd orders get one first-order section, padded to second order with a pole and a zero
/// at the origin, as scipy does. Bit-identical to scipy 1.17.1 in every case checked
/// (orders 1..=32, eight cutoff/fs pairs; sections, `sosfilt_zi` and DC gain).
///
/// Returns `Err` if `order == 0` or `order > MAX_BUTTER_ORDER`, an input is not finite,
/// `sample_rate_hz <= 0`, `cutoff_hz <= 0` or `cutoff_hz >= sample_rate_hz / 2`, or if the
/// rounded design's DC gain differs from 1 by more than [`MAX_DC_GAIN_ERROR`] (cut-off a
/// tiny fraction of the sampling rate, e.g. order 2 at 0.1 Hz with fs = 10 kHz: 1.2e-8).
pub fn butter_lowpass(order: usize, cutoff_hz: f64, sample_rate_hz: f64) -> Result<Iir, String> {
    let fs = sample_rate_hz;
    // Comparisons with NaN are false, and fs finite + 0 < cutoff < fs/2 covers the rest.
    let order_ok = (1..=MAX_BUTTER_ORDER).contains(&order);
    if !(order_ok && fs.is_finite() && cutoff_hz > 0.0 && cutoff_hz < fs / 2.0) {
        return Err(format!(
            "butter_lowpass: need 1 <= order <= {MAX_BUTTER_ORDER} and finite 0 < cutoff < fs/2, \
             got order={order}, cutoff={cutoff_hz}, fs={fs}"
        ));
    }
    let n = order as f64;
    // scipy: Wn = 2*Wn/fs; fs = 2; warped = 2*fs*tan(pi*Wn/fs)
    let warped = 4.0 * (PI * (2.0 * cutoff_hz / fs) / 2.0).tan();
    let mut poles = Vec::with_capacity(order);
    let mut den = Cx(1.0, 0.0);
    for j in 0..order {
        // buttap: p = -exp(1j*pi*m/(2N)), evaluated by numpy as a multiply by 1/(2N).
        let theta = (PI * (2.0 * j as f64 - (n - 1.0))) * (1.0 / (2.0 * n));
        // lp2lp: p *= warped; bilinear_zpk (fs2 = 4): pz = (4 + p) / (4 - p)
        let p = Cx(-theta.cos(), -theta.sin()).mul(Cx(warped, 0.0));
        let (num, dif) = (Cx(4.0 + p.0, p.1), Cx(4.0 - p.0, -p.1));
        den = den.mul(dif);
        poles.push(num.div(dif));
    }
    // lp2lp: k = warped**N; bilinear_zpk: k *= real(1 / prod(4 - p)); all zeros at z = -1.
    let k = warped.powf(n) * Cx(1.0, 0.0).div(den).0;
    let f = Iir {
        sos: zpk2sos(&vec![Cx(-1.0, 0.0); order], &poles, k),
    };
    let g = f.dc_gain();
    if (g - 1.0).abs() > MAX_DC_GAIN_ERROR || !g.is_finite() {
        return Err(format!(
            "butter_lowpass: order {order}, cutoff {cutoff_hz} Hz at fs = {fs} Hz: DC gain \
             {g} differs from 1 by more than {MAX_DC_GAIN_ERROR:e} (cut-off too low for the \
             sampling rate; raise the cut-off or the time step)"
        ));
    }
    Ok(f)
}

/// scipy's `_cplxreal`: complex values of conjugate pairs (one per pair, positive imaginary
/// part, the pair averaged; sorted by real part) followed by the real values (|imag| ≤
/// 100 eps |z|, sorted). Pairs are matched by position in the (real, |imag|) order; scipy
/// also re-sorts runs of equal real part by |imag|, which that order already gives.
///
/// # Panics
/// If a complex value has no conjugate partner.
fn cplxreal(z: &[Cx]) -> Vec<Cx> {
    let tol = 100.0 * f64::EPSILON;
    let mut z = z.to_vec();
    // `+ 0.0` maps -0 to +0, so total_cmp orders like numpy's comparisons.
    z.sort_by(|a, b| {
        (a.0 + 0.0)
            .total_cmp(&(b.0 + 0.0))
            .then((a.1.abs()).total_cmp(&b.1.abs()))
    });
    let real = |v: &Cx| v.1.abs() <= tol * v.abs();
    let zr = z.iter().filter(|v| real(v)).map(|v| Cx(v.0, 0.0));
    let zp: Vec<Cx> = z
        .iter()
        .filter(|v| !real(v) && v.1 > 0.0)
        .copied()
        .collect();
    let zn: Vec<Cx> = z
        .iter()
        .filter(|v| !real(v) && v.1 < 0.0)
        .copied()
        .collect();
    assert_eq!(zp.len(), zn.len(), "cplxreal: unpaired complex value");
    let zc = zp.iter().zip(&zn).map(|(p, n)| {
        assert!(p.dist(n.conj()) <= tol * n.abs(), "cplxreal: no conjugate");
        Cx((p.0 + n.0) * 0.5, (p.1 - n.1) * 0.5)
    });
    zc.chain(zr).collect()
}

/// Which zeros [`nearest`] may pick.
#[derive(Clone, Copy, PartialEq)]
enum Kind {
    Real,
    Complex,
    Any,
}

/// scipy's `_nearest_real_complex_idx`: index of the zero of the given kind nearest to `to`
/// (first one on ties).
///
/// # Panics
/// If there is no zero of that kind (scipy raises IndexError).
fn nearest(fro: &[Cx], to: Cx, kind: Kind) -> usize {
    let ok = |v: &Cx| match kind {
        Kind::Real => v.is_real(),
        Kind::Complex => !v.is_real(),
        Kind::Any => true,
    };
    let pick = (0..fro.len())
        .filter(|&i| ok(&fro[i]))
        .min_by(|&i, &j| fro[i].dist(to).total_cmp(&fro[j].dist(to)));
    pick.expect("zpk2sos: no zero of the kind needed")
}

/// Index of the pole nearest to the unit circle among `idx` (numpy argmin: first on ties).
fn worst(p: &[Cx], idx: impl Iterator<Item = usize>) -> usize {
    let d = |i: usize| (1.0 - p[i].abs()).abs();
    idx.min_by(|&i, &j| d(i).total_cmp(&d(j)))
        .expect("zpk2sos: no pole left")
}

/// numpy's `poly` of up to two roots (conjugate or real, so the result is real), as
/// scipy's `_single_zpksos` places it: right-aligned in three slots.
fn poly3(r: &[Cx]) -> [f64; 3] {
    match *r {
        [] => [0.0, 0.0, 1.0],
        [a] => [0.0, 1.0, -a.0],
        [a, b] => [1.0, -a.0 - b.0, a.0 * b.0 - a.1 * b.1],
        _ => unreachable!("a section has at most two roots"),
    }
}

/// One section `[b, a]` from up to two zeros and poles, gain 1 (scipy's `_single_zpksos`).
fn section(z: &[Cx], p: &[Cx]) -> [f64; 6] {
    let (b, a) = (poly3(z), poly3(p));
    [b[0], b[1], b[2], a[0], a[1], a[2]]
}

/// scipy's `zpk2sos(z, p, k)` for digital systems with the default pairing 'nearest':
/// sections built from the last one back, each around the remaining pole nearest to the unit
/// circle, paired with the nearest zeros; the gain multiplies the first section's b.
/// Every complex value must come with its conjugate.
fn zpk2sos(z: &[Cx], p: &[Cx], k: f64) -> Vec<[f64; 6]> {
    let (mut z, mut p) = (z.to_vec(), p.to_vec());
    let len = z.len().max(p.len());
    z.resize(len, Cx::ZERO);
    p.resize(len, Cx::ZERO);
    if len == 0 {
        return vec![[k, 0.0, 0.0, 1.0, 0.0, 0.0]];
    }
    let n_sections = len.div_ceil(2);
    if len % 2 == 1 {
        z.push(Cx::ZERO);
        p.push(Cx::ZERO);
    }
    let (mut z, mut p) = (cplxreal(&z), cplxreal(&p));
    let count_real = |v: &[Cx]| v.iter().filter(|c| c.is_real()).count();
    let mut sos = vec![[0.0; 6]; n_sections];
    for si in (0..n_sections).rev() {
        let p1 = p.remove(worst(&p, 0..p.len()));
        let real_left = count_real(&p);
        sos[si] = if p1.is_real() && real_left == 0 {
            // Last remaining real pole: a first-order section padded with the origin.
            let z1 = z.remove(nearest(&z, p1, Kind::Real));
            section(&[z1, Cx::ZERO], &[p1, Cx::ZERO])
        } else if p.len() + 1 == z.len() && !p1.is_real() && real_left == 1 && count_real(&z) == 1 {
            // One real pole and one real zero left: keep them for each other.
            let z1 = z.remove(nearest(&z, p1, Kind::Complex));
            section(&[z1, z1.conj()], &[p1, p1.conj()])
        } else {
            let p2 = if p1.is_real() {
                let idx = worst(&p, (0..p.len()).filter(|&i| p[i].is_real()));
                p.remove(idx)
            } else {
                p1.conj()
            };
            if z.is_empty() {
                section(&[], &[p1, p2])
            } else {
                let z1 = z.remove(nearest(&z, p1, Kind::Any));
                if !z1.is_real() {
                    section(&[z1, z1.conj()], &[p1, p2])
                } else if z.is_empty() {
                    section(&[z1], &[p1, p2])
                } else {
                    let z2 = z.remove(nearest(&z, p1, Kind::Real));
                    section(&[z1, z2], &[p1, p2])
                }
            }
        };
    }
    for v in &mut sos[0][..3] {
        *v *= k;
    }
    sos
}

/// Steady state of one section's step response, as `scipy.signal.lfilter_zi(b, a)` for a
/// section (a0 == 1): solve (I − Aᵀ) zi = b[1..] − a[1..] b0, A = companion(a), by
/// Gaussian elimination with partial pivoting in the operation order of numpy's
/// `linalg.solve` (OpenBLAS: reciprocal multiplier, fused multiply-add in the forward
/// substitution, division in the back substitution), bit-identical to numpy 2.4.6 on 160
/// Butterworth sections. A pole at z = 1 gives non-finite values rather than an error.
fn section_zi(s: &[f64; 6]) -> [f64; 2] {
    let (b, a) = (&s[..3], &s[3..]);
    let mut m = [[1.0 + a[1], -1.0], [a[2], 1.0]];
    let mut r = [b[1] - a[1] * b[0], b[2] - a[2] * b[0]];
    if m[1][0].abs() > m[0][0].abs() {
        m.swap(0, 1);
        r.swap(0, 1);
    }
    let l = m[1][0] * (1.0 / m[0][0]);
    let u22 = m[1][1] - l * m[0][1];
    let x2 = (-l).mul_add(r[0], r[1]) / u22;
    let x1 = (r[0] - x2 * m[0][1]) / m[0][0];
    [x1, x2]
}

/// `scipy.signal.sosfilt_zi`: per section `lfilter_zi`, scaled by the DC gain of the
/// sections before it, so that the cascade starts in the steady state of a unit step.
fn sosfilt_zi(sos: &[[f64; 6]]) -> Vec<[f64; 2]> {
    let mut scale = 1.0;
    sos.iter()
        .map(|s| {
            let zi = section_zi(s).map(|v| scale * v);
            scale *= section_gain(s);
            zi
        })
        .collect()
}

/// One sample through the cascade, each section in direct form II transposed, in the
/// operation order of scipy's `_sosfilt`.
#[inline]
fn sosfilt_step(sos: &[[f64; 6]], z: &mut [[f64; 2]], x: f64) -> f64 {
    let mut cur = x;
    for (s, z) in sos.iter().zip(z.iter_mut()) {
        let new = s[0] * cur + z[0];
        z[0] = s[1] * cur - s[4] * new + z[1];
        z[1] = s[2] * cur - s[5] * new;
        cur = new;
    }
    cur
}

/// Zero-phase forward-backward filtering like `scipy.signal.sosfiltfilt(sos, x)` with its
/// defaults: padtype='odd', padlen = 3 · ntaps, ntaps = 2 · sections + 1 − min(number of
/// b2 == 0, number of a2 == 0), initial states `sosfilt_zi` times the first sample of
/// each pass.
///
/// Bit-identical to scipy 1.17.1 on 3000 samples for orders 1..=8 at four cutoff/fs
/// pairs. Where scipy raises because `x.len() <= padlen`, this uses
/// `padlen = x.len() - 1` (same as scipy given that `padlen`). Empty input gives empty
/// output. The result is linear in `x`: filtfilt(x + y) == filtfilt(x) + filtfilt(y) up
/// to rounding.
pub fn filtfilt(f: &Iir, x: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; x.len()];
    FiltFiltWorkspace::new(f, x.len()).apply(x, &mut out);
    out
}

/// Reusable state for [`filtfilt`]: after `new(f, len)`, `apply` to series of length
/// up to `len` does not allocate.
#[derive(Debug, Clone)]
pub struct FiltFiltWorkspace {
    sos: Vec<[f64; 6]>,
    zi: Vec<[f64; 2]>,
    z: Vec<[f64; 2]>,
    ntaps: usize,
    ext: Vec<f64>,
}

impl FiltFiltWorkspace {
    /// Normalises the sections, computes `sosfilt_zi` and scipy's ntaps, sizes buffers
    /// for `len`.
    pub fn new(f: &Iir, len: usize) -> Self {
        let sos = f.normalized();
        let zeros = |j: usize| sos.iter().filter(|s| s[j] == 0.0).count();
        let ntaps = 2 * sos.len() + 1 - zeros(2).min(zeros(5));
        let zi = sosfilt_zi(&sos);
        let z = vec![[0.0; 2]; sos.len()];
        let ext = Vec::with_capacity(len + 2 * edge(ntaps, len));
        FiltFiltWorkspace {
            sos,
            zi,
            z,
            ntaps,
            ext,
        }
    }

    /// Writes [`filtfilt`]`(f, x)` into `out`. Any `x.len()` works; one longer than
    /// the `len` given to `new` grows the buffer once.
    ///
    /// # Panics
    /// If `out.len() != x.len()`.
    pub fn apply(&mut self, x: &[f64], out: &mut [f64]) {
        assert_eq!(
            out.len(),
            x.len(),
            "FiltFiltWorkspace::apply: lengths differ"
        );
        let len = x.len();
        if len == 0 {
            return;
        }
        let e = edge(self.ntaps, len);
        let (first, last) = (x[0], x[len - 1]);
        // Odd extension: 2*x[0] - x[e:0:-1], x, 2*x[-1] - x[-2:-(e+2):-1].
        let (sos, z, ext) = (&self.sos, &mut self.z, &mut self.ext);
        ext.clear();
        ext.extend(x[1..=e].iter().rev().map(|v| 2.0 * first - v));
        ext.extend_from_slice(x);
        ext.extend(x[len - 1 - e..len - 1].iter().rev().map(|v| 2.0 * last - v));
        let start = |z: &mut [[f64; 2]], v: f64| {
            for (z, zi) in z.iter_mut().zip(&self.zi) {
                *z = zi.map(|c| c * v);
            }
        };
        start(z, ext[0]);
        for v in ext.iter_mut() {
            *v = sosfilt_step(sos, z, *v);
        }
        start(z, ext[ext.len() - 1]);
        for v in ext.iter_mut().rev() {
            *v = sosfilt_step(sos, z, *v);
        }
        out.copy_from_slice(&ext[e..e + len]);
    }
}

/// Pad length: scipy's default 3 * ntaps, capped at `len - 1`.
fn edge(ntaps: usize, len: usize) -> usize {
    (3 * ntaps).min(len.saturating_sub(1))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Source: the paper filter (4th order, 20 Hz at 2 kHz). Setup: its slowest pole pair
    /// decays as exp(−ωc·sin(π/8)·t) = exp(−48.1 t), so 1e-15 is reached near 0.7 s (1400
    /// samples); the bound must land in that range. A 100 N change of the input m samples
    /// after sample 3000 must then move the output up to sample 3000 by no more than the
    /// round-off floor of the cascade, measured at 1.8e-12 N on 100 N signals (a change
    /// 2m later gives 1.9e-12 N, so it is not filter reach; the (b, a) form had 1.5e-9 N);
    /// tolerance 1e-11 N. A change m/4
    /// after must reach it (measured 3e-3 N), so the test can fail. Goal: the contract the
    /// surrogate relies on (changes after `settle_samples` do not reach the window).
    #[test]
    fn settle_samples_bounds_the_reach_of_later_input() {
        let f = butter_lowpass(4, 20.0, 2000.0).unwrap();
        let m = f.settle_samples(1e-15, 20_000).unwrap();
        assert!((1000..2500).contains(&m), "settle {m} samples");
        let x: Vec<f64> = (0..6000).map(|k| 100.0 + (k as f64 * 0.01).sin()).collect();
        let fx = filtfilt(&f, &x);
        let reach = |d: usize| {
            let mut y = x.clone();
            for v in &mut y[3000 + d..] {
                *v -= 100.0;
            }
            let fy = filtfilt(&f, &y);
            (0..3000).map(|k| (fx[k] - fy[k]).abs()).fold(0.0, f64::max)
        };
        assert!(reach(m) < 1e-11, "reach {:e} N", reach(m));
        assert!(reach(m / 4) > 1e-4, "reach {:e} N", reach(m / 4));
        // An unstable section has no settle distance.
        let unstable = Iir {
            sos: vec![[1.0, 0.0, 0.0, 1.0, -1.0, -0.01]],
        };
        assert_eq!(unstable.settle_samples(1e-15, 2000), None);
    }

    /// scipy 1.17.1 / numpy 2.4.6 values, printed with repr by this snippet (the Rust
    /// signals below evaluate the same expressions in the same order, with the same libm):
    ///
    /// ```python
    /// import math, numpy as np
    /// from scipy import signal
    /// def sig(n):   # signal(n)
    ///     return np.array([math.sin(0.05*i) + 0.3*math.sin(1.3*i) + 0.01*i
    ///                      for i in map(float, range(n))])
    /// def slow(n):  # slow_signal(n)
    ///     return np.array([math.sin(0.01*i) + 0.3*math.sin(0.26*i) + 0.5*math.sin(0.0125*i + 1.0)
    ///                      + 2e-3*i + (1.0 if i >= 10000 else 0.0) for i in map(float, range(n))])
    /// sos4 = signal.butter(4, 20, fs=2000, output='sos')
    /// sos8 = signal.butter(8, 20, fs=10000, output='sos')
    /// sos3 = signal.butter(3, 20, fs=2000, output='sos')
    /// idx = list(range(0, 200, 20)) + [199]
    /// idx8 = list(range(0, 20000, 2000)) + [9999, 19999]
    /// for name, v in [('SOS4', sos4), ('SOS3', sos3), ('SOS8', sos8),
    ///                 ('LONG4', signal.sosfiltfilt(sos4, sig(200))[idx]),
    ///                 ('LONG3', signal.sosfiltfilt(sos3, sig(200))[idx]),
    ///                 ('LONG8', signal.sosfiltfilt(sos8, slow(20000))[idx8]),
    ///                 ('SHORT4', signal.sosfiltfilt(sos4, sig(10), padlen=9))]:
    ///     print(name, [list(map(repr, map(float, r))) for r in v] if v.ndim == 2
    ///           else list(map(repr, map(float, v))))
    /// ```
    #[rustfmt::skip]
    mod scipy {
        pub const SOS4: [[f64; 6]; 2] = [
            [8.984861463970648e-07, 1.7969722927941296e-06, 8.984861463970648e-07,
             1.0, -1.8866095826215064, 0.8903397362840242],
            [1.0, 2.0, 1.0, 1.0, -1.9492159580258417, 0.9530698953278909],
        ];
        pub const SOS3: [[f64; 6]; 2] = [
            [2.914649446569766e-05, 5.829298893139532e-05, 2.914649446569766e-05,
             1.0, -0.9390625058174923, 0.0],
            [1.0, 1.0, 0.0, 1.0, -1.9352943868599919, 0.939120798806424],
        ];
        pub const SOS8: [[f64; 6]; 4] = [
            [2.352325538518655e-18, 4.70465107703731e-18, 2.352325538518655e-18,
             1.0, -1.9754949293801118, 0.9756509184713612],
            [1.0, 2.0, 1.0, 1.0, -1.9791632361372444, 0.9793195148854446],
            [1.0, 2.0, 1.0, 1.0, -1.9859773495730888, 0.9861341663775232],
            [1.0, 2.0, 1.0, 1.0, -1.994951439483573, 0.9951089649003703],
        ];
        pub const LONG4: [f64; 11] = [
            0.09807337960890258, 0.8973636127092196, 1.1276933588306153, 0.7101628546700259,
            0.19076967725852445, 0.2216607635230515, 0.9242932762021012, 1.8204775334581025,
            2.383874382415199, 2.54373264555591, 2.5524401250042423,
        ];
        pub const LONG3: [f64; 11] = [
            0.1435652509121076, 0.8594927721377913, 1.0825853944158463, 0.7005892214007726,
            0.21509223882358428, 0.25398043310536816, 0.9502262664061494, 1.8338494381772683,
            2.3485734284593027, 2.42155604448381, 2.384032288910691,
        ];
        pub const LONG8: [f64; 12] = [
            0.6462506541719005, 5.090853253860084, 8.901001863932727, 11.85039599825313,
            15.14977566533672, 20.094401930755854, 25.61782951469953, 29.97396323323399,
            33.197686328779284, 36.159754109006926, 20.076913620354368, 41.06198169501637,
        ];
        pub const SHORT4: [f64; 10] = [
            -0.2766876405216962, -0.2766086054873978, -0.27654169263211625, -0.27648588714195216,
            -0.2764401278195004, -0.27640332316801214, -0.2763743691960592, -0.2763521686394688,
            -0.27633565118237524, -0.2763237941170979,
        ];
    }
    use scipy::*;

    fn signal(n: usize) -> Vec<f64> {
        let s = |t: f64| (0.05 * t).sin() + 0.3 * (1.3 * t).sin() + 0.01 * t;
        (0..n).map(|i| s(i as f64)).collect()
    }

    /// Components at 15.9 Hz and 19.9 Hz, 414 Hz, a ramp and a unit step at sample 10 000:
    /// pass band edge, stop band and transients for 20 Hz at fs = 10 kHz.
    fn slow_signal(n: usize) -> Vec<f64> {
        let s = |t: f64| {
            (0.01 * t).sin() + 0.3 * (0.26 * t).sin() + 0.5 * (0.0125 * t + 1.0).sin() + 2e-3 * t
        };
        (0..n)
            .map(|i| s(i as f64) + if i >= 10_000 { 1.0 } else { 0.0 })
            .collect()
    }

    fn assert_close(got: &[f64], want: &[f64], abs_tol: f64, rel_tol: f64) {
        assert_eq!(got.len(), want.len());
        for (i, (g, w)) in got.iter().zip(want).enumerate() {
            let ok = (g - w).abs() <= abs_tol + rel_tol * w.abs();
            assert!(ok, "[{i}] got {g:e}, want {w:e}");
        }
    }

    fn f4() -> Iir {
        butter_lowpass(4, 20.0, 2000.0).unwrap()
    }

    fn f3() -> Iir {
        butter_lowpass(3, 20.0, 2000.0).unwrap()
    }

    fn f8() -> Iir {
        butter_lowpass(8, 20.0, 10_000.0).unwrap()
    }

    /// Source: scipy `butter(N, 20, fs, output='sos')` (module `scipy` above). Setup: the
    /// paper filter (order 4, fs = 2 kHz), odd order 3 (padded first-order section, scipy's
    /// pairing puts the real pole with the two z = −1 zeros) and order 8 at Δt = 0.1 ms.
    /// Goal: same sections in the same order with the gain in the first. Measured
    /// bit-identical (also for all orders 1..=32 at seven cutoff/fs pairs); tolerance 1e-13
    /// relative leaves room for 1-ulp differences of another libm's tan/sin/cos (a few ulp
    /// in the coefficients, up to ~10 for the gain k ∝ warped⁸), while a pairing, ordering
    /// or gain slip changes some coefficient by ≥ 1e-3 relative.
    #[test]
    fn butter_sos_matches_scipy() {
        for (f, want) in [(f4(), &SOS4[..]), (f3(), &SOS3[..]), (f8(), &SOS8[..])] {
            assert_eq!(f.sos.len(), want.len());
            for (got, want) in f.sos.iter().zip(want) {
                assert_close(got, want, 0.0, 1e-13);
            }
        }
    }

    /// Source: scipy `sosfiltfilt` with default padding (module `scipy` above). Setup: 200
    /// samples through orders 4 and 3 at fs = 2 kHz (padlen 15 and 12), 20 000 samples through
    /// order 8 at fs = 10 kHz (padlen 27), 10 samples (< padlen) through order 4 with
    /// padlen = 9. Goal: padding, ntaps, `sosfilt_zi` and the section recursion as scipy's.
    /// Measured bit-identical (max |Δ| = 0). Tolerances from the sensitivity to coefficient
    /// rounding (another libm): 4-ulp noise on every coefficient moves the outputs by up to
    /// 5.7e-12 (orders 3, 4; values ≤ 2.6) and 3.8e-9 (order 8; values ≤ 41): tolerances
    /// 1e-10 and 1e-8 absolute. Padding 3 samples shorter errs by 0.058 resp. 0.10.
    #[test]
    fn sosfiltfilt_matches_scipy() {
        let x = signal(200);
        let idx: Vec<usize> = (0..200).step_by(20).chain([199]).collect();
        for (f, want) in [(f4(), &LONG4), (f3(), &LONG3)] {
            let y = filtfilt(&f, &x);
            let got: Vec<f64> = idx.iter().map(|&i| y[i]).collect();
            assert_close(&got, want, 1e-10, 0.0);
        }
        let y = filtfilt(&f8(), &slow_signal(20_000));
        let idx: Vec<usize> = (0..20_000).step_by(2000).chain([9999, 19_999]).collect();
        let got: Vec<f64> = idx.iter().map(|&i| y[i]).collect();
        assert_close(&got, &LONG8, 1e-8, 0.0);
        // 10 samples <= default padlen 15: padlen falls back to len - 1 = 9.
        assert_close(&filtfilt(&f4(), &signal(10)), &SHORT4, 1e-10, 0.0);
    }

    /// Source: issue 6 (reject a design whose DC gain is off by more than 1e-9). Setup:
    /// every order 1..=8 at 20 Hz and fs = 2, 10, 20 kHz (Δt = 0.5, 0.1, 0.05 ms), and
    /// order 8 at fs = 10 kHz in (b, a) form, expanded here from the sections. Goal: the
    /// sections keep the DC gain, measured |G − 1| ≤ 3.3e-14, 1.2e-12, 3.2e-12 for the three
    /// rates (the same as scipy's sections, which these equal); tolerance 1e-11. The (b, a)
    /// form loses it entirely (sum(a) ~ 1e-15 is pure rounding; scipy's own (b, a) gives
    /// G = −0.15), so the check in the design is not vacuous.
    #[test]
    fn every_order_keeps_unit_dc_gain() {
        for order in 1..=8 {
            for fs in [2000.0, 10_000.0, 20_000.0] {
                let f = butter_lowpass(order, 20.0, fs).unwrap();
                assert_eq!(f.sos.len(), order.div_ceil(2), "order {order}");
                let g = f.dc_gain();
                assert!(
                    (g - 1.0).abs() < 1e-11,
                    "order {order}, fs {fs}: G - 1 = {:e}",
                    g - 1.0
                );
            }
        }
        // (b, a) = products of the section polynomials.
        let (mut b, mut a) = (vec![1.0], vec![1.0]);
        for s in &f8().sos {
            let conv = |p: &[f64], q: &[f64]| {
                let mut r = vec![0.0; p.len() + q.len() - 1];
                for (i, u) in p.iter().enumerate() {
                    for (j, v) in q.iter().enumerate() {
                        r[i + j] += u * v;
                    }
                }
                r
            };
            (b, a) = (conv(&b, &s[..3]), conv(&a, &s[3..]));
        }
        let g_ba = b.iter().sum::<f64>() / a.iter().sum::<f64>();
        assert!((g_ba - 1.0).abs() > 1e-3, "(b, a) DC gain {g_ba:e}");
    }

    /// Source: issue 6. Setup: cut-offs that are tiny fractions of the sampling rate, where
    /// scipy's own sections are off at DC by 1.2e-8 (order 2, 0.1 Hz at 10 kHz) and 2.7e-6
    /// (order 4, 0.01 Hz at 10 kHz). Goal: such designs are errors naming order and cut-off,
    /// while a slightly less extreme one (order 2, 1 Hz at 10 kHz, scipy 1.2e-12) passes.
    #[test]
    fn design_with_wrong_dc_gain_is_rejected() {
        for (order, fc) in [(2, 0.1), (4, 0.01)] {
            let err = butter_lowpass(order, fc, 10_000.0).unwrap_err();
            assert!(err.contains("DC gain"), "{err}");
            assert!(err.contains(&format!("order {order}")), "{err}");
            assert!(err.contains(&format!("cutoff {fc} Hz")), "{err}");
        }
        assert!(butter_lowpass(2, 1.0, 10_000.0).is_ok());
    }

    /// Source: linearity of filtfilt (odd padding and zi · x0 are linear). Setup: two
    /// signals and a combination, lengths 1..1000 (all padding cases), orders 4, 3, 8.
    /// Goal: filtfilt(ca x + cb y) = ca filtfilt(x) + cb filtfilt(y), which the surrogate
    /// relies on. Tolerance 1e-10 relative to max |value|: only rounding differs (a
    /// non-linear step would err by O(1)).
    #[test]
    fn filtfilt_is_linear() {
        let (ca, cb) = (2.5, -0.7);
        for n in [1, 2, 10, 15, 16, 28, 200, 1000] {
            let x = signal(n);
            let y: Vec<f64> = (0..n)
                .map(|i| (0.3 * i as f64).cos() * i as f64 - 4.0)
                .collect();
            let mix: Vec<f64> = x.iter().zip(&y).map(|(p, q)| ca * p + cb * q).collect();
            for f in [f4(), f3(), f8()] {
                let (fx, fy) = (filtfilt(&f, &x), filtfilt(&f, &y));
                let want: Vec<f64> = fx.iter().zip(&fy).map(|(p, q)| ca * p + cb * q).collect();
                let scale = want.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
                assert_close(&filtfilt(&f, &mix), &want, 1e-10 * scale, 0.0);
            }
        }
    }

    /// Source: odd padding keeps a constant c and `sosfilt_zi` · c is the steady state, so
    /// the output is c · G², G the DC gain of the rounded sections. Setup: orders 4, 3 and 8
    /// and a well-conditioned order 4 at 100 Hz, fs = 1 kHz, lengths 1..500. Goal: constants
    /// pass unchanged. |G − 1| ≤ 3.9e-13 for these: measured max deviation 4.1e-13
    /// relative (order 8; ≤ 4.7e-14 for the others); tolerance 2e-12 relative. A lost zi
    /// or wrong padding errs by O(1) at the ends.
    #[test]
    fn constant_is_unchanged() {
        let g4 = butter_lowpass(4, 100.0, 1000.0).unwrap();
        for f in [f4(), f3(), f8(), g4] {
            for n in [1, 2, 5, 16, 500] {
                assert_close(&filtfilt(&f, &vec![3.7; n]), &vec![3.7; n], 0.0, 2e-12);
            }
        }
    }

    /// Source: `FiltFiltWorkspace` is the allocation-free path of `filtfilt`. Setup: one
    /// workspace reused over shorter, longer and empty series, orders 4 and 3. Goal: exact
    /// equality (same code path, reused buffers).
    #[test]
    fn workspace_equals_filtfilt() {
        for f in [f4(), f3()] {
            let mut ws = FiltFiltWorkspace::new(&f, 300);
            for n in [300, 300, 10, 0, 301, 1] {
                let x: Vec<f64> = signal(n).iter().map(|v| v * n as f64).collect();
                let mut out = vec![f64::NAN; n];
                ws.apply(&x, &mut out);
                assert_eq!(out, filtfilt(&f, &x));
            }
            assert!(filtfilt(&f, &[]).is_empty());
        }
    }

    /// Source: the documented contract of `butter_lowpass`. Setup: cut-offs outside
    /// (0, fs/2), bad sampling rates, orders outside 1..=MAX_BUTTER_ORDER. Goal: errors,
    /// while the limits themselves are accepted.
    #[test]
    fn bad_parameters_are_errors() {
        let (nan, inf) = (f64::NAN, f64::INFINITY);
        for fc in [0.0, -5.0, 1000.0, 1500.0, nan, inf, -inf] {
            assert!(butter_lowpass(4, fc, 2000.0).is_err(), "cutoff {fc}");
        }
        for fs in [inf, nan, 0.0, -2000.0, 30.0] {
            assert!(butter_lowpass(4, 20.0, fs).is_err(), "fs {fs}");
        }
        for order in [0, MAX_BUTTER_ORDER + 1, usize::MAX] {
            let r = butter_lowpass(order, 20.0, 2000.0);
            assert!(r.is_err(), "order {order}");
        }
        assert!(butter_lowpass(1, 999.9, 2000.0).is_ok());
        assert!(butter_lowpass(MAX_BUTTER_ORDER, 20.0, 2000.0).is_ok());
    }

    /// Source: the `Iir` doc (a0 != 1 is divided out; no sections is the identity). Setup:
    /// the paper filter with its first section scaled by 4, and an empty cascade. Goal: the
    /// same output as the normalised filter (dividing by 4 is exact: measured identical;
    /// tolerance 1e-13 absolute on values ≤ 2.6 in case a compiler reorders), and the input
    /// itself for the identity.
    #[test]
    fn unnormalised_and_empty_cascades() {
        let mut scaled = f4();
        scaled.sos[0] = scaled.sos[0].map(|v| 4.0 * v);
        let x = signal(200);
        assert_close(&filtfilt(&scaled, &x), &filtfilt(&f4(), &x), 1e-13, 0.0);
        assert_eq!(filtfilt(&Iir { sos: vec![] }, &x), x);
    }
}
