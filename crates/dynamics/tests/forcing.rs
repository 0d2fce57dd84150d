//! Forcing term (eq. 4) and the exact inversion of both systems.

use cyclic_dynamics::{
    DampedSystem, DofState, Error, TransformationSystem, UndampedSystem, forcing, forcing_unchecked,
};
use proptest::prelude::*;

#[test]
fn forcing_is_the_scaled_weighted_mean() {
    // Normalised features of a partition of unity: f / A is a convex
    // combination of the weights.
    let weights = [1.0, -2.0, 4.0, 0.5];
    let psi = [0.1, 0.2, 0.3, 0.4];
    let f = forcing(&weights, &psi, 0.5).expect("valid test input");
    let exact = 0.5 * (0.1 - 0.4 + 1.2 + 0.2);
    assert!((f - exact).abs() < 1e-15, "{f} vs {exact}");
    // Constant weights give A * w whatever the features.
    let f = forcing(&[3.0; 4], &psi, 2.0).expect("valid test input");
    assert!((f - 6.0).abs() < 1e-14);
    assert_eq!(
        forcing_unchecked(&weights, &psi, 0.5).to_bits(),
        forcing(&weights, &psi, 0.5)
            .expect("valid test input")
            .to_bits()
    );
    assert_eq!(
        forcing(&weights, &psi[..3], 1.0),
        Err(Error::LengthMismatch {
            weights: 4,
            features: 3
        })
    );
    assert_eq!(forcing(&[], &[], 1.0), Ok(0.0));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn target_inverts_acceleration(
        y in -2.0..2.0_f64,
        v in -5.0..5.0_f64,
        goal in -2.0..2.0_f64,
        goal_vel in -0.5..0.5_f64,
        tau in 0.02..2.0_f64,
        f in -50.0..50.0_f64,
        alpha in 1.0..40.0_f64,
    ) {
        let damped = DampedSystem::critically_damped(alpha).expect("valid test input");
        let state = DofState { y, v };
        let a = damped.acceleration(state, goal, goal_vel, tau, f);
        let back = damped.target(y, v, a, goal, goal_vel, tau);
        let scale = (alpha * damped.beta() * (goal - y)).abs()
            + (alpha * tau * (v - goal_vel)).abs()
            + f.abs();
        prop_assert!((back - f).abs() <= 8.0 * f64::EPSILON * scale, "{} vs {}", back, f);

        let undamped = UndampedSystem::new();
        let a = undamped.acceleration(state, goal, goal_vel, tau, f);
        let back = undamped.target(y, v, a, goal, goal_vel, tau);
        let scale = (goal - y).abs() + f.abs();
        prop_assert!((back - f).abs() <= 8.0 * f64::EPSILON * scale, "{} vs {}", back, f);
    }

    #[test]
    fn forcing_is_linear_in_weights_and_amplitude(
        weights in proptest::collection::vec(-10.0..10.0_f64, 1..60),
        amplitude in -3.0..3.0_f64,
    ) {
        let n = weights.len();
        let psi: Vec<f64> = (0..n).map(|i| 1.0 / n as f64 + 0.0 * i as f64).collect();
        let f = forcing(&weights, &psi, amplitude).expect("valid test input");
        let mean: f64 = weights.iter().sum::<f64>() / n as f64;
        let scale = weights.iter().map(|w| w.abs()).sum::<f64>() / n as f64 * amplitude.abs();
        prop_assert!((f - amplitude * mean).abs() <= 1e-13 * scale.max(1e-300));
    }
}
