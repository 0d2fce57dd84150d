//! Invariants over random start states: every switch carries the state over
//! and matches the acceleration; the run stays finite and bounded.

mod common;

use std::f64::consts::TAU;

use common::*;
use cyclic_dynamics::DofState;
use cyclic_supervisor::Supervisor;
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn switches_are_continuous_from_any_start(
        y0 in -0.3_f64..0.3,
        v0 in -0.5_f64..0.5,
        c in -0.5_f64..0.5,
        period in 1.0_f64..3.0,
    ) {
        let (b, a) = (0.0, 0.2);
        let plan = plan(vec![cosine_dof(&basis(), b, a, c)]);
        let mut sup = Supervisor::new(&plan, period, &[DofState::new(y0, v0)], Some(4.0 * period)).unwrap();
        let dt = 0.002;
        let mut max_y = 0.0_f64;
        for _ in 0..(4.0 * period / dt) as usize {
            sup.step(dt).unwrap();
            max_y = max_y.max(sup.position()[0].abs());
        }
        let omega = TAU / period;
        let events = sup.events();
        prop_assert!(events.len() >= 2, "{:?}", events);
        for e in events {
            let scale = a * omega * omega + e.a_before.abs();
            prop_assert!((e.a_after - e.a_before).abs() <= 1e-9 * scale, "{:?}", e);
        }
        prop_assert!(max_y.is_finite() && max_y < 2.0, "{}", max_y);
        prop_assert!((sup.position()[0] - plan.dofs[0].final_position).abs() < 1e-2 * a);
    }
}
