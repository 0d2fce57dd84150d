//! Reproduction accuracy against analytic cases and the paper's E1
//! experiment (instantaneous vs constant-frequency phase).

use std::path::{Path, PathBuf};

use cyclic_dmp::metrics::{Aligned, rmse_neutral_phase};
use cyclic_dmp::phase::PhaseMethod;
use cyclic_dmp::signal::{CsvOptions, Trajectory};
use cyclic_dmp::{Learner, LearnerConfig, Model, Reproduction, ReproductionSpec, SetAnalysis};

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures")
}

fn demos(dir: &str) -> Vec<Trajectory> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(fixtures().join(dir))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.file_name().unwrap().to_string_lossy().starts_with("demo_"))
        .collect();
    files.sort();
    files.iter().map(|f| Trajectory::from_csv_path(f, &CsvOptions::default()).unwrap()).collect()
}

fn learn(demos: &[Trajectory], method: PhaseMethod, map: bool) -> (Model, SetAnalysis) {
    let mut cfg = LearnerConfig::default();
    cfg.phase.method = method;
    cfg.phase.protophase_map = map;
    let learner = Learner::new(cfg).unwrap();
    let set = learner.analyze(demos).unwrap();
    (learner.fit_analyzed(&set).unwrap(), set)
}

/// RMSE of coordinate `d` against the demos' mean, aligned by neutral phase
/// (the reproduction's own reference peaks vs each demo's).
fn neutral_rmse(model: &Model, set: &SetAnalysis, out: &Reproduction, d: usize) -> f64 {
    let learner = Learner::new(model.config().clone()).unwrap();
    let r = set.reference;
    let repro = Trajectory::from_slices("repro", &out.t, &[("y", &out.position[r])]).unwrap();
    let repro_set = learner.analyze(&[repro]).unwrap();
    let repro_peaks: Vec<f64> = repro_set.reference_of(0).peaks.iter().map(|e| e.t).collect();
    let demo_peaks: Vec<Vec<f64>> = (0..set.demos.len())
        .map(|m| set.reference_of(m).peaks.iter().map(|e| e.t).collect())
        .collect();
    let aligned: Vec<Aligned<'_>> = set
        .demos
        .iter()
        .zip(&demo_peaks)
        .map(|(demo, peaks)| Aligned { t: &demo.t, y: &demo.coordinates[d].position, peaks })
        .collect();
    rmse_neutral_phase(Aligned { t: &out.t, y: &out.position[d], peaks: &repro_peaks }, &aligned)
}

#[test]
fn report() {
    for case in ["synthetic/cosine", "synthetic/harmonics", "synthetic/drifting", "painting"] {
        let demos = demos(case);
        for (method, map) in [(PhaseMethod::Instantaneous, true), (PhaseMethod::Instantaneous, false), (PhaseMethod::Constant, false), (PhaseMethod::Peaks, false)] {
            let (model, set) = learn(&demos, method, map);
            let out = model.reproduce(&ReproductionSpec::default()).unwrap();
            let r = set.reference;
            let e = neutral_rmse(&model, &set, &out, r);
            println!("{case:22} {method:?} map={map}: rmse {e:.3e} = {:.4} % of A {:.4}", 100.0 * e / model.dofs()[r].amplitude, model.dofs()[r].amplitude);
        }
    }
}

#[test]
fn probe() {
    for case in ["synthetic/noisy", "synthetic/cosine"] {
        let demos = demos(case);
        let learner = Learner::new(LearnerConfig::default()).unwrap();
        match learner.analyze(&demos) {
            Err(e) => println!("{case}: analyze error {e}"),
            Ok(set) => {
                for (m, d) in set.demos.iter().enumerate() {
                    let r = set.reference_of(m);
                    println!("{case} demo {m}: peaks {:?} onset {} initial phase {:.3}", r.peaks.iter().map(|e| (e.t * 100.0).round() / 100.0).collect::<Vec<_>>(), d.phase.diagnostics.onset, d.phase.phase[0]);
                }
                match learner.fit_analyzed(&set) {
                    Err(e) => println!("fit error {e}"),
                    Ok(model) => {
                        let out = model.reproduce(&ReproductionSpec::default()).unwrap();
                        let dof = &model.dofs()[0];
                        let n = out.t.len();
                        let mut worst: f64 = 0.0;
                        let mut sum = 0.0; let mut cnt = 0;
                        for j in 0..n {
                            if out.t[j] < 2.0 * out.period { continue; }
                            let e = out.position[0][j] - (dof.goal + dof.amplitude * out.phase[j].cos());
                            worst = worst.max(e.abs()); sum += e * e; cnt += 1;
                        }
                        println!("{case}: initial phase {:.3}, goal {:.5} amp {:.5}; vs analytic after 2 periods: rms {:.3e} max {:.3e}", model.initial_phase(), dof.goal, dof.amplitude, (sum / cnt as f64).sqrt(), worst);
                    }
                }
            }
        }
    }
}

#[test]
fn probe_smoothing() {
    let demos = demos("synthetic/cosine");
    for (order, integ) in [(3usize, 0), (3, 1), (3, 2)] {
        for frac in [0.2] {
            let mut cfg = LearnerConfig::default();
            cfg.analysis.smoothing_order = order;
            cfg.analysis.smoothing_fraction = frac;
            let learner = Learner::new(cfg).unwrap();
            let model = learner.fit(&demos).unwrap();
            let spec = match integ { 0 => ReproductionSpec::default(), 1 => ReproductionSpec { integrator: cyclic_dmp::dynamics::Integrator::Rk4, ..Default::default() }, _ => ReproductionSpec { dt: Some(0.001), ..Default::default() } };
            let out = model.reproduce(&spec).unwrap();
            let dof = &model.dofs()[0];
            let (mut sum, mut cnt, mut worst) = (0.0, 0, 0.0f64);
            for j in 0..out.t.len() {
                if out.t[j] < 2.0 * out.period { continue; }
                let e = out.position[0][j] - (0.5 + 0.15 * out.phase[j].cos());
                worst = worst.max(e.abs()); sum += e * e; cnt += 1;
            }
            println!("order {order} integ {integ} frac {frac}: amp {:.6} rms {:.3e} max {:.3e}", dof.amplitude, (sum / cnt as f64).sqrt(), worst);
        }
    }
}
