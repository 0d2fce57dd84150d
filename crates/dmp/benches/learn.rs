//! Learning benchmark: the 7 painting demonstrations, 3 DOFs, 50 kernels,
//! everything included (analysis, phase, targets, regression).

mod common;

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};

use cyclic_dmp::{Learner, LearnerConfig};

fn fit(c: &mut Criterion) {
    let demos = common::painting();
    let learner = Learner::new(LearnerConfig::default()).expect("default config");
    c.bench_with_input(BenchmarkId::new("fit", "painting"), &demos, |b, demos| {
        b.iter(|| learner.fit(black_box(demos)).expect("fit"));
    });
}

criterion_group!(benches, fit);
criterion_main!(benches);
