//! Learning benchmarks: `Learner::fit` on the 7 painting demonstrations (3
//! DOFs, 50 kernels, everything included: analysis, phase, targets, start-up
//! and damped systems, regression), its scaling with the number of samples
//! and DOFs, and learning several skills at once on 1 and 2 threads; and
//! `analyze_set/painting`, the set's analysis alone as `cyclic analyze` and
//! `Learner::fit` make it (`Learner::analyze`: one rough period per
//! demonstration, the 21 coordinate analyses, the phases and the phase
//! map, on every core).

mod common;

use std::hint::black_box;
use std::time::Duration;

use criterion::{BenchmarkId, Criterion, criterion_group};

use cyclic_dmp::signal::Trajectory;
use cyclic_dmp::{Learner, LearnerConfig};

fn learner() -> Learner {
    Learner::new(LearnerConfig::default()).expect("default config")
}

fn fit(c: &mut Criterion) {
    let demos = common::painting();
    let learner = learner();
    c.bench_with_input(BenchmarkId::new("fit", "painting"), &demos, |b, demos| {
        b.iter(|| learner.fit(black_box(demos)).expect("fit"));
    });
}

fn analyze_set(c: &mut Criterion) {
    let demos = common::painting();
    let learner = learner();
    c.bench_with_input(
        BenchmarkId::new("analyze_set", "painting"),
        &demos,
        |b, demos| {
            b.iter(|| learner.analyze(black_box(demos)).expect("analysis"));
        },
    );
}

fn fit_scaling(c: &mut Criterion) {
    let demos = common::painting();
    let learner = learner();
    let mut group = c.benchmark_group("fit_scaling");
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(3));
    for repeat in [1usize, 10, 100] {
        let set: Vec<Trajectory> = (0..repeat).flat_map(|_| demos.iter().cloned()).collect();
        group.bench_with_input(
            BenchmarkId::new("samples", format!("{repeat}x")),
            &set,
            |b, set| b.iter(|| learner.fit(black_box(set)).expect("fit")),
        );
    }
    let one: Vec<Trajectory> = demos.iter().map(|d| d.select(&["y"]).expect("y")).collect();
    let seven: Vec<Trajectory> = demos.iter().map(common::seven_columns).collect();
    for (dofs, set) in [(1usize, &one), (3, &demos), (7, &seven)] {
        group.bench_with_input(BenchmarkId::new("dofs", dofs), set, |b, set| {
            b.iter(|| learner.fit(black_box(set)).expect("fit"));
        });
    }
    group.finish();
}

fn fit_many(c: &mut Criterion) {
    let demos = common::painting();
    let learner = learner();
    // Eight skills: the painting set rotated, so every skill differs.
    let sets: Vec<Vec<Trajectory>> = (0..8)
        .map(|k| {
            (0..demos.len())
                .map(|i| demos[(i + k) % demos.len()].clone())
                .collect()
        })
        .collect();
    let mut group = c.benchmark_group("fit_many");
    for threads in [1usize, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("thread pool");
        group.bench_with_input(
            BenchmarkId::new("8_skills", format!("{threads}_threads")),
            &sets,
            |b, sets| {
                b.iter(|| {
                    pool.install(|| {
                        for model in learner.fit_many(black_box(sets)) {
                            black_box(model.expect("fit"));
                        }
                    });
                });
            },
        );
    }
    group.finish();
}

/// One analysis of the painting set.
fn count_analysis(learner: &Learner, demos: &[Trajectory]) {
    black_box(learner.analyze(black_box(demos)).expect("analysis"));
}

/// One painting fit.
fn count_fit(learner: &Learner, demos: &[Trajectory]) {
    black_box(learner.fit(black_box(demos)).expect("fit"));
}

criterion_group!(benches, fit, analyze_set, fit_scaling, fit_many);

/// `FIT_COUNT=N` runs `N` painting fits without criterion, for
/// `valgrind --tool=callgrind` of the whole program (the fit runs on a pool
/// thread): the cost of one fit is the difference between `N = 3` and
/// `N = 1`, halved (the first fit also builds the thread pool, FFT plans
/// and per-thread buffers). Run with `RAYON_NUM_THREADS=1` for one thread's
/// count. `ANALYZE_SET_COUNT=N` does the same for `Learner::analyze` alone.
fn main() {
    if let Ok(reps) = std::env::var("ANALYZE_SET_COUNT") {
        let reps: usize = reps
            .parse()
            .expect("ANALYZE_SET_COUNT is a number of analyses");
        let demos = common::painting();
        let learner = learner();
        for _ in 0..reps {
            count_analysis(&learner, &demos);
        }
        return;
    }
    if let Ok(reps) = std::env::var("FIT_COUNT") {
        let reps: usize = reps.parse().expect("FIT_COUNT is a number of fits");
        let demos = common::painting();
        let learner = learner();
        for _ in 0..reps {
            count_fit(&learner, &demos);
        }
        return;
    }
    benches();
    Criterion::default().configure_from_args().final_summary();
}
