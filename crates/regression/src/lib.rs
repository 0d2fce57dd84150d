//! Weight regression for DMP forcing terms: batch least squares, ridge, LWR and
//! recursive least squares.
//!
//! The forcing term is $f(\phi) = A \sum_i w_i \bar\psi_i(\phi)$ (paper eq. 4); the
//! facade divides the targets by the amplitude first, so this crate finds $w$ in
//! $$\min_w \sum_j \left(f_j - w^\top \bar\psi(x_j)\right)^2 + \lambda \lVert w \rVert^2$$
//! over the samples of *all* demonstrations stacked (eq. 10 for the start-up
//! system), in one of the three modes the paper names ([`Mode`]):
//! - [`NormalEquations`]: batch, one pass over the samples, Cholesky (faer, sequential),
//!   several right-hand sides (DOFs) sharing one Gram matrix;
//! - [`Lwr`]: locally weighted regression, one weighted mean per kernel;
//! - [`Rls`]: recursive least squares with forgetting, allocation-free updates.
//!
//! [`fit`] and [`fit_multi`] do it all from a [`Basis`](cyclic_basis::Basis);
//! [`fit_multi_rows`] from normalised features evaluated once by the caller
//! (shared by several fits over overlapping samples); [`fit_windowed`] and
//! [`fit_multi_windowed`] from only the kernels near each sample
//! ([`WindowedBasis`]), without a design matrix or feature rows;
//! [`fit_windowed_weights`] the weights alone, without the exact residual pass;
//! [`fit_moment_weights`] the same weights to rounding from each sample's
//! Chebyshev moments through the basis' window quadrature ([`PhaseMoments`],
//! [`OffsetBasis`]), a few dozen vector operations per sample instead of a
//! window and its products.
//!
//! ```
//! use cyclic_basis::{Basis, BasisConfig, VonMisesBasis};
//! use cyclic_regression::{fit, RegressionConfig};
//! let basis = VonMisesBasis::new(BasisConfig { n_kernels: 10, ..Default::default() })?;
//! let phases: Vec<f64> = (0..500).map(|j| 0.02 * f64::from(j)).collect();
//! let targets: Vec<f64> = phases.iter().map(|p| p.cos()).collect();
//! let fit = fit(&basis, &phases, &targets, &RegressionConfig::default())?;
//! assert_eq!(fit.weights.len(), 10);
//! assert!(fit.diagnostics.r_squared > 0.999);
//! # Ok::<(), cyclic_regression::Error>(())
//! ```
mod api;
mod config;
mod dense;
mod error;
mod fit;
mod lwr;
mod moments;
mod normal;
mod residuals;
mod rls;
mod run;
mod window;

// The whole public surface, in one place.
pub use crate::{
    api::{
        FEATURE_CACHE_BYTES, fit, fit_moment_weights, fit_multi, fit_multi_rows,
        fit_multi_windowed, fit_windowed, fit_windowed_weights,
    },
    config::{Mode, RegressionConfig},
    error::{Error, Result},
    fit::{Fit, FitDiagnostics},
    lwr::Lwr,
    moments::{OFFSET_SLACK, PhaseMoments},
    normal::{GRAM_RESIDUAL_FLOOR, NormalEquations},
    residuals::Residuals,
    rls::Rls,
    window::{OffsetBasis, WindowedBasis},
};
