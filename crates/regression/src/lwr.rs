//! Locally weighted regression (Ijspeert et al.): one weighted mean per kernel.

use crate::{
    Error, Result,
    fit::{check_dims, check_sample, check_weights},
};

/// Locally weighted regression with unit input: each kernel's weight is the
/// $\psi_i$-weighted mean of the targets,
/// $$w_i = \frac{\sum_j \psi_i(x_j) f_j}{\sum_j \psi_i(x_j)},$$
/// computed independently per kernel from the **raw** (not normalised) kernel
/// values, as in Ijspeert et al.'s rhythmic DMPs. It minimises
/// $\sum_j \psi_i(x_j) (f_j - w_i)^2$ for each $i$ separately, so it is close to
/// but not equal to the batch least-squares solution (kernels overlap); it never
/// needs a matrix solve and is well-defined from the first sample. A kernel
/// that no sample activated ($\sum_j \psi_{ij} = 0$ after underflow) gets weight 0.
#[derive(Debug, Clone, PartialEq)]
pub struct Lwr {
    n: usize,
    m: usize,
    /// Row-major $N \times m$: $\sum_j \psi_{ij} f_{jk}$.
    num: Vec<f64>,
    /// $\sum_j \psi_{ij}$.
    den: Vec<f64>,
    samples: usize,
}

impl Lwr {
    /// Empty accumulator for `n_kernels` kernels and `n_rhs` right-hand sides.
    ///
    /// # Errors
    /// [`Error::EmptyDimension`] if either is zero.
    pub fn new(n_kernels: usize, n_rhs: usize) -> Result<Self> {
        check_dims(n_kernels, n_rhs)?;
        Ok(Self {
            n: n_kernels,
            m: n_rhs,
            num: vec![0.0; n_kernels * n_rhs],
            den: vec![0.0; n_kernels],
            samples: 0,
        })
    }

    /// Samples added so far.
    #[must_use]
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// Adds one sample: raw kernel values $\psi_i(x_j) \ge 0$ and one target per
    /// right-hand side. Allocation-free; on error nothing is added.
    ///
    /// # Errors
    /// As [`NormalEquations::add_sample`](crate::NormalEquations::add_sample).
    pub fn add_sample(&mut self, psi: &[f64], targets: &[f64]) -> Result<()> {
        check_sample(psi, self.n, targets, self.m, self.samples)?;
        for (i, &p) in psi.iter().enumerate() {
            self.den[i] += p;
            for (acc, &f) in self.num[i * self.m..(i + 1) * self.m]
                .iter_mut()
                .zip(targets)
            {
                *acc += p * f;
            }
        }
        self.samples += 1;
        Ok(())
    }

    /// Weights per right-hand side (`result[k][i]`) and the activation condition
    /// $\max_i \sum_j \psi_{ij} / \min_i \sum_j \psi_{ij}$ (infinite if a kernel never fired).
    ///
    /// # Errors
    /// [`Error::NoSamples`] before the first sample, [`Error::NonFiniteWeights`] on overflow.
    pub fn weights(&self) -> Result<(Vec<Vec<f64>>, f64)> {
        if self.samples == 0 {
            return Err(Error::NoSamples);
        }
        let weights: Vec<Vec<f64>> = (0..self.m)
            .map(|k| {
                (0..self.n)
                    .map(|i| {
                        let d = self.den[i];
                        if d > 0.0 {
                            self.num[i * self.m + k] / d
                        } else {
                            0.0
                        }
                    })
                    .collect()
            })
            .collect();
        check_weights(weights.iter().map(Vec::as_slice))?;
        let max = self.den.iter().copied().fold(0.0, f64::max);
        let min = self.den.iter().copied().fold(f64::INFINITY, f64::min);
        let condition = if min > 0.0 { max / min } else { f64::INFINITY };
        Ok((weights, condition))
    }
}
