//! `Runner::step` never allocates: a counting global allocator watches
//! 10^4 steps of the 3-DOF painting model with each integrator and scheme.
//! An analysis into a reused output takes no fresh memory for its
//! per-sample signals.
//!
//! Counting is switched on per thread, into counters of that thread, so
//! other tests of this binary running in parallel are not counted.

// A `#[global_allocator]` must implement the `unsafe` trait `GlobalAlloc`;
// this wrapper only forwards to `System` and bumps a counter.
#![allow(unsafe_code)]

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use cyclic_dmp::dynamics::Integrator;
use cyclic_dmp::{ReproductionSpec, Scheme};

struct Counting;

thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    /// This thread's allocator calls and the bytes asked for by `alloc`,
    /// `alloc_zeroed` and growing `realloc`s, while it counts.
    static COUNTS: Cell<(usize, usize)> = const { Cell::new((0, 0)) };
}

/// Counts a call that asks for `bytes` fresh bytes, if this thread counts.
fn note(bytes: usize) {
    if COUNTING.try_with(Cell::get).unwrap_or(false) {
        let _ = COUNTS.try_with(|c| {
            let (calls, total) = c.get();
            c.set((calls + 1, total + bytes));
        });
    }
}

// SAFETY: every call is forwarded unchanged to `System`.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note(layout.size());
        // SAFETY: the caller upholds `GlobalAlloc::alloc`'s contract.
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note(layout.size());
        // SAFETY: as `alloc`.
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note(new_size.saturating_sub(layout.size()));
        // SAFETY: `ptr` was allocated by `System` with `layout` (all allocations go through it).
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        note(0);
        // SAFETY: as `realloc`.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocator calls (alloc, realloc, dealloc) made by `f` on this thread.
fn allocations_in<R>(f: impl FnOnce() -> R) -> (usize, R) {
    let ((calls, _), out) = counted(f);
    (calls, out)
}

/// Allocator calls and fresh bytes asked for by `f` on this thread.
fn counted<R>(f: impl FnOnce() -> R) -> ((usize, usize), R) {
    COUNTS.with(|c| c.set((0, 0)));
    COUNTING.with(|c| c.set(true));
    let out = f();
    COUNTING.with(|c| c.set(false));
    (COUNTS.with(Cell::get), out)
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

/// `Analyzer::analyze_into` on a reused output asks for at least the nine
/// per-sample signals' bytes less than a fresh `Analyzer::analyze` (what it
/// still asks for is the analysis's own working memory), and refills the
/// output with the fresh analysis's values.
#[test]
fn an_analysis_into_a_reused_output_takes_no_memory_for_its_signals() {
    use cyclic_dmp::signal::{Analysis, AnalysisConfig, Analyzer};
    let demos = common::demos("painting");
    let analyzer = Analyzer::new(AnalysisConfig::default()).unwrap();
    let mut out = Analysis::default();
    for demo in &demos {
        let (t, x) = (demo.t(), demo.column(1).unwrap());
        // Once each, so the per-thread buffers of both have grown.
        let fresh = analyzer.analyze(t, x).unwrap();
        analyzer.analyze_into(t, x, &mut out).unwrap();
        let ((_, fresh_bytes), again) = counted(|| analyzer.analyze(t, x).unwrap());
        let ((_, reused_bytes), ()) = counted(|| analyzer.analyze_into(t, x, &mut out).unwrap());
        let signals = 9 * t.len() * std::mem::size_of::<f64>();
        eprintln!(
            "{} samples: {fresh_bytes} B fresh, {reused_bytes} B reused",
            t.len()
        );
        assert!(
            reused_bytes + signals <= fresh_bytes,
            "{reused_bytes} B reused against {fresh_bytes} B fresh ({signals} B of signals)"
        );
        assert_eq!(again, fresh);
        assert_eq!(out, fresh);
    }
}
