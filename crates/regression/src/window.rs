//! Bases whose normalised features are evaluated on a window of kernels.

use cyclic_basis::{Basis, GaussianBasis, VonMisesBasis};

/// A [`Basis`] that evaluates only the kernels around its input: the
/// window of [`WindowedBasis::window_len`] consecutive kernels $L \le N$
/// starting at the index `window_into` returns, indices taken mod $N$.
///
/// Every kernel left out has a normalised value below `f64::EPSILON`
/// (the basis crate's `WINDOW_EXPONENT`), so the normalised window
/// $\tilde\psi_a = \text{out}_a / \sum_b \text{out}_b$ differs from the full
/// normalised features $\bar\psi$ by at most $\lVert \tilde\psi - \bar\psi \rVert_1
/// \le 2 (N - L)\\,\varepsilon$ per sample ($1.3 \cdot 10^{-14}$ for the
/// default von Mises basis, $N = 50$, $L = 21$). A product
/// $\bar\psi_a \bar\psi_b$ or $\bar\psi_a f$ summed into the normal equations
/// therefore changes by at most $4 (N - L)\\,\varepsilon$ of its sample's
/// largest contribution: the same order as the rounding of the sums, so the
/// weights of [`fit_multi_windowed`](crate::fit_multi_windowed) agree with
/// the dense [`fit_multi`](crate::fit_multi) to about
/// $\kappa_2(G)\\,(N - L)\\,\varepsilon$ relative (measured: $10^{-12}$).
pub trait WindowedBasis: Basis {
    /// Number $L$ of kernels in a window ($1 \le L \le N$).
    fn window_len(&self) -> usize;

    /// The window's kernels at `x`, relative to the largest (so the sum is at
    /// least 1), into `out` (length [`WindowedBasis::window_len`]); returns
    /// the index of the window's first kernel: `out[a]` belongs to kernel
    /// $(\text{first} + a) \bmod N$.
    ///
    /// # Errors
    /// [`cyclic_basis::Error::BufferLength`] for a wrong-length `out`,
    /// [`cyclic_basis::Error::NonFinitePhase`] for a non-finite `x`.
    fn window_into(&self, x: f64, out: &mut [f64]) -> cyclic_basis::Result<usize>;

    /// The window at `x` normalised by its sum, $\tilde\psi_a$ (the
    /// features [`NormalEquations::add_window`](crate::NormalEquations::add_window)
    /// takes); returns the first kernel's index as
    /// [`WindowedBasis::window_into`].
    ///
    /// # Errors
    /// As [`WindowedBasis::window_into`].
    fn normalized_window_into(&self, x: f64, out: &mut [f64]) -> cyclic_basis::Result<usize> {
        let first = self.window_into(x, out)?;
        let mut sum = 0.0;
        for v in out.iter() {
            sum += v;
        }
        for v in out.iter_mut() {
            *v /= sum;
        }
        Ok(first)
    }
}

impl WindowedBasis for VonMisesBasis {
    fn window_len(&self) -> usize {
        VonMisesBasis::window_len(self)
    }

    fn window_into(&self, x: f64, out: &mut [f64]) -> cyclic_basis::Result<usize> {
        VonMisesBasis::window_into(self, x, out)
    }
}

impl WindowedBasis for GaussianBasis {
    fn window_len(&self) -> usize {
        GaussianBasis::window_len(self)
    }

    fn window_into(&self, x: f64, out: &mut [f64]) -> cyclic_basis::Result<usize> {
        GaussianBasis::window_into(self, x, out)
    }
}

/// [`WindowedBasis::normalized_window_into`] with this crate's error.
pub(crate) fn normalized_window<B: WindowedBasis + ?Sized>(
    basis: &B,
    x: f64,
    out: &mut [f64],
) -> crate::Result<usize> {
    Ok(basis.normalized_window_into(x, out)?)
}
