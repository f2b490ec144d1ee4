//! Criterion benchmarks of a sweep's cost per variant, for planning a cluster run: building a
//! variant from its index (the base plus five drawn values, the paper's default variation), a
//! variant's row for a 0.01 s run (the overhead: building, validating, the row's text), and a
//! variant of the default sweep (the paper's case for 20 s, one thread).
use criterion::{Criterion, criterion_group, criterion_main};
use hri_sweep::{SweepInput, SweepSpec};
use std::hint::black_box;

fn spec(t_final_s: f64) -> SweepSpec {
    SweepInput {
        t_final_s: Some(t_final_s),
        n: Some(1_000_000),
        ..SweepInput::default()
    }
    .build()
    .expect("the default sweep is valid")
}

fn per_variant(c: &mut Criterion) {
    let short = spec(0.01);
    let mut k = 0u64;
    c.bench_function("sweep_variant_build", |b| {
        b.iter(|| {
            k = (k + 7919) % short.len();
            black_box(short.variant(black_box(k)).expect("in range"))
        })
    });
    c.bench_function("sweep_row_0.01s", |b| {
        b.iter(|| {
            k = (k + 7919) % short.len();
            black_box(short.run_row(black_box(k)).expect("in range"))
        })
    });
    let full = spec(20.0);
    // The same variants on every run of the benchmark (their cost varies with their values).
    k = 0;
    let mut g = c.benchmark_group("sweep_row_paper_20s");
    g.sample_size(10);
    g.bench_function("one_thread", |b| {
        b.iter(|| {
            k = (k + 7919) % full.len();
            black_box(full.run_row(black_box(k)).expect("in range"))
        })
    });
    g.finish();
}

criterion_group!(benches, per_variant);
criterion_main!(benches);
