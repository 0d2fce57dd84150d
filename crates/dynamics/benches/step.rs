//! One damped step of one degree of freedom with given features, and one
//! oscillator step.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use cyclic_dynamics::{
    DampedSystem, DofState, Integrator, PhaseOscillator, TransformationSystem, forcing_unchecked,
};
use std::{f64::consts::TAU, hint::black_box};

/// Normalised von Mises features at `phi` for `n` uniform centres, `h = n`.
fn features(n: usize, phi: f64) -> Vec<f64> {
    let h = n as f64;
    let raw: Vec<f64> = (0..n)
        .map(|i| (h * ((phi - TAU * i as f64 / n as f64).cos() - 1.0)).exp())
        .collect();
    let sum: f64 = raw.iter().sum();
    raw.iter().map(|p| p / sum).collect()
}

fn damped_step(c: &mut Criterion) {
    let system = DampedSystem::default();
    let tau = 1.9 / TAU;
    let mut group = c.benchmark_group("damped_step");
    for n in [25, 50, 100] {
        let psi = features(n, 1.0);
        let weights: Vec<f64> = (0..n).map(|i| (i as f64 * 0.3).sin()).collect();
        for integrator in [Integrator::SemiImplicitEuler, Integrator::Rk4] {
            let id = BenchmarkId::new(format!("{integrator:?}"), n);
            group.bench_with_input(id, &n, |b, _| {
                let mut state = DofState::new(0.1, 0.0);
                b.iter(|| {
                    // The features are those of the step's start phase.
                    let f = forcing_unchecked(black_box(&weights), black_box(&psi), 0.05);
                    let a = integrator.step(&mut state, black_box(0.01), |_, y, v| {
                        system.acceleration(DofState { y, v }, 0.0, 0.0, tau, f)
                    });
                    black_box(a)
                });
            });
        }
    }
    group.finish();
}

fn oscillator_step(c: &mut Criterion) {
    let mut osc = PhaseOscillator::new(0.0, 1.9).expect("valid period");
    c.bench_function("oscillator_step", |b| {
        b.iter(|| {
            let r = osc.step(black_box(0.01));
            black_box(r)
        });
    });
}

criterion_group!(benches, damped_step, oscillator_step);
criterion_main!(benches);
