//! Start-up and first hand-over on analytic cosines.

mod common;

use std::f64::consts::{PI, TAU};

use common::*;
use cyclic_dynamics::{DofState, Integrator};
use cyclic_supervisor::{ActiveSystem, Supervisor};

const T: f64 = 2.0;
const DT: f64 = 0.001;
const B: f64 = 0.3;
const A: f64 = 0.1;

fn omega() -> f64 {
    TAU / T
}

/// Largest deviation from `b + A cos(omega t)` over samples with `t >= t0`.
fn cosine_error(samples: &[Sample], t0: f64) -> f64 {
    samples
        .iter()
        .filter(|s| s.t >= t0)
        .map(|s| (s.y - (B + A * (omega() * s.t).cos())).abs())
        .fold(0.0, f64::max)
}

#[test]
fn start_at_top_hands_over_at_first_valley_and_stays_on_the_cosine() {
    // Undamped start from rest at the top with zero forcing is exactly
    // b + A cos(omega t); the first extremum is the valley at T / 2.
    let plan = plan(vec![cosine_dof(&basis(), B, A, 0.0)]);
    let mut sup = Supervisor::new(&plan, T, &[DofState::at_rest(B + A)], None).unwrap();
    let samples = run(&mut sup, 0, DT, (4.0 * T / DT) as usize);
    let events = sup.events();
    assert_eq!(events.len(), 1, "{events:?}");
    let e = events[0];
    assert_eq!(
        (e.from, e.to, e.dof),
        (ActiveSystem::Startup, ActiveSystem::Damped, 0)
    );
    assert!((e.t - T / 2.0).abs() <= 1.5 * DT, "hand-over at {} s", e.t);
    // Phase set to the demos' valley phase, advanced by the sub-step remainder.
    assert!(
        (e.phase - PI).abs() <= 2.0 * omega() * DT,
        "phase {}",
        e.phase
    );
    let a_max = A * omega() * omega();
    let jump = (e.a_after - e.a_before).abs();
    assert!(jump <= 1e-9 * a_max, "acceleration jump {jump}");
    let step_jump = max_acc_jump(&samples, e.t - 0.01, e.t + 0.01);
    assert!(step_jump <= 0.25 * a_max, "{step_jump}");
    let err = cosine_error(&samples, 0.0);
    eprintln!(
        "exact start: hand-over t = {} s, |da| = {jump:e}, max |da| per step {step_jump:e} (a_max {a_max:e}), max cosine error {err:e}",
        e.t
    );
    // Semi-implicit Euler: phase error O(omega dt) per period, times A.
    assert!(err < 2e-3 * A, "{err}");
    assert_eq!(sup.active(), &[ActiveSystem::Damped]);
}

#[test]
fn off_cycle_start_up_hands_over_smoothly_and_converges() {
    // Constant start-up forcing 0.2 A: the undamped spring oscillates about
    // b + 0.2 A with amplitude 0.8 A, so its first valley lies 0.4 A above the
    // damped limit cycle's valley.
    let plan = plan(vec![cosine_dof(&basis(), B, A, 0.2)]);
    let mut sup = Supervisor::new(&plan, T, &[DofState::at_rest(B + A)], None).unwrap();
    let samples = run(&mut sup, 0, DT, (5.0 * T / DT) as usize);
    let e = sup.events()[0];
    assert!((e.t - T / 2.0).abs() <= 1.5 * DT, "hand-over at {} s", e.t);
    assert!((e.y - (B - 0.6 * A)).abs() < 1e-4 * A, "valley at {}", e.y);
    let a_max = A * omega() * omega();
    let jump = (e.a_after - e.a_before).abs();
    assert!(jump <= 1e-9 * a_max, "{jump}");
    // Without the offset the damped system would jump by alpha beta e / tau^2.
    let tau = T / TAU;
    let naive = ALPHA * BETA * 0.4 * A / (tau * tau);
    let step_jump = max_acc_jump(&samples, e.t - 0.01, e.t + 0.01);
    assert!(step_jump <= 0.25 * a_max, "{step_jump}");
    // Position and velocity continuous: per-step changes bounded by the motion.
    let (dy, dv) = samples
        .windows(2)
        .filter(|w| (w[0].t - e.t).abs() < 0.01)
        .fold((0.0_f64, 0.0_f64), |(dy, dv), w| {
            (
                dy.max((w[1].y - w[0].y).abs()),
                dv.max((w[1].v - w[0].v).abs()),
            )
        });
    assert!(
        dy <= 1.1 * A * omega() * DT && dv <= 2.0 * a_max * DT,
        "{dy} {dv}"
    );
    let err_late = cosine_error(&samples, 3.0 * T);
    eprintln!(
        "off-cycle start: |da| at switch {jump:e}, max |da| per step {step_jump:e}, naive jump {naive:e} (a_max {a_max:e}), error after 3 T {err_late:e}"
    );
    assert!(err_late < 2e-3 * A, "{err_late}");
}

#[test]
fn fallback_switches_a_start_up_that_never_moves() {
    // Zero forcing and a start at the spring's goal: the start-up stays at rest.
    let plan = plan(vec![cosine_dof(&basis(), B, A, 0.0)]);
    let mut sup = Supervisor::new(&plan, T, &[DofState::at_rest(B)], None).unwrap();
    let samples = run(&mut sup, 0, DT, (6.0 * T / DT) as usize);
    let e = sup.events()[0];
    assert_eq!(
        (e.from, e.to),
        (ActiveSystem::Startup, ActiveSystem::Damped)
    );
    let fallback = plan.switching.fallback_periods * T;
    assert!(
        e.t >= fallback - 1e-9 && e.t <= fallback + 1.5 * DT,
        "{}",
        e.t
    );
    // The phase is not touched by a fallback: the clock's 3 pi.
    assert!((e.phase - PI).abs() < 2.0 * omega() * DT, "{}", e.phase);
    assert!((e.a_after - e.a_before).abs() < 1e-12 && e.y.to_bits() == B.to_bits());
    let err = cosine_error(&samples, 4.5 * T);
    eprintln!("fallback at {} s, error after 4.5 T {err:e}", e.t);
    assert!(err < 2e-3 * A, "{err}");
}

#[test]
fn rk4_follows_the_cosine_closer_than_semi_implicit_euler() {
    let plan = plan(vec![cosine_dof(&basis(), B, A, 0.0)]);
    let dt = 0.005;
    let mut errors = [0.0; 2];
    for (k, integrator) in [Integrator::SemiImplicitEuler, Integrator::Rk4]
        .into_iter()
        .enumerate()
    {
        let mut sup = Supervisor::new(&plan, T, &[DofState::at_rest(B + A)], None)
            .unwrap()
            .with_integrator(integrator);
        let samples = run(&mut sup, 0, dt, (3.0 * T / dt) as usize);
        assert_eq!(sup.events().len(), 1);
        errors[k] = cosine_error(&samples, 0.0);
    }
    eprintln!(
        "dt {dt}: SIE error {:e}, RK4 error {:e}",
        errors[0], errors[1]
    );
    assert!(errors[1] < 0.2 * errors[0], "{errors:?}");
}

#[test]
fn only_the_reference_sets_the_phase_and_other_dofs_keep_their_start_up() {
    // DOF 0 (reference) starts at the top: valley at T / 2. DOF 1 starts at
    // its spring's goal at rest: it falls back at 1.5 T.
    let mut plan = plan(vec![
        cosine_dof(&basis(), B, A, 0.0),
        cosine_dof(&basis(), -1.0, 0.5, 0.0),
    ]);
    // The demos' valley is 0.3 rad later than the clock's: the canonical phase jumps.
    plan.handover_phase = PI + 0.3;
    plan.valley_phase = PI + 0.3;
    let start = [DofState::at_rest(B + A), DofState::at_rest(-1.0)];
    let mut sup = Supervisor::new(&plan, T, &start, None).unwrap();
    for _ in 0..(T / DT) as usize {
        sup.step(DT).unwrap();
    }
    let events = sup.events();
    assert_eq!(events.len(), 1, "{events:?}");
    assert_eq!(events[0].dof, 0);
    assert!((events[0].phase - (PI + 0.3)).abs() < 2.0 * omega() * DT);
    assert_eq!(sup.active(), &[ActiveSystem::Damped, ActiveSystem::Startup]);
    // The clock phase is not moved by the jump.
    assert!((sup.clock_phase() - omega() * sup.t()).abs() < 1e-9);
    assert!((sup.unwrapped_phase() - (omega() * sup.t() + 0.3)).abs() < 2.0 * omega() * DT);
}

#[test]
fn phase_jump_keeps_a_damped_non_reference_dof_smooth() {
    // DOF 1 starts a quarter stroke past the top: valley at 3 T / 8, before
    // the reference's at T / 2, whose phase jump (0.3 rad) it must not feel.
    let mut plan = plan(vec![
        cosine_dof(&basis(), B, A, 0.0),
        cosine_dof(&basis(), B, A, 0.0),
    ]);
    plan.handover_phase = PI + 0.3;
    plan.valley_phase = PI + 0.3;
    let th = PI / 4.0;
    let start = [
        DofState::at_rest(B + A),
        DofState::new(B + A * th.cos(), -A * omega() * th.sin()),
    ];
    let mut sup = Supervisor::new(&plan, T, &start, None).unwrap();
    let samples = run(&mut sup, 1, DT, (T / DT) as usize);
    let events = sup.events();
    assert_eq!(events.len(), 2, "{events:?}");
    assert_eq!((events[0].dof, events[1].dof), (1, 0));
    assert!(
        (events[0].t - 3.0 * T / 8.0).abs() < 1.5 * DT,
        "{}",
        events[0].t
    );
    let t_jump = events[1].t;
    let a_max = A * omega() * omega();
    let at_jump = max_acc_jump(&samples, t_jump - 1.5 * DT, t_jump + 1.5 * DT);
    let typical = max_acc_jump(&samples, t_jump - 0.05, t_jump - 0.01);
    eprintln!(
        "phase jump: DOF 1 |da| over the jump step {at_jump:e}, typical per step {typical:e}"
    );
    // Only the jerk changes (the forcing rate at the new phase): the
    // acceleration moves by a few per cent of its range, not by alpha beta
    // Delta f (about 4 a_max here without re-matching the offset).
    assert!(at_jump <= 0.05 * a_max, "{at_jump} vs {typical}");
}
