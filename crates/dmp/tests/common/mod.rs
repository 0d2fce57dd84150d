//! Shared fixtures and measurements of the facade's integration tests.
#![allow(dead_code)] // every test binary uses a different subset

use std::path::PathBuf;

use cyclic_dmp::signal::{CsvOptions, Trajectory};
use cyclic_dmp::{Learner, LearnerConfig, Model};

/// The workspace's `fixtures/` folder.
pub(crate) fn fixtures() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures")
}

/// Every `demo_NN.csv` of a fixture folder (relative to `fixtures/`), in name order.
pub(crate) fn demos(folder: &str) -> Vec<Trajectory> {
    let dir = fixtures().join(folder);
    let mut paths: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.expect("readable fixture folder").path())
        .filter(|p| {
            let name = p.file_name().expect("a file name").to_string_lossy();
            name.starts_with("demo_") && name.ends_with(".csv")
        })
        .collect();
    paths.sort();
    assert!(!paths.is_empty(), "no demos in {}", dir.display());
    paths
        .iter()
        .map(|p| Trajectory::from_csv_path(p, &CsvOptions::default()).expect("a valid fixture CSV"))
        .collect()
}

/// Learns with the default configuration.
pub(crate) fn learn(demos: &[Trajectory]) -> Model {
    learn_with(demos, LearnerConfig::default())
}

/// Learns with `cfg`.
pub(crate) fn learn_with(demos: &[Trajectory], cfg: LearnerConfig) -> Model {
    Learner::new(cfg)
        .expect("valid configuration")
        .fit(demos)
        .expect("the demonstrations learn")
}

/// Interior local maxima of `y` sampled every `dt` from 0, located to
/// sub-sample precision by a parabola through the three samples around each.
/// Returns `(time, value)` pairs.
pub(crate) fn maxima(y: &[f64], dt: f64) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    for j in 1..y.len().saturating_sub(1) {
        if let Some(peak) = parabolic_peak(y[j - 1], y[j], y[j + 1]) {
            out.push(((j as f64 + peak.0) * dt, peak.1));
        }
    }
    out
}

/// Interior local minima, as [`maxima`].
pub(crate) fn minima(y: &[f64], dt: f64) -> Vec<(f64, f64)> {
    let negated: Vec<f64> = y.iter().map(|v| -v).collect();
    maxima(&negated, dt)
        .into_iter()
        .map(|(t, v)| (t, -v))
        .collect()
}

/// If `b` is a local maximum of `a, b, c` (`a < b >= c`), the offset of the
/// parabola's vertex from `b` (in samples, within `[-0.5, 0.5]`) and its value.
pub(crate) fn parabolic_peak(a: f64, b: f64, c: f64) -> Option<(f64, f64)> {
    if !(b > a && b >= c) {
        return None;
    }
    let curvature = a - 2.0 * b + c;
    if curvature >= 0.0 {
        return Some((0.0, b));
    }
    let offset = 0.5 * (a - c) / curvature;
    Some((offset, b - 0.25 * (a - c) * offset))
}

/// Largest absolute value of `a - b`, element by element.
pub(crate) fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// Largest absolute value.
pub(crate) fn max_abs(a: &[f64]) -> f64 {
    a.iter().map(|x| x.abs()).fold(0.0, f64::max)
}

/// 64 cases; failures are saved to `proptest-regressions/<name>.txt` in the
/// crate (commit that file) and replayed first on every run.
pub(crate) fn proptest_config(name: &'static str) -> proptest::test_runner::Config {
    let path: &'static str = Box::leak(format!("proptest-regressions/{name}.txt").into_boxed_str());
    proptest::test_runner::Config {
        cases: 64,
        failure_persistence: Some(Box::new(
            proptest::test_runner::FileFailurePersistence::Direct(path),
        )),
        ..proptest::test_runner::Config::default()
    }
}
