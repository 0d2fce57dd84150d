//! Invalid plans and arguments are typed errors; plans round-trip through serde.

mod common;

use common::*;
use cyclic_dynamics::DofState;
use cyclic_supervisor::{ActiveSystem, Error, Plan, Supervisor, SwitchingConfig, TransitionPlan};

fn good() -> Plan {
    plan(vec![cosine_dof(&basis(), 0.3, 0.1, 0.0)])
}

fn build(plan: &Plan) -> Result<Supervisor, Error> {
    Supervisor::new(plan, 2.0, &[DofState::at_rest(0.4)], None)
}

#[test]
fn the_good_plan_builds() {
    let sup = build(&good()).unwrap();
    assert_eq!(sup.active(), &[ActiveSystem::Startup]);
    assert_eq!(sup.n_dofs(), 1);
    assert!(sup.events().is_empty());
}

#[test]
fn invalid_plans_are_typed_errors() {
    let mut p = good();
    p.dofs.clear();
    assert_eq!(build(&p).unwrap_err(), Error::NoDofs);

    let p = good();
    assert_eq!(
        Supervisor::new(&p, 2.0, &[], None).unwrap_err(),
        Error::StartLength {
            found: 0,
            expected: 1
        }
    );

    let mut p = good();
    p.reference = 3;
    assert_eq!(
        build(&p).unwrap_err(),
        Error::ReferenceOutOfRange {
            reference: 3,
            dofs: 1
        }
    );

    let mut p = good();
    p.dofs[0].damped.weights.pop();
    assert_eq!(
        build(&p).unwrap_err(),
        Error::WeightCount {
            dof: 0,
            system: ActiveSystem::Damped,
            found: 49,
            expected: 50
        }
    );

    let mut p = good();
    p.dofs[0].startup.weights.push(0.0);
    assert_eq!(
        build(&p).unwrap_err(),
        Error::WeightCount {
            dof: 0,
            system: ActiveSystem::Startup,
            found: 21,
            expected: 20
        }
    );

    let mut p = good();
    p.dofs[0].damped.weights[7] = f64::NAN;
    assert!(matches!(
        build(&p).unwrap_err(),
        Error::NonFinite {
            name: "weight",
            dof: Some(0),
            ..
        }
    ));

    let mut p = good();
    p.dofs[0].damped.amplitude = -1.0;
    assert!(matches!(
        build(&p).unwrap_err(),
        Error::NegativeAmplitude { dof: Some(0), .. }
    ));

    let mut p = good();
    p.dofs[0].final_position = f64::INFINITY;
    assert!(matches!(
        build(&p).unwrap_err(),
        Error::NonFinite {
            name: "final_position",
            ..
        }
    ));

    let mut p = good();
    p.dofs[0].startup.s_end = p.dofs[0].startup.s_start;
    assert!(matches!(build(&p).unwrap_err(), Error::Basis(_)));

    let mut p = good();
    p.alpha = 0.0;
    assert!(matches!(build(&p).unwrap_err(), Error::Dynamics(_)));

    let mut p = good();
    p.basis.n_kernels = 0;
    assert!(matches!(build(&p).unwrap_err(), Error::Basis(_)));

    let mut p = good();
    p.switching.onset_fraction = 1.5;
    assert_eq!(
        build(&p).unwrap_err(),
        Error::InvalidOnsetFraction { value: 1.5 }
    );

    let mut p = good();
    p.switching.blend_periods = 0.0;
    assert_eq!(
        build(&p).unwrap_err(),
        Error::NotPositive {
            name: "blend_periods",
            value: 0.0
        }
    );

    let mut p = good();
    let tr = TransitionPlan {
        at_phase: 10.0,
        system: p.dofs[0].startup.clone(),
        new_goal: 0.5,
        new_amplitude: 0.1,
    };
    p.dofs[0].transitions = vec![
        tr.clone(),
        TransitionPlan {
            at_phase: 9.0,
            ..tr.clone()
        },
    ];
    assert_eq!(
        build(&p).unwrap_err(),
        Error::TransitionOrder {
            dof: 0,
            index: 1,
            at_phase: 9.0,
            previous: 10.0
        }
    );
    let mut bad = tr;
    bad.system.weights.clear();
    p.dofs[0].transitions = vec![bad];
    assert!(matches!(
        build(&p).unwrap_err(),
        Error::WeightCount {
            system: ActiveSystem::Transition(0),
            found: 0,
            ..
        }
    ));

    let p = good();
    for period in [0.0, -1.0, f64::NAN] {
        assert!(matches!(
            Supervisor::new(&p, period, &[DofState::at_rest(0.4)], None).unwrap_err(),
            Error::NotPositive { name: "period", .. }
        ));
    }
    assert!(matches!(
        Supervisor::new(&p, 2.0, &[DofState::at_rest(0.4)], Some(-1.0)).unwrap_err(),
        Error::NotPositive {
            name: "duration",
            ..
        }
    ));
    assert!(matches!(
        Supervisor::new(&p, 2.0, &[DofState::new(0.4, f64::NAN)], None).unwrap_err(),
        Error::NonFinite {
            name: "start velocity",
            ..
        }
    ));
}

#[test]
fn invalid_arguments_while_running_are_typed_errors_and_change_nothing() {
    let mut sup = build(&good()).unwrap();
    sup.step(0.01).unwrap();
    let (y, t) = (sup.position()[0], sup.t());
    for dt in [0.0, -0.01, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            sup.step(dt).unwrap_err(),
            Error::NotPositive { name: "dt", .. }
        ));
    }
    assert!(matches!(
        sup.set_period(0.0).unwrap_err(),
        Error::NotPositive { name: "period", .. }
    ));
    assert!(matches!(
        sup.set_amplitude_scale(-0.5).unwrap_err(),
        Error::NegativeAmplitude { .. }
    ));
    assert_eq!(
        sup.set_goal_shift(1, 0.1).unwrap_err(),
        Error::UnknownDof { dof: 1, dofs: 1 }
    );
    assert!(matches!(
        sup.set_goal_shift(0, f64::NAN).unwrap_err(),
        Error::NonFinite { .. }
    ));
    assert_eq!(
        sup.perturb(2, 0.1, 0.0).unwrap_err(),
        Error::UnknownDof { dof: 2, dofs: 1 }
    );
    assert!(matches!(
        sup.perturb(0, 0.0, f64::INFINITY).unwrap_err(),
        Error::NonFinite { .. }
    ));
    assert_eq!(sup.position()[0].to_bits(), y.to_bits());
    assert_eq!(sup.t().to_bits(), t.to_bits());
}

#[test]
fn plan_and_switching_config_round_trip_through_serde() {
    let mut p = good();
    let system = p.dofs[0].startup.clone();
    p.dofs[0].transitions.push(TransitionPlan {
        at_phase: 12.5,
        system,
        new_goal: 0.55,
        new_amplitude: 0.12,
    });
    p.switching.blend_periods = 0.75;
    // MessagePack (the model format) keeps every bit.
    let bytes = rmp_serde::to_vec_named(&p).unwrap();
    let back: Plan = rmp_serde::from_slice(&bytes).unwrap();
    assert_eq!(back, p);
    // JSON keeps the structure (floats to within serde_json's parser rounding).
    let back: Plan = serde_json::from_str(&serde_json::to_string(&p).unwrap()).unwrap();
    assert_eq!(back.dofs[0].transitions, p.dofs[0].transitions);
    assert!(serde_json::from_str::<Plan>(r#"{"alpha": 10.0}"#).is_err());
    let cfg: SwitchingConfig = serde_json::from_str("{}").unwrap();
    assert_eq!(cfg, SwitchingConfig::default());
    let cfg: SwitchingConfig = serde_json::from_str(r#"{"fallback_periods": 2.0}"#).unwrap();
    assert_eq!(cfg.fallback_periods.to_bits(), 2.0_f64.to_bits());
    assert_eq!(cfg.onset_fraction.to_bits(), 0.1_f64.to_bits());
    assert!(serde_json::from_str::<SwitchingConfig>(r#"{"fallback": 2.0}"#).is_err());
    let back: SwitchingConfig =
        serde_json::from_str(&serde_json::to_string(&cfg).unwrap()).unwrap();
    assert_eq!(back, cfg);
}

#[test]
fn events_serialize_and_runs_are_deterministic() {
    let p = good();
    let runs: Vec<(Vec<u64>, String)> = (0..2)
        .map(|_| {
            let mut sup = build(&p).unwrap();
            let mut bits = Vec::new();
            for _ in 0..3000 {
                sup.step(0.001).unwrap();
                bits.push(sup.position()[0].to_bits());
            }
            (bits, serde_json::to_string(sup.events()).unwrap())
        })
        .collect();
    assert_eq!(runs[0], runs[1]);
    assert!(
        runs[0].1.contains(r#""from":"startup","to":"damped""#),
        "{}",
        runs[0].1
    );
}

/// A DOF may have as many transitions as `ActiveSystem::Transition`'s `u16`
/// can index, the last one `Transition(u16::MAX)`, and no more.
#[test]
fn a_dof_has_at_most_max_transitions() {
    use cyclic_supervisor::MAX_TRANSITIONS;
    let mut p = good();
    let startup = p.dofs[0].startup.clone();
    #[allow(clippy::cast_precision_loss)] // indices below 2^17
    let at = |i: usize| TransitionPlan {
        at_phase: 10.0 + i as f64,
        system: startup.clone(),
        new_goal: 0.5,
        new_amplitude: 0.1,
    };
    p.dofs[0].transitions = (0..MAX_TRANSITIONS).map(at).collect();
    assert!(build(&p).is_ok());
    // The last transition's system is checked under its own index.
    let last = p.dofs[0].transitions.last_mut().unwrap();
    last.system.weights.clear();
    assert!(matches!(
        build(&p).unwrap_err(),
        Error::WeightCount {
            system: ActiveSystem::Transition(u16::MAX),
            ..
        }
    ));
    p.dofs[0].transitions = (0..=MAX_TRANSITIONS).map(at).collect();
    assert_eq!(
        build(&p).unwrap_err(),
        Error::TooManyTransitions {
            dof: 0,
            found: MAX_TRANSITIONS + 1,
            max: MAX_TRANSITIONS
        }
    );
}
