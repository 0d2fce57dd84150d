//! The interface regression and dynamics use, generic over the basis.

use crate::Result;

/// A set of kernels evaluated into caller buffers, allocation-free.
///
/// `x` is the basis' input: the phase in rad for [`VonMisesBasis`](crate::VonMisesBasis),
/// the (clock) phase for [`GaussianBasis`](crate::GaussianBasis).
pub trait Basis {
    /// Number of kernels $N$; every output buffer must have this length.
    fn n_kernels(&self) -> usize;

    /// Raw kernel values $\psi_i(x)$ into `out`.
    ///
    /// # Errors
    /// [`Error::BufferLength`](crate::Error::BufferLength) if `out.len() != n_kernels()`,
    /// [`Error::NonFinitePhase`](crate::Error::NonFinitePhase) if `x` is not finite.
    fn evaluate_into(&self, x: f64, out: &mut [f64]) -> Result<()>;

    /// Normalised values $\bar\psi_i(x) = \psi_i(x) / \sum_j \psi_j(x)$ into `out`;
    /// they are non-negative and sum to 1 (to rounding) for every finite `x`.
    ///
    /// # Errors
    /// As [`Basis::evaluate_into`].
    fn normalized_into(&self, x: f64, out: &mut [f64]) -> Result<()>;
}
