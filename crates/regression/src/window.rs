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
    #[inline(always)]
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

/// A [`WindowedBasis`] whose window depends on its input only through the
/// nearest center and the offset from it, so that sums over many inputs go
/// through the basis' [`WindowQuadrature`](cyclic_basis::WindowQuadrature)
/// ([`PhaseMoments`](crate::PhaseMoments), [`fit_moment_weights`](crate::fit_moment_weights)).
pub trait OffsetBasis: WindowedBasis {
    /// The nearest center of `x` and the scaled offset from it, as the
    /// basis' quadrature takes them.
    ///
    /// # Errors
    /// [`cyclic_basis::Error::NonFinitePhase`] for a non-finite `x`.
    fn window_offset(&self, x: f64) -> cyclic_basis::Result<(usize, f64)>;

    /// The key of this basis' quadrature, `None` if it has none: a
    /// quadrature with another key is another basis' tables.
    fn quadrature_key(&self) -> Option<cyclic_basis::QuadratureKey>;
}

impl WindowedBasis for VonMisesBasis {
    fn window_len(&self) -> usize {
        VonMisesBasis::window_len(self)
    }

    fn window_into(&self, x: f64, out: &mut [f64]) -> cyclic_basis::Result<usize> {
        VonMisesBasis::window_into(self, x, out)
    }
}

impl OffsetBasis for VonMisesBasis {
    #[inline(always)]
    fn window_offset(&self, x: f64) -> cyclic_basis::Result<(usize, f64)> {
        VonMisesBasis::window_offset(self, x)
    }

    fn quadrature_key(&self) -> Option<cyclic_basis::QuadratureKey> {
        VonMisesBasis::quadrature_key(self)
    }
}

/// The window is [`GaussianBasis::fast_window_into`]'s, the one the
/// real-time start-up and transition systems evaluate: two `exp`s and a
/// recurrence instead of an `exp` per kernel, each value $\psi$ within
/// $48\,\varepsilon\,(1 + |\ln\psi|)$ relative of
/// [`GaussianBasis::window_into`]'s (the bound and its test are there;
/// about $10^{-14}$ near the peak, the same order as the exact window's own
/// rounding of its exponents). The weights it gives differ from the exact
/// window's by about $\kappa_2(G)$ times that (measured: at most
/// $1.4 \cdot 10^{-12}$ of the largest weight on the bundled demonstration
/// sets).
impl WindowedBasis for GaussianBasis {
    fn window_len(&self) -> usize {
        GaussianBasis::window_len(self)
    }

    #[inline(always)]
    fn window_into(&self, x: f64, out: &mut [f64]) -> cyclic_basis::Result<usize> {
        GaussianBasis::fast_window_inline(self, x, out)
    }
}

impl OffsetBasis for GaussianBasis {
    #[inline(always)]
    fn window_offset(&self, x: f64) -> cyclic_basis::Result<(usize, f64)> {
        GaussianBasis::window_offset(self, x)
    }

    fn quadrature_key(&self) -> Option<cyclic_basis::QuadratureKey> {
        GaussianBasis::quadrature_key(self)
    }
}

/// [`WindowedBasis::normalized_window_into`] with this crate's error.
#[inline(always)]
pub(crate) fn normalized_window<B: WindowedBasis + ?Sized>(
    basis: &B,
    x: f64,
    out: &mut [f64],
) -> crate::Result<usize> {
    Ok(basis.normalized_window_into(x, out)?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{RegressionConfig, fit_windowed};
    use cyclic_basis::GaussianConfig;

    /// A Gaussian basis windowed through the exact `exp` per kernel.
    struct Exact(GaussianBasis);

    impl Basis for Exact {
        fn n_kernels(&self) -> usize {
            self.0.n_kernels()
        }
        fn evaluate_into(&self, x: f64, out: &mut [f64]) -> cyclic_basis::Result<()> {
            self.0.evaluate_into(x, out)
        }
        fn normalized_into(&self, x: f64, out: &mut [f64]) -> cyclic_basis::Result<()> {
            self.0.normalized_into(x, out)
        }
    }

    impl WindowedBasis for Exact {
        fn window_len(&self) -> usize {
            self.0.window_len()
        }
        fn window_into(&self, x: f64, out: &mut [f64]) -> cyclic_basis::Result<usize> {
            self.0.window_into(x, out)
        }
    }

    /// The fast Gaussian window's weights are the exact window's to about
    /// the condition number times the window's few-ulp error, for bases
    /// of several widths and phases inside and past the interval (where
    /// the fast window is the exact one).
    #[test]
    fn fast_gaussian_window_fits_as_the_exact_window() {
        let cfg = RegressionConfig::default();
        for (width, s0, s1) in [(1.0, 0.0, 6.3), (0.7, -1.0, 2.0), (1.3, 2.0, 9.0)] {
            let config = GaussianConfig {
                width_factor: width,
                ..GaussianConfig::default()
            };
            let basis = GaussianBasis::new(config, s0, s1).unwrap();
            let phases: Vec<f64> = (0..2700)
                .map(|j| s0 - 0.05 + (s1 - s0 + 0.1) * j as f64 / 2699.0)
                .collect();
            let targets: Vec<f64> = phases
                .iter()
                .map(|&s| (1.3 * s).sin() + 0.4 * (4.2 * s).cos())
                .collect();
            let fast = fit_windowed(&basis, &phases, &targets, &cfg).unwrap();
            let exact = fit_windowed(&Exact(basis), &phases, &targets, &cfg).unwrap();
            let scale = exact.weights.iter().fold(0.0_f64, |m, w| m.max(w.abs()));
            let worst = fast
                .weights
                .iter()
                .zip(&exact.weights)
                .fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
            let condition = exact.diagnostics.condition_estimate;
            assert!(
                worst <= 1e-14 * condition * scale,
                "width {width}: {worst:e} of {scale:e} at condition {condition:e}"
            );
            assert!(fast.diagnostics.r_squared > 0.999);
        }
    }
}
