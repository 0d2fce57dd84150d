//! The forcing term (eq. 4).

use crate::error::{Error, Result};

/// Forcing term of eq. 4 from normalised features:
///
/// $$f = A \sum_i w_i \bar\psi_i, \quad \bar\psi_i = \frac{\psi_i}{\sum_j \psi_j}.$$
///
/// The caller passes the normalised features `psi_normalized` (as the basis
/// crate writes them); this function forms the dot product, summed
/// sequentially in index order (deterministic), and scales it by the
/// amplitude `A`. Allocation-free.
///
/// `Err(Error::LengthMismatch)` if the slices differ in length: the check is
/// one comparison, cheap enough for the real-time path. Use
/// [`forcing_unchecked`] where the lengths were validated once (a runner does
/// so at construction).
pub fn forcing(weights: &[f64], psi_normalized: &[f64], amplitude: f64) -> Result<f64> {
    if weights.len() != psi_normalized.len() {
        return Err(Error::LengthMismatch {
            weights: weights.len(),
            features: psi_normalized.len(),
        });
    }
    Ok(forcing_unchecked(weights, psi_normalized, amplitude))
}

/// [`forcing`] without the length check, for callers that validated the
/// lengths once. With different lengths it uses the common prefix (it never
/// panics).
pub fn forcing_unchecked(weights: &[f64], psi_normalized: &[f64], amplitude: f64) -> f64 {
    let mut sum = 0.0;
    for (w, psi) in weights.iter().zip(psi_normalized) {
        sum += w * psi;
    }
    amplitude * sum
}
