//! `cargo bench -p ocrtol-benches --bench asbuilt`: `ocrtol asbuilt` on the paper section (docs/model.md defaults,
//! 50 supports): the verdict of a surveyed section and its plan, each including the model and
//! surrogate build as the command runs them (targets: verdict ≤ 1 s, plan ≤ 3 s), and the SOCP
//! alone. The survey is the first section of the paper study's σ = 10 mm samples that fails a
//! window std limit of 0.2 × the mean force.

use criterion::{Criterion, criterion_group, criterion_main};
use ocrtol::plan::{self, Margins, PlanSettings, SectionLimits, StdLimit};
use ocrtol::sim::{ModelSettings, Simulator};
use ocrtol::study::ErrorSettings;
use ocrtol::surrogate::AffineSurrogate;
use ocrtol::surrogate::montecarlo::sample_offsets;

fn bench(c: &mut Criterion) {
    let settings = ModelSettings::default();
    let limits = SectionLimits {
        std: Some(StdLimit::Ratio(0.2)),
        max_force_n: None,
        min_force_n: None,
        filtered: false,
    };
    let errors = ErrorSettings {
        seed: 20240611,
        ..Default::default()
    };
    let sim = Simulator::new(&settings).unwrap();
    let sur = AffineSurrogate::build(&sim);
    let nk = sur.free_supports();
    let d = (0..1000)
        .map(|i| sample_offsets(&errors, nk, i, 10.0))
        .find(|d| !plan::verdict(&sur, &limits, d).pass)
        .expect("a failing section among 1000");
    let nominal = sur.evaluate(&vec![0.0; nk]).indicators;
    let margins = Margins::new(&limits, None, &nominal);
    let mut g = c.benchmark_group("asbuilt");
    g.sample_size(10);
    g.bench_function("verdict, with model and surrogate build", |b| {
        b.iter(|| {
            let sim = Simulator::new(&settings).unwrap();
            let sur = AffineSurrogate::build(&sim);
            plan::verdict(&sur, &limits, &d).pass
        })
    });
    g.bench_function("verdict and plan, with model and surrogate build", |b| {
        b.iter(|| {
            let sim = Simulator::new(&settings).unwrap();
            let sur = AffineSurrogate::build(&sim);
            let v = plan::verdict(&sur, &limits, &d);
            let p = plan::plan(&sur, &limits, &margins, &d, &PlanSettings::default()).unwrap();
            (v.pass, p)
        })
    });
    g.bench_function("plan alone (SOCP with active set)", |b| {
        b.iter(|| plan::plan(&sur, &limits, &margins, &d, &PlanSettings::default()).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
