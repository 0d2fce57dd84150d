//! Real-time stepping benchmarks: one `Runner::step` for models of 1, 3 and
//! 7 DOFs (50 kernels each) with the switching scheme in steady state (every
//! DOF handed over to the damped system, no ending), the damped scheme for
//! comparison, and a 10^4-step batch reproduction of 3 DOFs with each scheme
//! (and with the switching scheme into one reused output).

mod common;

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, criterion_group};

use cyclic_dmp::dynamics::Integrator;
use cyclic_dmp::signal::Trajectory;
use cyclic_dmp::supervisor::ActiveSystem;
use cyclic_dmp::{Model, Reproduction, ReproductionSpec, Runner, Scheme};

use common::{learn, painting};

/// A spec for `scheme` with semi-implicit Euler and no end (`duration` unset).
fn spec(scheme: Scheme) -> ReproductionSpec {
    ReproductionSpec {
        integrator: Integrator::SemiImplicitEuler,
        scheme,
        ..Default::default()
    }
}

/// A runner stepped for three periods: with the switching scheme every DOF
/// has handed over to the damped system by then.
fn steady_runner(model: &Model, scheme: Scheme) -> Runner {
    let mut runner = model.runner(&spec(scheme)).expect("runner");
    let dt = model.dt();
    let warm_up = (3.0 * model.period().mean / dt).ceil() as usize;
    for _ in 0..warm_up {
        runner.step(dt).expect("warm-up step");
    }
    if let Some(active) = runner.active() {
        assert!(
            active.iter().all(|&a| a == ActiveSystem::Damped),
            "not in steady state: {active:?}"
        );
    }
    runner
}

fn bench_step(c: &mut Criterion, group: &str, model: &Model, name: &str, scheme: Scheme) {
    let dt = model.dt();
    let mut runner = steady_runner(model, scheme);
    c.benchmark_group(group)
        .bench_function(BenchmarkId::from_parameter(name), |b| {
            b.iter(|| {
                let s = runner.step(black_box(dt)).expect("step");
                black_box(s.position[0]);
            });
        });
}

fn step(c: &mut Criterion) {
    let demos = painting();
    let one: Vec<Trajectory> = demos.iter().map(|d| d.select(&["y"]).expect("y")).collect();
    let seven: Vec<Trajectory> = demos.iter().map(common::seven_columns).collect();
    let three = learn(&demos);
    for (name, set) in [("1dof", &one), ("3dof", &demos), ("7dof", &seven)] {
        let model = if name == "3dof" {
            three.clone()
        } else {
            learn(set)
        };
        bench_step(c, "step", &model, name, Scheme::Switching);
    }
    bench_step(c, "step_damped", &three, "3dof", Scheme::Damped);

    for (group, scheme) in [
        ("reproduce", Scheme::Switching),
        ("reproduce_damped", Scheme::Damped),
    ] {
        let spec = ReproductionSpec {
            duration: Some(1e4 * three.dt()),
            ..spec(scheme)
        };
        c.bench_with_input(BenchmarkId::new(group, "10k_3dof"), &spec, |b, spec| {
            b.iter(|| three.reproduce(black_box(spec)).expect("reproduce"));
        });
    }
    // The same into one reused output: its columns' memory is not
    // allocated or faulted in again.
    let spec = ReproductionSpec {
        duration: Some(1e4 * three.dt()),
        ..spec(Scheme::Switching)
    };
    let mut out = Reproduction::default();
    c.bench_with_input(
        BenchmarkId::new("reproduce_into", "10k_3dof"),
        &spec,
        |b, spec| {
            b.iter(|| {
                three
                    .reproduce_into(black_box(spec), &mut out)
                    .expect("reproduce");
                black_box(out.position[0][0])
            });
        },
    );
}

/// Steps `runner` 1000 times (a named frame for instruction counts).
#[inline(never)]
fn count_steps(runner: &mut Runner, dt: f64) {
    for _ in 0..1000 {
        black_box(runner.step(black_box(dt)).expect("step").position[0]);
    }
}

/// One batch reproduction (a named frame for instruction counts).
#[inline(never)]
fn count_reproduce(model: &Model, spec: &ReproductionSpec) {
    black_box(model.reproduce(black_box(spec)).expect("reproduce"));
}

/// `STEP_COUNT=CASE` runs one case once, without criterion, for
/// `valgrind --tool=callgrind`: the inclusive cost of `count_steps` is 1000
/// steps, that of `count_reproduce` one reproduction. Cases: `1dof`,
/// `3dof`, `7dof`, `damped_3dof`, `reproduce`, `reproduce_damped`.
fn count(case: &str) {
    let demos = painting();
    let model = match case {
        "1dof" => learn(
            &demos
                .iter()
                .map(|d| d.select(&["y"]).expect("y"))
                .collect::<Vec<_>>(),
        ),
        "7dof" => learn(&demos.iter().map(common::seven_columns).collect::<Vec<_>>()),
        _ => learn(&demos),
    };
    let scheme = if case.contains("damped") {
        Scheme::Damped
    } else {
        Scheme::Switching
    };
    if case.starts_with("reproduce") {
        let spec = ReproductionSpec {
            duration: Some(1e4 * model.dt()),
            ..spec(scheme)
        };
        count_reproduce(&model, &spec);
    } else {
        let mut runner = steady_runner(&model, scheme);
        count_steps(&mut runner, model.dt());
    }
}

criterion_group!(benches, step);

fn main() {
    if let Ok(case) = std::env::var("STEP_COUNT") {
        count(&case);
        return;
    }
    benches();
    Criterion::default().configure_from_args().final_summary();
}
