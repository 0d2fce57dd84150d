//! One damped step of one degree of freedom with given features, one exact
//! (first-order-hold) step, and one oscillator step.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use cyclic_dynamics::{
    DampedSystem, DofState, ExactStep, Integrator, PhaseOscillator, TransformationSystem,
    forcing_unchecked,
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

fn exact_step(c: &mut Criterion) {
    let tau = 1.9 / TAU;
    let damped = ExactStep::damped(10.0, 2.5, tau, 0.01).expect("valid parameters");
    let undamped = ExactStep::undamped(tau, 0.01).expect("valid parameters");
    let mut group = c.benchmark_group("exact_step");
    for (name, step) in [("damped", damped), ("undamped", undamped)] {
        group.bench_function(BenchmarkId::new("advance", name), |b| {
            let mut state = DofState::new(0.1, 0.0);
            b.iter(|| {
                black_box(&step).advance(&mut state, black_box(0.0), 0.0, 0.5, 0.6);
                black_box(state)
            });
        });
    }
    // Recomputing the matrices (a tau change): the cost of `update`.
    group.bench_function("update", |b| {
        let mut step = damped;
        let mut k = 0_u32;
        b.iter(|| {
            k = k.wrapping_add(1);
            let tau = black_box(tau) * (1.0 + f64::from(k % 2) * 1e-3);
            black_box(step.update(tau, 0.01))
        });
    });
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

criterion_group!(benches, damped_step, exact_step, oscillator_step);
criterion_main!(benches);
