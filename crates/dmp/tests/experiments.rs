//! The paper's experiments as tests (DESIGN.md E2 and E4, and hand-over
//! continuity); E1 is in `accuracy.rs`.

#![allow(clippy::unwrap_used)] // test helpers outside #[test] functions

mod common;

use common::demos;

use std::path::Path;

use cyclic_dmp::evaluate::evaluate;
use cyclic_dmp::signal::{CsvOptions, Trajectory};
use cyclic_dmp::{Learner, LearnerConfig, ReproductionSpec, Scheme, Translation};

/// E2: with switching, the first period's largest acceleration stays within
/// `bound` x the demonstrations' own (DESIGN.md asks 1.5) and its start-aligned error is lower than
/// damped-only; `factor` is how much larger damped-only's peak acceleration
/// must be.
fn e2(case: &str, coord: &str, factor: f64, bound: f64) {
    let e = evaluate(&demos(case), &LearnerConfig::default()).unwrap();
    let s = e.e2["switching"][coord];
    let d = e.e2["damped"][coord];
    println!("E2 {case} {coord}: switching {s:?}\n   damped {d:?}");
    assert!(
        s.max_acc <= bound * s.demo_max_acc,
        "switching max_acc {} vs demos {}",
        s.max_acc,
        s.demo_max_acc
    );
    assert!(
        s.rmse < d.rmse,
        "switching rmse {} vs damped {}",
        s.rmse,
        d.rmse
    );
    assert!(
        d.max_acc >= factor * s.max_acc,
        "damped {} vs switching {}",
        d.max_acc,
        s.max_acc
    );
}

#[test]
fn e2_painting_start_at_rest_near_the_top() {
    e2("painting", "y", 1.0, 1.5);
}

#[test]
fn e2_rest_at_mid_stroke_is_where_damped_only_is_worst() {
    // Measured: switching 1.10 x the demos' peak acceleration, damped-only
    // 18.7 x. With the goal offset alone the hand-over at the first, still
    // shallow valley of the ramping start gave 1.72 x; the hand-over
    // amplitude factor (docs/method.md, step 2c) brings it within 1.5 x.
    e2("synthetic/rest_midstroke", "y", 3.0, 1.5);
}

#[test]
fn e4_a_line_through_the_peaks_beats_the_per_cycle_median() {
    let e = evaluate(&demos("painting"), &LearnerConfig::default()).unwrap();
    let e4 = e.e4.expect("x translates in the painting set");
    let (line, median) = (e4["line"]["x"], e4["median"]["x"]);
    let switching = e4["line_switching"]["x"];
    println!(
        "E4 painting x: line {line:?}\n   median {median:?}\n   line, switching {switching:?}"
    );
    assert!(line.rmse < median.rmse && line.max_acc < median.max_acc);
    assert!(switching.max_acc < line.max_acc);
    assert!(!e4["line"].contains_key("y"), "y does not translate");
}

/// Hand-over in the paper's setting (period 3.773 s): within the first
/// period, at the first extremum (the paper saw 1.78 s; the painting demos
/// hold and ramp before their first valley), with the state carried over and
/// the acceleration continuous.
#[test]
fn handover_in_the_papers_setting_is_continuous() {
    let demos = demos("painting");
    let model = Learner::new(LearnerConfig::default())
        .unwrap()
        .fit(&demos)
        .unwrap();
    let spec = ReproductionSpec {
        period: Some(3.773),
        duration: Some(23.07),
        dt: Some(0.01),
        scheme: Scheme::Switching,
        ..Default::default()
    };
    let out = model.reproduce(&spec).unwrap();
    let y = out.names.iter().position(|n| n == "y").unwrap();
    let first = out
        .events
        .iter()
        .find(|e| e.dof == y)
        .expect("y hands over");
    println!("y hands over at {:.2} s, phase {:.3}", first.t, first.phase);
    assert!(first.t > 0.5 && first.t < 3.773, "hand-over at {}", first.t);
    let demo_max: f64 = demos
        .iter()
        .map(|d| {
            let a = Learner::new(LearnerConfig::default())
                .unwrap()
                .analyze(std::slice::from_ref(d))
                .unwrap();
            a.demos[0].coordinates[y]
                .acceleration
                .iter()
                .fold(0.0f64, |m, v| m.max(v.abs()))
        })
        .fold(0.0, f64::max);
    for e in &out.events {
        let jump = (e.a_after - e.a_before).abs();
        assert!(jump <= 0.25 * demo_max, "{e:?}: acceleration jump {jump}");
        // The state is carried: position and velocity continuous in the trace.
        let j = (e.t / 0.01).round() as usize;
        if j > 0 && j < out.t.len() {
            let dy = (out.position[e.dof][j] - out.position[e.dof][j - 1]).abs();
            let dv = (out.velocity[e.dof][j] - out.velocity[e.dof][j - 1]).abs();
            let a = out.acceleration[e.dof][j]
                .abs()
                .max(out.acceleration[e.dof][j - 1].abs());
            assert!(
                dy <= 0.01 * out.velocity[e.dof][j].abs().max(1e-3) + 1e-9,
                "position jump {dy}"
            );
            assert!(dv <= 0.01 * a * 1.5 + 1e-9, "velocity jump {dv}");
        }
    }
    // The switching columns say which system drives each sample.
    let system = out.system.as_ref().unwrap();
    assert_eq!(cyclic_dmp::system_label(system[y][0]), "undamped");
    assert_eq!(
        cyclic_dmp::system_label(system[y][out.t.len() / 2]),
        "damped"
    );
    // The damped-only scheme has no events.
    let damped = model
        .reproduce(&ReproductionSpec {
            scheme: Scheme::Damped,
            ..spec
        })
        .unwrap();
    assert!(damped.events.is_empty() && damped.system.is_none());
}

/// E4 on real data: one pass of the gaitmap heel marker along the walkway
/// (x translates at about 1.3 m/s while the heel cycles once per stride).
#[test]
fn e4_on_the_gaitmap_heel_one_pass() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/real/gaitmap_walk_mocap/mocap_markers.csv");
    let options = CsvOptions {
        columns: Some(vec!["L_FCC_x".into(), "L_FCC_z".into()]),
        ..Default::default()
    };
    let walk = Trajectory::from_csv_path(path, &options).unwrap();
    // The first pass ends before the turn at about 17.5 s.
    let n = walk.t().iter().take_while(|&&t| t <= 17.5).count();
    let x = &walk.column_by_name("L_FCC_x").unwrap()[..n];
    let z = &walk.column_by_name("L_FCC_z").unwrap()[..n];
    let pass = Trajectory::from_slices(
        "first pass",
        &walk.t()[..n],
        &[("L_FCC_x", x), ("L_FCC_z", z)],
    )
    .unwrap();
    let e = evaluate(&[pass], &LearnerConfig::default()).unwrap();
    let e4 = e.e4.expect("the heel translates along the walkway");
    let (line, median) = (e4["line"]["L_FCC_x"], e4["median"]["L_FCC_x"]);
    let switching = e4["line_switching"]["L_FCC_x"];
    println!(
        "E4 gaitmap heel x: line {line:?}\n   median {median:?}\n   line, switching {switching:?}"
    );
    assert!(line.rmse < median.rmse && line.max_acc < median.max_acc);
    // With switching the heel follows the walk stroke for stroke (the
    // hand-over keeps the demonstration's stroke count) without the damped
    // start's transient. Measured: rmse 0.112 m (1.43 m, a stroke behind,
    // when the hand-over took the clock's branch and the fallback fired
    // during the rest), max_acc 279 vs the damped line's 349 (913 with the
    // regression's condition cap at 1e7) and the walk's 31.
    assert!(switching.max_acc < line.max_acc);
    assert!(switching.rmse < 2.0 * line.rmse);
}

/// E3: at a baseline/amplitude change the switching scheme's transition
/// system keeps the acceleration at the demonstrations' level; damped-only
/// shows a spike several times larger.
#[test]
fn e3_no_acceleration_spike_at_a_baseline_change() {
    let e = evaluate(&demos("synthetic/baseline_step"), &LearnerConfig::default()).unwrap();
    let e3 = e.e3.expect("the fixture has one baseline/amplitude change");
    let (s, d) = (e3["switching"]["y"], e3["damped"]["y"]);
    println!("E3 baseline_step y: switching {s:?}\n   damped {d:?}");
    assert!(
        s.max_acc <= 1.5 * s.demo_max_acc,
        "switching {} vs demos {}",
        s.max_acc,
        s.demo_max_acc
    );
    assert!(
        d.max_acc >= 3.0 * s.max_acc,
        "damped {} vs switching {}",
        d.max_acc,
        s.max_acc
    );
    assert!(s.rmse < d.rmse);
    // Painting has no such change: E3 does not apply.
    assert!(
        evaluate(&demos("painting"), &LearnerConfig::default())
            .unwrap()
            .e3
            .is_none()
    );
}

/// Translation at twice the period: per stroke keeps the stroke spacing
/// (half the speed), time-linked keeps the demonstrations' 0.03 m/s, with
/// either scheme.
#[test]
fn translation_per_stroke_or_time_linked_at_another_period() {
    let model = Learner::new(LearnerConfig::default())
        .unwrap()
        .fit(&demos("synthetic/translation"))
        .unwrap();
    let x = model.dofs().iter().position(|d| d.name == "x").unwrap();
    let period = 2.0 * model.period().mean;
    // Least-squares slope of x over 8..30 s (past the start, before the ending).
    let slope = |r: &cyclic_dmp::Reproduction| {
        let pts: Vec<(f64, f64)> =
            r.t.iter()
                .zip(&r.position[x])
                .filter(|(t, _)| (8.0..30.0).contains(*t))
                .map(|(&t, &y)| (t, y))
                .collect();
        cyclic_dmp::signal::line_fit(pts.iter().copied()).1
    };
    for scheme in [Scheme::Damped, Scheme::Switching] {
        for (translation, speed) in [
            (Translation::PerStroke, 0.03 * model.period().mean / period),
            (Translation::PerSecond, 0.03),
        ] {
            let spec = ReproductionSpec {
                period: Some(period),
                duration: Some(40.0),
                scheme,
                translation,
                ..Default::default()
            };
            let s = slope(&model.reproduce(&spec).unwrap());
            println!("{scheme:?} {translation:?}: {s:.5} m/s vs {speed:.5}");
            assert!((s - speed).abs() < 0.05 * speed, "{s} vs {speed}");
        }
    }
}
