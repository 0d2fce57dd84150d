//! The runner's limit cycle is robust: perturbations and holds die out,
//! a million steps do not drift, and parameters changed while running are
//! followed without jumps.

mod common;

use std::f64::consts::TAU;
use std::sync::OnceLock;

use cyclic_dmp::{Model, ReproductionSpec, Runner};

const T: f64 = 2.0;
const DT: f64 = 0.01;
/// Steps per period.
const N: usize = 200;

fn model() -> &'static Model {
    static MODEL: OnceLock<Model> = OnceLock::new();
    MODEL.get_or_init(|| common::learn(&common::demos("synthetic/cosine")))
}

fn runner() -> Runner {
    model()
        .runner(&ReproductionSpec {
            period: Some(T),
            dt: Some(DT),
            ..Default::default()
        })
        .expect("a valid spec")
}

fn amplitude() -> f64 {
    model().dofs()[0].amplitude
}

/// Positions and velocities of DOF 0 over `steps` steps.
fn run(r: &mut Runner, steps: usize) -> (Vec<f64>, Vec<f64>) {
    let (mut y, mut v) = (Vec::with_capacity(steps), Vec::with_capacity(steps));
    for _ in 0..steps {
        let s = r.step(DT).expect("a valid step");
        y.push(s.position[0]);
        v.push(s.velocity[0]);
    }
    (y, v)
}

/// Half peak-to-valley and midline of a stretch holding whole cycles.
fn half_range_and_mid(y: &[f64]) -> (f64, f64) {
    let hi = y.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let lo = y.iter().copied().fold(f64::INFINITY, f64::min);
    (0.5 * (hi - lo), 0.5 * (hi + lo))
}

/// Mean spacing of the sub-sample peaks of `y` (sampled every `DT`).
fn peak_spacing(y: &[f64]) -> f64 {
    let peaks = common::maxima(y, DT);
    assert!(peaks.len() >= 2, "{} peaks", peaks.len());
    (peaks[peaks.len() - 1].0 - peaks[0].0) / (peaks.len() - 1) as f64
}

/// Runs both runners two more periods from a disturbance of `disturbed`:
/// the disturbance must be visible at first (over 1 % of the amplitude in
/// the first half-period) and gone (under 1 %) in the second period.
fn assert_recovers(reference: &mut Runner, disturbed: &mut Runner, what: &str) {
    let a = amplitude();
    let (yr, _) = run(reference, 2 * N);
    let (yd, _) = run(disturbed, 2 * N);
    let first = common::max_abs_diff(&yr[..N / 2], &yd[..N / 2]);
    let second_period = common::max_abs_diff(&yr[N..], &yd[N..]);
    eprintln!(
        "{what}: max error first half-period {:.3e} A, second period {:.3e} A",
        first / a,
        second_period / a
    );
    assert!(
        first > 0.01 * a,
        "{what}: the disturbance must be visible: {first}"
    );
    assert!(
        second_period < 0.01 * a,
        "{what}: {second_period} >= 1 % of {a}"
    );
}

#[test]
fn half_amplitude_perturbation_returns_within_two_periods() {
    let a = amplitude();
    for (dy, dv) in [(0.5 * a, 0.0), (-0.5 * a, 0.0), (0.0, 0.5 * a * TAU / T)] {
        let (mut reference, mut perturbed) = (runner(), runner());
        run(&mut reference, 3 * N);
        run(&mut perturbed, 3 * N);
        perturbed.perturb(0, dy, dv).unwrap();
        let jump = perturbed.current().position[0] - reference.current().position[0];
        assert!((jump - dy).abs() < 1e-12, "{jump}");
        assert_recovers(
            &mut reference,
            &mut perturbed,
            &format!("perturbation ({dy:.4}, {dv:.4})"),
        );
    }
}

#[test]
fn a_million_steps_do_not_drift() {
    const STEPS: usize = 1_000_000;
    const WINDOW: usize = 5 * N;
    let mut r = runner();
    run(&mut r, 2 * N); // start transient
    let (early, _) = run(&mut r, WINDOW);
    let mut phase_ok = true;
    for _ in 0..STEPS - 2 * N - 2 * WINDOW {
        let phase = r.step(DT).unwrap().phase;
        phase_ok &= (0.0..TAU).contains(&phase);
    }
    let (late, _) = run(&mut r, WINDOW);
    assert!(phase_ok, "phase left [0, 2 pi)");
    assert!((0.0..TAU).contains(&r.current().phase));
    let (a_early, mid_early) = half_range_and_mid(&early);
    let (a_late, mid_late) = half_range_and_mid(&late);
    let (t_early, t_late) = (peak_spacing(&early), peak_spacing(&late));
    eprintln!(
        "10^6 steps: amplitude {a_early:.9} -> {a_late:.9} (rel {:.2e}), midline {mid_early:.9} -> {mid_late:.9}, period {t_early:.9} -> {t_late:.9} s (rel {:.2e})",
        (a_late - a_early) / a_early,
        (t_late - t_early) / t_early
    );
    assert!(((a_late - a_early) / a_early).abs() < 1e-6);
    assert!((mid_late - mid_early).abs() < 1e-6 * a_early);
    assert!(((t_late - t_early) / t_early).abs() < 1e-6);
    assert!(((t_early - T) / T).abs() < 1e-3, "{t_early}");
    // The same cycle, sample by sample: the phase has not drifted either.
    let shift = STEPS - WINDOW - 2 * N;
    assert_eq!(shift % N, 0);
    let same = common::max_abs_diff(&early, &late);
    eprintln!(
        "10^6 steps: late cycles vs early ones, max |dy| = {:.2e} A",
        same / a_early
    );
    assert!(same < 1e-6 * a_early, "{same}");
}

/// Largest per-step change of position and velocity.
fn max_step_change(y: &[f64], v: &[f64]) -> (f64, f64) {
    let dy = y
        .windows(2)
        .map(|w| (w[1] - w[0]).abs())
        .fold(0.0, f64::max);
    let dv = v
        .windows(2)
        .map(|w| (w[1] - w[0]).abs())
        .fold(0.0, f64::max);
    (dy, dv)
}

/// Per-step changes in the period after a change relative to those of the
/// period before, and the settled cycles afterwards.
struct Change {
    dy_ratio: f64,
    dv_ratio: f64,
    before: Vec<f64>,
    settled: Vec<f64>,
}

fn change(apply: impl FnOnce(&mut Runner)) -> Change {
    let mut r = runner();
    run(&mut r, 2 * N);
    let (before, vb) = run(&mut r, 2 * N);
    let last = (before[before.len() - 1], vb[vb.len() - 1]);
    apply(&mut r);
    let (mut after, mut va) = run(&mut r, 2 * N);
    let (dy0, dv0) = max_step_change(&before, &vb);
    after.insert(0, last.0);
    va.insert(0, last.1);
    let (dy1, dv1) = max_step_change(&after, &va);
    run(&mut r, 4 * N);
    let (settled, _) = run(&mut r, 4 * N);
    Change {
        dy_ratio: dy1 / dy0,
        dv_ratio: dv1 / dv0,
        before,
        settled,
    }
}

#[test]
fn period_changed_while_running_is_followed_without_jumps() {
    for new_period in [1.5, 2.6] {
        let c = change(|r| r.set_period(new_period).unwrap());
        let spacing = peak_spacing(&c.settled);
        eprintln!(
            "period {T} -> {new_period}: per-step |dy| x{:.3}, |dv| x{:.3}; settled peak spacing {spacing:.6} s",
            c.dy_ratio, c.dv_ratio
        );
        // A faster motion changes faster per step: dy by T / T', dv by (T / T')^2.
        let speedup = (T / new_period).max(1.0);
        assert!(c.dy_ratio < 1.5 * speedup, "{}", c.dy_ratio);
        assert!(c.dv_ratio < 1.5 * speedup * speedup, "{}", c.dv_ratio);
        assert!(
            ((spacing - new_period) / new_period).abs() < 1e-3,
            "{spacing}"
        );
        let (a0, mid0) = half_range_and_mid(&c.before);
        let (a1, mid1) = half_range_and_mid(&c.settled);
        assert!(((a1 - a0) / a0).abs() < 0.01, "{a0} {a1}");
        assert!((mid1 - mid0).abs() < 0.01 * a0, "{mid0} {mid1}");
    }
}

#[test]
fn amplitude_changed_while_running_is_followed_without_jumps() {
    for k in [0.5, 1.5] {
        let c = change(|r| r.set_amplitude_scale(k).unwrap());
        let (a0, mid0) = half_range_and_mid(&c.before);
        let (a1, mid1) = half_range_and_mid(&c.settled);
        eprintln!(
            "K 1 -> {k}: per-step |dy| x{:.3}, |dv| x{:.3}; settled half range {:.5} (x{:.5})",
            c.dy_ratio,
            c.dv_ratio,
            a1,
            a1 / a0
        );
        assert!(c.dy_ratio < 1.5 * k.max(1.0), "{}", c.dy_ratio);
        assert!(c.dv_ratio < 1.5 * k.max(1.0), "{}", c.dv_ratio);
        assert!((a1 / a0 - k).abs() < 0.01 * k, "{a1} / {a0}");
        assert!((mid1 - mid0).abs() < 0.01 * a0);
    }
}

#[test]
fn goal_changed_while_running_is_followed_without_jumps() {
    let a = amplitude();
    for shift in [0.5 * a, -a] {
        let c = change(|r| r.set_baseline_shift(0, shift).unwrap());
        let (a0, mid0) = half_range_and_mid(&c.before);
        let (a1, mid1) = half_range_and_mid(&c.settled);
        eprintln!(
            "goal {:+.2} A: per-step |dy| x{:.3}, |dv| x{:.3}; settled midline moved {:.5} A",
            shift / a,
            c.dy_ratio,
            c.dv_ratio,
            (mid1 - mid0) / a
        );
        assert!(c.dy_ratio < 1.5, "{}", c.dy_ratio);
        assert!(c.dv_ratio < 3.0, "{}", c.dv_ratio);
        assert!((mid1 - mid0 - shift).abs() < 0.01 * a, "{mid0} -> {mid1}");
        assert!(((a1 - a0) / a0).abs() < 0.01);
    }
}

#[test]
fn a_state_held_for_a_second_returns_to_the_limit_cycle() {
    let (mut reference, mut held) = (runner(), runner());
    run(&mut reference, 3 * N);
    run(&mut held, 3 * N);
    let hold = held.current().position[0];
    let steps = (1.0 / DT).round() as usize;
    for _ in 0..steps {
        let s = held.step(DT).unwrap();
        let (dy, dv) = (hold - s.position[0], -s.velocity[0]);
        held.perturb(0, dy, dv).unwrap();
        reference.step(DT).unwrap();
    }
    let s = held.current();
    assert!((s.position[0] - hold).abs() < 1e-12 && s.velocity[0].abs() < 1e-12);
    let off = (s.position[0] - reference.current().position[0]).abs();
    eprintln!(
        "held 1 s: {:.3} A off the cycle at release",
        off / amplitude()
    );
    assert_recovers(&mut reference, &mut held, "held 1 s");
}
