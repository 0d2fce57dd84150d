//! Phase oscillator (eq. 3): wrapping, cycle count and absence of drift over
//! long runs, period changes, validation.

use cyclic_dynamics::{Error, PhaseOscillator};
use std::f64::consts::{PI, TAU};

#[test]
fn ten_million_steps_do_not_drift() {
    let (period, dt) = (1.9, 0.01);
    let mut osc = PhaseOscillator::new(0.0, period).expect("valid test input");
    let omega = TAU / period;
    let increment = omega * dt;
    // Plain summation of the same increment, for comparison.
    let mut naive = 0.0_f64;
    let mut worst = 0.0_f64;
    let total: u64 = 10_000_000;
    for n in 1..=total {
        osc.step(dt).expect("valid test input");
        naive += increment;
        let phi = osc.phase();
        assert!((0.0..TAU).contains(&phi), "step {n}: phi = {phi}");
        if n % 1_000_000 == 0 {
            // Analytic phase after n steps: n dt omega, split into cycles and phase.
            let theta = n as f64 * increment;
            let cycles = (theta / TAU).floor();
            let phi_ref = theta - cycles * TAU;
            let cycle_diff = osc.cycles() - cycles as i64;
            // Exact cycle count, unless the phase sits within one step of the wrap.
            let err = match cycle_diff {
                0 => phi - phi_ref,
                1 => phi + TAU - phi_ref,
                -1 => phi - TAU - phi_ref,
                _ => panic!("cycle count off by {cycle_diff}"),
            };
            if cycle_diff != 0 {
                assert!(phi_ref.min(TAU - phi_ref) < increment);
            }
            worst = worst.max(err.abs());
        }
    }
    let t = total as f64 * dt;
    assert_eq!(osc.cycles(), (t / period).floor() as i64); // 52631 cycles
    let naive_err = (naive - total as f64 * increment).abs();
    eprintln!(
        "1e7 steps: cycles {} , max phase error {worst:.3e} rad (plain summation {naive_err:.3e} rad)",
        osc.cycles()
    );
    // The reference itself carries ~1e-10 rad of rounding at 3.3e5 rad.
    assert!(worst < 1e-9, "{worst}");
    let unwrapped = osc.unwrapped_phase();
    assert!((unwrapped - total as f64 * increment).abs() < 1e-9);
}

#[test]
fn period_change_keeps_the_phase_continuous() {
    let mut osc = PhaseOscillator::new(-PI / 2.0, 2.0).expect("valid test input");
    assert_eq!(osc.cycles(), -1);
    assert!((osc.phase() - 1.5 * PI).abs() < 1e-15);
    assert!((osc.unwrapped_phase() + PI / 2.0).abs() < 1e-15);
    for _ in 0..50 {
        osc.step(0.01).expect("valid test input"); // 0.5 s at T = 2: a quarter cycle
    }
    assert_eq!(osc.cycles(), 0);
    assert!(osc.phase() < 1e-12 || TAU - osc.phase() < 1e-12);
    let before = osc.unwrapped_phase();
    osc.set_period(0.5).expect("valid test input");
    assert!((osc.unwrapped_phase() - before).abs() < 1e-15);
    assert!((osc.tau() - 0.5 / TAU).abs() < 1e-16);
    assert!((osc.omega() - 4.0 * PI).abs() < 1e-14);
    for _ in 0..25 {
        osc.step(0.01).expect("valid test input"); // 0.25 s at T = 0.5: half a cycle
    }
    assert!((osc.unwrapped_phase() - before - PI).abs() < 1e-12);
    // A step longer than several periods.
    let start = osc.unwrapped_phase();
    osc.step(1.3).expect("valid test input"); // 2.6 cycles
    assert!((osc.unwrapped_phase() - start - 2.6 * TAU).abs() < 1e-12);
    assert!((0.0..TAU).contains(&osc.phase()));
}

#[test]
fn set_unwrapped_phase_round_trips() {
    let mut osc = PhaseOscillator::new(0.0, 1.0).expect("valid test input");
    for theta in [-1e-300, -7.0 * PI, -TAU, 0.0, 3.0, TAU, 123.456] {
        osc.set_unwrapped_phase(theta).expect("valid test input");
        assert!((0.0..TAU).contains(&osc.phase()), "{theta}");
        assert!((osc.unwrapped_phase() - theta).abs() < 1e-13 * theta.abs().max(1.0));
    }
}

#[test]
fn invalid_inputs_are_errors() {
    for bad in [0.0, -1.9, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            PhaseOscillator::new(0.0, bad),
            Err(Error::InvalidPeriod { .. })
        ));
    }
    assert!(matches!(
        PhaseOscillator::new(f64::NAN, 1.0),
        Err(Error::NonFinite { .. })
    ));
    let mut osc = PhaseOscillator::new(1.0, 1.0).expect("valid test input");
    let before = osc.clone();
    assert!(matches!(
        osc.step(-0.01),
        Err(Error::InvalidTimeStep { .. })
    ));
    assert!(matches!(
        osc.step(f64::NAN),
        Err(Error::InvalidTimeStep { .. })
    ));
    assert!(matches!(
        osc.set_period(0.0),
        Err(Error::InvalidPeriod { .. })
    ));
    assert!(osc.set_unwrapped_phase(f64::INFINITY).is_err());
    assert_eq!(osc, before);
}
