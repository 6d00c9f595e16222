//! `cargo bench -p ocrtol-benches --bench montecarlo`: the pieces of the paper study's Monte Carlo at the defaults:
//! building the surrogate (one 49-lane run), evaluating a batch of 64 samples through it at
//! σ = 3.5 mm (no fallback), and one direct nonlinear simulation of a sample for comparison.
//! Then the kernel choice of issue 11 item 18 in isolation: the batch rows h = G·D of the
//! paper section's shape (every record × 48 free supports × 64 samples) as faer block products
//! of 256 records (what `src/surrogate/rows.rs` does) against the plain row-by-row loop it
//! replaced, each followed by the same running max over the batch so that nothing is optimised
//! away.

use criterion::{Criterion, criterion_group, criterion_main};
use faer::linalg::matmul::matmul;
use faer::{Accum, MatMut, MatRef, Par};
use ocrtol::sim::{ModelSettings, Simulator};
use ocrtol::stats::sampling::standard_draws;
use ocrtol::study::ErrorSettings;
use ocrtol::surrogate::AffineSurrogate;
use std::hint::black_box;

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

    // the kernel alone: G [records][k] · D [k][b]
    let records = sim.steps + 1;
    let g_rows: Vec<f64> = (0..records * nk)
        .map(|i| ((i * 7919) % 1013) as f64 * 1e-3 - 0.5)
        .collect();
    let nb = ds.len();
    let mut d_kb = vec![0.0; nk * nb];
    for (b, v) in ds.iter().enumerate() {
        for k in 0..nk {
            d_kb[k * nb + b] = v[k];
        }
    }
    let mut k = c.benchmark_group("batch rows kernel");
    k.sample_size(10);
    k.bench_function(
        format!("faer block products, {records} records x {nk} x {nb}"),
        |b| {
            let mut buf = vec![0.0; nb * 256];
            b.iter(|| {
                let dt = MatRef::from_column_major_slice(&d_kb, nb, nk);
                let mut acc = f64::NEG_INFINITY;
                let mut r0 = 0;
                while r0 < records {
                    let r1 = (r0 + 256).min(records);
                    let len = r1 - r0;
                    let out = &mut buf[..nb * len];
                    let gt = MatRef::from_column_major_slice(&g_rows[r0 * nk..r1 * nk], nk, len);
                    matmul(
                        MatMut::from_column_major_slice_mut(out, nb, len),
                        Accum::Replace,
                        dt,
                        gt,
                        1.0,
                        Par::Seq,
                    );
                    acc = out.iter().fold(acc, |m, &x| m.max(x));
                    r0 = r1;
                }
                black_box(acc)
            })
        },
    );
    k.bench_function(
        format!("plain row loop, {records} records x {nk} x {nb}"),
        |b| {
            let mut row = vec![0.0; nb];
            b.iter(|| {
                let mut acc = f64::NEG_INFINITY;
                for r in 0..records {
                    let gr = &g_rows[r * nk..(r + 1) * nk];
                    row.iter_mut().for_each(|x| *x = 0.0);
                    for (kk, &gk) in gr.iter().enumerate() {
                        let dk = &d_kb[kk * nb..(kk + 1) * nb];
                        for (x, &dv) in row.iter_mut().zip(dk) {
                            *x += gk * dv;
                        }
                    }
                    acc = row.iter().fold(acc, |m, &x| m.max(x));
                }
                black_box(acc)
            })
        },
    );
    k.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
