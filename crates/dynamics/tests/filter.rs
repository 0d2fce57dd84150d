//! Live changes: a goal, amplitude or period step followed through the
//! first-order filters, and the smoothstep blend.

use cyclic_dynamics::{
    DampedSystem, DofState, Error, FilterConfig, GoalFilter, Integrator, ParameterFilter,
    PhaseOscillator, TransformationSystem, smoothstep, smoothstep_derivative,
};
use std::f64::consts::TAU;

const PERIOD: f64 = 1.9;
const DT: f64 = 0.001;

/// Largest per-step change of position, velocity and acceleration of an
/// unforced damped system at rest at 0 whose goal steps to `step` at t = 0,
/// fed raw or through a goal filter. Also returns the final state.
fn goal_step(filtered: bool, step: f64) -> ([f64; 3], DofState) {
    let system = DampedSystem::default();
    let tau = PERIOD / TAU;
    let time_constant = FilterConfig::default()
        .time_constant(PERIOD)
        .expect("valid test input");
    let mut goal = GoalFilter::new(0.0, time_constant).expect("valid test input");
    goal.set_target(step).expect("valid test input");
    let mut state = DofState::at_rest(0.0);
    let mut previous_a = 0.0; // at rest at the old goal
    let mut jumps = [0.0_f64; 3];
    for _ in 0..(4.0 * PERIOD / DT) as usize {
        let g = if filtered {
            goal.step(DT).expect("valid test input")
        } else {
            step
        };
        let before = state;
        let a = Integrator::SemiImplicitEuler
            .step(&mut state, DT, |_, y, v| {
                system.acceleration(DofState { y, v }, g, 0.0, tau, 0.0)
            })
            .expect("valid test input");
        jumps[0] = jumps[0].max((state.y - before.y).abs());
        jumps[1] = jumps[1].max((state.v - before.v).abs());
        jumps[2] = jumps[2].max((a - previous_a).abs());
        previous_a = a;
    }
    (jumps, state)
}

#[test]
fn goal_step_is_followed_smoothly_and_settles() {
    let step = 0.1;
    let tau = PERIOD / TAU;
    let system = DampedSystem::default();
    let (raw, raw_end) = goal_step(false, step);
    let (smooth, end) = goal_step(true, step);
    // A raw step jumps the acceleration by alpha beta dg / tau^2 = 27 m/s^2.
    let raw_jump = system.alpha() * system.beta() * step / (tau * tau);
    eprintln!(
        "goal step 0.1: per-step |dy|, |dv|, |da| raw {raw:?}, filtered {smooth:?}; raw jump {raw_jump:.3}"
    );
    assert!((raw[2] - raw_jump).abs() < 1e-9 * raw_jump);
    // Filtered: the goal moves at most at rate dg / T_f (its first step), so the
    // acceleration changes by at most alpha beta (dg dt / T_f) / tau^2 per step:
    // O(dt), no jump.
    let time_constant = FilterConfig::default()
        .time_constant(PERIOD)
        .expect("valid test input");
    let a_bound = raw_jump * DT / time_constant;
    assert!(smooth[2] <= 1.0001 * a_bound, "{smooth:?} vs {a_bound}");
    assert!(smooth[2] < 3e-3 * raw[2], "{smooth:?}");
    assert!(smooth[1] < 0.1 * raw[1], "{smooth:?}");
    assert!(smooth[0] < 0.5 * raw[0], "{smooth:?}");
    // Both settle at the new goal within four periods.
    for s in [raw_end, end] {
        assert!((s.y - step).abs() < 1e-6 * step, "{s:?}");
        assert!(s.v.abs() < 1e-5, "{s:?}");
    }
}

#[test]
fn filter_matches_its_exponential() {
    let mut filter = ParameterFilter::new(2.0, 0.3).expect("valid test input");
    filter.set_target(5.0).expect("valid test input");
    assert!((filter.rate() - 10.0).abs() < 1e-12);
    let mut t = 0.0;
    for dt in [0.01, 0.01, 0.05, 0.2, 1e-4] {
        let value = filter.step(dt).expect("valid test input");
        t += dt;
        let exact = 5.0 - 3.0 * (-t / 0.3_f64).exp();
        assert!((value - exact).abs() < 1e-14 * 5.0, "{value} vs {exact}");
    }
    // A step longer than the time constant never overshoots.
    filter.step(100.0).expect("valid test input");
    assert!(filter.value() <= 5.0 && (filter.value() - 5.0).abs() < 1e-12);
    filter.reset(-1.0).expect("valid test input");
    assert_eq!(filter.value().to_bits(), (-1.0_f64).to_bits());
    assert_eq!(filter.target().to_bits(), (-1.0_f64).to_bits());
}

#[test]
fn period_and_amplitude_changes_keep_the_motion_smooth() {
    // A cyclic motion driven by the exact cosine forcing of amplitude A at
    // period T; mid-run A and T are changed through filters. The reproduced
    // position and velocity stay continuous and the motion settles on the new
    // cosine.
    let system = DampedSystem::default();
    let (alpha, beta) = (system.alpha(), system.beta());
    let forcing = |amplitude: f64, phi: f64| {
        amplitude * (-phi.cos() + alpha * (beta * phi.cos() - phi.sin()))
    };
    let config = FilterConfig::default();
    let mut period = ParameterFilter::new(
        PERIOD,
        config.time_constant(PERIOD).expect("valid test input"),
    )
    .expect("valid test input");
    let mut amplitude =
        ParameterFilter::new(0.1, config.time_constant(PERIOD).expect("valid test input"))
            .expect("valid test input");
    let mut osc = PhaseOscillator::new(0.0, PERIOD).expect("valid test input");
    let mut state = DofState::at_rest(0.1);
    let mut previous = state;
    let mut previous_a = 0.0;
    let (mut worst_dv, mut worst_da) = (0.0_f64, 0.0_f64);
    let steps_per_period = (PERIOD / DT) as usize;
    for k in 0..12 * steps_per_period {
        if k == 2 * steps_per_period {
            period.set_target(1.2).expect("valid test input");
            amplitude.set_target(0.15).expect("valid test input");
        }
        osc.set_period(period.step(DT).expect("valid test input"))
            .expect("valid test input");
        let a_amp = amplitude.step(DT).expect("valid test input");
        let (phi, tau) = (osc.phase(), osc.tau());
        let a = Integrator::SemiImplicitEuler
            .step(&mut state, DT, |_, y, v| {
                system.acceleration(DofState { y, v }, 0.0, 0.0, tau, forcing(a_amp, phi))
            })
            .expect("valid test input");
        osc.step(DT).expect("valid test input");
        if k > 0 {
            worst_dv = worst_dv.max((state.v - previous.v).abs());
            worst_da = worst_da.max((a - previous_a).abs());
        }
        previous = state;
        previous_a = a;
    }
    // Steady state at the new period: a cosine of amplitude 0.15 at T = 1.2,
    // peak velocity 0.15 * 2 pi / 1.2 = 0.785 m/s, peak acceleration 4.1 m/s^2.
    let phi = osc.phase();
    let exact_y = 0.15 * phi.cos();
    let exact_v = -0.15 * phi.sin() / osc.tau();
    eprintln!(
        "period 1.9 -> 1.2 s, amplitude 0.1 -> 0.15: max per-step |dv| {worst_dv:.3e}, |da| {worst_da:.3e}; end error y {:.3e} v {:.3e}",
        state.y - exact_y,
        state.v - exact_v
    );
    // Per-step changes stay of the order of the steady ones (a_max dt, jerk_max dt).
    assert!(worst_dv < 4.2 * DT * 1.5, "{worst_dv}");
    assert!(worst_da < 22.0 * DT * 1.5, "{worst_da}");
    assert!((state.y - exact_y).abs() < 2e-3 * 0.15);
    assert!((state.v - exact_v).abs() < 5e-3 * 0.785);
}

#[test]
fn smoothstep_blends() {
    assert_eq!(smoothstep(0.0).to_bits(), 0.0_f64.to_bits());
    assert_eq!(smoothstep(1.0).to_bits(), 1.0_f64.to_bits());
    assert!((smoothstep(0.5) - 0.5).abs() < 1e-16);
    assert!((smoothstep(0.25) - 0.15625).abs() < 1e-16);
    assert_eq!(smoothstep(-3.0).to_bits(), 0.0_f64.to_bits());
    assert_eq!(smoothstep(7.0).to_bits(), 1.0_f64.to_bits());
    let mut previous = 0.0;
    for k in 1..=1000 {
        let s = k as f64 / 1000.0;
        let value = smoothstep(s);
        assert!(value >= previous);
        // Derivative against a central difference.
        let h = 1e-6;
        let numeric = (smoothstep(s + h) - smoothstep(s - h)) / (2.0 * h);
        if s < 1.0 - h {
            assert!((numeric - smoothstep_derivative(s)).abs() < 1e-8);
        }
        previous = value;
    }
    assert_eq!(smoothstep_derivative(0.0).to_bits(), 0.0_f64.to_bits());
    assert_eq!(smoothstep_derivative(1.0).to_bits(), 0.0_f64.to_bits());
    assert_eq!(smoothstep_derivative(2.0).to_bits(), 0.0_f64.to_bits());
}

#[test]
fn filters_validate() {
    for bad in [0.0, -1.0, f64::NAN] {
        assert!(matches!(
            ParameterFilter::new(0.0, bad),
            Err(Error::InvalidTimeConstant { .. })
        ));
        let config = FilterConfig {
            time_constant_periods: bad,
        };
        assert!(config.time_constant(1.0).is_err());
        assert!(FilterConfig::default().time_constant(bad).is_err());
    }
    let mut filter = ParameterFilter::new(0.0, 1.0).expect("valid test input");
    assert!(matches!(
        filter.set_target(f64::NAN),
        Err(Error::NonFinite { .. })
    ));
    assert!(matches!(
        filter.step(0.0),
        Err(Error::InvalidTimeStep { .. })
    ));
    assert!(filter.set_time_constant(-2.0).is_err());
    assert!(ParameterFilter::new(f64::INFINITY, 1.0).is_err());
    let cfg: FilterConfig = serde_json::from_str("{}").expect("valid test input");
    assert_eq!(cfg, FilterConfig::default());
    assert!(serde_json::from_str::<FilterConfig>(r#"{"tau": 1}"#).is_err());
}

#[test]
fn filter_settles_on_the_target_bits_in_finite_time() {
    // A gain of 1e-3 leaves the value stuck up to 500 ulp short of the target
    // without the final snap.
    let mut f = ParameterFilter::new(1.0, 1.0).expect("valid test input");
    f.set_target(1.8).expect("valid test input");
    let mut steps = 0;
    let mut previous = f.value();
    while !f.is_settled() {
        let v = f.step(1e-3).expect("valid test input");
        // Monotone, never past the target.
        assert!(v >= previous && v <= 1.8, "{v}");
        previous = v;
        steps += 1;
        assert!(steps < 100_000, "not settled after {steps} steps: {v}");
    }
    assert_eq!(f.value().to_bits(), 1.8_f64.to_bits());
    // e^-(t / 1 s) from 0.8 down to about 500 ulp of 1.8 (1e-13): t = 29 s.
    assert!((25_000..35_000).contains(&steps), "{steps}");
}
