//! Invariances of a learned model's reproduction: time scaling (period and
//! step together), amplitude scale `K` about the goal, and baseline shift `D`.
//!
//! The discrete system depends on time only through `dt / tau` (phase step
//! `dt / tau`, semi-implicit Euler on `z = tau y'`, goal and scale filters
//! with `dt / (0.25 T)`), and `y - g` obeys a linear system driven by
//! `K A f(phi)`. Those give the exact checks; the rest are stated tolerances.

mod common;

use std::sync::OnceLock;

use proptest::prelude::*;

use cyclic_dmp::{Model, Reproduction, ReproductionSpec};

/// The cosine fixture's model, learned once per test binary.
fn model() -> &'static Model {
    static MODEL: OnceLock<Model> = OnceLock::new();
    MODEL.get_or_init(|| common::learn(&common::demos("synthetic/cosine")))
}

fn reproduce(spec: ReproductionSpec) -> Reproduction {
    model().reproduce(&spec).expect("a valid spec")
}

/// Goal and amplitude of the (single) coordinate.
fn goal_and_amplitude() -> (f64, f64) {
    let dof = &model().dofs()[0];
    (dof.goal, dof.amplitude)
}

/// A start at rest off the goal (the explicit start makes the initial
/// velocity zero, which every time scaling leaves zero).
fn rest_start(offset: f64) -> Vec<f64> {
    let (g, a) = goal_and_amplitude();
    vec![g + offset * a]
}

const T: f64 = 2.0;
const DT: f64 = 0.01;
/// Periods reproduced.
const CYCLES: f64 = 4.0;

fn time_scaled(c: f64, start: Vec<f64>) -> Reproduction {
    reproduce(ReproductionSpec {
        period: Some(c * T),
        dt: Some(c * DT),
        duration: Some(c * CYCLES * T),
        start: Some(start),
        ..Default::default()
    })
}

proptest! {
    #![proptest_config(common::proptest_config("invariance"))]

    /// Period `c T` with step `c dt`: the same positions sample by sample,
    /// velocities divided by `c`, accelerations by `c^2`. Checked to 1e-9
    /// relative; measured about 1e-15 (the rounding of `c dt / (c T)`).
    #[test]
    fn period_and_step_scaled_together_give_the_same_samples(c in 0.25f64..4.0, offset in -1.5f64..1.5) {
        let base = time_scaled(1.0, rest_start(offset));
        let scaled = time_scaled(c, rest_start(offset));
        prop_assert_eq!(base.t.len(), scaled.t.len());
        let (g, a) = goal_and_amplitude();
        let size = g.abs() + a;
        let v_size = common::max_abs(&base.velocity[0]);
        let acc_size = common::max_abs(&base.acceleration[0]);
        for j in 0..base.t.len() {
            let (y1, yc) = (base.position[0][j], scaled.position[0][j]);
            prop_assert!((y1 - yc).abs() <= 1e-9 * size, "sample {j}: {y1} vs {yc} (c = {c})");
            let (v1, vc) = (base.velocity[0][j], scaled.velocity[0][j] * c);
            prop_assert!((v1 - vc).abs() <= 1e-9 * v_size, "velocity {j}: {v1} vs {vc}");
            let (a1, ac) = (base.acceleration[0][j], scaled.acceleration[0][j] * c * c);
            prop_assert!((a1 - ac).abs() <= 1e-9 * acc_size, "acceleration {j}: {a1} vs {ac}");
            let dphi = (base.phase[j] - scaled.phase[j]).rem_euclid(std::f64::consts::TAU);
            prop_assert!(dphi.min(std::f64::consts::TAU - dphi) <= 1e-9, "phase {j}");
        }
    }

    /// With the start scaled about the goal too, `y - g` is exactly `K`
    /// times the `K = 1` one (up to rounding), from the first sample
    /// (measured about 5e-15 A).
    #[test]
    fn amplitude_scale_with_scaled_start_is_exact(k in 0.0f64..3.0, offset in -1.5f64..1.5) {
        let (g, a) = goal_and_amplitude();
        let run = |k: f64| reproduce(ReproductionSpec {
            amplitude_scale: k,
            duration: Some(CYCLES * T),
            start: Some(vec![g + k * offset * a]),
            ..Default::default()
        });
        let (one, scaled) = (run(1.0), run(k));
        let tol = 1e-12 * (g.abs() + (1.0 + k) * a);
        for (j, (y1, yk)) in one.position[0].iter().zip(&scaled.position[0]).enumerate() {
            let expected = g + k * (y1 - g);
            prop_assert!((yk - expected).abs() <= tol, "sample {j}: {yk} vs {expected} (K = {k})");
        }
    }

    /// From the demonstrations' start (not scaled), the oscillation about
    /// the goal is `K` times the `K = 1` one once the start transient has
    /// died out (after one period; critical damping decays as
    /// `exp(-alpha t / (2 tau))`, `e^-31` per period; measured 6e-12 A after
    /// one period).
    #[test]
    fn amplitude_scale_after_the_transient(k in 0.0f64..3.0) {
        let (g, a) = goal_and_amplitude();
        let run = |k: f64| reproduce(ReproductionSpec { amplitude_scale: k, duration: Some(CYCLES * T), ..Default::default() });
        let (one, scaled) = (run(1.0), run(k));
        let settled = (T / DT).round() as usize;
        let tol = 1e-9 * (g.abs() + (1.0 + k) * a);
        for j in settled..one.t.len() {
            let expected = g + k * (one.position[0][j] - g);
            let got = scaled.position[0][j];
            prop_assert!((got - expected).abs() <= tol, "sample {j}: {got} vs {expected} (K = {k})");
        }
    }

    /// A baseline shift `D` moves every position by `D` (the default start
    /// is shifted too); velocities are unchanged (measured about 4e-15 A).
    #[test]
    fn baseline_shift_moves_positions_exactly(d in -1.0f64..1.0) {
        let run = |d: f64| reproduce(ReproductionSpec { baseline_shift: d, duration: Some(CYCLES * T), ..Default::default() });
        let (zero, shifted) = (run(0.0), run(d));
        let (g, a) = goal_and_amplitude();
        let tol = 1e-12 * (g.abs() + d.abs() + a);
        let v_tol = 1e-9 * common::max_abs(&zero.velocity[0]);
        for j in 0..zero.t.len() {
            let (y0, yd) = (zero.position[0][j], shifted.position[0][j]);
            prop_assert!((yd - (y0 + d)).abs() <= tol, "sample {j}: {yd} vs {} (D = {d})", y0 + d);
            prop_assert!((zero.velocity[0][j] - shifted.velocity[0][j]).abs() <= v_tol);
        }
    }
}

/// With a fixed `dt`, half and double the period give the time-scaled
/// shape: `y_c(c t) = y_1(t)`, up to the integrator's `O(dt / tau)` error.
/// Compared at common instants after two periods (of the slower run), where
/// the samples line up exactly (`c = 2`: every other sample of `y_2`).
#[test]
fn fixed_step_half_and_double_period_keep_the_shape() {
    let (g, a) = goal_and_amplitude();
    let run = |c: f64| {
        reproduce(ReproductionSpec {
            period: Some(c * T),
            dt: Some(DT),
            duration: Some(c * 6.0 * T),
            start: Some(vec![g]),
            ..Default::default()
        })
    };
    let (half, one, double) = (run(0.5), run(1.0), run(2.0));
    // (slow, fast): slow sample 2 j is at the instant of fast sample j.
    let mut report = Vec::new();
    for (name, slow, fast) in [("T/2 vs T", &one, &half), ("T vs 2T", &double, &one)] {
        let skip = (2.0 * slow.period / DT).round() as usize / 2;
        let mut worst: f64 = 0.0;
        for j in skip..fast.t.len() {
            worst = worst.max((slow.position[0][2 * j] - fast.position[0][j]).abs());
        }
        report.push((name, worst / a));
        // Measured: 6.0e-3 A (T/2 vs T), 3.0e-3 A (T vs 2T): first order in dt / tau.
        assert!(worst < 0.02 * a, "{name}: {worst} > 2 % of A = {a}");
    }
    // First order: halving dt / tau about halves the discrepancy.
    let ratio = report[0].1 / report[1].1;
    assert!((1.6..2.4).contains(&ratio), "{report:?}");
    eprintln!("fixed-dt time scaling, max error / A: {report:?}");
}
