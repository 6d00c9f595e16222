//! Butterworth low-pass design and zero-phase (forward-backward) filtering,
//! numerically following `scipy.signal.butter` and `scipy.signal.filtfilt`.

use std::f64::consts::PI;

/// Highest order accepted by [`butter_lowpass`] ((b, a) form is useless far above).
pub const MAX_BUTTER_ORDER: usize = 32;

/// Digital IIR filter in transfer-function form (b, a), a[0] == 1.
///
/// `a[0] != 1` is tolerated: both are divided by `a[0]` before use, as scipy does.
/// An empty `a` counts as `[1.0]`, an empty `b` as `[0.0]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Iir {
    pub b: Vec<f64>,
    pub a: Vec<f64>,
}

impl Iir {
    /// (b, a) divided by a[0] and padded with zeros to a common length ≥ 1, as scipy's
    /// lfilter uses them (an empty `a` counts as [1], an empty `b` as [0]).
    fn normalized(&self) -> (Vec<f64>, Vec<f64>) {
        let n = self.a.len().max(self.b.len()).max(1);
        let a0 = self.a.first().copied().unwrap_or(1.0);
        let mut a: Vec<f64> = self.a.iter().map(|v| v / a0).collect();
        let mut b: Vec<f64> = self.b.iter().map(|v| v / a0).collect();
        if a.is_empty() {
            a.push(1.0);
        }
        a.resize(n, 0.0);
        b.resize(n, 0.0);
        (b, a)
    }

    /// Samples after which a change of the input can no longer reach the zero-phase output:
    /// the smallest m with ‖h‖₁ · Σ_{n ≥ m} |h[n]| ≤ `eps`, h the impulse response of
    /// (b, a), computed over `horizon` samples. A change Δ of the input at sample r moves the
    /// forward–backward output at sample q ≤ r − m by at most about `eps` · max|Δ| (plus the
    /// same bound for the odd padding at the series end). Returns `None` when h has not decayed
    /// within the first half of the horizon (unstable or very slow filter): then every sample
    /// matters.
    pub fn settle_samples(&self, eps: f64, horizon: usize) -> Option<usize> {
        let (b, a) = self.normalized();
        let mut z = vec![0.0; (b.len() - 1).max(1)];
        let h: Vec<f64> = (0..horizon)
            .map(|k| df2t_step(&b, &a, &mut z, if k == 0 { 1.0 } else { 0.0 }))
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

/// Minimal complex number for the zpk design path.
#[derive(Debug, Clone, Copy)]
struct Cx(f64, f64);

impl Cx {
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
}

/// `order`-th order Butterworth low-pass designed like
/// `scipy.signal.butter(order, cutoff_hz, btype='low', fs=sample_rate_hz)`: analog
/// prototype poles, pre-warped cutoff, bilinear transform in zpk form, expansion to
/// polynomials with numpy's rounding (bit-identical to scipy 1.17.1 in every case
/// checked: orders 1..=32, seven cutoff/fs pairs).
///
/// Returns `Err` if `order == 0` or `order > MAX_BUTTER_ORDER`, an input is not finite,
/// `sample_rate_hz <= 0`, `cutoff_hz <= 0` or `cutoff_hz >= sample_rate_hz / 2`.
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
    let mut a = vec![Cx(1.0, 0.0)];
    let mut den = Cx(1.0, 0.0);
    for j in 0..order {
        // buttap: p = -exp(1j*pi*m/(2N)), evaluated by numpy as a multiply by 1/(2N).
        let theta = (PI * (2.0 * j as f64 - (n - 1.0))) * (1.0 / (2.0 * n));
        // lp2lp: p *= warped; bilinear_zpk (fs2 = 4): pz = (4 + p) / (4 - p)
        let p = Cx(-theta.cos(), -theta.sin()).mul(Cx(warped, 0.0));
        let (num, dif) = (Cx(4.0 + p.0, p.1), Cx(4.0 - p.0, -p.1));
        den = den.mul(dif);
        let nr = num.div(dif);
        let nr = Cx(-nr.0, -nr.1);
        // scipy poly: a = convolve(a, [1, -pz]). Each entry is a 2-term complex dot
        // product rounded like the BLAS zdotu numpy calls (separate re*re, im*im,
        // re*im, im*re sums): this makes `a` bit-identical to scipy's.
        a.push(Cx(0.0, 0.0));
        for i in (1..a.len()).rev() {
            let (x, y) = (a[i], a[i - 1]);
            a[i] = Cx(
                (x.0 + y.0 * nr.0) - y.1 * nr.1,
                y.0 * nr.1 + (x.1 + y.1 * nr.0),
            );
        }
    }
    // lp2lp: k = warped**N; bilinear_zpk: k *= real(1 / prod(4 - p))
    let k = warped.powf(n) * Cx(1.0, 0.0).div(den).0;
    // All zeros at z = -1: binomial coefficients, exact in f64.
    let mut binom = vec![0.0_f64; order + 1];
    binom[0] = 1.0;
    for len in 2..=order + 1 {
        for i in (1..len).rev() {
            binom[i] += binom[i - 1];
        }
    }
    Ok(Iir {
        b: binom.iter().map(|c| k * c).collect(),
        a: a.iter().map(|c| c.0).collect(),
    })
}

/// Steady state of the step response, as `scipy.signal.lfilter_zi` (b, a normalised,
/// same length): solve (I - A^T) zi = b[1..] - a[1..] * b[0], A = companion(a), by
/// Gaussian elimination with partial pivoting (LAPACK-like: reciprocal multipliers,
/// column-oriented back substitution). A singular system (pole at z = 1) gives
/// non-finite values rather than an error.
pub(crate) fn lfilter_zi(b: &[f64], a: &[f64]) -> Vec<f64> {
    let m = a.len().saturating_sub(1);
    let mut mat = vec![0.0; m * m]; // row-major
    let mut rhs: Vec<f64> = (0..m).map(|i| b[i + 1] - a[i + 1] * b[0]).collect();
    for i in 0..m {
        mat[i * m + i] = 1.0;
        mat[i * m] += a[i + 1];
        if i + 1 < m {
            mat[i * m + i + 1] -= 1.0;
        }
    }
    for c in 0..m {
        let abs = |r: usize| mat[r * m + c].abs();
        let piv = (c..m)
            .max_by(|&r, &s| abs(r).total_cmp(&abs(s)))
            .unwrap_or(c);
        for j in 0..m {
            mat.swap(piv * m + j, c * m + j);
        }
        rhs.swap(piv, c);
        let inv = 1.0 / mat[c * m + c];
        for r in c + 1..m {
            let fac = mat[r * m + c] * inv;
            for j in c..m {
                mat[r * m + j] -= fac * mat[c * m + j];
            }
            rhs[r] -= fac * rhs[c];
        }
    }
    for k in (0..m).rev() {
        rhs[k] /= mat[k * m + k];
        for i in 0..k {
            rhs[i] -= rhs[k] * mat[i * m + k];
        }
    }
    rhs
}

/// One sample of direct-form II transposed, in scipy lfilter's operation order.
#[inline]
fn df2t_step(b: &[f64], a: &[f64], z: &mut [f64], x: f64) -> f64 {
    let n = b.len();
    if n == 1 {
        return x * b[0];
    }
    let y = z[0] + b[0] * x;
    for i in 0..n - 2 {
        z[i] = z[i + 1] + x * b[i + 1] - y * a[i + 1];
    }
    z[n - 2] = x * b[n - 1] - y * a[n - 1];
    y
}

/// Zero-phase forward-backward filtering like `scipy.signal.filtfilt(b, a, x)` with
/// its defaults: method='pad', padtype='odd', padlen = 3 * max(len(a), len(b)),
/// initial states `lfilter_zi` times the first sample of each pass.
///
/// Where scipy raises because `x.len() <= padlen`, this uses `padlen = x.len() - 1`
/// (same as scipy given that `padlen`). Empty input gives empty output. The result
/// is linear in `x`: filtfilt(x + y) == filtfilt(x) + filtfilt(y) up to rounding.
pub fn filtfilt(f: &Iir, x: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; x.len()];
    FiltFiltWorkspace::new(f, x.len()).apply(x, &mut out);
    out
}

/// Reusable state for [`filtfilt`]: after `new(f, len)`, `apply` to series of length
/// up to `len` does not allocate.
#[derive(Debug, Clone)]
pub struct FiltFiltWorkspace {
    b: Vec<f64>,
    a: Vec<f64>,
    zi: Vec<f64>,
    z: Vec<f64>,
    ext: Vec<f64>,
}

impl FiltFiltWorkspace {
    /// Normalises coefficients, computes `lfilter_zi`, sizes buffers for `len`.
    pub fn new(f: &Iir, len: usize) -> Self {
        let (b, a) = f.normalized();
        let n = b.len();
        let zi = lfilter_zi(&b, &a);
        let (z, ext) = (vec![0.0; n - 1], Vec::with_capacity(len + 2 * edge(n, len)));
        FiltFiltWorkspace { b, a, zi, z, ext }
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
        let e = edge(self.b.len(), len);
        let (first, last) = (x[0], x[len - 1]);
        // Odd extension: 2*x[0] - x[e:0:-1], x, 2*x[-1] - x[-2:-(e+2):-1].
        let (b, a, z, ext) = (&self.b, &self.a, &mut self.z, &mut self.ext);
        ext.clear();
        ext.extend(x[1..=e].iter().rev().map(|v| 2.0 * first - v));
        ext.extend_from_slice(x);
        ext.extend(x[len - 1 - e..len - 1].iter().rev().map(|v| 2.0 * last - v));
        let x0 = ext[0];
        z.iter_mut().zip(&self.zi).for_each(|(z, zi)| *z = zi * x0);
        for v in ext.iter_mut() {
            *v = df2t_step(b, a, z, *v);
        }
        let y0 = ext[ext.len() - 1];
        z.iter_mut().zip(&self.zi).for_each(|(z, zi)| *z = zi * y0);
        for v in ext.iter_mut().rev() {
            *v = df2t_step(b, a, z, *v);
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

    /// The paper filter (4th order, 20 Hz at 2 kHz) settles: its slowest pole pair decays as
    /// exp(−ωc·sin(π/8)·t) = exp(−48.1 t), so 1e-15 is reached near 0.7 s (1400 samples); the
    /// bound must land in that range. A 100 N change of the input m samples after sample 3000
    /// must then move the output up to sample 3000 by no more than the round-off floor of the
    /// (b, a) recursion, measured at 1.5e-9 N on 100 N signals (the same as for a change 2m
    /// later, so it is not filter reach); tolerance 1e-8 N. A change m/4 after must reach it
    /// (measured 3e-3 N), so the test can fail.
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
        assert!(reach(m) < 1e-8, "reach {:e} N", reach(m));
        assert!(reach(m / 4) > 1e-4, "reach {:e} N", reach(m / 4));
    }

    /// scipy 1.17.1 / numpy 2.4.6 output, printed with repr: butter(4, 20, fs=2000)
    /// and butter(2, 100, fs=1000); filtfilt of signal(200) at indices 0, 20, .., 180,
    /// 199; filtfilt(b, a, signal(10), padlen=9).
    #[rustfmt::skip]
    mod scipy {
        pub const B4: [f64; 5] = [
            8.984861463970648e-07, 3.593944585588259e-06, 5.390916878382389e-06,
            3.593944585588259e-06, 8.984861463970648e-07,
        ];
        pub const A4: [f64; 5] = [
            1.0, -3.835825540647348, 5.520819136622229,
            -3.5335352194630145, 0.848555999266477,
        ];
        pub const B2: [f64; 3] = [0.0674552738890719, 0.1349105477781438, 0.0674552738890719];
        pub const A2: [f64; 3] = [1.0, -1.1429805025399011, 0.41280159809618877];
        pub const LONG4: [f64; 11] = [
            0.0980733796071484, 0.897363612715536, 1.1276933588234397, 0.7101628546247093,
            0.19076967717322854, 0.22166076341310706, 0.9242932760775017, 1.8204775333237904,
            2.383874382290038, 2.5437326454513185, 2.5524401249096673,
        ];
        pub const LONG2: [f64; 11] = [
            -0.0009582960119087526, 1.0488294655584964, 1.3188242684460691, 0.7460946312669258,
            0.040108078283078365, 0.032098222522846914, 0.9120513160845138, 2.054921446265918,
            2.59522438024586, 2.2217247699266185, 1.7523388968489388,
        ];
        pub const SHORT4: [f64; 10] = [
            -0.27668764051093253, -0.27660860547667304, -0.27654169262142453, -0.27648588713128797,
            -0.2764401278088587, -0.2764033231573882, -0.2763743691854489, -0.27635216862886847,
            -0.2763356511717816, -0.27632379410650837,
        ];
        pub const SHORT2: [f64; 10] = [
            0.00020241269680681614, 0.07412979448471596, 0.13513587893730675, 0.18906508199304828,
            0.2506196732850583, 0.31748342660974055, 0.36594680250285966, 0.3748984159727394,
            0.346026550752565, 0.2977619858433995,
        ];
    }
    use scipy::*;

    fn signal(n: usize) -> Vec<f64> {
        let s = |t: f64| (0.05 * t).sin() + 0.3 * (1.3 * t).sin() + 0.01 * t;
        (0..n).map(|i| s(i as f64)).collect()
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

    fn f2() -> Iir {
        butter_lowpass(2, 100.0, 1000.0).unwrap()
    }

    #[test]
    fn butter_matches_scipy() {
        // 1e-12 relative as required; the same zpk path with numpy's rounding is in fact
        // bit-identical here, while any design slip (warping, pole order, gain) is
        // off by far more than 1e-12.
        let (g4, g2) = (f4(), f2());
        assert_close(&g4.b, &B4, 0.0, 1e-12);
        assert_close(&g4.a, &A4, 0.0, 1e-12);
        assert_close(&g2.b, &B2, 0.0, 1e-12);
        assert_close(&g2.a, &A2, 0.0, 1e-12);
    }

    #[test]
    fn filtfilt_matches_scipy() {
        // Coefficients equal scipy's; only the zi solve rounds differently from
        // OpenBLAS's LU. For butter(4, 20, fs=2000) sum(a) = 1.4e-5, so I - A^T is
        // ill-conditioned and zi differs by ~1e-11: measured max deviation 2.1e-11,
        // tolerance 1e-10 absolute on values ~1 (a padding/zi bug errs by >= 1e-4).
        // butter(2, 100, fs=1000) is well conditioned, measured bit-identical: 1e-13.
        let x = signal(200);
        for (f, want, tol) in [(f4(), &LONG4, 1e-10), (f2(), &LONG2, 1e-13)] {
            let y = filtfilt(&f, &x);
            let got: Vec<f64> = (0..200).step_by(20).chain([199]).map(|i| y[i]).collect();
            assert_close(&got, want, tol, 0.0);
        }
        // 10 samples <= default padlen (15 resp. 9): padlen falls back to len - 1 = 9.
        let x = signal(10);
        assert_close(&filtfilt(&f4(), &x), &SHORT4, 1e-10, 0.0);
        assert_close(&filtfilt(&f2(), &x), &SHORT2, 1e-13, 0.0);
    }

    #[test]
    fn filtfilt_is_linear() {
        // 1e-10 relative to max |value|: linear by construction, only rounding differs
        // (padding and zi * x0 are linear; a non-linear step would err by O(1)).
        let (ca, cb) = (2.5, -0.7);
        for n in [1, 2, 10, 15, 16, 200, 1000] {
            let x = signal(n);
            let y: Vec<f64> = (0..n)
                .map(|i| (0.3 * i as f64).cos() * i as f64 - 4.0)
                .collect();
            let mix: Vec<f64> = x.iter().zip(&y).map(|(p, q)| ca * p + cb * q).collect();
            for f in [f4(), f2()] {
                let (fx, fy) = (filtfilt(&f, &x), filtfilt(&f, &y));
                let want: Vec<f64> = fx.iter().zip(&fy).map(|(p, q)| ca * p + cb * q).collect();
                let scale = want.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
                assert_close(&filtfilt(&f, &mix), &want, 1e-10 * scale, 0.0);
            }
        }
    }

    #[test]
    fn constant_is_unchanged() {
        // Odd padding keeps a constant c and zi * c is the steady state, so the output
        // is c * G^2, G = sum(b) / sum(a) of the rounded coefficients. Well-conditioned
        // designs have |G - 1| ~ 1e-16: tolerance 1e-12 relative. For butter(4, 20,
        // fs=2000), sum(a) = 1.4e-5 makes G^2 - 1 = -8.4e-11 exactly for scipy's own
        // coefficients (scipy returns c * (1 - 5e-11)), so 1e-12 is unreachable there:
        // tolerance 2e-10. A lost zi or wrong padding errs by O(1) at the ends.
        let g4 = butter_lowpass(4, 100.0, 1000.0).unwrap();
        for (f, tol) in [(f2(), 1e-12), (g4, 1e-12), (f4(), 2e-10)] {
            for n in [1, 2, 5, 16, 500] {
                assert_close(&filtfilt(&f, &vec![3.7; n]), &vec![3.7; n], 0.0, tol);
            }
        }
    }

    #[test]
    fn workspace_equals_filtfilt() {
        // Exact equality: same code path, reused buffers (also shorter/longer/empty).
        let f = f4();
        let mut ws = FiltFiltWorkspace::new(&f, 300);
        for n in [300, 300, 10, 0, 301, 1] {
            let x: Vec<f64> = signal(n).iter().map(|v| v * n as f64).collect();
            let mut out = vec![f64::NAN; n];
            ws.apply(&x, &mut out);
            assert_eq!(out, filtfilt(&f, &x));
        }
        assert!(filtfilt(&f, &[]).is_empty());
    }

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

    #[test]
    fn timing_20000_samples() {
        // Time is printed, not asserted: `cargo test --release timing -- --nocapture`.
        let (x, f) = (signal(20_000), f4());
        let mut ws = FiltFiltWorkspace::new(&f, x.len());
        let mut out = vec![0.0; x.len()];
        let t = std::time::Instant::now();
        for _ in 0..100 {
            ws.apply(&x, &mut out);
        }
        let per_call = t.elapsed() / 100;
        let t = std::time::Instant::now();
        let y = filtfilt(&f, &x);
        let alloc = t.elapsed();
        println!("filtfilt, 20000 samples, order 4: {per_call:?} (workspace), {alloc:?} (alloc)");
        assert_eq!(y, out);
    }
}
