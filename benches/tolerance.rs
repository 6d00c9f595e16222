//! `cargo bench -p ocrtol-benches --bench tolerance`: the pieces of `ocrtol tolerance` on the paper study: the
//! exact per-sample thresholds of 1 000 samples from the affine map (first touches by batched
//! matrix products, window moments, closed forms), and the whole exact σ* of its 10 000 samples
//! (thresholds, direct resolution of the 131 samples that leave the affine range, σ*).

use criterion::{Criterion, criterion_group, criterion_main};
use ocrtol::progress::Silent;
use ocrtol::sim::{ModelSettings, Simulator};
use ocrtol::study::{ErrorSettings, LimitSettings};
use ocrtol::surrogate::AffineSurrogate;
use ocrtol::tolerance::{Criteria, Resolve, compute_thresholds, exact_sigma_star};

fn bench(c: &mut Criterion) {
    let sim = Simulator::new(&ModelSettings::default()).unwrap();
    let sur = AffineSurrogate::build(&sim);
    let nominal = sim.indicators(&sim.simulate_offsets(&vec![0.0; sim.supports()]).force);
    let criteria = Criteria::new(&LimitSettings {
        std_max_ratio: Some(0.3),
        ..Default::default()
    });
    let errors = ErrorSettings {
        samples: 10_000,
        ..Default::default()
    };
    let mut g = c.benchmark_group("tolerance");
    g.sample_size(10);
    g.bench_function("affine thresholds of 1000 samples", |b| {
        b.iter(|| {
            compute_thresholds(&sur, &criteria, &errors, 1000, &Silent)
                .samples
                .len()
        })
    });
    g.bench_function("exact sigma* of 10000 samples", |b| {
        b.iter(|| {
            exact_sigma_star(
                &sur,
                &criteria,
                &errors,
                &nominal,
                Resolve::EveryLimit,
                &Silent,
            )
            .unwrap()
            .0
            .sigma_star
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
