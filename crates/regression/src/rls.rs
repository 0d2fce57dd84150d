//! Recursive least squares with a forgetting factor (the incremental mode).

use faer::Mat;

use crate::{Error, RegressionConfig, Result, dense::eigen_range, fit::check_sample};

/// Recursive least squares over normalised features, one sample at a time.
///
/// With $u = P \bar\psi$, $d = \lambda_f + \bar\psi^\top u$ and the a-priori error
/// $e = f - w^\top \bar\psi$:
/// $$w \leftarrow w + \frac{u}{d} e, \qquad P \leftarrow \frac{1}{\lambda_f}
///   \left(P - \frac{u u^\top}{d}\right),$$
/// from $w = 0$, $P_0 = p_0 I$. It minimises
/// $\sum_j \lambda_f^{n-j} (f_j - w^\top \bar\psi_j)^2 + \lambda_f^n p_0^{-1} \lVert w \rVert^2$,
/// so with $\lambda_f = 1$ it is the batch solution with an absolute ridge $1 / p_0$
/// (with $p_0 = 10^8$ it matches unregularised batch least squares to about
/// $10^{-8}$ relative on a well-posed problem). $P$ stays exactly symmetric (the
/// update uses $u_i u_j = u_j u_i$). [`Rls::update`] does $O(N^2)$ work and never allocates.
#[derive(Debug, Clone, PartialEq)]
pub struct Rls {
    n: usize,
    forgetting: f64,
    p0: f64,
    weights: Vec<f64>,
    /// Row-major $N \times N$ covariance $P$.
    p: Vec<f64>,
    /// Scratch $u = P \bar\psi$.
    u: Vec<f64>,
    samples: usize,
}

impl Rls {
    /// A fresh estimator for `n_kernels` kernels with the configuration's
    /// `forgetting` and `p0` (its `mode` is ignored).
    ///
    /// # Errors
    /// [`Error::EmptyDimension`] if `n_kernels == 0`, [`Error::InvalidConfig`].
    pub fn new(n_kernels: usize, cfg: &RegressionConfig) -> Result<Self> {
        cfg.validate()?;
        crate::fit::check_dims(n_kernels, 1)?;
        let n = n_kernels;
        let mut p = vec![0.0; n * n];
        for i in 0..n {
            p[i * n + i] = cfg.p0;
        }
        Ok(Self {
            n,
            forgetting: cfg.forgetting,
            p0: cfg.p0,
            weights: vec![0.0; n],
            p,
            u: vec![0.0; n],
            samples: 0,
        })
    }

    /// One update with features $\bar\psi$ (length $N$) and target $f$; returns
    /// the a-priori error $e = f - w^\top \bar\psi$. Allocation-free; on error
    /// nothing changes.
    ///
    /// # Errors
    /// [`Error::FeatureLength`], [`Error::NonFiniteFeature`],
    /// [`Error::NonFiniteTarget`]; [`Error::RlsBreakdown`] if the denominator is
    /// not positive and finite (lost positive definiteness).
    pub fn update(&mut self, psi: &[f64], f: f64) -> Result<f64> {
        check_sample(psi, self.n, &[f], 1, self.samples)?;
        let n = self.n;
        let mut d = self.forgetting;
        let mut prediction = 0.0;
        for (i, u) in self.u.iter_mut().enumerate() {
            let row = &self.p[i * n..(i + 1) * n];
            let mut acc = 0.0;
            for (pij, &x) in row.iter().zip(psi) {
                acc += pij * x;
            }
            *u = acc;
        }
        for ((u, &x), w) in self.u.iter().zip(psi).zip(&self.weights) {
            d += x * u;
            prediction += w * x;
        }
        if !(d > 0.0 && d.is_finite()) {
            return Err(Error::RlsBreakdown {
                sample: self.samples,
                denominator: d,
            });
        }
        let e = f - prediction;
        let inv_d = 1.0 / d;
        let inv_lambda = 1.0 / self.forgetting;
        for (w, u) in self.weights.iter_mut().zip(&self.u) {
            *w += u * inv_d * e;
        }
        for (i, &ui) in self.u.iter().enumerate() {
            let row = &mut self.p[i * n..(i + 1) * n];
            for (pij, &uj) in row.iter_mut().zip(&self.u) {
                *pij = (*pij - ui * uj * inv_d) * inv_lambda;
            }
        }
        self.samples += 1;
        Ok(e)
    }

    /// Current weights $w$.
    #[must_use]
    pub fn weights(&self) -> &[f64] {
        &self.weights
    }

    /// Current covariance $P$, row-major $N \times N$.
    #[must_use]
    pub fn covariance(&self) -> &[f64] {
        &self.p
    }

    /// Samples seen.
    #[must_use]
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// The initial covariance scale $p_0$.
    #[must_use]
    pub fn p0(&self) -> f64 {
        self.p0
    }

    /// 2-norm condition $\kappa_2(P)$ of the current covariance (allocates; not for
    /// the real-time loop). Infinite if $P$ has lost definiteness.
    ///
    /// # Errors
    /// [`Error::EigenNoConvergence`].
    pub fn condition_estimate(&self) -> Result<f64> {
        if !self.p.iter().all(|v| v.is_finite()) {
            return Ok(f64::INFINITY);
        }
        let n = self.n;
        let (min, max) = eigen_range(&Mat::from_fn(n, n, |i, j| self.p[i * n + j]))?;
        Ok(if min > 0.0 { max / min } else { f64::INFINITY })
    }
}
