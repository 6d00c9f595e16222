//! The standard normal distribution: erfc, Φ and the two-sided tail P(|z| > k).

use std::f64::consts::{FRAC_1_SQRT_2, PI};

/// Complementary error function erfc(x), relative accuracy ~1e-13 or better on the tested range:
/// the Maclaurin series of erf for |x| < 2 and the continued fraction of erfc (modified Lentz)
/// beyond, where the series would cancel.
pub fn erfc(x: f64) -> f64 {
    if x.is_nan() {
        return f64::NAN;
    }
    if x < 0.0 {
        return 2.0 - erfc(-x);
    }
    if x < 2.0 {
        // erf(x) = 2/√π Σ (−1)ⁿ x^(2n+1) / (n! (2n+1))
        let x2 = x * x;
        let mut term = x;
        let mut sum = x;
        for n in 1..200 {
            term *= -x2 / n as f64;
            let t = term / (2 * n + 1) as f64;
            sum += t;
            if t.abs() < 1e-17 * sum.abs() {
                break;
            }
        }
        return 1.0 - 2.0 / PI.sqrt() * sum;
    }
    if x > 27.0 {
        return 0.0;
    }
    // erfc(x) = e^{−x²}/√π · 1/(x + (1/2)/(x + 1/(x + (3/2)/(x + …)))), Lentz's algorithm
    let tiny = 1e-300;
    let mut f = x;
    let mut c = x;
    let mut d = 0.0;
    for n in 1..500 {
        let an = n as f64 / 2.0;
        d = x + an * d;
        d = if d.abs() < tiny { tiny } else { d };
        c = x + an / c;
        c = if c.abs() < tiny { tiny } else { c };
        d = 1.0 / d;
        let delta = c * d;
        f *= delta;
        if (delta - 1.0).abs() < 1e-16 {
            break;
        }
    }
    (-x * x).exp() / PI.sqrt() / f
}

/// Standard normal CDF Φ(x).
pub fn phi(x: f64) -> f64 {
    0.5 * erfc(-x * FRAC_1_SQRT_2)
}

/// P(|z| > k) for z standard normal, k ≥ 0: 2Φ(−k).
pub fn two_sided_tail(k: f64) -> f64 {
    erfc(k.max(0.0) * FRAC_1_SQRT_2)
}

/// Inverse of Φ for p in (0, 1): Acklam's rational approximation (relative error < 1.2e-9)
/// refined by one Halley step on Φ, to ~1e-15; ±∞ at 0 and 1, NaN outside.
#[allow(clippy::excessive_precision)] // the published coefficients, as printed
pub fn inv_phi(p: f64) -> f64 {
    if !(0.0..=1.0).contains(&p) || p.is_nan() {
        return f64::NAN;
    }
    if p == 0.0 {
        return f64::NEG_INFINITY;
    }
    if p == 1.0 {
        return f64::INFINITY;
    }
    const A: [f64; 6] = [
        -3.969683028665376e1,
        2.209460984245205e2,
        -2.759285104469687e2,
        1.383577518672690e2,
        -3.066479806614716e1,
        2.506628277459239,
    ];
    const B: [f64; 5] = [
        -5.447609879822406e1,
        1.615858368580409e2,
        -1.556989798598866e2,
        6.680131188771972e1,
        -1.328068155288572e1,
    ];
    const C: [f64; 6] = [
        -7.784894002430293e-3,
        -3.223964580411365e-1,
        -2.400758277161838,
        -2.549732539343734,
        4.374664141464968,
        2.938163982698783,
    ];
    const D: [f64; 4] = [
        7.784695709041462e-3,
        3.224671290700398e-1,
        2.445134137142996,
        3.754408661907416,
    ];
    let lo = 0.02425;
    let x = if p < lo {
        let q = (-2.0 * p.ln()).sqrt();
        (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    } else if p <= 1.0 - lo {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    } else {
        let q = (-2.0 * (1.0 - p).ln()).sqrt();
        -(((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    };
    // Halley step: e = Φ(x) − p, u = e·√(2π)·exp(x²/2)
    let e = phi(x) - p;
    let u = e * (2.0 * PI).sqrt() * (0.5 * x * x).exp();
    x - u / (1.0 + 0.5 * x * u)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn erfc_matches_reference_values() {
        // mpmath.erfc with mp.dps = 30, rounded to double (x = 2.1213… is 3/√2)
        for (x, want) in [
            (0.0, 1.0),
            (0.5, 0.4795001221869535),
            (1.0, 0.15729920705028513),
            (1.9, 0.00720957076474253),
            (2.0, 0.004677734981047266),
            (2.1213203435596424, 0.002699796063260189),
            (3.0, 2.209049699858544e-5),
            (5.0, 1.537459794428035e-12),
            (-1.0, 1.8427007929497148),
        ] {
            let got = erfc(x);
            assert!(
                ((got - want) / want).abs() < 1e-13,
                "erfc({x}) = {got}, want {want}"
            );
        }
        assert!((two_sided_tail(3.0) - 0.002699796063260189).abs() < 1e-16);
        assert!((phi(0.0) - 0.5).abs() < 1e-16);
    }

    #[test]
    fn inv_phi_inverts_phi() {
        // the upper tail stops at 3: p = Φ(x) near 1 keeps only ~ −log10(1 − p) digits of x
        for x in [-8.0, -5.0, -2.5, -1.0, -0.1, 0.0, 0.3, 1.7, 3.0] {
            let p = phi(x);
            let back = inv_phi(p);
            assert!(
                (back - x).abs() < 1e-12 * x.abs().max(1.0),
                "{x} → {p} → {back}"
            );
        }
        // scipy.stats.norm.ppf(0.05)
        assert!((inv_phi(0.05) + 1.6448536269514729).abs() < 1e-14);
    }
}
