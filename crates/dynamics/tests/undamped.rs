//! Undamped start-up system (eq. 7) with `f_hat = 0`: a harmonic oscillator of
//! angular frequency `omega = 1 / tau`; its energy must neither drift nor grow.

use cyclic_dynamics::{DofState, Integrator, TransformationSystem, UndampedSystem};
use std::f64::consts::TAU;

const PERIOD: f64 = 1.9;
const DT: f64 = 0.01;
const STEPS: usize = 100_000;

/// Energy per unit mass `(v^2 + omega^2 e^2) / 2`, `e = y - g`.
fn energy(state: DofState, goal: f64, omega: f64) -> f64 {
    let e = state.y - goal;
    0.5 * (state.v * state.v + omega * omega * e * e)
}

/// Runs `STEPS` steps; returns the energies after every step.
fn run(integrator: Integrator, goal: f64, start: DofState) -> Vec<f64> {
    let system = UndampedSystem::new();
    let tau = PERIOD / TAU;
    let mut state = start;
    let mut energies = Vec::with_capacity(STEPS);
    for _ in 0..STEPS {
        integrator
            .step(&mut state, DT, |_, y, v| {
                system.acceleration(DofState { y, v }, goal, 0.0, tau, 0.0)
            })
            .expect("valid test input");
        energies.push(energy(state, goal, 1.0 / tau));
    }
    energies
}

#[test]
fn semi_implicit_euler_conserves_energy() {
    let (goal, start) = (0.25, DofState::new(0.55, 0.1));
    let omega = TAU / PERIOD;
    let e0 = energy(start, goal, omega);
    let energies = run(Integrator::SemiImplicitEuler, goal, start);
    // Symplectic Euler conserves the modified energy
    // Q = v^2 + omega^2 e^2 - omega^2 dt e v exactly (up to rounding), so the
    // energy oscillates within a band of relative width ~omega dt and never drifts.
    let band = omega * DT;
    let worst = energies
        .iter()
        .map(|e| (e / e0 - 1.0).abs())
        .fold(0.0, f64::max);
    // Drift: the band's envelope over the last period against the first.
    let per_period = (PERIOD / DT) as usize + 1;
    let envelope = |window: &[f64]| {
        let hi = window.iter().copied().fold(f64::MIN, f64::max);
        let lo = window.iter().copied().fold(f64::MAX, f64::min);
        (hi, lo)
    };
    let (hi0, lo0) = envelope(&energies[..per_period]);
    let (hi1, lo1) = envelope(&energies[STEPS - per_period..]);
    let drift = ((hi1 - hi0) / e0).abs().max(((lo1 - lo0) / e0).abs());
    eprintln!(
        "semi-implicit Euler, {STEPS} steps: max |E/E0 - 1| = {worst:.3e} (omega dt = {band:.3e}), envelope drift {drift:.3e}"
    );
    assert!(worst <= band, "{worst}");
    assert!(drift < 1e-3, "{drift}");

    // The modified energy itself, recomputed along a fresh run.
    let system = UndampedSystem::new();
    let tau = PERIOD / TAU;
    let k = omega * omega;
    let q = |s: DofState| {
        let e = s.y - goal;
        s.v * s.v + k * e * e - k * DT * e * s.v
    };
    let mut state = start;
    let q0 = q(state);
    let mut q_worst = 0.0_f64;
    for _ in 0..STEPS {
        Integrator::SemiImplicitEuler
            .step(&mut state, DT, |_, y, v| {
                system.acceleration(DofState { y, v }, goal, 0.0, tau, 0.0)
            })
            .expect("valid test input");
        q_worst = q_worst.max((q(state) / q0 - 1.0).abs());
    }
    eprintln!("semi-implicit Euler: modified energy max relative change {q_worst:.3e}");
    assert!(q_worst < 1e-10, "{q_worst}");
}

#[test]
fn rk4_energy_barely_decays() {
    let (goal, start) = (-1.0, DofState::new(-0.7, -0.4));
    let omega = TAU / PERIOD;
    let e0 = energy(start, goal, omega);
    let energies = run(Integrator::Rk4, goal, start);
    // RK4's amplification on the oscillator is 1 - (omega dt)^6 / 144 per step:
    // over 1e5 steps the energy falls by 2e5 (omega dt)^6 / 144 = 1.8e-6.
    let predicted = 2.0 * STEPS as f64 * (omega * DT).powi(6) / 144.0;
    let last = energies[STEPS - 1] / e0 - 1.0;
    let worst = energies
        .iter()
        .map(|e| (e / e0 - 1.0).abs())
        .fold(0.0, f64::max);
    eprintln!(
        "RK4, {STEPS} steps: E/E0 - 1 = {last:.3e} (predicted -{predicted:.3e}), max {worst:.3e}"
    );
    assert!(worst < 1e-3);
    assert!(last < 0.0, "RK4 does not gain energy");
    assert!(
        (last + predicted).abs() < 0.05 * predicted,
        "{last} vs {predicted}"
    );
}

#[test]
fn explicit_euler_would_pump_energy() {
    // Not offered by `Integrator`, on purpose. Explicit Euler,
    // `y += v dt; v += a(y_old) dt`, multiplies the energy of the oscillator by
    // exactly `1 + (omega dt)^2` per step: over the 1e5 steps above that is
    // `e^(1e5 * 1.09e-3) = e^109`. Shown here on 1000 steps (factor e^1.09 = 2.98).
    let system = UndampedSystem::new();
    let tau = PERIOD / TAU;
    let omega = 1.0 / tau;
    let mut state = DofState::new(1.0, 0.0);
    let e0 = energy(state, 0.0, omega);
    for _ in 0..1000 {
        let a = system.acceleration(state, 0.0, 0.0, tau, 0.0);
        state.y += state.v * DT;
        state.v += a * DT;
    }
    let growth = energy(state, 0.0, omega) / e0;
    let expected = (1.0 + (omega * DT).powi(2)).powi(1000);
    assert!(
        (growth / expected - 1.0).abs() < 1e-9,
        "{growth} vs {expected}"
    );
    assert!(growth > 2.9);
}
