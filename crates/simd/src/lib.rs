//! Runtime dispatch of numeric kernels to the widest vector instruction set
//! the processor has, with the bits of the baseline build.
//!
//! The workspace builds for the default `x86-64` target, whose vectors hold
//! two `f64` (SSE2). [`vectorized`] runs a closure compiled a second time with
//! AVX2 enabled (x86-64-v3: four `f64` per vector) when the processor reports
//! it at run time, and as built otherwise. The dispatch itself is
//! [`pulp`]'s, so no crate of this workspace needs `unsafe` for it.
//!
//! **The result is bit-for-bit the same on every path.** Rust never
//! contracts `a * b + c` into a fused multiply-add, and the compiler
//! vectorises a loop only where that keeps each lane's operations and their
//! order, so a wider vector computes the same IEEE 754 operations on more
//! lanes at once. What changes is the instruction count: a loop of
//! independent lanes (the entries of a Gram matrix, the lags of a running
//! correlation) needs about half the instructions. A sequential reduction
//! stays sequential and gains nothing.
//!
//! An explicit [`f64::mul_add`] is one IEEE 754 operation as well (the
//! product and sum rounded once): on the AVX2 path, whose instruction set
//! includes FMA, it is one instruction; as built for the baseline it is a
//! call to the C library's correctly rounded `fma`, so it has the same bits
//! everywhere but is slow where the processor has no FMA. The accumulation
//! of the normal equations uses it.
//!
//! The closure is inlined into the dispatched copy, so keep it to the hot
//! loop (every function it calls should be `#[inline]` or small), and mark it
//! `#[inline(always)]`:
//!
//! ```
//! let a = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0];
//! let mut acc = [0.5; 8];
//! cyclic_simd::vectorized(
//!     #[inline(always)]
//!     || {
//!         for (s, x) in acc.iter_mut().zip(&a) {
//!             *s += x * x;
//!         }
//!     },
//! );
//! assert_eq!(acc[7], 64.5);
//! ```

/// Runs `f` compiled for the widest vector instruction set available at
/// run time (see the [crate docs](crate)); returns what `f` returns. It
/// asks the processor's features each call (a few dozen instructions);
/// a kernel called millions of times keeps a [`Dispatch`] instead.
#[inline(always)]
pub fn vectorized<R>(f: impl FnOnce() -> R) -> R {
    pulp::Arch::new().dispatch(Op(f))
}

/// The instruction set [`vectorized`] would choose, detected once: a real-time
/// kernel keeps one beside its tables, so each call costs one branch.
/// All values compare equal (the choice never changes a result).
#[derive(Debug, Clone, Copy)]
pub struct Dispatch(pulp::Arch);

impl Dispatch {
    /// Detects the widest instruction set this processor has.
    #[must_use]
    pub fn detect() -> Self {
        Self(pulp::Arch::new())
    }

    /// The baseline instruction set, whatever the processor has.
    #[must_use]
    pub fn baseline() -> Self {
        Self(pulp::Arch::Scalar)
    }

    /// Runs `f` compiled for the detected instruction set, as [`vectorized`].
    #[inline(always)]
    pub fn run<R>(self, f: impl FnOnce() -> R) -> R {
        self.0.dispatch(Op(f))
    }
}

impl Default for Dispatch {
    /// [`Dispatch::detect`].
    fn default() -> Self {
        Self::detect()
    }
}

impl PartialEq for Dispatch {
    /// Always `true`: every choice gives the same bits.
    fn eq(&self, _other: &Self) -> bool {
        true
    }
}

/// Runs `f` as built, for the baseline instruction set: the reference a
/// test compares [`vectorized`] with.
#[inline(always)]
pub fn baseline<R>(f: impl FnOnce() -> R) -> R {
    pulp::Arch::Scalar.dispatch(Op(f))
}

/// The closure as a [`pulp::WithSimd`] operation.
struct Op<F>(F);

impl<R, F: FnOnce() -> R> pulp::WithSimd for Op<F> {
    type Output = R;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> R {
        (self.0)()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Lanes of products and sums, then a sequential reduction: awkward
    /// values (no exact products) so any reordering or fusing would show.
    fn kernel(x: &[f64], y: &[f64], acc: &mut [f64; 8]) -> f64 {
        for (xs, ys) in x.chunks_exact(8).zip(y.chunks_exact(8)) {
            for ((a, &u), &v) in acc.iter_mut().zip(xs).zip(ys) {
                *a += u * v - 0.1 * u;
            }
        }
        let mut total = 0.0;
        for (u, v) in x.iter().zip(y) {
            total += u / (1.0 + v * v);
        }
        total + acc.iter().sum::<f64>()
    }

    fn assert_same_bits(a: (f64, &[f64; 8]), b: (f64, &[f64; 8])) {
        assert_eq!(a.0.to_bits(), b.0.to_bits());
        assert!(a.1.iter().zip(b.1).all(|(p, q)| p.to_bits() == q.to_bits()));
    }

    #[test]
    fn vectorized_and_baseline_give_the_same_bits() {
        let x: Vec<f64> = (0..4096).map(|i| (i as f64 * 0.37).sin() * 1e3).collect();
        let y: Vec<f64> = (0..4096).map(|i| (i as f64 * 1.13).cos() / 7.0).collect();
        let mut acc_v = [0.3; 8];
        let mut acc_b = [0.3; 8];
        let v = vectorized(
            #[inline(always)]
            || kernel(&x, &y, &mut acc_v),
        );
        let b = baseline(
            #[inline(always)]
            || kernel(&x, &y, &mut acc_b),
        );
        assert_same_bits((v, &acc_v), (b, &acc_b));
        // And the direct call, compiled for the build's own target.
        let mut acc_d = [0.3; 8];
        assert_eq!(kernel(&x, &y, &mut acc_d).to_bits(), b.to_bits());
    }

    /// Fused multiply-adds in lanes: a dot product's terms whose fused and
    /// unfused results differ, so a path that split them would show.
    fn fused(x: &[f64], y: &[f64], acc: &mut [f64; 4]) {
        for (xs, ys) in x.chunks_exact(4).zip(y.chunks_exact(4)) {
            for ((a, &u), &v) in acc.iter_mut().zip(xs).zip(ys) {
                *a = u.mul_add(v, *a);
            }
        }
    }

    #[test]
    fn fused_multiply_adds_give_the_same_bits_on_every_path() {
        let x: Vec<f64> = (0..4096).map(|i| (i as f64 * 0.29).sin() * 1e3).collect();
        let y: Vec<f64> = (0..4096).map(|i| (i as f64 * 0.83).cos() / 3.0).collect();
        let (mut acc_v, mut acc_b, mut acc_split) = ([0.1; 4], [0.1; 4], [0.1; 4]);
        vectorized(
            #[inline(always)]
            || fused(&x, &y, &mut acc_v),
        );
        baseline(
            #[inline(always)]
            || fused(&x, &y, &mut acc_b),
        );
        for (xs, ys) in x.chunks_exact(4).zip(y.chunks_exact(4)) {
            for ((a, &u), &v) in acc_split.iter_mut().zip(xs).zip(ys) {
                *a += u * v;
            }
        }
        assert!(
            acc_v
                .iter()
                .zip(&acc_b)
                .all(|(p, q)| p.to_bits() == q.to_bits())
        );
        // The inputs are such that fusing shows.
        assert!(
            acc_v
                .iter()
                .zip(&acc_split)
                .any(|(p, q)| p.to_bits() != q.to_bits())
        );
    }

    #[test]
    fn a_kept_dispatch_gives_the_same_bits() {
        let x: Vec<f64> = (0..1000).map(|i| (i as f64 * 0.21).cos() * 3.7).collect();
        let y: Vec<f64> = (0..1000).map(|i| (i as f64 * 0.05).sin() + 1.1).collect();
        let (mut acc_d, mut acc_b) = ([0.1; 8], [0.1; 8]);
        let d = Dispatch::detect().run(
            #[inline(always)]
            || kernel(&x, &y, &mut acc_d),
        );
        let b = Dispatch::baseline().run(
            #[inline(always)]
            || kernel(&x, &y, &mut acc_b),
        );
        assert_same_bits((d, &acc_d), (b, &acc_b));
        assert_eq!(Dispatch::detect(), Dispatch::baseline());
    }

    #[test]
    fn the_closure_result_is_returned() {
        assert_eq!(vectorized(|| 6 * 7), 42);
        assert_eq!(baseline(|| "same"), "same");
    }
}
