//! Golden traces: analysis summaries, learned weights and decimated
//! reproductions of every fixture, as insta snapshots.
//!
//! Values are rounded to 6 significant digits, so a snapshot is a tolerance
//! check, not a bit-for-bit one (determinism has its own tests).
//! `cargo xtask regenerate-goldens` rewrites the snapshots after an intended
//! change; review the diff before committing.

#![allow(clippy::unwrap_used)] // test helpers outside #[test] functions

use std::path::{Path, PathBuf};

use serde::Serialize;

use cyclic_dmp::phase::PhaseConfig;
use cyclic_dmp::signal::{AnalysisConfig, CsvOptions, Trajectory};
use cyclic_dmp::{Learner, LearnerConfig, ReproductionSpec, analyze_set};

/// Rounds to 6 significant digits (and maps -0 to 0) for stable snapshots.
fn r6(x: f64) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return if x.is_finite() { 0.0 } else { x };
    }
    let digits = 5 - x.abs().log10().floor() as i32;
    let scale = 10f64.powi(digits);
    let r = (x * scale).round() / scale;
    if r == 0.0 { 0.0 } else { r }
}

fn r6v(v: &[f64]) -> Vec<f64> {
    v.iter().copied().map(r6).collect()
}

fn fixtures() -> PathBuf {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures");
    path.canonicalize().unwrap_or(path)
}

/// A path relative to the fixtures folder, with `/` separators.
fn label(path: &Path) -> String {
    let rel = path.strip_prefix(fixtures()).unwrap_or(path);
    rel.components()
        .map(|c| c.as_os_str().to_string_lossy())
        .collect::<Vec<_>>()
        .join("/")
}

#[derive(Serialize)]
struct CoordinateSummary {
    name: String,
    rough_period: f64,
    smoothing_window: usize,
    peaks: usize,
    valleys: usize,
    first_peak: Option<f64>,
    last_peak: Option<f64>,
    periods: Vec<f64>,
    amplitude: f64,
    trend_slope: Option<f64>,
    stretches: Vec<[f64; 2]>,
}

#[derive(Serialize)]
struct AnalyzeSummary {
    samples: usize,
    duration: f64,
    reference: String,
    coordinates: Vec<CoordinateSummary>,
    phase_repairs: usize,
    circularity: f64,
}

#[test]
fn analyze() {
    let mut settings = insta::Settings::clone_current();
    settings.set_prepend_module_to_snapshot(false);
    settings.bind(|| {
        insta::glob!("../../../../fixtures", "{synthetic/*/demo_*.csv,painting/demo_*.csv,real/*/walk_*.csv,real/*/mocap_markers.csv}", |path| {
            let demo = Trajectory::from_csv_path(path, &CsvOptions::default()).unwrap();
            // insta appends the fixture's path to the name.
            let name = "analyze";
            let set = match analyze_set(std::slice::from_ref(&demo), &AnalysisConfig::default(), &PhaseConfig::default(), None) {
                Ok(set) => set,
                Err(e) => {
                    insta::assert_yaml_snapshot!(name, format!("error: {e}").replace(&label_root(), ""));
                    return;
                }
            };
            let d = &set.demos[0];
            let summary = AnalyzeSummary {
                samples: demo.len(),
                duration: r6(demo.duration()),
                reference: set.names[set.reference].clone(),
                coordinates: set
                    .names
                    .iter()
                    .zip(&d.coordinates)
                    .map(|(name, a)| CoordinateSummary {
                        name: name.clone(),
                        rough_period: r6(a.rough_period),
                        smoothing_window: a.smoothing.window_samples,
                        peaks: a.peaks.len(),
                        valleys: a.valleys.len(),
                        first_peak: a.peaks.first().map(|e| r6(e.t)),
                        last_peak: a.peaks.last().map(|e| r6(e.t)),
                        periods: r6v(&a.peak_periods()),
                        amplitude: r6(a.mean_amplitude()),
                        trend_slope: a.peak_line().ok().map(|l| r6(l.slope)),
                        stretches: a.stretches.iter().map(|s| [r6(s.t_start), r6(s.t_end)]).collect(),
                    })
                    .collect(),
                phase_repairs: d.phase.diagnostics.repairs,
                circularity: r6(d.phase.diagnostics.circularity),
            };
            insta::assert_yaml_snapshot!(name, summary);
        });
    });
}

#[derive(Serialize)]
struct DofSummary {
    name: String,
    goal: f64,
    amplitude: f64,
    r_squared: f64,
    weights: Vec<f64>,
}

#[derive(Serialize)]
struct LearnSummary {
    demos: Vec<String>,
    reference: String,
    period_mean: f64,
    initial_phase: f64,
    valley_phase: f64,
    dofs: Vec<DofSummary>,
    /// Every 25th sample of the default reproduction: t, phase, then
    /// position, velocity, acceleration per DOF.
    trace: Vec<Vec<f64>>,
    /// The same for the switching scheme, and its events as
    /// `[t, phase, dof, y, v, a_after]`.
    switching_trace: Vec<Vec<f64>>,
    switching_events: Vec<String>,
}

/// The demonstration sets learned: every synthetic case whose demos have at
/// least two reference cycles, and the painting set.
#[test]
fn learn_and_reproduce() {
    let mut settings = insta::Settings::clone_current();
    settings.set_prepend_module_to_snapshot(false);
    settings.bind(|| {
        insta::glob!(
            "../../../../fixtures",
            "{synthetic/*/case.json,painting/ground_truth.json}",
            |path| {
                let dir = path.parent().unwrap();
                let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
                    .unwrap()
                    .map(|e| e.unwrap().path())
                    .filter(|p| {
                        let name = p.file_name().unwrap().to_string_lossy().into_owned();
                        name.starts_with("demo_") && name.ends_with(".csv")
                    })
                    .collect();
                files.sort();
                let demos: Vec<Trajectory> = files
                    .iter()
                    .map(|f| Trajectory::from_csv_path(f, &CsvOptions::default()).unwrap())
                    .collect();
                let name = "learn";
                let model = match Learner::new(LearnerConfig::default()).unwrap().fit(&demos) {
                    Ok(m) => m,
                    Err(e) => {
                        insta::assert_yaml_snapshot!(
                            name,
                            format!("error: {e}").replace(&label_root(), "")
                        );
                        return;
                    }
                };
                let out = model.reproduce(&ReproductionSpec::default()).unwrap();
                let switching = model
                    .reproduce(&ReproductionSpec {
                        scheme: cyclic_dmp::Scheme::Switching,
                        ..Default::default()
                    })
                    .unwrap();
                let trace = decimate(&out);
                let switching_trace = decimate(&switching);
                let switching_events = switching
                    .events
                    .iter()
                    .map(|e| {
                        format!(
                            "{:?} -> {:?}: t {} phase {} dof {} y {} v {} a {}",
                            e.from,
                            e.to,
                            r6(e.t),
                            r6(e.phase),
                            e.dof,
                            r6(e.y),
                            r6(e.v),
                            r6(e.a_after)
                        )
                    })
                    .collect();
                let summary = LearnSummary {
                    demos: files.iter().map(|f| label(f)).collect(),
                    reference: model.reference().to_owned(),
                    period_mean: r6(model.period().mean),
                    initial_phase: r6(model.initial_phase()),
                    valley_phase: r6(model.valley_phase()),
                    dofs: model
                        .dofs()
                        .iter()
                        .map(|d| DofSummary {
                            name: d.name.clone(),
                            goal: r6(d.goal),
                            amplitude: r6(d.amplitude),
                            r_squared: r6(d.fit.r_squared),
                            weights: r6v(&d.weights),
                        })
                        .collect(),
                    trace,
                    switching_trace,
                    switching_events,
                };
                insta::assert_yaml_snapshot!(name, summary);
            }
        );
    });
}

/// The absolute fixtures path, as it appears in error messages.
fn label_root() -> String {
    format!("{}/", fixtures().display())
}

/// Every 25th sample: t, phase, then position, velocity, acceleration per DOF.
fn decimate(out: &cyclic_dmp::Reproduction) -> Vec<Vec<f64>> {
    (0..out.t.len())
        .step_by(25)
        .map(|j| {
            let mut row = vec![r6(out.t[j]), r6(out.phase[j])];
            for d in 0..out.names.len() {
                row.extend([
                    r6(out.position[d][j]),
                    r6(out.velocity[d][j]),
                    r6(out.acceleration[d][j]),
                ]);
            }
            row
        })
        .collect()
}
