//! Criterion benchmark of the sampled-data controller step ([`hri_scenarios::Cascade::step`],
//! the paper's two loops at 1 kHz) over the measurements of the paper's adaptive run, replayed in
//! order — one step per iteration, the next millisecond's signals each time, from the start
//! again after `t = 50 s`. Unlike `hri-cascade`'s `controller_step_paper_inner_plus_outer` (one
//! fixed input), the networks' peaks move, the walks change length and the branches see the
//! run's own sequence, as in a robot's control loop.
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::time::Duration;

fn bench(c: &mut Criterion) {
    let (cascade, st0, samples) = hri_scenarios::replay::paper_replay(50.0).unwrap();
    let mut st = st0.clone();
    let mut i = 0;
    c.bench_function("controller_step_paper_replay", |b| {
        b.iter(|| {
            if i == samples.len() {
                // The run starts over: the controller's state too (no allocation).
                i = 0;
                st.outer_mut().copy_from_slice(st0.outer());
                st.w1_mut().copy_from_slice(st0.w1());
            }
            let (t, s) = &samples[i];
            i += 1;
            cascade
                .step(*t, black_box(s), &mut st)
                .expect("the replay stays fault-free")
                .1
                .tau
        })
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(3));
    targets = bench
}
criterion_main!(benches);
