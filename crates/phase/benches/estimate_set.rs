//! `estimate_set` on 7 synthetic demonstrations of about 2300 samples.
#![allow(missing_docs)]

#[path = "../tests/common/mod.rs"]
mod common;

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use cyclic_phase::{PhaseConfig, PhaseEstimator, PhaseMethod};

fn bench(c: &mut Criterion) {
    let demos: Vec<common::Demo> = (0..7)
        .map(|m| {
            common::drifting(
                2200 + 30 * m,
                0.01,
                3.773,
                0.1,
                9.0 + m as f64,
                0.3 * m as f64,
            )
        })
        .collect();
    let inputs: Vec<_> = demos.iter().map(common::Demo::input).collect();
    let n: usize = demos.iter().map(|d| d.t.len()).sum();
    let mut group = c.benchmark_group("estimate_set");
    for (name, method) in [
        ("instantaneous", PhaseMethod::Instantaneous),
        ("constant", PhaseMethod::Constant),
        ("peaks", PhaseMethod::Peaks),
    ] {
        let est = PhaseEstimator::new(PhaseConfig {
            method,
            ..Default::default()
        })
        .expect("valid config");
        group.bench_with_input(BenchmarkId::new(name, n), &inputs, |b, inputs| {
            b.iter(|| est.estimate_set(black_box(inputs)).expect("estimate"));
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
