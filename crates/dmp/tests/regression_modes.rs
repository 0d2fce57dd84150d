//! The paper's three regression modes (batch least squares, LWR, RLS) learn
//! the same skill from the cosine fixture, and RLS without forgetting is
//! the batch solution with an absolute ridge `1 / p0`.

mod common;

use cyclic_dmp::regression::{Mode, RegressionConfig};
use cyclic_dmp::{LearnerConfig, Model, ReproductionSpec};

fn learn(regression: RegressionConfig) -> Model {
    let cfg = LearnerConfig {
        regression,
        ..Default::default()
    };
    common::learn_with(&common::demos("synthetic/cosine"), cfg)
}

fn mode(mode: Mode) -> RegressionConfig {
    RegressionConfig {
        mode,
        ..Default::default()
    }
}

/// Positions of the default reproduction.
fn positions(model: &Model) -> Vec<f64> {
    model
        .reproduce(&ReproductionSpec::default())
        .expect("the default spec reproduces")
        .position[0]
        .clone()
}

#[test]
fn batch_lwr_and_rls_reproduce_the_same_motion() {
    let batch = learn(mode(Mode::Batch));
    let a = batch.dofs()[0].amplitude;
    let y_batch = positions(&batch);
    let differences: Vec<(&str, f64, f64)> = [("LWR", Mode::Lwr, 0.05), ("RLS", Mode::Rls, 1e-8)]
        .into_iter()
        .map(|(name, m, tolerance)| {
            let worst = common::max_abs_diff(&y_batch, &positions(&learn(mode(m))));
            eprintln!(
                "batch vs {name}: max position difference {:.3e} A",
                worst / a
            );
            (name, worst / a, tolerance)
        })
        .collect();
    for (name, worst, tolerance) in differences {
        assert!(worst < tolerance, "{name}: {worst} A >= {tolerance} A");
    }
}

#[test]
fn rls_without_forgetting_matches_batch_with_the_equivalent_ridge() {
    let p0 = 1e8;
    // Batch's ridge is relative to tr(G) / N: find that scale from a first
    // fit's absolute ridge, then ask for lambda = 1 / p0 exactly.
    let probe = learn(mode(Mode::Batch));
    let fit = &probe.dofs()[0].fit;
    let default_ridge = RegressionConfig::default().ridge;
    let trace_mean = fit.ridge_used / default_ridge;
    assert!(
        fit.condition_estimate < RegressionConfig::default().max_condition,
        "ridge was raised"
    );
    let batch = learn(RegressionConfig {
        ridge: 1.0 / (p0 * trace_mean),
        ..mode(Mode::Batch)
    });
    let rls = learn(RegressionConfig {
        p0,
        forgetting: 1.0,
        ..mode(Mode::Rls)
    });
    let ridge = batch.dofs()[0].fit.ridge_used;
    assert!(
        (ridge * p0 - 1.0).abs() < 1e-12,
        "batch ridge {ridge} vs 1 / p0"
    );
    assert!((rls.dofs()[0].fit.ridge_used * p0 - 1.0).abs() < 1e-15);
    let (wb, wr) = (&batch.dofs()[0].weights, &rls.dofs()[0].weights);
    let scale = common::max_abs(wb);
    let worst = common::max_abs_diff(wb, wr);
    let plain = common::max_abs_diff(&probe.dofs()[0].weights, wr);
    eprintln!(
        "RLS (p0 = {p0:e}) vs batch (ridge 1/p0): max weight difference {:.3e} relative; vs batch with the default ridge {:.3e}; trace(G)/N = {trace_mean:.3}",
        worst / scale,
        plain / scale
    );
    assert!(worst <= 1e-8 * scale, "{worst} vs {scale}");
}
