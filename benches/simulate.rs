//! `cargo bench --bench simulate`: the nominal paper case at the defaults (362 m section,
//! 130 km/h, Δt = 0.5 ms, modal solver): the time loop of one simulation, and the one-off model
//! build (assembly, modal basis, contact shapes) that a study pays once.

use criterion::{Criterion, criterion_group, criterion_main};
use ocrtol::sim::{ModelSettings, Simulator, Solver};

fn bench(c: &mut Criterion) {
    let s = ModelSettings::default();
    let sim = Simulator::new(&s).unwrap();
    let zero = vec![0.0; sim.supports()];
    let mut g = c.benchmark_group("paper case");
    g.sample_size(20);
    g.bench_function("simulate nominal (time loop + indicators)", |b| {
        b.iter(|| {
            let t = sim.simulate_offsets(&zero);
            sim.indicators(&t.force)
        })
    });
    g.sample_size(10);
    g.bench_function("build model (assembly + modal basis)", |b| {
        b.iter(|| Simulator::new(&s).unwrap())
    });
    let mut sb = s.clone();
    sb.run.solver = Solver::Banded;
    let banded = Simulator::new(&sb).unwrap();
    g.bench_function("simulate nominal, banded reference solver", |b| {
        b.iter(|| banded.simulate_offsets(&zero))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
