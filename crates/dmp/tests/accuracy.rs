//! Reproduction accuracy against analytic cases and the paper's E1
//! experiment (instantaneous vs constant-frequency phase).

#![allow(clippy::unwrap_used)] // test helpers outside #[test] functions

mod common;

use common::demos;

use cyclic_dmp::dynamics::Integrator;
use cyclic_dmp::evaluate::neutral_arm;
use cyclic_dmp::phase::PhaseMethod;
use cyclic_dmp::signal::Trajectory;
use cyclic_dmp::{Learner, LearnerConfig, Model, Reproduction, ReproductionSpec, SetAnalysis};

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
    neutral_arm(set, model, out, Some(&[d])).unwrap()[&set.names[d]].rmse
}

/// RMS of `y - (g + A cos(phase))` over the samples after `skip` periods:
/// the reproduction's error against the analytic cosine at its own phase.
fn cosine_error(out: &Reproduction, goal: f64, amplitude: f64, skip: f64) -> f64 {
    let (mut sum, mut n) = (0.0, 0usize);
    for j in 0..out.t.len() {
        if out.t[j] >= skip * out.period {
            let e = out.position[0][j] - (goal + amplitude * out.phase[j].cos());
            sum += e * e;
            n += 1;
        }
    }
    (sum / n as f64).sqrt()
}

/// The cosine fixture: y = 0.5 + 0.15 cos(2 pi t / 2 + p), four demos of
/// different lengths and start phases.
const GOAL: f64 = 0.5;
const AMPLITUDE: f64 = 0.15;

#[test]
fn pure_cosine_is_reproduced_within_a_thousandth_of_the_amplitude() {
    let all = demos("synthetic/cosine");
    for (label, set) in [("one demo", &all[..1]), ("four demos", &all[..])] {
        let (model, _) = learn(set, PhaseMethod::Instantaneous, true);
        let dof = &model.dofs()[0];
        assert!(
            (dof.goal - GOAL).abs() < 1e-4 * AMPLITUDE,
            "{label}: goal {}",
            dof.goal
        );
        assert!(
            (dof.amplitude - AMPLITUDE).abs() < 1e-3 * AMPLITUDE,
            "{label}: amplitude {}",
            dof.amplitude
        );
        assert!(
            (model.period().mean - 2.0).abs() < 2e-3,
            "{label}: period {}",
            model.period().mean
        );
        // RK4 at the demos' step, and semi-implicit Euler at a 1 ms step: the
        // learned forcing term is accurate; semi-implicit Euler at 10 ms adds
        // its own O(dt) error (about 0.4 % here), reported, not asserted.
        let rk4 = ReproductionSpec {
            integrator: Integrator::Rk4,
            ..Default::default()
        };
        let fine = ReproductionSpec {
            dt: Some(0.001),
            ..Default::default()
        };
        for (name, spec) in [("rk4, dt 10 ms", rk4), ("euler, dt 1 ms", fine)] {
            let out = model.reproduce(&spec).unwrap();
            let e = cosine_error(&out, GOAL, AMPLITUDE, 2.0);
            println!(
                "{label}, {name}: rms error {e:.3e} = {:.4} % of A",
                100.0 * e / AMPLITUDE
            );
            assert!(e < 1e-3 * AMPLITUDE, "{label}, {name}: rms {e:.3e}");
        }
        let coarse = model.reproduce(&ReproductionSpec::default()).unwrap();
        let e = cosine_error(&coarse, GOAL, AMPLITUDE, 2.0);
        println!(
            "{label}, euler, dt 10 ms: rms error {e:.3e} = {:.4} % of A",
            100.0 * e / AMPLITUDE
        );
        assert!(e < 1e-2 * AMPLITUDE, "{label}, euler 10 ms: rms {e:.3e}");
    }
}

#[test]
fn non_sinusoidal_wave_is_reproduced_within_a_percent() {
    let demos = demos("synthetic/harmonics");
    let (model, set) = learn(&demos, PhaseMethod::Instantaneous, true);
    let out = model.reproduce(&ReproductionSpec::default()).unwrap();
    let a = model.dofs()[0].amplitude;
    let e = neutral_rmse(&model, &set, &out, 0);
    println!("harmonics: rms error {e:.3e} = {:.4} % of A", 100.0 * e / a);
    assert!(e < 1e-2 * a, "rms {e:.3e}");
}

/// E1 of DESIGN.md: the instantaneous phase tracks demonstrations whose
/// period drifts better than one Fourier frequency per demonstration.
fn e1(case: &str) -> [(String, f64); 4] {
    let demos = demos(case);
    let arms = [
        ("instantaneous", PhaseMethod::Instantaneous, true),
        ("raw protophase", PhaseMethod::Instantaneous, false),
        ("constant", PhaseMethod::Constant, false),
        ("peaks", PhaseMethod::Peaks, false),
    ];
    arms.map(|(name, method, map)| {
        let (model, set) = learn(&demos, method, map);
        let out = model.reproduce(&ReproductionSpec::default()).unwrap();
        let e = neutral_rmse(&model, &set, &out, set.reference);
        println!(
            "E1 {case}: {name:>14}: rmse {e:.4e} ({:.3} % of A)",
            100.0 * e / model.dofs()[set.reference].amplitude
        );
        (name.to_owned(), e)
    })
}

#[test]
fn e1_instantaneous_phase_beats_constant_frequency_on_drifting_period() {
    let [inst, _, constant, _] = e1("synthetic/drifting");
    assert!(
        inst.1 < 0.5 * constant.1,
        "instantaneous {} vs constant {}",
        inst.1,
        constant.1
    );
}

#[test]
fn e1_on_the_painting_set_the_mapped_phase_beats_constant_and_raw_protophase() {
    let [inst, raw, constant, _] = e1("painting");
    assert!(
        inst.1 < constant.1,
        "instantaneous {} vs constant {}",
        inst.1,
        constant.1
    );
    assert!(
        inst.1 < raw.1,
        "instantaneous {} vs raw protophase {}",
        inst.1,
        raw.1
    );
}
