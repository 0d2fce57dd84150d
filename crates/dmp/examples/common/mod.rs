//! What the examples share.

use cyclic_dmp::signal::{CsvOptions, Result, Trajectory};

/// The bundled painting set: 7 demonstrations of `x`, `y`, `z`.
pub(crate) fn painting() -> Result<Vec<Trajectory>> {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/painting");
    (1..=7)
        .map(|k| {
            Trajectory::from_csv_path(format!("{dir}/demo_{k:02}.csv"), &CsvOptions::default())
        })
        .collect()
}
