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
