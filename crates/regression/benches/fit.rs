//! Batch fit of the painting-set size and per-sample RLS updates.

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use cyclic_basis::{BasisConfig, VonMisesBasis};
use cyclic_regression::{NormalEquations, RegressionConfig, Rls, fit_multi};

fn inputs(samples: usize) -> (VonMisesBasis, Vec<f64>, Vec<Vec<f64>>) {
    let basis = VonMisesBasis::new(BasisConfig::default()).expect("default basis");
    #[allow(clippy::cast_precision_loss)]
    let phases: Vec<f64> = (0..samples)
        .map(|j| 0.0167 * j as f64 + 0.3 * (0.002 * j as f64).sin())
        .collect();
    let targets = (1..=3)
        .map(|k| {
            phases
                .iter()
                .map(|&p| (f64::from(k) * p).cos() + 0.2 * (3.0 * p).sin())
                .collect()
        })
        .collect();
    (basis, phases, targets)
}

fn bench(c: &mut Criterion) {
    let samples = 16_500;
    let (basis, phases, targets) = inputs(samples);
    let views: Vec<&[f64]> = targets.iter().map(Vec::as_slice).collect();
    let cfg = RegressionConfig::default();
    let mut psis = vec![0.0; 50 * samples];
    for (chunk, &x) in psis.chunks_mut(50).zip(&phases) {
        basis.normalized_into(x, chunk).expect("valid");
    }
    let accumulate = || {
        let mut ne = NormalEquations::new(50, 3).expect("dims");
        for (j, psi) in psis.chunks(50).enumerate() {
            ne.add_sample(psi, &[views[0][j], views[1][j], views[2][j]])
                .expect("sample");
        }
        ne
    };
    let ne = accumulate();

    let mut group = c.benchmark_group("fit");
    group.bench_function(BenchmarkId::new("normalized_into", 50), |b| {
        let mut psi = vec![0.0; 50];
        let mut x = 0.0;
        b.iter(|| {
            x += 0.01;
            basis
                .normalized_into(black_box(x), &mut psi)
                .expect("valid");
            black_box(psi[0])
        });
    });
    group.bench_function(BenchmarkId::new("batch_3rhs", samples), |b| {
        b.iter(|| fit_multi(&basis, black_box(&phases), black_box(&views), &cfg).expect("fit"));
    });
    group.bench_function(BenchmarkId::new("accumulate_3rhs", samples), |b| {
        b.iter(|| black_box(accumulate()));
    });
    group.bench_function(BenchmarkId::new("solve_3rhs", 50), |b| {
        b.iter(|| ne.solve(&cfg).expect("solve"));
    });
    group.bench_function(BenchmarkId::new("rls_update", 50), |b| {
        let mut rls = Rls::new(50, &cfg).expect("rls");
        let mut j = 0;
        b.iter(|| {
            j = (j + 1) % samples;
            rls.update(black_box(&psis[j * 50..(j + 1) * 50]), views[0][j])
                .expect("update")
        });
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
