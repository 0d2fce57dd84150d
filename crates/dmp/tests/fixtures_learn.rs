//! Every synthetic fixture case learns, and its model reproduces, with
//! either scheme, a motion that stays near the demonstrations' range for
//! every DOF, about the generator's baseline with the generator's amplitude.

mod common;

use cyclic_dmp::signal::Trajectory;
use cyclic_dmp::{ReproductionSpec, Scheme};

/// The smallest and largest value of coordinate `name` over the demonstrations.
fn demo_range(demos: &[Trajectory], name: &str) -> (f64, f64) {
    demos
        .iter()
        .flat_map(|d| {
            d.column_by_name(name)
                .expect("the model's coordinate")
                .iter()
        })
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        })
}

/// Learns `case`, reproduces it at the default spec and checks the
/// reference coordinate `y` against the generator (`b = 0.5`, `A = 0.15`
/// unless the case changes them; `None` skips that check).
fn learns(case: &str, baseline: Option<f64>, amplitude: Option<f64>) {
    let demos = common::demos(&format!("synthetic/{case}"));
    let model = common::learn(&demos);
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
    for scheme in [Scheme::Damped, Scheme::Switching] {
        let spec = ReproductionSpec {
            scheme,
            ..Default::default()
        };
        let r = model.reproduce(&spec).expect("the default spec reproduces");
        for (d, p) in r.position.iter().enumerate() {
            let (lo, hi) = demo_range(&demos, &model.dofs()[d].name);
            let margin = 0.5 * (hi - lo);
            assert!(
                p.iter().all(|v| (lo - margin..=hi + margin).contains(v)),
                "{case} {scheme:?}: DOF {d} leaves the demonstrations' range [{lo}, {hi}]"
            );
        }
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
