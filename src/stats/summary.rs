//! Summary statistics for Monte Carlo runs: sample distributions and exact binomial confidence
//! intervals.

/// Distribution summary of a sample of f64 values.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Distribution {
    pub mean: f64,
    pub sd: f64,
    pub min: f64,
    pub max: f64,
    pub p01: f64,
    pub p05: f64,
    pub p50: f64,
    pub p95: f64,
    pub p99: f64,
}

/// sd = sample standard deviation (n-1 denominator; 0 when n == 1). Quantiles by linear
/// interpolation between order statistics (numpy's default 'linear' method / R type 7). Returns
/// None for an empty slice or if any value is NaN.
pub fn describe(values: &[f64]) -> Option<Distribution> {
    if values.is_empty() || values.iter().any(|v| v.is_nan()) {
        return None;
    }
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let n = sorted.len() as f64;
    // Refined mean (the second pass removes most of the first pass's rounding error), then
    // two-pass variance.
    let m0 = sorted.iter().sum::<f64>() / n;
    let mean = m0 + sorted.iter().map(|v| v - m0).sum::<f64>() / n;
    let ss: f64 = sorted.iter().map(|v| (v - mean) * (v - mean)).sum();
    let sd = (ss / (n - 1.0).max(1.0)).sqrt(); // n == 1: ss is exactly 0, so sd = 0
    Some(Distribution {
        mean,
        sd,
        min: sorted[0],
        max: sorted[sorted.len() - 1],
        p01: quantile_sorted(&sorted, 0.01),
        p05: quantile_sorted(&sorted, 0.05),
        p50: quantile_sorted(&sorted, 0.50),
        p95: quantile_sorted(&sorted, 0.95),
        p99: quantile_sorted(&sorted, 0.99),
    })
}

/// Quantile q in [0,1] of a SORTED slice, type 7.
/// Returns NaN for an empty slice, or for q outside [0,1] or NaN.
pub fn quantile_sorted(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() || !(0.0..=1.0).contains(&q) {
        return f64::NAN;
    }
    let h = (sorted.len() - 1) as f64 * q;
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(sorted.len() - 1);
    let (a, b) = (sorted[lo], sorted[hi]);
    if a == b {
        return a; // also avoids inf - inf
    }
    a + (h - lo as f64) * (b - a)
}

/// Exact (Clopper–Pearson) two-sided confidence interval for a binomial proportion with k successes
/// in n trials at confidence level `level` (e.g. 0.95): lower = BetaInv(alpha/2; k, n-k+1) (0 if
/// k==0), upper = BetaInv(1-alpha/2; k+1, n-k) (1 if k==n). Returns Err(String) if n == 0, k > n,
/// or level not in (0,1).
pub fn clopper_pearson(k: u64, n: u64, level: f64) -> Result<(f64, f64), String> {
    if n == 0 {
        return Err("clopper_pearson: n must be > 0".to_string());
    }
    if k > n {
        return Err(format!("clopper_pearson: k ({k}) > n ({n})"));
    }
    if !(level > 0.0 && level < 1.0) {
        return Err(format!("clopper_pearson: level ({level}) must be in (0,1)"));
    }
    let alpha = 1.0 - level;
    let (kf, nf) = (k as f64, n as f64);
    let lower = if k == 0 {
        0.0
    } else {
        inv_reg_inc_beta(kf, nf - kf + 1.0, alpha / 2.0)
    };
    let upper = if k == n {
        1.0
    } else {
        inv_reg_inc_beta(kf + 1.0, nf - kf, 1.0 - alpha / 2.0)
    };
    Ok((lower, upper))
}

/// One-sided upper Clopper–Pearson bound at `confidence` (e.g. 0.95) for k successes in n
/// trials: BetaInv(confidence; k+1, n−k), 1 when k == n. Panics if n == 0 or k > n.
pub fn upper_bound_one_sided(k: u64, n: u64, confidence: f64) -> f64 {
    assert!(n > 0 && k <= n, "upper_bound_one_sided: k = {k}, n = {n}");
    if k == n {
        return 1.0;
    }
    inv_reg_inc_beta(k as f64 + 1.0, (n - k) as f64, confidence)
}

/// ln Γ(x) for x > 0, Lanczos approximation (g = 7, n = 9), relative accuracy ~1e-15.
fn ln_gamma(x: f64) -> f64 {
    const G: f64 = 7.0;
    const C: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        return ln_gamma(x + 1.0) - x.ln();
    }
    let x = x - 1.0;
    let t = x + G + 0.5;
    let sum = C[0] + (1..9).map(|i| C[i] / (x + i as f64)).sum::<f64>();
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + sum.ln()
}

/// Stirling remainder: ln Γ(z) = (z - 1/2) ln z - z + ln(2π)/2 + stirling_corr(z).
/// Truncation error < 2e-14 for z >= 10.
fn stirling_corr(z: f64) -> f64 {
    let z2 = 1.0 / (z * z);
    (1.0 / 12.0 - z2 * (1.0 / 360.0 - z2 * (1.0 / 1260.0 - z2 * (1.0 / 1680.0 - z2 / 1188.0)))) / z
}

/// ln( x^a (1-x)^b / B(a,b) ). For large a, b the big ln Γ terms are combined analytically
/// (Stirling) so that their cancellation does not cost ~1e-11 of relative accuracy, as it would
/// with ln_gamma differences.
fn ln_beta_prefactor(a: f64, b: f64, x: f64) -> f64 {
    let (lx, ly, c) = (x.ln(), (-x).ln_1p(), a + b);
    if a >= 10.0 && b >= 10.0 {
        // a ln(xc/a) + b ln(yc/b) + ln(ab/(2πc))/2 + corr(c) - corr(a) - corr(b),
        // with xc/a = 1 + d/a and yc/b = 1 - d/b (ln_1p near the mode, where the terms cancel).
        let d = x * c - a;
        let term = |s: f64, r: f64, ls: f64| {
            s * if r.abs() < 0.5 {
                r.ln_1p()
            } else {
                ls + (c / s).ln()
            }
        };
        let (ta, tb) = (term(a, d / a, lx), term(b, -d / b, ly));
        let corr = stirling_corr(c) - stirling_corr(a) - stirling_corr(b);
        ta + tb + 0.5 * (a / (2.0 * std::f64::consts::PI) * (b / c)).ln() + corr
    } else if a.max(b) >= 10.0 {
        // s small, l large:
        // ln Γ(c) - ln Γ(l) = (l - 1/2) ln1p(s/l) + s ln c - s + corr(c) - corr(l).
        let (s, l, ls, ll) = if a < b {
            (a, b, lx, ly)
        } else {
            (b, a, ly, lx)
        };
        let lg_ratio =
            (l - 0.5) * (s / l).ln_1p() + s * c.ln() - s + stirling_corr(c) - stirling_corr(l);
        s * ls + l * ll - ln_gamma(s) + lg_ratio
    } else {
        a * lx + b * ly - (ln_gamma(a) + ln_gamma(b) - ln_gamma(c))
    }
}

/// Continued fraction for I_x(a,b) (Numerical Recipes `betacf`), by the modified Lentz method.
fn beta_cf(a: f64, b: f64, x: f64) -> f64 {
    const TINY: f64 = 1e-300;
    let fix = |v: f64| if v.abs() < TINY { TINY } else { v };
    let (qab, qap, qam) = (a + b, a + 1.0, a - 1.0);
    let mut c = 1.0;
    let mut d = 1.0 / fix(1.0 - qab * x / qap);
    let mut h = d;
    for m in 1..=20_000 {
        let m = f64::from(m);
        let m2 = 2.0 * m;
        let aa = m * (b - m) * x / ((qam + m2) * (a + m2));
        d = 1.0 / fix(1.0 + aa * d);
        c = fix(1.0 + aa / c);
        h *= d * c;
        let aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
        d = 1.0 / fix(1.0 + aa * d);
        c = fix(1.0 + aa / c);
        let del = d * c;
        h *= del;
        if (del - 1.0).abs() <= f64::EPSILON {
            break;
        }
    }
    h
}

/// Regularized incomplete beta I_x(a,b) (continued fraction, Lentz, with ln_gamma by Lanczos),
/// accurate to ~1e-12 (observed <= 4e-15 against mpmath, also for a, b ~ 1e4 thanks to the
/// Stirling-form prefactor). Returns NaN if a <= 0, b <= 0 or any argument is NaN; x is clamped
/// to [0,1].
pub fn reg_inc_beta(a: f64, b: f64, x: f64) -> f64 {
    if !(a > 0.0 && b > 0.0) || x.is_nan() {
        return f64::NAN;
    }
    if !(x > 0.0 && x < 1.0) {
        return x.clamp(0.0, 1.0);
    }
    let front = ln_beta_prefactor(a, b, x).exp();
    if x < (a + 1.0) / (a + b + 2.0) {
        front * beta_cf(a, b, x) / a
    } else {
        1.0 - front * beta_cf(b, a, 1.0 - x) / b
    }
}

/// Inverse of reg_inc_beta in x, by safeguarded bisection+Newton to 1e-14 absolute (in fact to
/// ~1e-15 relative to min(x, 1-x), or to the last few ulps). Returns NaN if a <= 0, b <= 0 or p is
/// NaN; p <= 0 gives 0 and p >= 1 gives 1.
pub fn inv_reg_inc_beta(a: f64, b: f64, p: f64) -> f64 {
    if !(a > 0.0 && b > 0.0) || p.is_nan() {
        return f64::NAN;
    }
    if !(p > 0.0 && p < 1.0) {
        return p.clamp(0.0, 1.0);
    }
    let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
    let mut x = a / (a + b);
    for _ in 0..400 {
        let f = reg_inc_beta(a, b, x) - p;
        if f == 0.0 {
            return x;
        }
        if f < 0.0 {
            lo = x;
        } else {
            hi = x;
        }
        // d/dx I_x(a,b) = x^(a-1) (1-x)^(b-1) / B(a,b)
        let deriv = (ln_beta_prefactor(a, b, x) - x.ln() - (-x).ln_1p()).exp();
        let newton = x - f / deriv;
        let next = if newton.is_finite() && newton > lo && newton < hi {
            newton
        } else {
            0.5 * (lo + hi)
        };
        // Relative to the nearer end of [0,1]: resolves tiny bounds (k=1 of 1e6) and those near 1.
        if (next - x).abs() <= 1e-15 * next.min(1.0 - next) || hi - lo <= 1e-15 * hi {
            return next;
        }
        x = next;
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    /// assert |got - want| <= tol, with a formatted label.
    macro_rules! close {
        ($got:expr, $want:expr, $tol:expr, $($what:tt)+) => {{
            let (g, w, t): (f64, f64, f64) = ($got, $want, $tol);
            let what = format!($($what)+);
            assert!((g - w).abs() <= t, "{what}: got {g:e}, want {w:e}, tol {t:e}");
        }};
    }

    fn pdf(a: f64, b: f64, x: f64) -> f64 {
        (ln_beta_prefactor(a, b, x) - x.ln() - (-x).ln_1p()).exp()
    }

    #[test]
    fn clopper_pearson_matches_scipy() {
        // (k, n, level, lower, upper) from scipy 1.17.1 beta.ppf(alpha/2, k, n-k+1) and
        // beta.ppf(1-alpha/2, k+1, n-k). Tolerance 1e-9 absolute: far above both sides'
        // root-finding error (~1e-14), far below any reported digit; a wrong parameterisation (k vs
        // k+1, alpha vs alpha/2) moves the bounds by > 1e-4.
        const N: u64 = 1_000_000;
        let cases = [
            (0, 100, 0.95, 0.0, 0.03621669264517641),
            (5, 100, 0.95, 0.016431879182052158, 0.11283491110546275),
            (200, 10000, 0.95, 0.017346535326613344, 0.022937924776033188),
            (100, 100, 0.95, 0.9637833073548235, 1.0),
            (1, 1, 0.95, 0.025000000000000022, 1.0),
            (3, 7, 0.95, 0.09898827844250789, 0.8159484323599169),
            (50, 100, 0.95, 0.398321129503301, 0.601678870496699),
            (5, 100, 0.99, 0.010940333584790034, 0.1351446825356235),
            (N - 1, N, 0.95, 0.9999944283693448, 0.9999999746821924),
        ];
        for (k, n, level, lo, hi) in cases {
            let (l, u) = clopper_pearson(k, n, level).unwrap();
            close!(l, lo, 1e-9, "lower {k}/{n} @{level}");
            close!(u, hi, 1e-9, "upper {k}/{n} @{level}");
        }
    }

    #[test]
    fn clopper_pearson_tiny_bounds_relative() {
        // 1 of 1e6: bounds ~2.5e-8 and ~5.6e-6, where 1e-9 absolute means nothing: 1e-9 *relative*.
        // lower: closed form 1 - (1 - alpha/2)^(1/n); upper: scipy beta.ppf(0.975, 2, 999999).
        let (l, u) = clopper_pearson(1, 1_000_000, 0.95).unwrap();
        let lo = -((-0.025_f64).ln_1p() / 1e6).exp_m1();
        close!(l / lo, 1.0, 1e-9, "lower 1/1e6");
        close!(u / 5.571630655166939e-06, 1.0, 1e-9, "upper 1/1e6");
    }

    #[test]
    fn clopper_pearson_errors() {
        assert!(clopper_pearson(0, 0, 0.95).is_err());
        assert!(clopper_pearson(11, 10, 0.95).is_err());
        for level in [0.0, 1.0, -0.5, 1.5, f64::NAN] {
            assert!(clopper_pearson(3, 10, level).is_err(), "{level}");
        }
        assert!(clopper_pearson(10, 10, 0.95).is_ok());
    }

    #[test]
    fn reg_inc_beta_matches_mpmath() {
        // (a, b, x, I_x(a,b)): mpmath 1.4.1 at 50 digits, rounded to f64; scipy.special.betainc
        // 1.17.1 agrees to <= 2e-15 except (3, 20000) where it is off by 1.4e-13. Tolerance 1e-13
        // absolute, stricter than the 1e-11 target on purpose: observed error is ~1e-15, while the
        // textbook prefactor built from ln_gamma differences is off by 9.5e-12 at (200, 9801),
        // which 1e-11 would not catch.
        let cases = [
            (1.0, 1.0, 0.3, 0.3),
            (2.0, 3.0, 0.4, 0.5248),
            (0.5, 0.5, 0.2, 0.2951672353008666),
            (5.0, 100.0, 0.05, 0.5990589859509078),
            (200.0, 9801.0, 0.02, 0.509688732767687),
            (200.0, 9801.0, 0.0185, 0.14130722886339991),
            (9801.0, 200.0, 0.98, 0.490311267232308),
            (10.0, 10.0, 0.5, 0.5),
            (0.1, 20.0, 0.001, 0.7079970084234154),
            (50.0, 2.0, 0.99, 0.9075091007063049),
            (3.0, 20000.0, 0.00015, 0.576893935880976),
            (0.5, 5000.0, 0.0001, 0.6826894927420732),
            (20000.0, 3.0, 0.99985, 0.4231060641190979),
            (10000.0, 10000.0, 0.505, 0.9213529911183359),
        ];
        for (a, b, x, want) in cases {
            close!(reg_inc_beta(a, b, x), want, 1e-13, "I_{x}({a},{b})");
        }
        assert_eq!(reg_inc_beta(2.0, 3.0, 0.0), 0.0);
        assert_eq!(reg_inc_beta(2.0, 3.0, 1.0), 1.0);
        assert!(reg_inc_beta(0.0, 3.0, 0.5).is_nan());
    }

    #[test]
    fn inv_reg_inc_beta_closed_forms() {
        // Beta(1/2,1/2): sin^2(pi p/2); Beta(30,1): p^(1/30); Beta(1,2500): 1-(1-p)^(1/2500).
        // Tolerance 1e-14 absolute in x (the documented accuracy; closed forms are good to a few
        // ulps) plus 1e-15/pdf: p itself carries ~1e-16, so near p = 1 no method resolves x better
        // than that.
        use std::f64::consts::FRAC_PI_2;
        type Case = (f64, f64, fn(f64) -> f64);
        let cases: [Case; 3] = [
            (0.5, 0.5, |p| (FRAC_PI_2 * p).sin().powi(2)),
            (30.0, 1.0, |p| p.powf(1.0 / 30.0)),
            (1.0, 2500.0, |p| -((-p).ln_1p() / 2500.0).exp_m1()),
        ];
        for (a, b, exact) in cases {
            for p in [1e-9, 0.005, 0.025, 0.3, 0.5, 0.975, 0.999, 1.0 - 1e-9] {
                let (x, want) = (inv_reg_inc_beta(a, b, p), exact(p));
                let tol = 1e-14 + 1e-15 / pdf(a, b, x).max(pdf(a, b, want));
                close!(x, want, tol, "inv({p}; {a},{b})");
            }
        }
        assert_eq!(inv_reg_inc_beta(2.0, 3.0, 0.0), 0.0);
        assert_eq!(inv_reg_inc_beta(2.0, 3.0, 1.0), 1.0);
        assert!(inv_reg_inc_beta(2.0, -1.0, 0.5).is_nan());
    }

    #[test]
    fn inv_reg_inc_beta_round_trips() {
        // I(inv(p)) = p to 1e-12 + pdf(x) * 1e-14: forward error of I plus the allowed 1e-14 error
        // in x magnified by the density. A solver stopping on a loose bracket (e.g. width 1e-8)
        // fails this.
        let params = [
            (0.5, 0.5),
            (2.0, 3.0),
            (5.0, 96.0),
            (200.0, 9801.0),
            (30.0, 0.7),
            (0.2, 40.0),
        ];
        for (a, b) in params {
            for p in [1e-6, 0.005, 0.025, 0.3, 0.5, 0.975, 0.999] {
                let x = inv_reg_inc_beta(a, b, p);
                assert!(x > 0.0 && x < 1.0, "inv({p}; {a},{b}) = {x}");
                let tol = 1e-12 + pdf(a, b, x) * 1e-14;
                close!(reg_inc_beta(a, b, x), p, tol, "I(inv({p}); {a},{b})");
            }
        }
    }

    #[test]
    fn describe_matches_numpy() {
        // numpy 2.4.6: mean, std(ddof=1), np.percentile (default 'linear') at 1/5/50/95/99.
        // Tolerance 1e-12 absolute: values are O(10), so ~100 ulps; an off-by-one order statistic
        // or an n vs n-1 denominator is off by > 1e-2. min/max must be exact.
        let v = [
            3.2, 1.5, 7.8, 2.2, 9.1, 4.4, 5.5, 0.3, 6.6, 8.0, 2.9, 3.3, 7.1, 1.1, 4.8, 5.0, 6.2,
            9.9, 0.7, 3.8,
        ];
        let d = describe(&v).unwrap();
        let cases = [
            ("mean", d.mean, 4.67),
            ("sd", d.sd, 2.8321648777457926),
            ("p01", d.p01, 0.376),
            ("p05", d.p05, 0.6799999999999999),
            ("p50", d.p50, 4.6),
            ("p95", d.p95, 9.14),
            ("p99", d.p99, 9.748),
        ];
        for (name, got, want) in cases {
            close!(got, want, 1e-12, "{name}");
        }
        assert_eq!((d.min, d.max), (0.3, 9.9));
    }

    #[test]
    fn describe_edge_cases() {
        let d = describe(&[2.5]).unwrap();
        assert_eq!(d.sd, 0.0);
        for v in [d.mean, d.min, d.max, d.p01, d.p05, d.p50, d.p95, d.p99] {
            assert_eq!(v, 2.5);
        }
        assert_eq!(describe(&[]), None);
        assert_eq!(describe(&[1.0, f64::NAN, 3.0]), None);
    }

    #[test]
    fn quantile_sorted_type7() {
        // Exact by hand (h = (n-1) q); all results are exactly representable, so compare exactly.
        let s = [1.0, 2.0, 3.0, 4.0];
        let got = [0.0, 0.25, 0.5, 1.0].map(|q| quantile_sorted(&s, q));
        assert_eq!(got, [1.0, 1.75, 2.5, 4.0]);
        assert!(quantile_sorted(&[], 0.5).is_nan() && quantile_sorted(&s, 1.5).is_nan());
    }
}
