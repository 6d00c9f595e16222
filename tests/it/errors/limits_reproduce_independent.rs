//! Source: issue 22, verification: "ℓ → 0 (and r = 0) gives the independent model's σ* exactly;
//! equal class ratios give the plain σ*".
//! Setup: the paper study, 300 samples (the first 300 of the paper seed), the tolerance engine
//! as `ocrtol tolerance` runs it (`common::design_of`).
//! Goal: an exponential correlation of ℓ = 1 µm, a long-wave part of ratio 0, and two classes of
//! ratio 1 (end spans, the rest) each give the independent model's σ* bit for bit (the draws of
//! the first n columns are the independent draws, and exp(−1 m / 1 µm) underflows to 0).

use crate::common::{PAPER_STUDY, design_of};
use ocrtol::study::{ClassRule, ClassSettings, Correlation, LongWaveSettings, Study};

#[test]
fn zero_length_zero_ratio_and_equal_classes_give_the_independent_sigma_star() {
    let mut base = Study::from_toml(&std::fs::read_to_string(PAPER_STUDY).unwrap()).unwrap();
    base.errors.samples = 300;
    let plain = design_of(&base).sigma_star;
    let mut short = base.clone();
    short.errors.correlation = Correlation::Exponential;
    short.errors.correlation_length_m = Some(1e-6);
    let mut zero = base.clone();
    zero.errors.long_wave = Some(LongWaveSettings {
        sigma_ratio: 0.0,
        correlation_length_m: 50.0,
        frontier_ratios: vec![0.0],
    });
    let mut classes = base.clone();
    classes.errors.classes = vec![ClassSettings {
        name: "ends".into(),
        supports: None,
        rule: Some(ClassRule::EndSpans),
        sigma_ratio: 1.0,
    }];
    for (name, s) in [
        ("ℓ = 1 µm", short),
        ("r = 0", zero),
        ("equal classes", classes),
    ] {
        s.validate().unwrap();
        let d = design_of(&s);
        eprintln!(
            "{name}: σ* {} mm (independent {} mm)",
            d.sigma_star * 1e3,
            plain * 1e3
        );
        assert_eq!(d.sigma_star, plain, "{name}");
    }
}
