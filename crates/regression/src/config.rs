//! Regression configuration.

use serde::{Deserialize, Serialize};

use crate::{Error, Result};

/// Which of the paper's three regression modes to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// Least squares over all samples at once (the paper's choice): normal
    /// equations accumulated in one pass, solved by Cholesky.
    #[default]
    Batch,
    /// Locally weighted regression, one weighted mean per kernel (Ijspeert et al.).
    Lwr,
    /// Recursive least squares, sample by sample, with a forgetting factor.
    Rls,
}

/// Configuration of a forcing-term fit.
///
/// Objective (batch): $\min_w \sum_j (f_j - w^\top \bar\psi_j)^2 + \lambda \lVert w \rVert^2$.
///
/// | field | default | meaning |
/// |---|---|---|
/// | `mode` | [`Mode::Batch`] | the solver |
/// | `ridge` | `1e-12` | $\lambda = \text{ridge} \cdot \operatorname{tr}(G) / N$ (relative, dimensionless) |
/// | `max_condition` | `3e5` | largest accepted 2-norm condition of $G + \lambda I$; above it $\lambda$ is raised |
/// | `forgetting` | `1.0` | RLS forgetting factor in $(0, 1]$ (1: no forgetting) |
/// | `p0` | `1e8` | RLS initial covariance $P_0 = p_0 I$ (in target units squared per feature squared) |
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RegressionConfig {
    /// Solver. Default [`Mode::Batch`].
    pub mode: Mode,
    /// Relative ridge: the batch solve adds $\lambda = \text{ridge} \cdot \operatorname{tr}(G) / N$
    /// to the diagonal of the Gram matrix $G$. Default `1e-12` (a bias of order
    /// $10^{-12}\\,\kappa(G)$ relative, invisible for well-posed problems). Finite, $\ge 0$.
    pub ridge: f64,
    /// Largest accepted condition number $\kappa_2(G + \lambda I)$ of the batch
    /// solve. When $G$ is worse (phases that leave kernels unvisited), $\lambda$ is
    /// raised to the value that makes the condition exactly `max_condition` and the
    /// raised value is reported in [`FitDiagnostics::ridge_used`](crate::FitDiagnostics::ridge_used).
    /// Default `3e5`: kernels that the phases of the demonstrations barely
    /// visit (a protophase that races through part of the cycle) get weights
    /// held near zero by the ridge instead of huge alternating ones that the
    /// reproduction would meet at those phases; well-posed fits (50 kernels
    /// uniformly visited have $\kappa \approx 1.3 \cdot 10^5$, the painting set
    /// too) are untouched. Finite, $> 1$.
    pub max_condition: f64,
    /// RLS forgetting factor $\lambda_f \in (0, 1]$; old samples are down-weighted
    /// by $\lambda_f$ per new sample (memory about $1 / (1 - \lambda_f)$ samples).
    /// Default 1.0.
    pub forgetting: f64,
    /// RLS initial covariance scale $p_0$, $P_0 = p_0 I$; with `forgetting = 1`
    /// RLS equals the batch solution with an absolute ridge of $1 / p_0$.
    /// Default `1e8`. Finite, $> 0$.
    pub p0: f64,
}

impl Default for RegressionConfig {
    fn default() -> Self {
        Self {
            mode: Mode::Batch,
            ridge: 1e-12,
            max_condition: 3e5,
            forgetting: 1.0,
            p0: 1e8,
        }
    }
}

impl RegressionConfig {
    /// Checks every field's range.
    ///
    /// # Errors
    /// [`Error::InvalidConfig`] naming the first field out of range.
    pub fn validate(&self) -> Result<()> {
        let bad = |field, value| Err(Error::InvalidConfig { field, value });
        if !(self.ridge.is_finite() && self.ridge >= 0.0) {
            return bad("ridge", self.ridge);
        }
        if !(self.max_condition.is_finite() && self.max_condition > 1.0) {
            return bad("max_condition", self.max_condition);
        }
        if !(self.forgetting > 0.0 && self.forgetting <= 1.0) {
            return bad("forgetting", self.forgetting);
        }
        if !(self.p0.is_finite() && self.p0 > 0.0) {
            return bad("p0", self.p0);
        }
        Ok(())
    }
}
