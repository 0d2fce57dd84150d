//! One supervisor step of 3 DOFs with 50 von Mises and 50 Gaussian kernels,
//! in the start-up (Gaussian) and steady damped (von Mises) regimes.

use std::{f64::consts::TAU, hint::black_box};

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use cyclic_basis::{BasisConfig, GaussianConfig};
use cyclic_dynamics::{DofState, Integrator};
use cyclic_supervisor::{DampedPlan, DofPlan, Plan, Supervisor, SwitchingConfig, UndampedPlan};

fn plan(n: usize) -> Plan {
    let dof = |k: usize| DofPlan {
        startup: UndampedPlan {
            basis: GaussianConfig {
                n_kernels: n,
                width_factor: 1.0,
            },
            s_start: 0.0,
            s_end: 1.25 * TAU,
            weights: (0..n)
                .map(|i| 0.1 * (i as f64 * 0.2 + k as f64).sin())
                .collect(),
            goal: 0.0,
            amplitude: 0.1,
        },
        damped: DampedPlan {
            weights: (0..n).map(|i| (i as f64 * 0.3 + k as f64).sin()).collect(),
            goal: 0.1,
            goal_per_cycle: 0.01 * k as f64,
            amplitude: 0.1,
        },
        transitions: Vec::new(),
        final_position: 0.0,
    };
    Plan {
        alpha: 10.0,
        beta: 2.5,
        basis: BasisConfig {
            n_kernels: n,
            ..BasisConfig::default()
        },
        reference: 0,
        initial_phase: 0.0,
        handover_phase: std::f64::consts::PI,
        valley_phase: std::f64::consts::PI,
        dofs: (0..3).map(dof).collect(),
        switching: SwitchingConfig::default(),
    }
}

fn step(c: &mut Criterion) {
    let plan = plan(50);
    let start = [DofState::at_rest(0.1); 3];
    let mut group = c.benchmark_group("supervisor_step_3dof_50");
    for integrator in [Integrator::SemiImplicitEuler, Integrator::Rk4] {
        for (regime, warmup) in [("startup", 0_usize), ("damped", 2000)] {
            let mut sup = Supervisor::new(&plan, 1.9, &start, None)
                .expect("valid plan")
                .with_integrator(integrator);
            for _ in 0..warmup {
                sup.step(0.01).expect("valid dt");
            }
            let id = BenchmarkId::new(format!("{integrator:?}"), regime);
            group.bench_function(id, |b| {
                b.iter_batched_ref(
                    || sup.clone(),
                    |s| s.step(black_box(0.001)).expect("valid dt"),
                    criterion::BatchSize::SmallInput,
                );
            });
        }
    }
    group.finish();
}

criterion_group!(benches, step);
criterion_main!(benches);
