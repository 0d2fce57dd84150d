//! Transitions, ending, translation and live changes on analytic cosines.

mod common;

use std::f64::consts::{PI, TAU};

use common::*;
use cyclic_basis::GaussianConfig;
use cyclic_dynamics::DofState;
use cyclic_supervisor::{ActiveSystem, Supervisor, TransitionPlan, UndampedPlan};

const T: f64 = 2.0;
const DT: f64 = 0.001;

fn omega() -> f64 {
    TAU / T
}

/// `6 u^5 - 15 u^4 + 10 u^3` and its first two derivatives: zero slope and
/// curvature at both ends.
fn smootherstep(u: f64) -> (f64, f64, f64) {
    (
        u * u * u * (10.0 - 15.0 * u + 6.0 * u * u),
        30.0 * u * u * (1.0 - u) * (1.0 - u),
        60.0 * u * (1.0 - u) * (1.0 - 2.0 * u),
    )
}

/// Largest per-step change of y and v over the run.
fn max_steps(samples: &[Sample]) -> (f64, f64) {
    samples.windows(2).fold((0.0_f64, 0.0_f64), |(dy, dv), w| {
        (
            dy.max((w[1].y - w[0].y).abs()),
            dv.max((w[1].v - w[0].v).abs()),
        )
    })
}

#[test]
fn transition_switches_in_at_its_phase_and_out_at_the_next_extremum() {
    // Baseline 0 -> 0.5, amplitude 1 -> 0.6 over the half-cycle [4 pi, 5 pi],
    // peak 1 to valley -0.1:
    // y = m(phi) + r(phi) cos(phi), m and r blended by a smootherstep, so
    // position, velocity and acceleration are those of the old cosine at 4 pi
    // and of the new one at 5 pi.
    let (b1, a1, b2, a2) = (0.0, 1.0, 0.5, 0.6);
    let (s0, s1) = (4.0 * PI, 5.0 * PI);
    let y = |phi: f64| {
        let (s, ds, dds) = smootherstep((phi - s0) / PI);
        let (ds, dds) = (ds / PI, dds / (PI * PI));
        let (m, ddm) = (b1 + (b2 - b1) * s, (b2 - b1) * dds);
        let (r, dr, ddr) = (a1 + (a2 - a1) * s, (a2 - a1) * ds, (a2 - a1) * dds);
        let (c, sn) = (phi.cos(), phi.sin());
        (m + r * c, ddm + ddr * c - 2.0 * dr * sn - r * c)
    };
    let config = GaussianConfig {
        n_kernels: 25,
        width_factor: 1.0,
    };
    let weights = undamped_weights(&config, s0, s1, b1, a1, y);
    let mut dof = cosine_dof(&basis(), b1, a1, 0.0);
    dof.transitions.push(TransitionPlan {
        at_phase: s0,
        system: UndampedPlan {
            basis: config,
            s_start: s0,
            s_end: s1,
            weights,
            goal: b1,
            amplitude: a1,
        },
        new_goal: b2 + a2,
        new_amplitude: a2,
    });
    let plan = plan(vec![dof]);
    let mut sup = Supervisor::new(&plan, T, &[DofState::at_rest(b1 + a1)], None).unwrap();
    let samples = run(&mut sup, 0, DT, (6.0 * T / DT) as usize);
    let events = sup.events();
    assert_eq!(events.len(), 3, "{events:?}");
    let (into, out) = (events[1], events[2]);
    assert_eq!(
        (into.from, into.to),
        (ActiveSystem::Damped, ActiveSystem::Transition(0))
    );
    assert_eq!(
        (out.from, out.to),
        (ActiveSystem::Transition(0), ActiveSystem::Damped)
    );
    assert!((into.t - 2.0 * T).abs() <= 1.5 * DT, "in at {}", into.t);
    assert!(
        into.phase < omega() * 1.5 * DT,
        "in at phase {}",
        into.phase
    );
    assert!((out.t - 2.5 * T).abs() < 0.01 * T, "out at {}", out.t);
    assert!((out.y - (b2 - a2)).abs() < 2e-3 * a1, "valley {}", out.y);
    let a_max = a1 * omega() * omega();
    for e in [into, out] {
        assert!((e.a_after - e.a_before).abs() < 1e-9 * a_max, "{e:?}");
    }
    let in_transition: Vec<&Sample> = samples
        .iter()
        .filter(|s| s.t > into.t && s.t < out.t)
        .collect();
    let dev = in_transition
        .iter()
        .map(|s| (s.y - y(s.phase).0).abs())
        .fold(0.0, f64::max);
    let jump = max_acc_jump(&samples, into.t - 0.05, out.t + 0.05);
    let late = samples
        .iter()
        .filter(|s| s.t >= 4.0 * T)
        .map(|s| (s.y - (b2 + a2 * s.phase.cos())).abs())
        .fold(0.0, f64::max);
    eprintln!(
        "transition: in t = {} s, out t = {} s, y = {}; deviation from the designed half-cycle {dev:e}, max |da| per step {jump:e} (a_max {a_max:e}), error on the new cosine after 4 T {late:e}",
        into.t, out.t, out.y
    );
    assert!(dev < 5e-3 * a1, "{dev}");
    assert!(jump <= 0.25 * a_max, "{jump}");
    assert!(late < 2e-3 * a2, "{late}");
}

#[test]
fn ending_brings_every_dof_to_rest_at_its_final_position() {
    let (b, a) = (0.3, 0.1);
    let mut dofs = vec![
        cosine_dof(&basis(), b, a, 0.0),
        cosine_dof(&basis(), -0.2, 0.05, 0.0),
    ];
    dofs[0].final_position = 0.25;
    dofs[1].final_position = -0.1;
    let plan = plan(dofs);
    let duration = 3.0 * T;
    let start = [DofState::at_rest(b + a), DofState::at_rest(-0.15)];
    let mut sup = Supervisor::new(&plan, T, &start, Some(duration)).unwrap();
    let samples = run(&mut sup, 0, DT, (duration / DT).round() as usize);
    let endings: Vec<_> = sup
        .events()
        .iter()
        .filter(|e| e.to == ActiveSystem::Ending)
        .collect();
    assert_eq!(endings.len(), 2, "{:?}", sup.events());
    let settle = 16.0 * (T / TAU) / ALPHA;
    let start_end = duration - plan.switching.ending_periods * T - settle;
    for e in &endings {
        assert!(
            e.t >= start_end - 1e-9 && e.t < start_end + 1.5 * DT,
            "{}",
            e.t
        );
        assert!(
            (e.a_after - e.a_before).abs() < 1e-9 * a * omega() * omega(),
            "{e:?}"
        );
    }
    let a_max = a * omega() * omega();
    let jump = max_acc_jump(&samples, start_end - 0.01, duration);
    let at_end: Vec<(f64, f64)> = (0..2)
        .map(|d| {
            (
                sup.position()[d] - plan.dofs[d].final_position,
                sup.velocity()[d],
            )
        })
        .collect();
    for _ in 0..(T / DT) as usize {
        sup.step(DT).unwrap();
    }
    let later: Vec<(f64, f64)> = (0..2)
        .map(|d| {
            (
                sup.position()[d] - plan.dofs[d].final_position,
                sup.velocity()[d],
            )
        })
        .collect();
    eprintln!(
        "ending: at duration (y - final, v) = {at_end:?}, one period later {later:?}, max |da| per step {jump:e} (a_max {a_max:e})"
    );
    assert!(jump <= 0.25 * a_max, "{jump}");
    for (d, &(e, v)) in at_end.iter().enumerate() {
        let amp = plan.dofs[d].damped.amplitude;
        assert!(
            e.abs() < 1e-3 * amp && v.abs() < 1e-2 * amp * omega(),
            "DOF {d}: {e} {v}"
        );
    }
    for (d, &(e, v)) in later.iter().enumerate() {
        let amp = plan.dofs[d].damped.amplitude;
        assert!(
            e.abs() < 1e-4 * amp && v.abs() < 1e-4 * amp * omega(),
            "DOF {d}: {e} {v}"
        );
    }
    assert_eq!(sup.active(), &[ActiveSystem::Ending, ActiveSystem::Ending]);
}

#[test]
fn moving_goal_translates_the_stroke_with_the_canonical_phase() {
    // y = b + A cos(phi) + s (phi - pi) / (2 pi): the same forcing as the
    // fixed cosine in the error coordinate, goal velocity s / T.
    let (b, a, s) = (0.3, 0.1, 0.04);
    let mut dof = cosine_dof(&basis(), b, a, 0.0);
    dof.damped.goal_per_cycle = s;
    let plan = plan(vec![dof]);
    let mut sup = Supervisor::new(&plan, T, &[DofState::at_rest(b + a)], None).unwrap();
    let samples = run(&mut sup, 0, DT, (5.0 * T / DT) as usize);
    assert_eq!(sup.events().len(), 1);
    let expected = |p: f64| b + a * p.cos() + s * (p - PI) / TAU;
    let err = samples
        .iter()
        .filter(|x| x.t >= 3.0 * T)
        .map(|x| (x.y - expected(x.phase)).abs())
        .fold(0.0, f64::max);
    // Mean velocity over the last period: s / T.
    let last: Vec<&Sample> = samples.iter().filter(|x| x.t >= 4.0 * T - 1e-9).collect();
    let mean_v = (last[last.len() - 1].y - last[0].y) / (last[last.len() - 1].t - last[0].t);
    eprintln!(
        "translation: error after 3 T {err:e}, mean velocity {mean_v} (expected {})",
        s / T
    );
    assert!(err < 2e-3 * a, "{err}");
    assert!((mean_v - s / T).abs() < 1e-3 * s / T, "{mean_v}");
}

#[test]
fn perturbation_is_pulled_back_without_further_jumps() {
    let (b, a) = (0.3, 0.1);
    let plan = plan(vec![cosine_dof(&basis(), b, a, 0.0)]);
    let mut sup = Supervisor::new(&plan, T, &[DofState::at_rest(b + a)], None).unwrap();
    run(&mut sup, 0, DT, (2.3 * T / DT) as usize);
    let before = (sup.position()[0], sup.velocity()[0]);
    sup.perturb(0, 0.2 * a, -0.5 * a * omega()).unwrap();
    assert!((sup.position()[0] - before.0 - 0.2 * a).abs() < 1e-15);
    assert!((sup.velocity()[0] - before.1 + 0.5 * a * omega()).abs() < 1e-15);
    let samples = run(&mut sup, 0, DT, (2.0 * T / DT) as usize);
    let (dy, dv) = max_steps(&samples);
    let a_max = a * omega() * omega();
    let recovered = samples
        .iter()
        .filter(|x| x.t >= sup.t() - T)
        .map(|x| (x.y - (b + a * x.phase.cos())).abs())
        .fold(0.0, f64::max);
    eprintln!(
        "perturbation: max step |dy| {dy:e}, |dv| {dv:e}; error one period later {recovered:e}"
    );
    // The pull-back is bounded by the damped system's own gains.
    let tau = T / TAU;
    let a_pert = ALPHA * BETA * 0.2 * a / (tau * tau) + ALPHA * 0.5 * a * omega() / tau + a_max;
    assert!(dy < 2.0 * a * omega() * DT && dv < a_pert * DT, "{dy} {dv}");
    assert!(recovered < 2e-3 * a, "{recovered}");
    assert_eq!(sup.events().len(), 1, "a perturbation is not a switch");
}

#[test]
fn period_change_is_followed_smoothly() {
    let (b, a) = (0.3, 0.1);
    let plan = plan(vec![cosine_dof(&basis(), b, a, 0.0)]);
    let mut sup = Supervisor::new(&plan, T, &[DofState::at_rest(b + a)], None).unwrap();
    run(&mut sup, 0, DT, (2.0 * T / DT) as usize);
    let t_new = 1.5;
    sup.set_period(t_new).unwrap();
    let samples = run(&mut sup, 0, DT, (6.0 * t_new / DT) as usize);
    let (dy, dv) = max_steps(&samples);
    let w_new = TAU / t_new;
    // Valleys (v - to +) in the last three periods: their spacing is the new period.
    let valleys: Vec<f64> = samples
        .windows(2)
        .filter(|w| w[0].v < 0.0 && w[1].v >= 0.0 && w[1].t > sup.t() - 3.5 * t_new)
        .map(|w| w[1].t)
        .collect();
    let spacing = (valleys[valleys.len() - 1] - valleys[0]) / (valleys.len() - 1) as f64;
    let err = samples
        .iter()
        .filter(|x| x.t >= sup.t() - t_new)
        .map(|x| (x.y - (b + a * x.phase.cos())).abs())
        .fold(0.0, f64::max);
    eprintln!(
        "period change 2 -> 1.5 s: max step |dy| {dy:e}, |dv| {dv:e}, valley spacing {spacing}, error on the cosine {err:e}, period {}",
        sup.period()
    );
    assert!(
        dy < 1.05 * a * w_new * DT && dv < 1.05 * a * w_new * w_new * DT,
        "{dy} {dv}"
    );
    assert!((spacing - t_new).abs() < 2.0 * DT, "{spacing}");
    assert!(err < 3e-3 * a, "{err}");
}

#[test]
fn amplitude_scale_and_goal_shift_move_the_stroke() {
    let (b, a) = (0.3, 0.1);
    let plan = plan(vec![cosine_dof(&basis(), b, a, 0.0)]);
    let mut sup = Supervisor::new(&plan, T, &[DofState::at_rest(b + a)], None).unwrap();
    run(&mut sup, 0, DT, (2.0 * T / DT) as usize);
    sup.set_amplitude_scale(1.5).unwrap();
    sup.set_goal_shift(0, -0.05).unwrap();
    let samples = run(&mut sup, 0, DT, (6.0 * T / DT) as usize);
    let (dy, dv) = max_steps(&samples);
    let err = samples
        .iter()
        .filter(|x| x.t >= sup.t() - T)
        .map(|x| (x.y - (b - 0.05 + 1.5 * a * x.phase.cos())).abs())
        .fold(0.0, f64::max);
    eprintln!(
        "K = 1.5, D = -0.05: error on b + D + K A cos {err:e}, max step |dy| {dy:e} |dv| {dv:e}"
    );
    assert!(err < 3e-3 * a, "{err}");
    assert!(
        dy < 1.6 * a * omega() * DT && dv < 2.0 * a * omega() * omega() * DT,
        "{dy} {dv}"
    );
}
