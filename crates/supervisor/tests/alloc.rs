//! `Supervisor::step` and the setters never allocate: a counting global
//! allocator over a run through every system (start-up, hand-over,
//! transition, damped, ending) with both integrators.
// The counting allocator needs `unsafe impl GlobalAlloc`; it only forwards to
// the system allocator.
#![allow(unsafe_code)]

mod common;

use std::{
    alloc::{GlobalAlloc, Layout, System},
    f64::consts::PI,
    sync::atomic::{AtomicUsize, Ordering},
};

use common::*;
use cyclic_basis::GaussianConfig;
use cyclic_dynamics::{DofState, Integrator};
use cyclic_supervisor::{ActiveSystem, Supervisor, TransitionPlan, UndampedPlan};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards every call unchanged to `System`.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn step_and_setters_never_allocate() {
    let t = 2.0;
    let dt = 0.002;
    let mut with_transition = cosine_dof(&basis(), 0.0, 1.0, 0.1);
    let config = GaussianConfig {
        n_kernels: 25,
        width_factor: 1.0,
    };
    with_transition.transitions.push(TransitionPlan {
        at_phase: 4.0 * PI,
        system: UndampedPlan {
            weights: vec![0.25; config.n_kernels],
            basis: config,
            s_start: 4.0 * PI,
            s_end: 5.0 * PI,
            goal: 0.0,
            amplitude: 1.0,
        },
        new_goal: 1.5,
        new_amplitude: 0.5,
    });
    let plan = plan(vec![
        with_transition,
        cosine_dof(&basis(), 0.3, 0.1, 0.0),
        cosine_dof(&basis(), -0.2, 0.05, 0.0),
    ]);
    let start = [
        DofState::at_rest(1.0),
        DofState::at_rest(0.4),
        DofState::at_rest(-0.2),
    ];
    let duration = 4.0 * t;
    for integrator in [Integrator::SemiImplicitEuler, Integrator::Rk4] {
        let built = ALLOCATIONS.load(Ordering::SeqCst);
        let mut sup = Supervisor::new(&plan, t, &start, Some(duration))
            .unwrap()
            .with_integrator(integrator);
        // The counter works: construction allocates its buffers.
        assert!(ALLOCATIONS.load(Ordering::SeqCst) > built);
        let steps = (duration / dt) as usize;
        let before = ALLOCATIONS.load(Ordering::SeqCst);
        let mut seen_transition = false;
        for k in 0..steps {
            sup.step(dt).unwrap();
            seen_transition |= sup.active()[0] == ActiveSystem::Transition(0);
            if k == steps / 2 {
                sup.set_period(1.8).unwrap();
                sup.set_amplitude_scale(1.2).unwrap();
                sup.set_goal_shift(1, 0.01).unwrap();
                sup.perturb(2, 0.01, -0.02).unwrap();
            }
        }
        let after = ALLOCATIONS.load(Ordering::SeqCst);
        assert_eq!(
            after - before,
            0,
            "{integrator:?}: {} allocations",
            after - before
        );
        assert!(seen_transition);
        assert_eq!(sup.active(), &[ActiveSystem::Ending; 3]);
        // Hand-over (3), transition in and out (2), ending (3).
        assert_eq!(sup.events().len(), 8, "{:?}", sup.events());
        assert_eq!(sup.dropped_events(), 0);
    }
}
