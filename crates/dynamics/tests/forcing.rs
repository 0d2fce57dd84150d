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

/// Weights of DOF `d`, kernel `i`: distinct, mixed signs.
fn table_weight(d: usize, i: usize) -> f64 {
    #[allow(clippy::cast_precision_loss)]
    let x = (d * 31 + i * 7) as f64;
    (0.3 * x).sin() * (1.0 + x / 50.0)
}

#[test]
fn forcing_table_matches_one_dot_product_per_dof() {
    use cyclic_dynamics::ForcingTable;
    let (n, len) = (11, 5);
    for dofs in [1, 2, 3, 4, 5, 9] {
        let weights: Vec<Vec<f64>> = (0..dofs)
            .map(|d| (0..n).map(|i| table_weight(d, i)).collect())
            .collect();
        let slices: Vec<&[f64]> = weights.iter().map(Vec::as_slice).collect();
        let mut table = ForcingTable::new(&slices, n, len).unwrap();
        assert_eq!(table.n_dofs(), dofs);
        let psi = [0.1, 0.5, 1.0, 0.4, 0.05];
        // The table's order: partial sums over the rows j = 0, 1, 2 (mod 3),
        // each in window order, then added in that order.
        let ordered = |term: &dyn Fn(usize) -> f64| {
            let mut partial = [0.0; 3];
            for j in 0..psi.len() {
                partial[j % 3] += term(j);
            }
            (partial[0] + partial[1]) + partial[2]
        };
        let sum = ordered(&|j| 1.0 * psi[j]);
        let mut out = vec![f64::NAN; dofs];
        for first in 0..n {
            table.weighted_into(first, &psi, &mut out).unwrap();
            // Without the checks: the same bits.
            let mut unchecked = vec![f64::NAN; dofs];
            table.weighted_into_unchecked(first, &psi, &mut unchecked);
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&unchecked), bits(&out), "{dofs} dofs, first {first}");
            // Without its own dispatch, as built and inside a dispatch.
            let mut inline = vec![f64::NAN; dofs];
            table.weighted_into_undispatched(first, &psi, &mut inline);
            assert_eq!(bits(&inline), bits(&out), "{dofs} dofs, first {first}");
            inline.fill(f64::NAN);
            cyclic_simd::vectorized(
                #[inline(always)]
                || table.weighted_into_undispatched(first, &psi, &mut inline),
            );
            assert_eq!(bits(&inline), bits(&out), "{dofs} dofs, first {first}");
            for (d, w) in weights.iter().enumerate() {
                // The window wraps past kernel n - 1.
                let dot = ordered(&|j| w[(first + j) % n] * psi[j]);
                // Same order of summation: the same bits.
                assert_eq!(
                    out[d].to_bits(),
                    (dot / sum).to_bits(),
                    "{dofs} dofs, first {first}, dof {d}"
                );
            }
        }
    }
}

#[test]
fn forcing_table_bad_input_is_an_error() {
    use cyclic_dynamics::ForcingTable;
    let w = [1.0, 2.0, 3.0];
    assert!(matches!(
        ForcingTable::new(&[&w, &w[..2]], 3, 2),
        Err(Error::LengthMismatch {
            weights: 2,
            features: 3
        })
    ));
    assert!(ForcingTable::new(&[&w], 3, 0).is_err());
    assert!(ForcingTable::new(&[&w], 3, 4).is_err());
    let mut table = ForcingTable::new(&[&w, &w], 3, 2).unwrap();
    let mut out = [0.0; 2];
    assert!(matches!(
        table.weighted_into(0, &[1.0], &mut out),
        Err(Error::BufferLength {
            what: "psi",
            found: 1,
            expected: 2
        })
    ));
    assert!(matches!(
        table.weighted_into(0, &[1.0, 0.5], &mut out[..1]),
        Err(Error::BufferLength { what: "out", .. })
    ));
    assert!(matches!(
        table.weighted_into(3, &[1.0, 0.5], &mut out),
        Err(Error::WindowOutOfRange { first: 3, .. })
    ));
    // Unchecked, the same mistakes give meaningless values, not a panic.
    table.weighted_into_unchecked(0, &[1.0], &mut out);
    table.weighted_into_unchecked(0, &[1.0, 0.5, 0.2], &mut out[..1]);
    let mut long = [0.0; 9];
    table.weighted_into_unchecked(0, &[1.0, 0.5], &mut long);
    table.weighted_into_unchecked(3, &[1.0, 0.5], &mut out);
    assert!(out.iter().all(|x| x.is_nan()), "{out:?}");
    // A window of one kernel at weight 3: 3 * 0.5 / 0.5.
    table.weighted_into(2, &[1.0, 0.5], &mut out).unwrap();
    assert!((out[0] - (3.0 + 0.5) / 1.5).abs() < 1e-15);
}
