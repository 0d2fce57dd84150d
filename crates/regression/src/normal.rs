//! Batch least squares through the normal equations (the paper's method).

use cyclic_basis::Basis;
use faer::Mat;

use crate::{
    Error, Fit, FitDiagnostics, RegressionConfig, Result,
    dense::{cholesky_solve, eigen_range},
    fit::{TargetStats, check_dims, check_sample, check_weights},
};

/// The normal equations of a stacked least-squares problem with several
/// right-hand sides sharing one Gram matrix.
///
/// Samples are added one by one, from any number of demonstrations of any
/// lengths, without materialising the design matrix:
/// $G = \sum_j \bar\psi_j \bar\psi_j^\top$ (upper triangle, $N(N+1)/2$
/// multiply-adds per sample), $r_k = \sum_j \bar\psi_j f_{jk}$ for each
/// right-hand side (DOF) $k$. Every DOF shares the phase and so $G$; only $r_k$
/// differs.
///
/// [`NormalEquations::solve`] minimises
/// $\sum_j (f_{jk} - w_k^\top \bar\psi_j)^2 + \lambda \lVert w_k \rVert^2$ by a
/// Cholesky factorisation of $G + \lambda I$, once for all right-hand sides.
///
/// **Why Cholesky of the normal equations, and when not.** The design matrix
/// (16,500 x 50 for the painting set) is never stored; $G$ is $N \times N$ and one
/// Cholesky costs $N^3 / 3$. Forming $G$ squares the condition number, so the
/// solve first computes the extreme eigenvalues of $G$ (a symmetric
/// eigenvalue solve, also $O(N^3)$, exact 2-norm condition) and, when
/// $\kappa_2(G + \lambda I)$ exceeds [`RegressionConfig::max_condition`], raises
/// $\lambda$ to $(\mu_{max} - \kappa \mu_{min}) / (\kappa - 1)$, the value that
/// makes the condition exactly $\kappa$ = `max_condition` (a documented ridge
/// fallback rather than a QR of the design matrix, which would need it stored).
/// The relative error of the weights is then bounded by about
/// $\kappa\\,\varepsilon$. Kernels that no sample reaches get weights near 0.
#[derive(Debug, Clone, PartialEq)]
pub struct NormalEquations {
    n: usize,
    m: usize,
    /// Row-major $N \times N$; only the upper triangle ($j \ge i$) is accumulated.
    gram: Vec<f64>,
    /// Row-major $N \times m$.
    rhs: Vec<f64>,
    stats: Vec<TargetStats>,
    samples: usize,
}

impl NormalEquations {
    /// Empty normal equations for `n_kernels` kernels and `n_rhs` right-hand sides.
    ///
    /// # Errors
    /// [`Error::EmptyDimension`] if either is zero.
    pub fn new(n_kernels: usize, n_rhs: usize) -> Result<Self> {
        check_dims(n_kernels, n_rhs)?;
        Ok(Self {
            n: n_kernels,
            m: n_rhs,
            gram: vec![0.0; n_kernels * n_kernels],
            rhs: vec![0.0; n_kernels * n_rhs],
            stats: vec![TargetStats::default(); n_rhs],
            samples: 0,
        })
    }

    /// Number of kernels $N$.
    #[must_use]
    pub fn n_kernels(&self) -> usize {
        self.n
    }

    /// Number of right-hand sides.
    #[must_use]
    pub fn n_rhs(&self) -> usize {
        self.m
    }

    /// Samples added so far.
    #[must_use]
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// Adds one sample: features $\bar\psi_j$ (length $N$) and one target per
    /// right-hand side. Allocation-free; on error nothing is added.
    ///
    /// # Errors
    /// [`Error::FeatureLength`], [`Error::TargetLength`], [`Error::NonFiniteFeature`],
    /// [`Error::NonFiniteTarget`] (naming the sample's index in the stack).
    pub fn add_sample(&mut self, psi: &[f64], targets: &[f64]) -> Result<()> {
        check_sample(psi, self.n, targets, self.m, self.samples)?;
        let n = self.n;
        for (i, &pi) in psi.iter().enumerate() {
            let row = &mut self.gram[i * n + i..(i + 1) * n];
            for (g, &pj) in row.iter_mut().zip(&psi[i..]) {
                *g += pi * pj;
            }
            let r = &mut self.rhs[i * self.m..(i + 1) * self.m];
            for (rk, &f) in r.iter_mut().zip(targets) {
                *rk += pi * f;
            }
        }
        for (s, &f) in self.stats.iter_mut().zip(targets) {
            s.add(f);
        }
        self.samples += 1;
        Ok(())
    }

    /// Adds one demonstration: phases $x_j$ and, per right-hand side $k$, the
    /// targets `targets[k][j]`, evaluating the normalised features of `basis`.
    /// Demonstrations may have any lengths; adding them one by one gives the same
    /// bits as adding their concatenation. Everything is checked before anything is
    /// added, so on error the equations are unchanged.
    ///
    /// # Errors
    /// [`Error::FeatureLength`] if the basis' kernel count differs,
    /// [`Error::TargetLength`] if `targets.len()` is not the number of right-hand
    /// sides or a slice's length differs from `phases.len()`,
    /// [`Error::Basis`] for a non-finite phase, [`Error::NonFiniteTarget`] naming
    /// the sample's index in the stack.
    pub fn add_demo<B: Basis + ?Sized>(
        &mut self,
        basis: &B,
        phases: &[f64],
        targets: &[&[f64]],
    ) -> Result<()> {
        validate_demo(basis, self.n, self.m, phases, targets, self.samples)?;
        let mut psi = vec![0.0; self.n];
        let mut f = vec![0.0; self.m];
        for (j, &x) in phases.iter().enumerate() {
            basis.normalized_into(x, &mut psi)?;
            for (fk, t) in f.iter_mut().zip(targets) {
                *fk = t[j];
            }
            self.add_sample(&psi, &f)?;
        }
        Ok(())
    }

    /// The full symmetric Gram matrix $G$.
    fn gram_matrix(&self) -> Mat<f64> {
        let n = self.n;
        Mat::from_fn(n, n, |i, j| {
            let (a, b) = if i <= j { (i, j) } else { (j, i) };
            self.gram[a * n + b]
        })
    }

    /// Solves for every right-hand side (see the type's docs for the method).
    ///
    /// The diagnostics' `residual_rms` and `r_squared` come from the accumulated
    /// sums, $\text{SSE} = \sum f^2 - 2 w^\top r + w^\top G w$, which cancels: they
    /// are accurate to about $\sqrt{\varepsilon} \cdot \text{rms}(f)$. [`fit`](crate::fit)
    /// recomputes them exactly from the samples.
    ///
    /// # Errors
    /// [`Error::InvalidConfig`]; [`Error::NoSamples`]; [`Error::TooFewSamples`] when
    /// there are fewer samples than kernels (always, ridge or not: it is never an
    /// intended use); [`Error::Singular`] if $G = 0$, overflowed, or the factorisation fails;
    /// [`Error::NonFiniteWeights`] on overflow.
    pub fn solve(&self, cfg: &RegressionConfig) -> Result<Vec<Fit>> {
        cfg.validate()?;
        if self.samples == 0 {
            return Err(Error::NoSamples);
        }
        if self.samples < self.n {
            return Err(Error::TooFewSamples {
                found: self.samples,
                required: self.n,
            });
        }
        if !self.gram.iter().all(|v| v.is_finite()) {
            return Err(Error::Singular {
                largest_eigenvalue: f64::INFINITY,
            });
        }
        let n = self.n;
        let g = self.gram_matrix();
        let (mu_min, mu_max) = eigen_range(&g)?;
        if !(mu_max > 0.0 && mu_max.is_finite()) {
            return Err(Error::Singular {
                largest_eigenvalue: mu_max,
            });
        }
        let mu_min = mu_min.max(0.0);
        #[allow(clippy::cast_precision_loss)]
        let trace_mean = (0..n).map(|i| g[(i, i)]).sum::<f64>() / n as f64;
        let mut lambda = cfg.ridge * trace_mean;
        let kappa = cfg.max_condition;
        if mu_max + lambda > kappa * (mu_min + lambda) {
            lambda = (mu_max - kappa * mu_min) / (kappa - 1.0);
        }
        let condition = (mu_max + lambda) / (mu_min + lambda);

        let mut a = g.clone();
        for i in 0..n {
            a[(i, i)] += lambda;
        }
        let mut w = Mat::from_fn(n, self.m, |i, k| self.rhs[i * self.m + k]);
        if !cholesky_solve(&mut a, &mut w) {
            return Err(Error::Singular {
                largest_eigenvalue: mu_max,
            });
        }
        let columns: Vec<Vec<f64>> = (0..self.m)
            .map(|k| (0..n).map(|i| w[(i, k)]).collect())
            .collect();
        check_weights(columns.iter().map(Vec::as_slice))?;
        let fits = columns
            .into_iter()
            .enumerate()
            .map(|(k, weights)| {
                // SSE = sum f^2 - 2 w.r + w.G w
                let mut wr = 0.0;
                let mut wgw = 0.0;
                for i in 0..n {
                    wr += weights[i] * self.rhs[i * self.m + k];
                    let mut gw = 0.0;
                    for (j, wj) in weights.iter().enumerate() {
                        gw += g[(i, j)] * wj;
                    }
                    wgw += weights[i] * gw;
                }
                let sse = self.stats[k].sum_sq - 2.0 * wr + wgw;
                let (residual_rms, r_squared) = self.stats[k].quality(sse);
                Fit {
                    weights,
                    diagnostics: FitDiagnostics {
                        residual_rms,
                        r_squared,
                        condition_estimate: condition,
                        samples: self.samples,
                        ridge_used: lambda,
                    },
                }
            })
            .collect();
        Ok(fits)
    }
}

/// Checks a demonstration's shapes and values before any of it is used;
/// `first_sample` is the stack index of its first sample (for error messages).
pub(crate) fn validate_demo<B: Basis + ?Sized>(
    basis: &B,
    n: usize,
    m: usize,
    phases: &[f64],
    targets: &[&[f64]],
    first_sample: usize,
) -> Result<()> {
    if basis.n_kernels() != n {
        return Err(Error::FeatureLength {
            found: basis.n_kernels(),
            expected: n,
        });
    }
    if targets.len() != m {
        return Err(Error::TargetLength {
            found: targets.len(),
            expected: m,
        });
    }
    if let Some(t) = targets.iter().find(|t| t.len() != phases.len()) {
        return Err(Error::TargetLength {
            found: t.len(),
            expected: phases.len(),
        });
    }
    if let Some(&phase) = phases.iter().find(|p| !p.is_finite()) {
        return Err(cyclic_basis::Error::NonFinitePhase { phase }.into());
    }
    for (rhs, t) in targets.iter().enumerate() {
        if let Some((j, &value)) = t.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(Error::NonFiniteTarget {
                sample: first_sample + j,
                rhs,
                value,
            });
        }
    }
    Ok(())
}
