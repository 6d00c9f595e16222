use super::*;
use crate::model::SectionSettings;
use crate::study::{ClassRule, ClassSettings, LongWaveSettings};

fn paper() -> Section {
    Section::new(&SectionSettings::default()).unwrap()
}

fn long_wave(r: f64, ell: f64) -> ErrorSettings {
    ErrorSettings {
        long_wave: Some(LongWaveSettings {
            sigma_ratio: r,
            correlation_length_m: ell,
            frontier_ratios: vec![0.0],
        }),
        ..Default::default()
    }
}

// What: MODEL.md's covariance of the two-component model, σ²(I + r²C), r = 3, ℓ = 50 m, on the
// paper section. Goal: the empirical covariance of 10⁵ draws matches it entry by entry within
// 5 of its sampling standard errors √((ΣᵢᵢΣⱼⱼ + Σᵢⱼ²)/N) (≈ 1200 entries: a 5 SE excursion has
// probability ≈ 6e-7 each).
#[test]
fn long_wave_draws_have_the_model_covariance() {
    let (r, ell) = (3.0, 50.0);
    let m = ErrorModel::new(&long_wave(r, ell), &paper()).unwrap();
    let n = m.free_supports();
    let c = exponential::correlation(m.positions(), ell);
    let want: Vec<f64> = (0..n * n)
        .map(|k| f64::from(u8::from(k / n == k % n)) + r * r * c[k])
        .collect();
    assert_eq!(m.covariance().len(), want.len());
    for (a, b) in m.covariance().iter().zip(&want) {
        assert!((a - b).abs() < 1e-12);
    }
    let draws = 100_000;
    let mut sum = vec![0.0; n * n];
    for i in 0..draws {
        let w = m.unit_offsets(i);
        for p in 0..n {
            for q in 0..=p {
                sum[p * n + q] += w[p] * w[q];
            }
        }
    }
    for p in 0..n {
        for q in 0..=p {
            let emp = sum[p * n + q] / draws as f64;
            let s = want[p * n + q];
            let se = ((want[p * n + p] * want[q * n + q] + s * s) / draws as f64).sqrt();
            assert!((emp - s).abs() < 5.0 * se, "({p},{q}): {emp} vs {s} ± {se}");
        }
    }
}

// What: r = 0 and ℓ → 0. Goal: the unit offsets are the independent model's draws bit for bit.
#[test]
fn limits_reproduce_the_independent_draws() {
    let s = paper();
    let plain = ErrorModel::new(&ErrorSettings::default(), &s).unwrap();
    assert!(plain.is_identity());
    let zero_ratio = ErrorModel::new(&long_wave(0.0, 50.0), &s).unwrap();
    let short = ErrorModel::new(
        &ErrorSettings {
            correlation: Correlation::Exponential,
            correlation_length_m: Some(1e-6),
            ..Default::default()
        },
        &s,
    )
    .unwrap();
    for i in [0, 1, 977] {
        let z = plain.unit_offsets(i);
        assert_eq!(zero_ratio.unit_offsets(i), z);
        assert_eq!(short.unit_offsets(i), z);
    }
}

// What: the adjacent-difference std of MODEL.md, σ·√(2 + 2r²(1 − exp(−Δx/ℓ))), and the
// specification built from it. Goal: the formula at every pair; T_abs = 3σ√(1 + r²); the
// largest pair is across a regular 8 m span.
#[test]
fn adjacent_std_and_specification() {
    let (r, ell) = (3.0, 50.0);
    let m = ErrorModel::new(&long_wave(r, ell), &paper()).unwrap();
    let x = m.positions();
    for (i, v) in m.adjacent_std().iter().enumerate() {
        let dx = x[i + 1] - x[i];
        let want = (2.0 + 2.0 * r * r * (1.0 - (-dx / ell).exp())).sqrt();
        assert!((v - want).abs() < 1e-12, "pair {i}: {v} vs {want}");
    }
    let spec = m.specification(8e-3, 3.0);
    assert!((spec.absolute_std_mm - 8.0 * 10f64.sqrt()).abs() < 1e-9);
    assert!((spec.tolerance_abs_mm - 24.0 * 10f64.sqrt()).abs() < 1e-9);
    assert_eq!(spec.adjacent_span_m, 8.0);
    assert!((spec.long_wave_sigma_mm - 24.0).abs() < 1e-12);
}

// What: classes scale their rows. Goal: offsets of class members are ρ times the independent
// draws; the rest keep ratio 1 and are named "other".
#[test]
fn classes_scale_their_supports() {
    let s = paper();
    let e = ErrorSettings {
        classes: vec![ClassSettings {
            name: "ends".into(),
            supports: None,
            rule: Some(ClassRule::EndSpans),
            sigma_ratio: 0.5,
        }],
        ..Default::default()
    };
    let m = ErrorModel::new(&e, &s).unwrap();
    assert_eq!(m.classes()[1].name, OTHER);
    let plain = ErrorModel::new(&ErrorSettings::default(), &s).unwrap();
    let (w, z) = (m.unit_offsets(3), plain.unit_offsets(3));
    for (i, k) in m.support_numbers().iter().enumerate() {
        let rho = if [1, 2, 3, 46, 47, 48].contains(k) {
            0.5
        } else {
            1.0
        };
        assert_eq!(w[i], rho * z[i], "support {k}");
    }
    let spec = m.specification(10e-3, 3.0);
    assert_eq!(spec.classes[0].tolerance_mm, 15.0);
    assert_eq!(spec.classes[1].tolerance_mm, 30.0);
}

// What: G·A. Goal: each transformed row dotted with z equals the original row dotted with A z.
#[test]
fn rows_over_draws_compose_with_a() {
    let m = ErrorModel::new(&long_wave(2.0, 16.0), &paper()).unwrap();
    let (n, k) = (m.free_supports(), m.draws());
    let g: Vec<f64> = (0..3 * n).map(|i| ((i * 37) % 11) as f64 - 5.0).collect();
    let ga = m.rows_over_draws(&g);
    let z: Vec<f64> = (0..k).map(|j| (j as f64 * 0.37).sin()).collect();
    let w = m.apply(&z);
    for row in 0..3 {
        let a: f64 = ga[row * k..(row + 1) * k]
            .iter()
            .zip(&z)
            .map(|(p, q)| p * q)
            .sum();
        let b: f64 = g[row * n..(row + 1) * n]
            .iter()
            .zip(&w)
            .map(|(p, q)| p * q)
            .sum();
        assert!(
            (a - b).abs() < 1e-9 * b.abs().max(1.0),
            "row {row}: {a} vs {b}"
        );
    }
}
