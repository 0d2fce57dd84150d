//! `analyze/painting`: analysis of the 7 painting demonstrations, 3
//! coordinates each, one after another (`painting_parallel`: the same through
//! `Analyzer::analyze_all` on every core; `painting_shared_period`: with the
//! reference's rough period shared, as learning does; `painting_into` and
//! `painting_parallel_into`: the first two into analyses reused from call
//! to call, `Analyzer::analyze_into` and `Analyzer::analyze_all_into`).

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, criterion_group};
use cyclic_signal::{Analysis, AnalysisConfig, Analyzer, Series};

/// `(t, [x, y, z])` of every painting demonstration.
fn load() -> Vec<(Vec<f64>, [Vec<f64>; 3])> {
    (1..=7)
        .map(|d| {
            let path = format!(
                "{}/../../fixtures/painting/demo_0{d}.csv",
                env!("CARGO_MANIFEST_DIR")
            );
            let mut rdr = csv::Reader::from_path(path).expect("painting fixture");
            let mut t = Vec::new();
            let mut xyz = [Vec::new(), Vec::new(), Vec::new()];
            for rec in rdr.records() {
                let rec = rec.expect("csv record");
                let v: Vec<f64> = rec.iter().map(|f| f.parse().expect("number")).collect();
                t.push(v[0]);
                for (c, col) in xyz.iter_mut().enumerate() {
                    col.push(v[c + 1]);
                }
            }
            (t, xyz)
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let demos = load();
    let an = Analyzer::new(AnalysisConfig::default()).expect("default config");
    let mut group = c.benchmark_group("analyze");
    group.bench_function(BenchmarkId::from_parameter("painting"), |b| {
        b.iter(|| {
            for (t, xyz) in &demos {
                for x in xyz {
                    black_box(an.analyze(black_box(t), black_box(x)).expect("analysis"));
                }
            }
        });
    });
    // The same 21 analyses through `Analyzer::analyze_all`, on every core.
    let series: Vec<Series<'_>> = demos
        .iter()
        .flat_map(|(t, xyz)| xyz.iter().map(move |x| Series { t, x }))
        .collect();
    group.bench_function(BenchmarkId::from_parameter("painting_parallel"), |b| {
        b.iter(|| {
            for a in an.analyze_all(black_box(&series)) {
                black_box(a.expect("analysis"));
            }
        });
    });
    // The same two into reused analyses (no fresh memory for the signals).
    let mut reused: Vec<Analysis> = vec![Analysis::default(); series.len()];
    group.bench_function(BenchmarkId::from_parameter("painting_into"), |b| {
        b.iter(|| {
            for (s, out) in series.iter().zip(reused.iter_mut()) {
                an.analyze_into(black_box(s.t), black_box(s.x), out)
                    .expect("analysis");
                black_box(&*out);
            }
        });
    });
    group.bench_function(BenchmarkId::from_parameter("painting_parallel_into"), |b| {
        b.iter(|| {
            for r in an.analyze_all_into(black_box(&series), &mut reused) {
                r.expect("analysis");
            }
            black_box(&reused);
        });
    });
    group.bench_function(BenchmarkId::from_parameter("painting_shared_period"), |b| {
        b.iter(|| {
            for (t, [x, y, z]) in &demos {
                let reference = an.analyze(black_box(t), black_box(y)).expect("analysis");
                for other in [x, z] {
                    black_box(
                        an.analyze_with_period(t, other, reference.rough_period)
                            .expect("analysis"),
                    );
                }
                black_box(reference);
            }
        });
    });
    group.finish();
}

/// The 21 painting analyses one after another (a named frame for
/// instruction counts).
#[inline(never)]
fn count_analyses(an: &Analyzer, demos: &[(Vec<f64>, [Vec<f64>; 3])]) {
    for (t, xyz) in demos {
        for x in xyz {
            black_box(an.analyze(black_box(t), black_box(x)).expect("analysis"));
        }
    }
}

criterion_group!(benches, bench);

/// `ANALYZE_COUNT=N` runs `N` passes of the 21 analyses without criterion,
/// for `valgrind --tool=callgrind --toggle-collect='*count_analyses*'`: the
/// cost of one pass is the difference between `N = 2` and `N = 1` (the
/// first pass also makes the FFT plans and per-thread buffers).
fn main() {
    if let Ok(reps) = std::env::var("ANALYZE_COUNT") {
        let reps: usize = reps.parse().expect("ANALYZE_COUNT is a number of passes");
        let demos = load();
        let an = Analyzer::new(AnalysisConfig::default()).expect("default config");
        for _ in 0..reps {
            count_analyses(&an, &demos);
        }
        return;
    }
    benches();
    Criterion::default().configure_from_args().final_summary();
}
