//! `Runner::step` never allocates: a counting global allocator watches
//! 10^4 steps of the 3-DOF painting model with each integrator and scheme.
//!
//! Counting is switched on per thread (a thread-local flag), so other tests
//! of this binary running in parallel are not counted.

// A `#[global_allocator]` must implement the `unsafe` trait `GlobalAlloc`;
// this wrapper only forwards to `System` and bumps a counter.
#![allow(unsafe_code)]

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

use cyclic_dmp::dynamics::Integrator;
use cyclic_dmp::{ReproductionSpec, Scheme};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
}

fn note() {
    if COUNTING.try_with(Cell::get).unwrap_or(false) {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
    }
}

// SAFETY: every call is forwarded unchanged to `System`.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note();
        // SAFETY: the caller upholds `GlobalAlloc::alloc`'s contract.
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note();
        // SAFETY: as `alloc`.
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note();
        // SAFETY: `ptr` was allocated by `System` with `layout` (all allocations go through it).
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        note();
        // SAFETY: as `realloc`.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocator calls (alloc, realloc, dealloc) made by `f` on this thread.
fn allocations_in<R>(f: impl FnOnce() -> R) -> (usize, R) {
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    COUNTING.with(|c| c.set(true));
    let out = f();
    COUNTING.with(|c| c.set(false));
    (ALLOCATIONS.load(Ordering::Relaxed) - before, out)
}

#[test]
fn the_counter_sees_allocations() {
    let (n, v) = allocations_in(|| std::hint::black_box(vec![1.0_f64; 16]));
    assert!(n >= 1, "{n}");
    drop(v);
}

#[test]
fn runner_step_never_allocates() {
    let model = common::learn(&common::demos("painting"));
    assert_eq!(model.dofs().len(), 3);
    let dt = model.dt();
    let cases = [Scheme::Damped, Scheme::Switching]
        .into_iter()
        .flat_map(|s| [(s, Integrator::SemiImplicitEuler), (s, Integrator::Rk4)]);
    for (scheme, integrator) in cases {
        let mut runner = model
            .runner(&ReproductionSpec {
                integrator,
                scheme,
                ..Default::default()
            })
            .unwrap();
        for _ in 0..100 {
            runner.step(dt).unwrap();
        }
        let (n, checksum) = allocations_in(|| {
            let mut checksum = 0.0;
            for _ in 0..10_000 {
                let s = runner.step(dt).unwrap();
                checksum += s.position[0] + s.velocity[1] + s.acceleration[2];
            }
            checksum
        });
        assert!(checksum.is_finite());
        eprintln!("{scheme:?} {integrator:?}: {n} allocator calls in 10^4 steps");
        assert_eq!(n, 0, "{scheme:?} {integrator:?}: step allocated");
        // Steering calls between steps do not allocate either.
        let (n, ()) = allocations_in(|| {
            runner.set_period(1.1 * model.period().mean).unwrap();
            runner.set_amplitude_scale(0.8).unwrap();
            runner.set_baseline_shift(1, 0.01).unwrap();
            runner.perturb(2, 0.01, 0.0).unwrap();
            for _ in 0..1000 {
                runner.step(dt).unwrap();
            }
        });
        assert_eq!(n, 0, "{scheme:?} {integrator:?}: steering allocated");
    }
}
