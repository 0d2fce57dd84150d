//! Every synthetic fixture case learns, and its model reproduces a finite
//! motion about the generator's baseline with the generator's amplitude.

mod common;

use cyclic_dmp::ReproductionSpec;

/// Learns `case`, reproduces it at the default spec and checks the
/// reference coordinate `y` against the generator (`b = 0.5`, `A = 0.15`
/// unless the case changes them; `None` skips that check).
fn learns(case: &str, baseline: Option<f64>, amplitude: Option<f64>) {
    let model = common::learn(&common::demos(&format!("synthetic/{case}")));
    let y = model
        .dofs()
        .iter()
        .find(|d| d.name == "y")
        .expect("a `y` coordinate");
    if let Some(b) = baseline {
        assert!(
            (y.goal - b).abs() < 0.02 * 0.15,
            "{case}: goal {} vs {b}",
            y.goal
        );
    }
    if let Some(a) = amplitude {
        assert!(
            (y.amplitude - a).abs() < 0.02 * a,
            "{case}: amplitude {} vs {a}",
            y.amplitude
        );
    }
    let r = model
        .reproduce(&ReproductionSpec::default())
        .expect("the default spec reproduces");
    for (d, p) in r.position.iter().enumerate() {
        assert!(
            p.iter().all(|v| v.is_finite()),
            "{case}: DOF {d} not finite"
        );
    }
    eprintln!(
        "{case}: goal {:.4}, amplitude {:.4}, period {:.3} s, R^2 {:.5}",
        y.goal,
        y.amplitude,
        model.period().mean,
        y.fit.r_squared
    );
}

#[test]
fn cosine() {
    learns("cosine", Some(0.5), Some(0.15));
}

#[test]
fn drifting() {
    learns("drifting", Some(0.5), Some(0.15));
}

#[test]
fn harmonics() {
    learns("harmonics", Some(0.5), Some(0.15));
}

#[test]
fn rest_top() {
    learns("rest_top", Some(0.5), Some(0.15));
}

#[test]
fn rest_midstroke() {
    // The amplitude ramps in, so the mean amplitude is below 0.15.
    learns("rest_midstroke", Some(0.5), None);
}

#[test]
fn baseline_step() {
    // Two baselines and amplitudes; one goal is a compromise.
    learns("baseline_step", None, None);
}

#[test]
fn noncyclic() {
    learns("noncyclic", None, None);
}

#[test]
fn translation() {
    learns("translation", Some(0.5), Some(0.15));
}

#[test]
fn noisy() {
    learns("noisy", Some(0.5), Some(0.15));
}
