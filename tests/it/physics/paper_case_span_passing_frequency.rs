//! Source: issue 6; the physics of a periodically supported rail: on the nominal paper case the
//! contact force is periodic in the span, so its dominant frequency is the span-passing
//! frequency v/L (130 km/h over 8 m spans: 4.514 Hz) or a harmonic k·v/L of it.
//! Setup: the nominal paper case at the defaults (`Simulator::new(&ModelSettings::default())`,
//! no support offsets), the raw contact force over the window records (x = 81…281 m, 25 spans,
//! T = 5.54 s), mean removed, Hann window, amplitude spectrum by a direct DFT on a 0.005 Hz grid
//! from 0.5 Hz to 100 Hz (scaled so that a sinusoid of amplitude A shows as A).
//! Goal: the spectrum's peak lies within one bin of the unpadded record, 1/T = v/(25 L) =
//! 0.181 Hz, of k·v/L for an integer k ≥ 1 (the window holds exactly 25 spans, so k·v/L falls on
//! the DFT bin 25k). The harmonics' amplitudes are printed.

use ocrtol::sim::{ModelSettings, Simulator};
use std::f64::consts::PI;

/// Amplitude [N] at frequency `f` [Hz] of the Hann-windowed series `x` sampled at `dt` [s].
fn amplitude(x: &[f64], dt: f64, f: f64) -> f64 {
    let n = x.len();
    let (mut re, mut im, mut wsum) = (0.0, 0.0, 0.0);
    let (sd, cd) = (-2.0 * PI * f * dt).sin_cos();
    let (mut c, mut s) = (1.0, 0.0);
    for (j, &v) in x.iter().enumerate() {
        let w = 0.5 - 0.5 * (2.0 * PI * j as f64 / (n - 1) as f64).cos();
        re += w * v * c;
        im += w * v * s;
        wsum += w;
        // rotate the phasor by e^(−iωΔt)
        (c, s) = (c * cd - s * sd, c * sd + s * cd);
    }
    2.0 * (re * re + im * im).sqrt() / wsum
}

#[test]
fn dominant_force_frequency_is_a_span_passing_harmonic() {
    let sim = Simulator::new(&ModelSettings::default()).unwrap();
    let t = sim.simulate_offsets(&vec![0.0; sim.supports()]);
    let w = &t.force[sim.window_steps.clone()];
    let mean = w.iter().sum::<f64>() / w.len() as f64;
    let x: Vec<f64> = w.iter().map(|f| f - mean).collect();
    let dt = sim.dt;
    let span = 8.0;
    let fs = sim.speed / span;
    let dur = dt * x.len() as f64;
    let bin = 1.0 / dur;
    let (mut fpk, mut apk) = (0.0, 0.0);
    // largest amplitude farther than 3 bins from every harmonic (the spectrum between them)
    let mut between: f64 = 0.0;
    let df = 0.005;
    for i in 0..((100.0 - 0.5) / df) as usize {
        let f = 0.5 + df * i as f64;
        let a = amplitude(&x, dt, f);
        if a > apk {
            (fpk, apk) = (f, a);
        }
        let near = (f - (f / fs).round() * fs).abs() <= 3.0 * bin;
        if !near {
            between = between.max(a);
        }
    }
    let k = (fpk / fs).round();
    eprintln!(
        "window {} records, T = {dur:.4} s, bin {bin:.4} Hz; v/L = {fs:.4} Hz; peak {apk:.4} N at \
         {fpk:.3} Hz = {:.4} v/L (k = {k}, off by {:.4} Hz)",
        x.len(),
        fpk / fs,
        (fpk - k * fs).abs()
    );
    for h in 1..=6 {
        let f = h as f64 * fs;
        eprintln!(
            "  harmonic {h}: {f:.3} Hz, amplitude {:.4} N",
            amplitude(&x, dt, f)
        );
    }
    assert!(
        k >= 1.0,
        "peak at {fpk} Hz below the span-passing frequency"
    );
    assert!(
        (fpk - k * fs).abs() <= bin,
        "peak {fpk} Hz is not within {bin} Hz of a multiple of {fs} Hz"
    );
    // the passage excites harmonics, not a broadband response: the peak stands clear of the
    // spectrum between harmonics (measured ratio printed; a random peak would not)
    eprintln!(
        "largest amplitude more than 3 bins from every harmonic: {between:.4} N (peak/that = {:.1})",
        apk / between
    );
    assert!(
        apk > 3.0 * between,
        "peak {apk} N vs {between} N between harmonics"
    );
}
