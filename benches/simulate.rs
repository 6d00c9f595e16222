//! `cargo bench -p ocrtol-benches --bench simulate`: the nominal paper case at the defaults (362 m section,
//! 130 km/h, Δt = 0.5 ms, modal solver): the time loop of one simulation, the one-off model
//! build (assembly, modal basis, contact shapes) that a study pays once, and the modal basis
//! alone (255 modes below 150 Hz of the 3622-DOF rail).

use criterion::{Criterion, criterion_group, criterion_main};
use ocrtol::model::modal::modal_basis;
use ocrtol::model::{RailModel, Section};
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
    let section = Section::new(&s.section).unwrap();
    let rail = RailModel::new(&section, &s.rail, &s.flange, &s.damping).unwrap();
    g.bench_function("modal basis (Sturm slicing + inverse iteration)", |b| {
        b.iter(|| modal_basis(&rail.k, &rail.m, s.run.modal_cutoff_hz, rail.ndof()).unwrap())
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
