//! Damped system (eq. 2): unforced critical damping against the analytic
//! solution, the exact forcing term of a cosine, the moving goal, convergence
//! orders of both integrators.

use cyclic_dynamics::{
    DampedConfig, DampedSystem, DofState, Error, Integrator, TransformationSystem,
};
use std::f64::consts::TAU;

const PERIOD: f64 = 1.9;

fn tau() -> f64 {
    PERIOD / TAU
}

/// Unforced critically damped error `e(t)`, `e'(t)` for `e(0) = e0`, `e'(0) = v0`:
/// double root `lambda = -alpha / (2 tau)`, `e = (e0 + (v0 - lambda e0) t) e^(lambda t)`.
fn critical(alpha: f64, tau: f64, e0: f64, v0: f64, t: f64) -> (f64, f64) {
    let lambda = -alpha / (2.0 * tau);
    let c = v0 - lambda * e0;
    let exp = (lambda * t).exp();
    ((e0 + c * t) * exp, (c + lambda * (e0 + c * t)) * exp)
}

/// Largest position error (relative to `scale`) of an unforced run over `duration`
/// with `n` steps, from `y0` at rest, goal `goal`.
fn unforced_error(integrator: Integrator, n: usize, duration: f64) -> f64 {
    let system = DampedSystem::default();
    let (tau, goal, y0) = (tau(), 0.3, 1.3);
    let dt = duration / n as f64;
    let mut state = DofState::at_rest(y0);
    let mut worst = 0.0_f64;
    for k in 1..=n {
        integrator
            .step(&mut state, dt, |_, y, v| {
                system.acceleration(DofState { y, v }, goal, 0.0, tau, 0.0)
            })
            .expect("valid test input");
        let (e, _) = critical(system.alpha(), tau, y0 - goal, 0.0, k as f64 * dt);
        worst = worst.max((state.y - goal - e).abs());
    }
    worst / (y0 - goal)
}

fn sci(values: &[f64]) -> String {
    let parts: Vec<String> = values.iter().map(|v| format!("{v:.3e}")).collect();
    parts.join(" ")
}

fn order(errors: &[f64]) -> Vec<f64> {
    errors.windows(2).map(|w| (w[0] / w[1]).log2()).collect()
}

#[test]
fn unforced_is_critically_damped_without_overshoot() {
    let system = DampedSystem::default();
    assert!((system.beta() - system.alpha() / 4.0).abs() < 1e-15);
    let (tau, goal) = (tau(), -0.2);
    for integrator in [Integrator::SemiImplicitEuler, Integrator::Rk4] {
        let mut state = DofState::at_rest(0.8);
        let mut previous = state.y - goal;
        for _ in 0..(3.0 * PERIOD / 0.01) as usize {
            integrator
                .step(&mut state, 0.01, |_, y, v| {
                    system.acceleration(DofState { y, v }, goal, 0.0, tau, 0.0)
                })
                .expect("valid test input");
            let e = state.y - goal;
            // Monotone approach from above, never below the goal.
            assert!(e >= -1e-12, "{integrator:?} overshoots: e = {e}");
            assert!(e <= previous + 1e-15, "{integrator:?} not monotone");
            previous = e;
        }
        // Three periods are 31 time constants 2 tau / alpha: converged.
        assert!((state.y - goal).abs() < 1e-9, "{integrator:?}: {}", state.y);
        assert!(state.v.abs() < 1e-8, "{integrator:?}: {}", state.v);
    }
}

#[test]
fn unforced_convergence_orders() {
    // Half a period covers the whole transient (16 time constants).
    let steps = [100, 200, 400, 800];
    for (integrator, expected) in [(Integrator::SemiImplicitEuler, 1.0), (Integrator::Rk4, 4.0)] {
        let errors: Vec<f64> = steps
            .iter()
            .map(|&n| unforced_error(integrator, n, 0.5 * PERIOD))
            .collect();
        let orders = order(&errors);
        eprintln!(
            "unforced {integrator:?}: errors {} orders {orders:.3?}",
            sci(&errors)
        );
        for p in &orders {
            assert!((p - expected).abs() < 0.25, "{integrator:?} order {p}");
        }
        // The finest pair is in the asymptotic range.
        let last = orders[orders.len() - 1];
        assert!((last - expected).abs() < 0.1, "{integrator:?} order {last}");
    }
}

/// The exact forcing term of `y = g + A cos(phi)`, `phi = t / tau`, from the
/// target formula: `y' = -A sin / tau`, `y'' = -A cos / tau^2`, so
/// `f = tau^2 y'' - alpha (beta (g - y) - tau y') = A (-cos + alpha (beta cos - sin))`.
fn cosine_forcing(alpha: f64, beta: f64, amplitude: f64, phi: f64) -> f64 {
    amplitude * (-phi.cos() + alpha * (beta * phi.cos() - phi.sin()))
}

/// Largest error of the damped system driven by the exact cosine forcing,
/// over `periods` periods with `n_per_period` steps each, relative to `A`.
/// The goal moves with velocity `goal_vel`.
fn cosine_error(integrator: Integrator, n_per_period: usize, periods: usize, goal_vel: f64) -> f64 {
    let system = DampedSystem::default();
    let (tau, g0, amplitude) = (tau(), 0.4, 0.15);
    let dt = PERIOD / n_per_period as f64;
    let mut state = DofState::new(g0 + amplitude, goal_vel);
    let mut worst = 0.0_f64;
    for k in 0..n_per_period * periods {
        let t = k as f64 * dt;
        integrator
            .step(&mut state, dt, |offset, y, v| {
                let time = t + offset;
                let f = cosine_forcing(system.alpha(), system.beta(), amplitude, time / tau);
                let goal = g0 + goal_vel * time;
                system.acceleration(DofState { y, v }, goal, goal_vel, tau, f)
            })
            .expect("valid test input");
        let t1 = (k + 1) as f64 * dt;
        let exact = g0 + goal_vel * t1 + amplitude * (t1 / tau).cos();
        worst = worst.max((state.y - exact).abs());
    }
    worst / amplitude
}

#[test]
fn exact_cosine_forcing_is_matched_by_the_target_formula() {
    let system = DampedSystem::default();
    let (tau, g, amplitude) = (tau(), 0.4, 0.15);
    for k in 0..64 {
        let phi = k as f64 * TAU / 64.0;
        let y = g + amplitude * phi.cos();
        let v = -amplitude * phi.sin() / tau;
        let a = -amplitude * phi.cos() / (tau * tau);
        let f = system.target(y, v, a, g, 0.0, tau);
        let exact = cosine_forcing(system.alpha(), system.beta(), amplitude, phi);
        // f/A = -cos + alpha (beta cos - sin) has magnitude up to ~27.
        assert!(
            (f - exact).abs() < 1e-13 * 30.0 * amplitude,
            "{f} vs {exact}"
        );
    }
}

#[test]
fn exact_cosine_forcing_reproduces_the_cosine() {
    let per_period = [100, 200, 400, 800];
    for (integrator, expected, bound) in [
        (Integrator::SemiImplicitEuler, 1.0, 0.02),
        (Integrator::Rk4, 4.0, 1e-5),
    ] {
        let errors: Vec<f64> = per_period
            .iter()
            .map(|&n| cosine_error(integrator, n, 5, 0.0))
            .collect();
        let orders = order(&errors);
        eprintln!(
            "cosine {integrator:?}: errors/A {} orders {orders:.3?}",
            sci(&errors)
        );
        assert!(errors[0] < bound, "{integrator:?}: {}", errors[0]);
        for p in &orders {
            assert!((p - expected).abs() < 0.25, "{integrator:?} order {p}");
        }
        // The finest pair is in the asymptotic range.
        let last = orders[orders.len() - 1];
        assert!((last - expected).abs() < 0.1, "{integrator:?} order {last}");
    }
}

#[test]
fn moving_goal_is_tracked_in_error_coordinates() {
    // y = g0 + gd t + A cos(t / tau): the same forcing term, the goal moving.
    let gd = 0.05; // m/s, a sideways sweep
    for (integrator, n, bound) in [
        (Integrator::SemiImplicitEuler, 1000, 5e-3),
        (Integrator::Rk4, 200, 1e-6),
    ] {
        let moving = cosine_error(integrator, n, 5, gd);
        let still = cosine_error(integrator, n, 5, 0.0);
        eprintln!("moving goal {integrator:?}: error/A {moving:.3e} (still goal {still:.3e})");
        assert!(moving < bound, "{integrator:?}: {moving}");
    }
    // Without the goal velocity the system lags the goal by alpha tau gd / (alpha beta)
    // = tau gd / beta in steady state: the error coordinates matter.
    let system = DampedSystem::default();
    let tau = tau();
    let mut state = DofState::new(0.0, gd);
    let dt = 0.001;
    let steps = (3.0 * PERIOD / dt) as usize;
    for k in 0..steps {
        let t = k as f64 * dt;
        Integrator::Rk4
            .step(&mut state, dt, |o, y, v| {
                system.acceleration(DofState { y, v }, gd * (t + o), 0.0, tau, 0.0)
            })
            .expect("valid test input");
    }
    let lag = gd * steps as f64 * dt - state.y;
    let expected = tau * gd / system.beta();
    assert!(
        (lag - expected).abs() < 1e-6 * expected.max(1.0),
        "{lag} vs {expected}"
    );
}

#[test]
fn with_still_goal_it_is_eq_2() {
    let system = DampedSystem::new(12.0, 3.0).expect("valid test input");
    let (alpha, beta) = (system.alpha(), system.beta());
    for k in 0..50 {
        let x = k as f64;
        let (y, v, g, tau, f) = (
            (0.37 * x).sin(),
            (0.11 * x).cos() * 2.0,
            0.1 * x - 2.0,
            0.1 + 0.02 * x,
            (0.7 * x).sin() * 5.0,
        );
        // Eq. 2 as written: tau z' = alpha (beta (g - y) - z) + f, z = tau y', y'' = z' / tau.
        let z = tau * v;
        let z_dot = (alpha * (beta * (g - y) - z) + f) / tau;
        let eq2 = z_dot / tau;
        let a = system.acceleration(DofState { y, v }, g, 0.0, tau, f);
        let scale = (alpha * beta * (g - y)).abs() + (alpha * z).abs() + f.abs();
        assert!(
            (a - eq2).abs() <= 1e-14 * scale / (tau * tau),
            "{a} vs {eq2}"
        );
    }
}

#[test]
fn constructors_validate() {
    assert!(matches!(
        DampedSystem::new(0.0, 2.5),
        Err(Error::InvalidGain { name: "alpha", .. })
    ));
    assert!(matches!(
        DampedSystem::new(10.0, f64::NAN),
        Err(Error::InvalidGain { name: "beta", .. })
    ));
    assert!(DampedSystem::new(-1.0, 2.5).is_err());
    assert!(DampedSystem::new(f64::INFINITY, 2.5).is_err());
    assert!(DampedSystem::critically_damped(8.0).is_ok());
    let err = DampedSystem::new(-3.0, 1.0).unwrap_err();
    assert_eq!(
        err.to_string(),
        "gain `alpha` must be positive and finite, got -3"
    );
    let mut state = DofState::at_rest(0.0);
    for dt in [0.0, -0.01, f64::NAN, f64::INFINITY] {
        for integrator in [Integrator::SemiImplicitEuler, Integrator::Rk4] {
            let r = integrator.step(&mut state, dt, |_, _, _| panic!("must not be called"));
            assert!(matches!(r, Err(Error::InvalidTimeStep { .. })));
        }
    }
}

#[test]
fn serde_goes_through_validation() {
    let system: DampedSystem = serde_json::from_str(r#"{"alpha": 8.0}"#).expect("valid test input");
    assert_eq!((system.alpha(), system.beta()), (8.0, 2.5));
    assert!(serde_json::from_str::<DampedSystem>(r#"{"alpha": -8.0}"#).is_err());
    assert!(serde_json::from_str::<DampedConfig>(r#"{"alpha": 8.0, "gamma": 1}"#).is_err());
    let json = serde_json::to_string(&DampedSystem::default()).expect("valid test input");
    assert_eq!(json, r#"{"alpha":10.0,"beta":2.5}"#);
    let integrator: Integrator = serde_json::from_str(r#""rk4""#).expect("valid test input");
    assert_eq!(integrator, Integrator::Rk4);
    assert_eq!(
        serde_json::to_string(&Integrator::default()).expect("valid test input"),
        r#""semi_implicit_euler""#
    );
}
