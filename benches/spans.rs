//! `cargo bench -p ocrtol-benches --bench spans`: one layout of `ocrtol spans` on the paper case (L = 8 m at
//! 130 km/h, the paper study's limits): model, nominal run, affine surrogate and the exact σ*
//! of 1 000 samples, as `ocrtol spans` evaluates every layout and every refinement candidate;
//! and the layout rule alone (cases and generated studies of `studies/span-whatif.toml`).

use criterion::{Criterion, criterion_group, criterion_main};
use ocrtol::layout::{cases, evaluate, layout_study};
use ocrtol::study::Study;

fn bench(c: &mut Criterion) {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../studies/span-whatif.toml"
    ))
    .unwrap();
    let base = Study::from_toml(&text).unwrap();
    base.validate().unwrap();
    let spans = base.spans.clone().unwrap();
    let list = cases(&base, &spans).unwrap();
    let eight = list.iter().find(|c| c.span_m == 8.0).unwrap();
    let (mut study, _) = layout_study(&base, &spans, eight).unwrap();
    study.errors.samples = 1000;
    let mut g = c.benchmark_group("spans");
    g.sample_size(10);
    g.bench_function("layout rule: 13 layouts of span-whatif", |b| {
        b.iter(|| {
            list.iter()
                .map(|c| layout_study(&base, &spans, c).unwrap().1.n_supports)
                .sum::<usize>()
        })
    });
    g.bench_function(
        "one layout (8 m): model + surrogate + exact sigma* of 1000 samples",
        |b| b.iter(|| evaluate(&study).unwrap().sigma_star_mm),
    );
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
