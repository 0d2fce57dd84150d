//! Real-time stepping benchmarks: one `Runner::step` for models of 1, 3 and
//! 7 DOFs (50 kernels each), and a 10^4-step batch reproduction of 3 DOFs.

mod common;

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};

use cyclic_dmp::ReproductionSpec;
use cyclic_dmp::signal::Trajectory;

use common::{learn, painting};

fn column<'a>(d: &'a Trajectory, name: &str) -> &'a [f64] {
    d.column_by_name(name).expect("painting column")
}

/// Seven coordinates from the painting columns: x, y, z and combinations.
fn seven(d: &Trajectory) -> Trajectory {
    let (x, y, z) = (column(d, "x"), column(d, "y"), column(d, "z"));
    let combine = |f: fn(f64, f64, f64) -> f64| -> Vec<f64> {
        (0..x.len()).map(|j| f(x[j], y[j], z[j])).collect()
    };
    let extra = [
        combine(|x, y, _| y + x),
        combine(|_, y, z| y - z),
        combine(|_, y, _| 2.0 * y),
        combine(|x, _, z| x + z),
    ];
    let columns: [(&str, &[f64]); 7] = [
        ("x", x),
        ("y", y),
        ("z", z),
        ("y_plus_x", &extra[0]),
        ("y_minus_z", &extra[1]),
        ("two_y", &extra[2]),
        ("x_plus_z", &extra[3]),
    ];
    Trajectory::from_slices(d.source(), d.t(), &columns).expect("seven columns")
}

fn step(c: &mut Criterion) {
    let demos = painting();
    let one: Vec<Trajectory> = demos.iter().map(|d| d.select(&["y"]).expect("y")).collect();
    let seven: Vec<Trajectory> = demos.iter().map(seven).collect();
    let mut group = c.benchmark_group("step");
    for (name, set) in [("1dof", &one), ("3dof", &demos), ("7dof", &seven)] {
        let model = learn(set);
        let dt = model.dt();
        let mut runner = model.runner(&ReproductionSpec::default()).expect("runner");
        group.bench_function(BenchmarkId::from_parameter(name), |b| {
            b.iter(|| {
                let s = runner.step(black_box(dt)).expect("step");
                black_box(s.position[0]);
            });
        });
    }
    group.finish();

    let model = learn(&demos);
    let spec = ReproductionSpec {
        duration: Some(1e4 * model.dt()),
        ..Default::default()
    };
    c.bench_with_input(
        BenchmarkId::new("reproduce", "10k_3dof"),
        &spec,
        |b, spec| {
            b.iter(|| model.reproduce(black_box(spec)).expect("reproduce"));
        },
    );
}

criterion_group!(benches, step);
criterion_main!(benches);
