//! Inputs shared by the benchmarks.
#![allow(dead_code)] // each bench uses a subset

use cyclic_dmp::signal::{CsvOptions, Trajectory};
use cyclic_dmp::{Learner, LearnerConfig, Model};

/// The 7 painting demonstrations (`t,x,y,z`).
pub(crate) fn painting() -> Vec<Trajectory> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/painting");
    (1..=7)
        .map(|k| {
            Trajectory::from_csv_path(dir.join(format!("demo_{k:02}.csv")), &CsvOptions::default())
        })
        .collect::<Result<_, _>>()
        .expect("painting fixtures")
}

/// A model learned with the default configuration.
pub(crate) fn learn(demos: &[Trajectory]) -> Model {
    Learner::new(LearnerConfig::default())
        .and_then(|l| l.fit(demos))
        .expect("learn")
}

/// Seven coordinates from the painting columns `x, y, z`: the three and four
/// combinations (`y + x`, `y - z`, `2 y`, `x + z`).
pub(crate) fn seven_columns(d: &Trajectory) -> Trajectory {
    let col = |name: &str| d.column_by_name(name).expect("painting column");
    let (x, y, z) = (col("x"), col("y"), col("z"));
    let combine = |f: fn(f64, f64, f64) -> f64| -> Vec<f64> {
        x.iter()
            .zip(y)
            .zip(z)
            .map(|((&x, &y), &z)| f(x, y, z))
            .collect()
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
