//! von Mises kernels on the phase circle (paper eq. 5).

use serde::{Deserialize, Serialize};

use crate::{BasisConfig, Error, Result, check_len};

/// $N$ von Mises kernels $\psi_i(\phi) = e^{h(\cos(\phi - c_i) - 1)}$ on the phase
/// circle (the paper's eq. 5, whose $h$ is twice ours).
///
/// Built by [`VonMisesBasis::new`], which validates the [`BasisConfig`];
/// deserialisation goes through the same constructor. Evaluation writes into
/// caller buffers and never allocates. The exponent is evaluated in half-angle
/// form, $h(\cos(\phi - c_i) - 1) = -2h\\,t_i^2$ with
/// $t_i = \sin\frac{\phi - c_i}{2} = \sin\frac{\phi}{2}\cos\frac{c_i}{2} - \cos\frac{\phi}{2}\sin\frac{c_i}{2}$,
/// from one `sin_cos` of $\phi / 2$ and the precomputed half-angle cosines and
/// sines of the centers, then one `exp` per kernel. Unlike $\cos\phi\cos c_i +
/// \sin\phi\sin c_i - 1$ this does not cancel near the peak (error $O(h\\,|t|\\,\varepsilon)$
/// instead of $O(h\\,\varepsilon)$), and $\psi_i(c_i) = 1$ exactly.
///
/// Every kernel is $2\pi$-periodic: $\phi$ and $\phi + 2\pi$ flip the sign of
/// every $t_i$ and give the same values up to the rounding of $\phi + 2\pi$
/// itself (measured below $10^{-14}$).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "BasisConfig", into = "BasisConfig")]
pub struct VonMisesBasis {
    config: BasisConfig,
    h: f64,
    centers: Vec<f64>,
    /// $\cos(c_i / 2)$.
    cos_half: Vec<f64>,
    /// $\sin(c_i / 2)$.
    sin_half: Vec<f64>,
}

impl VonMisesBasis {
    /// Builds the basis.
    ///
    /// # Errors
    /// [`Error::TooFewKernels`] if `n_kernels == 0`, [`Error::InvalidWidth`] unless
    /// `width_factor` is finite and positive (or $h$ overflows),
    /// [`Error::CenterCount`] / [`Error::NonFiniteCenter`] for bad explicit centers.
    pub fn new(config: BasisConfig) -> Result<Self> {
        let n = config.n_kernels;
        if n == 0 {
            return Err(Error::TooFewKernels {
                found: 0,
                required: 1,
            });
        }
        #[allow(clippy::cast_precision_loss)] // kernel counts are far below 2^53
        let h = config.width_factor * n as f64;
        if !(config.width_factor.is_finite() && config.width_factor > 0.0 && h.is_finite()) {
            return Err(Error::InvalidWidth {
                width: config.width_factor,
            });
        }
        let centers = match &config.centers {
            Some(c) => {
                if c.len() != n {
                    return Err(Error::CenterCount {
                        found: c.len(),
                        expected: n,
                    });
                }
                if let Some((index, &value)) = c.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                    return Err(Error::NonFiniteCenter { index, value });
                }
                c.clone()
            }
            None => uniform_circle(n),
        };
        let cos_half = centers.iter().map(|c| (0.5 * c).cos()).collect();
        let sin_half = centers.iter().map(|c| (0.5 * c).sin()).collect();
        Ok(Self {
            config,
            h,
            centers,
            cos_half,
            sin_half,
        })
    }

    /// Kernel centers $c_i$ in rad.
    #[must_use]
    pub fn centers(&self) -> &[f64] {
        &self.centers
    }

    /// Kernel width $h$ (ours; the paper's eq. 5 uses $2h$).
    #[must_use]
    pub fn width(&self) -> f64 {
        self.h
    }

    /// The configuration the basis was built from.
    #[must_use]
    pub fn config(&self) -> &BasisConfig {
        &self.config
    }

    /// Writes $-t_i^2 = (\cos(\phi - c_i) - 1) / 2$ into `out`, after the argument checks.
    fn exponents_into(&self, phi: f64, out: &mut [f64]) -> Result<()> {
        check_len(out, self.n_kernels())?;
        if !phi.is_finite() {
            return Err(Error::NonFinitePhase { phase: phi });
        }
        let (s, c) = (0.5 * phi).sin_cos();
        for ((o, &ch), &sh) in out.iter_mut().zip(&self.cos_half).zip(&self.sin_half) {
            let t = s * ch - c * sh;
            *o = -(t * t);
        }
        Ok(())
    }

    /// Raw kernel values $\psi_i(\phi) = e^{h(\cos(\phi - c_i) - 1)} \in (0, 1]$.
    ///
    /// # Errors
    /// [`Error::BufferLength`] if `out.len() != n_kernels()`,
    /// [`Error::NonFinitePhase`] if `phi` is not finite.
    pub fn evaluate_into(&self, phi: f64, out: &mut [f64]) -> Result<()> {
        self.exponents_into(phi, out)?;
        let two_h = 2.0 * self.h;
        for o in out.iter_mut() {
            *o = (two_h * *o).exp();
        }
        Ok(())
    }

    /// Normalised values $\bar\psi_i(\phi) = \psi_i(\phi) / \sum_j \psi_j(\phi)$.
    ///
    /// Evaluated relative to the largest kernel,
    /// $\bar\psi_i = e^{2h(t_{min}^2 - t_i^2)} / \sum_j e^{2h(t_{min}^2 - t_j^2)}$
    /// (notation of the type's docs), so the sum is at least 1 and the result is
    /// finite even when every raw value underflows (very narrow kernels).
    ///
    /// # Errors
    /// As [`VonMisesBasis::evaluate_into`].
    pub fn normalized_into(&self, phi: f64, out: &mut [f64]) -> Result<()> {
        self.exponents_into(phi, out)?;
        normalize_exponents(out, 2.0 * self.h);
        Ok(())
    }
}

/// $c_i = 2\pi i / N$, $i = 0, \dots, N - 1$.
fn uniform_circle(n: usize) -> Vec<f64> {
    #[allow(clippy::cast_precision_loss)] // kernel counts are far below 2^53
    let step = std::f64::consts::TAU / n as f64;
    #[allow(clippy::cast_precision_loss)]
    (0..n).map(|i| step * i as f64).collect()
}

/// Relative exponents below this are not evaluated: their kernel is set to 0.
/// $e^{-70} < 4 \cdot 10^{-31}$, so each skipped normalised value is below
/// $4 \cdot 10^{-31}$ absolute (the sum is at least 1) and every other value
/// changes by less than $N \cdot 4 \cdot 10^{-31}$ relative: far below the
/// rounding of a sum near 1, so the kept values have in practice the same bits
/// as with every kernel evaluated.
const SKIP_EXPONENT: f64 = -70.0;

/// Replaces exponents $e_i$ (to be multiplied by `scale`) by $e^{scale (e_i - e_{max})} / \sum_j e^{scale (e_j - e_{max})}$,
/// skipping the `exp` of kernels below [`SKIP_EXPONENT`] (with $h = N = 50$
/// those further than about 2 rad from the nearest center, over a third of them).
fn normalize_exponents(out: &mut [f64], scale: f64) {
    let max = out.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let mut sum = 0.0;
    for o in out.iter_mut() {
        let d = scale * (*o - max);
        *o = if d < SKIP_EXPONENT { 0.0 } else { d.exp() };
        sum += *o;
    }
    for o in out.iter_mut() {
        *o /= sum;
    }
}

impl TryFrom<BasisConfig> for VonMisesBasis {
    type Error = Error;
    fn try_from(config: BasisConfig) -> Result<Self> {
        Self::new(config)
    }
}

impl From<VonMisesBasis> for BasisConfig {
    fn from(basis: VonMisesBasis) -> Self {
        basis.config
    }
}

crate::impl_basis!(VonMisesBasis);
