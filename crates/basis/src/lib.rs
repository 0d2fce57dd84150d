//! Basis functions for cyclic DMPs: von Mises kernels on the phase circle and
//! Gaussian kernels on a phase interval.
//!
//! $$\bar\psi_i(\phi) = \frac{\psi_i(\phi)}{\sum_j \psi_j(\phi)}, \quad
//!   \psi_i(\phi) = e^{h(\cos(\phi - c_i) - 1)}$$
//!
//! (the paper's eq. 5, whose $h$ is twice ours; defaults $N = 50$, $h = N$,
//! centers uniform on $[0, 2\pi)$). The start-up and transition systems use
//! [`GaussianBasis`], $\psi_i(s) = e^{-(s - c_i)^2 / (2\sigma^2)}$ with centers
//! uniform on a phase interval (eq. 9). Both implement [`Basis`] and write into
//! caller buffers, allocation-free; a wrong buffer length is an [`Error`].
//!
//! The real-time path evaluates only the kernels near the phase
//! ([`VonMisesBasis::window_into`], 21 of the default 50): every kernel left
//! out has a normalised value below `f64::EPSILON`, so a forcing term from the
//! window is within $2 (N - L)\,\varepsilon\, A \max_i |w_i|$
//! ($1.3 \cdot 10^{-14} A \max_i |w_i|$ for the defaults) of the full sum
//! ([`WINDOW_EXPONENT`]). The real-time step uses
//! [`VonMisesBasis::fast_window_into`], the same window with the kernel
//! pairs $k \pm j$ sharing one `exp` and no `sin_cos`: its normalised
//! features are within $(4\sqrt h + 8)\,\varepsilon$ of those of
//! [`VonMisesBasis::window_into`] (measured $9.3\,\varepsilon$), and a forcing
//! term from it within $(2 (N - L) + 4\sqrt h + 16)\,\varepsilon\, A \max_i |w_i|$
//! ($2.2 \cdot 10^{-14} A \max_i |w_i|$ for the defaults) of the full sum,
//! both tested. Learning keeps [`VonMisesBasis::window_into`], or sums
//! over many samples through a [`WindowQuadrature`] (the Chebyshev
//! coefficients of the window's features and their products in the offset
//! from the nearest center, [`VonMisesBasis::window_quadrature`],
//! [`GaussianBasis::window_quadrature`]).
//!
//! ```
//! use cyclic_basis::{BasisConfig, VonMisesBasis};
//! let basis = VonMisesBasis::new(BasisConfig { n_kernels: 12, ..Default::default() })?;
//! let mut psi = vec![0.0; basis.n_kernels()];
//! basis.normalized_into(0.3, &mut psi)?; // Err on a wrong-length buffer
//! assert!((psi.iter().sum::<f64>() - 1.0).abs() < 1e-12);
//! assert!(basis.normalized_into(0.3, &mut psi[..5]).is_err());
//! # Ok::<(), cyclic_basis::Error>(())
//! ```
//!
//! ```
//! use cyclic_basis::{Basis, GaussianBasis, GaussianConfig};
//! let basis = GaussianBasis::new(GaussianConfig::default(), 0.0, 6.0)?;
//! let mut psi = vec![0.0; basis.n_kernels()];
//! basis.normalized_into(42.0, &mut psi)?; // far outside: still a partition of unity
//! assert!((psi.iter().sum::<f64>() - 1.0).abs() < 1e-12);
//! assert!(psi.iter().all(|p| p.is_finite()));
//! # Ok::<(), cyclic_basis::Error>(())
//! ```
mod config;
mod error;
mod exp;
mod gaussian;
mod quadrature;
mod traits;
mod von_mises;

// The whole public surface, in one place.
pub use crate::{
    config::{BasisConfig, GaussianConfig},
    error::{Error, Result},
    gaussian::GaussianBasis,
    quadrature::{COEFFICIENT_FLOOR, MAX_NODES, QuadratureKey, WindowQuadrature},
    traits::Basis,
    von_mises::{VonMisesBasis, WINDOW_EXPONENT},
};

/// Implements [`Basis`] and the inherent `n_kernels` for a type with `centers`
/// and inherent `evaluate_into` / `normalized_into`.
macro_rules! impl_basis {
    ($ty:ty) => {
        impl $ty {
            /// Number of kernels $N$.
            #[must_use]
            pub fn n_kernels(&self) -> usize {
                self.centers.len()
            }
        }

        impl $crate::Basis for $ty {
            fn n_kernels(&self) -> usize {
                self.n_kernels()
            }
            fn evaluate_into(&self, x: f64, out: &mut [f64]) -> $crate::Result<()> {
                self.evaluate_into(x, out)
            }
            fn normalized_into(&self, x: f64, out: &mut [f64]) -> $crate::Result<()> {
                self.normalized_into(x, out)
            }
        }
    };
}
pub(crate) use impl_basis;

/// Err unless `out` has `expected` entries.
/// First kernel of the window of `window` kernels around center `k` on the
/// circle of `n` kernels: $(k - \lfloor L/2 \rfloor) \bmod N$, without a
/// division (`k < n`).
#[inline(always)]
pub(crate) fn circle_window_start(k: usize, n: usize, window: usize) -> usize {
    let first = k + n - window / 2;
    if first >= n { first - n } else { first }
}

/// First kernel of the window of `window` kernels around center `k` on an
/// interval of `n` kernels: centred, then cut at the ends.
#[inline(always)]
pub(crate) fn interval_window_start(k: usize, n: usize, window: usize) -> usize {
    k.saturating_sub(window / 2).min(n - window)
}

fn check_len(out: &[f64], expected: usize) -> Result<()> {
    if out.len() == expected {
        Ok(())
    } else {
        Err(Error::BufferLength {
            found: out.len(),
            expected,
        })
    }
}
