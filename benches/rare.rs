//! `cargo bench -p ocrtol-benches --bench rare`: rare-event estimation on the paper section (docs/model.md
//! defaults): the half-spaces (‖g_t‖ of every window record, once per study) and the mixture
//! importance-sampling estimate of P(contact loss in the window) at σ = 8 mm (P ≈ 2.2e-6) with
//! 10 000 and 1 000 draws (target: 1e-6-level probabilities to 10 % relative error in < 10 s).

use criterion::{Criterion, criterion_group, criterion_main};
use ocrtol::sim::{ModelSettings, Simulator};
use ocrtol::surrogate::AffineSurrogate;
use ocrtol::surrogate::rare::{HalfSpaces, RareLimit};

fn bench(c: &mut Criterion) {
    let sim = Simulator::new(&ModelSettings::default()).unwrap();
    let sur = AffineSurrogate::build(&sim);
    let h = HalfSpaces::new(&sur, RareLimit::Loss, false);
    for n in [10_000, 1_000] {
        let r = h.estimate(8e-3, n, 20240611);
        eprintln!(
            "{n} draws: P = {:.4e} ± {:.1e} (relative error {:.2} %)",
            r.estimate,
            r.std_error,
            100.0 * r.std_error / r.estimate
        );
    }
    let mut g = c.benchmark_group("rare");
    g.sample_size(10);
    g.bench_function("half-spaces of the window records", |b| {
        b.iter(|| HalfSpaces::new(&sur, RareLimit::Loss, false).len())
    });
    g.bench_function("IS estimate at 8 mm, 10 000 draws", |b| {
        b.iter(|| h.estimate(8e-3, 10_000, 20240611).estimate)
    });
    g.bench_function("IS estimate at 8 mm, 1 000 draws", |b| {
        b.iter(|| h.estimate(8e-3, 1_000, 20240611).estimate)
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
