//! Exact discretization: unforced and linearly forced runs against analytic
//! solutions for any step (also `dt > tau`), energy conservation of the
//! undamped system, second order for the cosine's forcing term (against
//! semi-implicit Euler and RK4), the moving goal, determinism, validation.

use cyclic_dynamics::{
    DampedSystem, DofState, Error, ExactStep, Integrator, TransformationSystem, UndampedSystem,
};
use proptest::prelude::*;
use std::f64::consts::TAU;

/// Homogeneous solution of `e'' + gamma e' + kappa e = 0` in scaled time `s`
/// from `e(0) = e0`, `e'(0) = w0`: returns `(e(s), e'(s))`, per regime.
fn homogeneous(kappa: f64, gamma: f64, e0: f64, w0: f64, s: f64) -> (f64, f64) {
    let half = 0.5 * gamma;
    let d = half * half - kappa;
    if d == 0.0 {
        // Double root lambda = -gamma / 2.
        let lambda = -half;
        let c = w0 - lambda * e0;
        let exp = (lambda * s).exp();
        ((e0 + c * s) * exp, (c + lambda * (e0 + c * s)) * exp)
    } else if d > 0.0 {
        let (l1, l2) = (-half + d.sqrt(), -half - d.sqrt());
        // e = c1 e^(l1 s) + c2 e^(l2 s).
        let c1 = (w0 - l2 * e0) / (l1 - l2);
        let c2 = (l1 * e0 - w0) / (l1 - l2);
        let (x1, x2) = ((l1 * s).exp(), (l2 * s).exp());
        (c1 * x1 + c2 * x2, c1 * l1 * x1 + c2 * l2 * x2)
    } else {
        let (sigma, omega) = (-half, (-d).sqrt());
        let (a, b) = (e0, (w0 - sigma * e0) / omega);
        let exp = (sigma * s).exp();
        let (c, sn) = ((omega * s).cos(), (omega * s).sin());
        (
            exp * (a * c + b * sn),
            exp * ((sigma * a + omega * b) * c + (sigma * b - omega * a) * sn),
        )
    }
}

/// Solution for the linear forcing `f(s) = f0 + f1 s` (scaled time): the
/// particular solution `p0 + p1 s`, `p1 = f1 / kappa`,
/// `p0 = (f0 - gamma p1) / kappa`, plus the homogeneous rest.
fn linearly_forced(kappa: f64, gamma: f64, x0: (f64, f64), f: (f64, f64), s: f64) -> (f64, f64) {
    let p1 = f.1 / kappa;
    let p0 = (f.0 - gamma * p1) / kappa;
    let (h, hd) = homogeneous(kappa, gamma, x0.0 - p0, x0.1 - p1, s);
    (h + p0 + p1 * s, hd + p1)
}

/// The systems under test: `(name, step, kappa, gamma)`.
fn systems(tau: f64, dt: f64) -> Vec<(&'static str, ExactStep, f64, f64)> {
    let mut out = Vec::new();
    for (name, alpha, beta) in [
        ("critical", 10.0, 2.5),
        ("over-damped", 10.0, 1.0),
        ("under-damped", 10.0, 10.0),
        ("near-critical", 10.0, 2.5 * (1.0 + 1e-9)),
    ] {
        let step = ExactStep::damped(alpha, beta, tau, dt).expect("valid test input");
        out.push((name, step, alpha * beta, alpha));
    }
    let step = ExactStep::undamped(tau, dt).expect("valid test input");
    out.push(("undamped", step, 1.0, 0.0));
    out
}

/// Largest error of the state over a run, `|de| + tau |de'|`, relative to the
/// state's current size `|e| + tau |e'|` until that falls below `1e-30` of the
/// initial size, for the forcing `f = f0 + f1 t / tau`.
/// The goal is at zero: `y` is stored absolutely, so with a goal `g` the
/// relative accuracy of a small `e` is limited to `eps |g| / |e|`.
fn worst_relative_error(
    step: &ExactStep,
    kappa: f64,
    gamma: f64,
    tau: f64,
    forcing: (f64, f64),
    steps: usize,
) -> f64 {
    let (goal, e0, v0) = (0.0, 1.0, -0.7);
    let dt = step.dt();
    let mut state = DofState::new(goal + e0, v0);
    let size0 = e0.abs() + (tau * v0).abs();
    let mut worst = 0.0_f64;
    for n in 0..steps {
        let (s0, s1) = (n as f64 * dt / tau, (n + 1) as f64 * dt / tau);
        let f_now = forcing.0 + forcing.1 * s0;
        let f_next = forcing.0 + forcing.1 * s1;
        step.advance(&mut state, goal, 0.0, f_now, f_next);
        let (e, w) = linearly_forced(kappa, gamma, (e0, tau * v0), forcing, s1);
        let size = e.abs() + w.abs();
        if size < 1e-30 * size0 {
            break;
        }
        let err = (state.y - goal - e).abs() + (tau * state.v - w).abs();
        worst = worst.max(err / size);
    }
    worst
}

/// Rounding level after `steps` steps of scaled length `theta`: `1e-12`, or
/// for long runs `2 n eps (1 + gamma s / 2)`, `s = n theta`: a rounding error
/// `eps |x_j|` made at step `j` grows relative to the solution by at most the
/// factor `1 + (gamma / 2)(s - s_j)` of the (critically) damped modes.
fn rounding_level(steps: usize, theta: f64, gamma: f64) -> f64 {
    let n = steps as f64;
    1e-12_f64.max(2.0 * n * f64::EPSILON * (1.0 + 0.5 * gamma * n * theta))
}

#[test]
fn unforced_matches_the_analytic_solution_for_any_step() {
    let tau = 1.9 / TAU;
    for dt in [1e-4, 0.001, 0.01, 0.1, 0.5 * tau, tau, 2.5 * tau, 3.0] {
        let steps = ((6.0 / dt) as usize).clamp(40, 20_000);
        for (name, step, kappa, gamma) in systems(tau, dt) {
            let worst = worst_relative_error(&step, kappa, gamma, tau, (0.0, 0.0), steps);
            eprintln!(
                "unforced {name:13} dt {dt:.3e} ({steps:5} steps): relative error {worst:.2e}"
            );
            assert!(
                worst < rounding_level(steps, dt / tau, gamma),
                "{name} dt {dt}: {worst:e}"
            );
        }
    }
}

#[test]
fn linear_forcing_is_exact_for_any_step() {
    // The first-order hold is exact for forcing linear in time.
    let tau = 2.0 / TAU; // T = 2 s
    for dt in [0.001, 0.01, 0.2, tau, 2.0] {
        let steps = ((4.0 / dt) as usize).clamp(40, 4000);
        for (name, step, kappa, gamma) in systems(tau, dt) {
            for forcing in [(3.0, 0.0), (-2.0, 0.4)] {
                let worst = worst_relative_error(&step, kappa, gamma, tau, forcing, steps);
                eprintln!("forcing {forcing:?} {name:13} dt {dt:.3e}: relative error {worst:.2e}");
                assert!(
                    worst < rounding_level(steps, dt / tau, gamma),
                    "{name} dt {dt} {forcing:?}: {worst:e}"
                );
            }
        }
    }
}

#[test]
fn undamped_conserves_energy_over_a_million_steps() {
    let (tau, dt, goal) = (1.9 / TAU, 0.01, 0.25);
    let step = ExactStep::undamped(tau, dt).expect("valid test input");
    let energy = |s: DofState| {
        let e = s.y - goal;
        e * e + tau * tau * s.v * s.v
    };
    let mut state = DofState::new(0.55, 0.1);
    let e0 = energy(state);
    let mut drift = 0.0_f64;
    let steps = 1_000_000;
    for _ in 0..steps {
        step.advance(&mut state, goal, 0.0, 0.0, 0.0);
        drift = drift.max((energy(state) / e0 - 1.0).abs());
    }
    // The phase after n steps is n dt / tau; compare with the analytic solution.
    let (e, w) = homogeneous(1.0, 0.0, 0.3, tau * 0.1, steps as f64 * dt / tau);
    let phase_error = ((state.y - goal - e).abs() + (tau * state.v - w).abs()) / e0.sqrt();
    eprintln!("undamped 1e6 steps: energy drift {drift:.2e}, state error {phase_error:.2e}");
    assert!(drift < 1e-9, "{drift:e}");
    assert!(phase_error < 1e-8, "{phase_error:e}");
}

/// The exact forcing term of `y = g + A cos(t / tau)` for the damped system:
/// `f = A (-cos + alpha (beta cos - sin))`.
fn cosine_forcing(system: &DampedSystem, amplitude: f64, phi: f64) -> f64 {
    let (alpha, beta) = (system.alpha(), system.beta());
    amplitude * (-phi.cos() + alpha * (beta * phi.cos() - phi.sin()))
}

/// Which integrator reproduces the cosine.
#[derive(Debug, Clone, Copy)]
enum Method {
    Exact,
    Euler,
    Rk4,
}

/// Largest and RMS error of the reproduced cosine, relative to `A`, over five
/// periods of `period` with step `dt`; the goal moves with `goal_vel`.
/// Returns `(max, rms, final error in error coordinates)`.
fn cosine_run(method: Method, period: f64, dt: f64, goal_vel: f64) -> (f64, f64, Vec<f64>) {
    let system = DampedSystem::default();
    let (tau, g0, amplitude) = (period / TAU, 0.4, 0.15);
    let step = ExactStep::for_system(&system, tau, dt).expect("valid test input");
    let steps = (5.0 * period / dt).round() as usize;
    let mut state = DofState::new(g0 + amplitude, goal_vel);
    let (mut worst, mut sum_sq) = (0.0_f64, 0.0);
    let mut errors = Vec::with_capacity(steps);
    for n in 0..steps {
        let t = n as f64 * dt;
        let goal = g0 + goal_vel * t;
        match method {
            Method::Exact => {
                let f_now = cosine_forcing(&system, amplitude, t / tau);
                let f_next = cosine_forcing(&system, amplitude, (t + dt) / tau);
                step.advance(&mut state, goal, goal_vel, f_now, f_next);
            }
            Method::Euler | Method::Rk4 => {
                let integrator = match method {
                    Method::Euler => Integrator::SemiImplicitEuler,
                    _ => Integrator::Rk4,
                };
                integrator
                    .step(&mut state, dt, |o, y, v| {
                        let f = cosine_forcing(&system, amplitude, (t + o) / tau);
                        let g = g0 + goal_vel * (t + o);
                        system.acceleration(DofState { y, v }, g, goal_vel, tau, f)
                    })
                    .expect("valid test input");
            }
        }
        let t1 = (n + 1) as f64 * dt;
        let goal1 = g0 + goal_vel * t1;
        let err = state.y - goal1 - amplitude * (t1 / tau).cos();
        errors.push(err);
        worst = worst.max(err.abs());
        sum_sq += err * err;
    }
    let rms = (sum_sq / steps as f64).sqrt();
    (worst / amplitude, rms / amplitude, errors)
}

#[test]
fn cosine_forcing_is_reproduced_to_second_order() {
    let period = 2.0;
    let per_period = [50, 100, 200, 400, 800];
    let errors: Vec<f64> = per_period
        .iter()
        .map(|&n| cosine_run(Method::Exact, period, period / n as f64, 0.0).0)
        .collect();
    let orders: Vec<f64> = errors.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
    let shown: Vec<String> = errors.iter().map(|e| format!("{e:.3e}")).collect();
    eprintln!("cosine exact: max errors/A {shown:?} orders {orders:.3?}");
    for p in &orders {
        assert!((p - 2.0).abs() < 0.1, "order {p}");
    }
    // dt = 0.01 s, T = 2 s, against semi-implicit Euler and RK4.
    let mut table = Vec::new();
    for method in [Method::Exact, Method::Euler, Method::Rk4] {
        let (max, rms, _) = cosine_run(method, period, 0.01, 0.0);
        eprintln!("cosine {method:?} dt 0.01 T 2: max error/A {max:.3e}, rms error/A {rms:.3e}");
        table.push(max);
    }
    let (exact, euler, rk4) = (table[0], table[1], table[2]);
    // Second order with a small constant: far below first-order Euler.
    assert!(exact < 1e-4, "{exact:e}");
    assert!(exact < euler / 50.0, "{exact:e} vs Euler {euler:e}");
    assert!(rk4 < exact, "{rk4:e} vs exact {exact:e}");
}

#[test]
fn moving_goal_is_a_still_goal_in_error_coordinates() {
    let (period, dt) = (2.0, 0.01);
    let (_, _, still) = cosine_run(Method::Exact, period, dt, 0.0);
    for gd in [0.05, -0.3] {
        let (max, _, moving) = cosine_run(Method::Exact, period, dt, gd);
        // The goal reaches |gd| 10 s = 3 m: rounding of y - g is ~ 1e-15 of that.
        let worst = still
            .iter()
            .zip(&moving)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        eprintln!("moving goal {gd}: max error/A {max:.3e}, differs from still by {worst:.2e}");
        assert!(worst < 1e-13 * (1.0 + gd.abs() * 5.0 * period), "{worst:e}");
    }
}

#[test]
fn advance_agrees_with_the_systems_acceleration() {
    // For a tiny step the exact step is the Taylor step of the system's own
    // acceleration: y1 = y + v dt + a dt^2 / 2 + O(dt^3).
    let (tau, dt) = (0.3, 1e-5);
    let damped = DampedSystem::new(8.0, 3.0).expect("valid test input");
    let exact_damped = ExactStep::for_system(&damped, tau, dt).expect("valid test input");
    let exact_undamped = ExactStep::undamped(tau, dt).expect("valid test input");
    let (y, v, g, gd, f) = (0.7, -0.4, 0.1, 0.2, 1.3);
    for (name, step, a) in [
        (
            "damped",
            exact_damped,
            damped.acceleration(DofState { y, v }, g, gd, tau, f),
        ),
        (
            "undamped",
            exact_undamped,
            UndampedSystem::new().acceleration(DofState { y, v }, g, gd, tau, f),
        ),
    ] {
        let mut state = DofState::new(y, v);
        step.advance(&mut state, g, gd, f, f);
        let y_taylor = y + v * dt + 0.5 * a * dt * dt;
        let a_fd = (state.v - v) / dt;
        eprintln!("{name}: a {a:.6e}, (v1 - v0)/dt {a_fd:.6e}");
        assert!(
            (state.y - y_taylor).abs() < 1e-3 * (a.abs() * dt * dt),
            "{name}"
        );
        assert!(
            (a_fd - a).abs() < 1e-3 * a.abs().max(1.0),
            "{name}: {a_fd} vs {a}"
        );
    }
}

#[test]
fn deterministic_and_update_is_consistent() {
    let (tau, dt) = (2.0 / TAU, 0.01);
    let run = |step: &ExactStep| {
        let mut state = DofState::new(0.2, 0.1);
        for n in 0..1000 {
            let f = (n as f64 * 0.01).sin();
            step.advance(&mut state, 0.05, 0.01, f, f + 0.001);
        }
        (state.y.to_bits(), state.v.to_bits())
    };
    let a = ExactStep::damped(10.0, 2.5, tau, dt).expect("valid test input");
    let b = ExactStep::damped(10.0, 2.5, tau, dt).expect("valid test input");
    assert_eq!(run(&a), run(&b));
    // Updating to other values and back gives the same bits as a fresh build.
    let mut c = ExactStep::damped(10.0, 2.5, 0.5, 0.002).expect("valid test input");
    c.update(tau, dt).expect("valid test input");
    assert_eq!(c, a);
    assert_eq!(run(&c), run(&a));
    c.update(tau, dt).expect("valid test input");
    assert_eq!(c, a);
    assert_eq!((c.tau(), c.dt()), (tau, dt));
    // Phi is the analytic critically damped transition at t = dt.
    let theta = dt / tau;
    let (e, w) = homogeneous(25.0, 10.0, 1.0, 0.0, theta);
    let phi = a.phi();
    assert!((phi[0][0] - e).abs() < 1e-15 && (phi[1][0] - w / tau).abs() < 1e-13);
    assert!(a.gamma0()[0] > 0.0 && a.gamma1()[0] > 0.0 && a.gamma1()[0] < a.gamma0()[0]);
}

#[test]
fn constructors_and_update_validate() {
    for tau in [0.0, -0.3, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            ExactStep::undamped(tau, 0.01),
            Err(Error::InvalidTau { .. })
        ));
    }
    for dt in [0.0, -0.01, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            ExactStep::damped(10.0, 2.5, 0.3, dt),
            Err(Error::InvalidTimeStep { .. })
        ));
    }
    assert!(matches!(
        ExactStep::damped(0.0, 2.5, 0.3, 0.01),
        Err(Error::InvalidGain { name: "alpha", .. })
    ));
    assert!(matches!(
        ExactStep::undamped(1e-300, 1e300),
        Err(Error::StepOutOfRange { .. })
    ));
    assert!(matches!(
        ExactStep::damped(1e200, 1e200, 0.3, 0.01),
        Err(Error::StepOutOfRange { .. })
    ));
    assert!(ExactStep::undamped(f64::NAN, f64::NAN).is_err());
    assert!(ExactStep::damped(10.0, 2.5, f64::NAN, f64::NAN).is_err());
    let mut step = ExactStep::undamped(0.3, 0.01).expect("valid test input");
    let before = step;
    assert!(step.update(-1.0, 0.01).is_err());
    assert!(step.update(0.3, f64::NAN).is_err());
    assert_eq!(step, before);
    let err = ExactStep::undamped(-2.0, 0.01).unwrap_err();
    assert_eq!(
        err.to_string(),
        "time constant tau must be positive and finite, got -2 s"
    );
    // Huge but finite steps decay (damped) or rotate (undamped) without overflow.
    let stiff = ExactStep::damped(10.0, 2.5, 1e-3, 1e3).expect("valid test input");
    let mut state = DofState::new(1.0, 1.0);
    stiff.advance(&mut state, 0.0, 0.0, 2.0, 2.0);
    // Converged to the static deflection f / (alpha beta) = 0.08.
    assert!(
        (state.y - 0.08).abs() < 1e-15 && state.v.abs() < 1e-12,
        "{state:?}"
    );
    // Extreme but representable scaled steps stay finite in every regime.
    for (alpha, beta, tau, dt) in [
        (1e150, 1e-151, 1e-100, 1e-2),
        (1e-3, 1e150, 1.0, 1e100),
        (1e100, 1e100, 1.0, 1e-150),
    ] {
        let step = ExactStep::damped(alpha, beta, tau, dt).expect("valid test input");
        let mut state = DofState::new(1.0, 0.0);
        step.advance(&mut state, 0.0, 0.0, 0.0, 0.0);
        let p = step.phi();
        assert!(p.iter().flatten().all(|x| x.is_finite()), "{step:?}");
        assert!(state.y.is_finite() && state.v.is_finite(), "{step:?}");
    }
}

/// One exact step against 4000 RK4 sub-steps of the system's own
/// acceleration, with the goal moving and the forcing linear over the step.
fn against_rk4(
    system: &dyn TransformationSystem,
    step: &ExactStep,
    start: DofState,
    f: (f64, f64),
) {
    let (g, gd) = (0.2, -0.3);
    let (tau, dt) = (step.tau(), step.dt());
    let mut exact = start;
    step.advance(&mut exact, g, gd, f.0, f.1);
    let n = 4000;
    let h = dt / n as f64;
    let mut reference = start;
    for k in 0..n {
        let t = k as f64 * h;
        Integrator::Rk4
            .step(&mut reference, h, |o, y, v| {
                let forcing = f.0 + (f.1 - f.0) * (t + o) / dt;
                system.acceleration(DofState { y, v }, g + gd * (t + o), gd, tau, forcing)
            })
            .expect("valid test input");
    }
    let scale = 1.0 + start.y.abs() + tau * start.v.abs() + f.0.abs() + f.1.abs();
    let err = (exact.y - reference.y).abs() + tau * (exact.v - reference.v).abs();
    assert!(err < 1e-8 * scale, "{exact:?} vs {reference:?}: {err:e}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn damped_step_matches_fine_rk4(
        alpha in 0.5..40.0_f64,
        beta in 0.05..20.0_f64,
        tau in 0.05..2.0_f64,
        theta in 1e-3..5.0_f64,
        y in -2.0..2.0_f64,
        v in -5.0..5.0_f64,
        f0 in -20.0..20.0_f64,
        f1 in -20.0..20.0_f64,
    ) {
        let system = DampedSystem::new(alpha, beta).expect("valid test input");
        let step = ExactStep::for_system(&system, tau, theta * tau).expect("valid test input");
        against_rk4(&system, &step, DofState::new(y, v), (f0, f1));
    }

    #[test]
    fn undamped_step_matches_fine_rk4_and_is_a_rotation(
        tau in 0.05..2.0_f64,
        theta in 1e-3..5.0_f64,
        y in -2.0..2.0_f64,
        v in -5.0..5.0_f64,
        f0 in -2.0..2.0_f64,
        f1 in -2.0..2.0_f64,
    ) {
        let step = ExactStep::undamped(tau, theta * tau).expect("valid test input");
        against_rk4(&UndampedSystem::new(), &step, DofState::new(y, v), (f0, f1));
        // In (e, tau e') Phi is the rotation by theta = dt / tau: orthogonal,
        // det 1 (angle rounding scaled by theta).
        let p = step.phi();
        let theta = step.dt() / tau;
        let tol = 4.0 * f64::EPSILON * (1.0 + theta);
        let (c, s) = (p[0][0], p[0][1] / tau);
        prop_assert!((c - theta.cos()).abs() < tol, "{c} vs {}", theta.cos());
        prop_assert!((s - theta.sin()).abs() < tol, "{s} vs {}", theta.sin());
        prop_assert!((p[1][1] - c).abs() < tol);
        prop_assert!((p[1][0] * tau + s).abs() < tol);
        let det = p[0][0] * p[1][1] - p[0][1] * p[1][0];
        prop_assert!((det - 1.0).abs() < 8.0 * f64::EPSILON, "det {det}");
    }
}
