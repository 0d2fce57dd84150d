//! Configurations of the two bases.

use serde::{Deserialize, Serialize};

/// Configuration of a [`VonMisesBasis`](crate::VonMisesBasis) on the phase circle.
///
/// Kernel `i` is $\psi_i(\phi) = e^{h(\cos(\phi - c_i) - 1)}$ with
/// $h = \text{width\\_factor} \cdot N$. This is the paper's eq. 5 with the paper's
/// $h$ equal to twice ours.
///
/// | field | default | unit |
/// |---|---|---|
/// | `n_kernels` | 50 | kernels |
/// | `width_factor` | 1.0 ([`Self::WIDTH_FACTOR_DEFAULT`], so $h = N$) | dimensionless |
/// | `centers` | `None`: uniform, $c_i = 2\pi i / N$, $i = 0, \dots, N-1$ | rad |
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BasisConfig {
    /// Number of kernels $N$ (at least 1). Default 50.
    pub n_kernels: usize,
    /// Width factor: the kernel width is $h = \text{width\\_factor} \cdot N$.
    /// Default 1.0; [`Self::WIDTH_FACTOR_GAMS`] = 2.5 is the preset of Gams et al.
    /// Must be finite and positive.
    pub width_factor: f64,
    /// Explicit centers in rad (any finite values; they are used modulo $2\pi$
    /// through the cosine), or `None` for centers uniform on $[0, 2\pi)$.
    /// When given, the length must equal `n_kernels`.
    pub centers: Option<Vec<f64>>,
}

impl BasisConfig {
    /// Default width factor: $h = N$.
    pub const WIDTH_FACTOR_DEFAULT: f64 = 1.0;
    /// Width factor of Gams et al.: $h = 2.5 N$.
    pub const WIDTH_FACTOR_GAMS: f64 = 2.5;

    /// The preset of Gams et al.: `n_kernels` uniform kernels with $h = 2.5 N$.
    #[must_use]
    pub fn gams(n_kernels: usize) -> Self {
        Self {
            n_kernels,
            width_factor: Self::WIDTH_FACTOR_GAMS,
            centers: None,
        }
    }
}

impl Default for BasisConfig {
    fn default() -> Self {
        Self {
            n_kernels: 50,
            width_factor: Self::WIDTH_FACTOR_DEFAULT,
            centers: None,
        }
    }
}

/// Configuration of a [`GaussianBasis`](crate::GaussianBasis) on a phase interval
/// $[s_0, s_1]$ (the start-up and transition systems, paper eq. 9).
///
/// Kernel `i` is $\psi_i(s) = e^{-(s - c_i)^2 / (2\sigma^2)}$, centers uniform on
/// $[s_0, s_1]$ (both ends included), $\sigma = \text{width\\_factor} \cdot \Delta c$
/// with $\Delta c = (s_1 - s_0) / (N - 1)$ the spacing ($\Delta c = s_1 - s_0$ when $N = 1$).
///
/// | field | default | unit |
/// |---|---|---|
/// | `n_kernels` | 50 | kernels |
/// | `width_factor` | 1.0 (width equal to the spacing) | spacings |
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GaussianConfig {
    /// Number of kernels $N$ (at least 1). Default 50.
    pub n_kernels: usize,
    /// $\sigma$ in units of the center spacing. Default 1.0. Finite and positive.
    pub width_factor: f64,
}

impl Default for GaussianConfig {
    fn default() -> Self {
        Self {
            n_kernels: 50,
            width_factor: 1.0,
        }
    }
}
