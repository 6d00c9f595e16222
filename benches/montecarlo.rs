//! `cargo bench --bench montecarlo`: the pieces of the paper study's Monte Carlo at the defaults:
//! building the surrogate (one 49-lane run), evaluating a batch of 64 samples through it at
//! σ = 3.5 mm (no fallback), and one direct nonlinear simulation of a sample for comparison.

use criterion::{Criterion, criterion_group, criterion_main};
use ocrtol::sim::{ModelSettings, Simulator};
use ocrtol::stats::sampling::standard_draws;
use ocrtol::study::ErrorSettings;
use ocrtol::surrogate::AffineSurrogate;

fn bench(c: &mut Criterion) {
    let sim = Simulator::new(&ModelSettings::default()).unwrap();
    let e = ErrorSettings::default();
    let sur = AffineSurrogate::build(&sim);
    let nk = sur.free_supports();
    let ds: Vec<Vec<f64>> = (0..64)
        .map(|i| {
            standard_draws(e.seed, i, nk, e.distribution, e.truncation_sigmas)
                .iter()
                .map(|z| z * 3.5e-3)
                .collect()
        })
        .collect();
    let mut g = c.benchmark_group("montecarlo");
    g.sample_size(10);
    g.bench_function("build surrogate (49 lanes)", |b| {
        b.iter(|| AffineSurrogate::build(&sim).build_s)
    });
    g.bench_function("surrogate, batch of 64 samples at 3.5 mm", |b| {
        b.iter(|| sur.evaluate_batch(&ds))
    });
    g.bench_function("direct, one sample at 3.5 mm", |b| {
        b.iter(|| sur.direct(&ds[0]))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
