//! Fit results and their diagnostics.

use serde::{Deserialize, Serialize};

use crate::{Error, Result};

/// Weights of one right-hand side (one DOF) and how well they fit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Fit {
    /// Weights $w_i$, one per kernel.
    pub weights: Vec<f64>,
    /// Quality of the fit.
    pub diagnostics: FitDiagnostics,
}

/// Soft information about a fit (never NaN).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FitDiagnostics {
    /// $\sqrt{\frac{1}{n}\sum_j (f_j - w^\top \bar\psi_j)^2}$, in target units.
    pub residual_rms: f64,
    /// $1 - \text{SSE} / \text{SST}$; 1 when the targets are constant (a normalised
    /// basis fits a constant exactly).
    pub r_squared: f64,
    /// Batch: 2-norm condition $\kappa_2(G + \lambda I)$ of the factored matrix.
    /// RLS: $\kappa_2(P)$ of the final covariance. LWR: largest over smallest kernel
    /// activation mass $\sum_j \psi_{ij}$ (infinite if a kernel never fired).
    pub condition_estimate: f64,
    /// Number of samples $n$ used.
    pub samples: usize,
    /// Absolute ridge $\lambda$ added to the diagonal of $G$ (batch; includes any
    /// raise for conditioning). RLS: $1 / p_0$, the ridge it is equivalent to with
    /// no forgetting. LWR: 0.
    pub ridge_used: f64,
}

/// Running statistics of one target sequence: $\sum f^2$ and Welford's mean and
/// centred sum of squares.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct TargetStats {
    pub(crate) count: usize,
    pub(crate) sum_sq: f64,
    pub(crate) mean: f64,
    pub(crate) m2: f64,
}

impl TargetStats {
    pub(crate) fn add(&mut self, f: f64) {
        self.count += 1;
        self.sum_sq += f * f;
        let delta = f - self.mean;
        #[allow(clippy::cast_precision_loss)] // sample counts are far below 2^53
        let n = self.count as f64;
        self.mean += delta / n;
        self.m2 += delta * (f - self.mean);
    }

    /// [`TargetStats::add`] for each row of `rows` (row-major, one target
    /// per entry of `stats`) in order, the targets side by side in chunks
    /// of four, two and one: each target's sums get the bits of adding its
    /// values one by one (the count enters as a float stepped by 1, exact
    /// below $2^{53}$).
    #[inline(always)]
    pub(crate) fn add_rows(stats: &mut [Self], rows: &[f64]) {
        let m = stats.len();
        if m == 0 {
            return;
        }
        let mut k0 = 0;
        while k0 < m {
            let w = match m - k0 {
                1 => 1,
                2 | 3 => 2,
                _ => 4,
            };
            let chunk = &mut stats[k0..k0 + w];
            match w {
                1 => Self::add_lanes::<1>(chunk, k0, m, rows),
                2 => Self::add_lanes::<2>(chunk, k0, m, rows),
                _ => Self::add_lanes::<4>(chunk, k0, m, rows),
            }
            k0 += w;
        }
    }

    /// [`TargetStats::add_rows`] for the `W` targets `k0..k0 + W` of rows of `m`.
    #[inline(always)]
    fn add_lanes<const W: usize>(chunk: &mut [Self], k0: usize, m: usize, rows: &[f64]) {
        let (mut n, mut sum_sq, mut mean, mut m2) = ([0.0; W], [0.0; W], [0.0; W], [0.0; W]);
        for (t, s) in chunk.iter().enumerate().take(W) {
            #[allow(clippy::cast_precision_loss)] // sample counts are far below 2^53
            let count = s.count as f64;
            (n[t], sum_sq[t], mean[t], m2[t]) = (count, s.sum_sq, s.mean, s.m2);
        }
        let mut samples = 0;
        for row in rows.chunks_exact(m) {
            let Some(f) = row.get(k0..k0 + W) else {
                return;
            };
            for t in 0..W {
                n[t] += 1.0;
                sum_sq[t] += f[t] * f[t];
                let delta = f[t] - mean[t];
                mean[t] += delta / n[t];
                m2[t] += delta * (f[t] - mean[t]);
            }
            samples += 1;
        }
        for (t, s) in chunk.iter_mut().enumerate().take(W) {
            s.count += samples;
            (s.sum_sq, s.mean, s.m2) = (sum_sq[t], mean[t], m2[t]);
        }
    }

    /// Adds the statistics of another group of samples (Chan et al.'s
    /// pairwise update of the mean and centred sum of squares).
    pub(crate) fn merge(&mut self, other: &Self) {
        if other.count == 0 {
            return;
        }
        if self.count == 0 {
            *self = *other;
            return;
        }
        let count = self.count + other.count;
        #[allow(clippy::cast_precision_loss)] // sample counts are far below 2^53
        let (na, nb, n) = (self.count as f64, other.count as f64, count as f64);
        let delta = other.mean - self.mean;
        self.mean += delta * nb / n;
        self.m2 += other.m2 + delta * delta * na * nb / n;
        self.sum_sq += other.sum_sq;
        self.count = count;
    }

    /// `(residual_rms, r_squared)` from the sum of squared errors.
    pub(crate) fn quality(&self, sse: f64) -> (f64, f64) {
        let sse = sse.max(0.0);
        #[allow(clippy::cast_precision_loss)]
        let n = self.count.max(1) as f64;
        let r_squared = if self.m2 > 0.0 {
            1.0 - sse / self.m2
        } else {
            1.0
        };
        ((sse / n).sqrt(), r_squared)
    }
}

/// Err unless the feature vector and targets of sample `sample` have the right
/// lengths and are finite.
pub(crate) fn check_sample(
    psi: &[f64],
    n: usize,
    f: &[f64],
    m: usize,
    sample: usize,
) -> Result<()> {
    if psi.len() != n {
        return Err(Error::FeatureLength {
            found: psi.len(),
            expected: n,
        });
    }
    if f.len() != m {
        return Err(Error::TargetLength {
            found: f.len(),
            expected: m,
        });
    }
    // One branch-free scan (vectorised) on the common path; the offending
    // value is looked for only when there is one.
    if !all_finite(psi)
        && let Some((index, &value)) = psi.iter().enumerate().find(|(_, v)| !v.is_finite())
    {
        return Err(Error::NonFiniteFeature {
            sample,
            index,
            value,
        });
    }
    if !all_finite(f)
        && let Some((rhs, &value)) = f.iter().enumerate().find(|(_, v)| !v.is_finite())
    {
        return Err(Error::NonFiniteTarget { sample, rhs, value });
    }
    Ok(())
}

/// Err if `n` (kernels) or `m` (right-hand sides) is zero.
pub(crate) fn check_dims(n: usize, m: usize) -> Result<()> {
    if n == 0 {
        return Err(Error::EmptyDimension { what: "kernel" });
    }
    if m == 0 {
        return Err(Error::EmptyDimension {
            what: "right-hand side",
        });
    }
    Ok(())
}

/// Err if any weight of any fit is not finite.
pub(crate) fn check_weights<'a>(weights: impl IntoIterator<Item = &'a [f64]>) -> Result<()> {
    for (rhs, w) in weights.into_iter().enumerate() {
        if !w.iter().all(|v| v.is_finite()) {
            return Err(Error::NonFiniteWeights { rhs });
        }
    }
    Ok(())
}

/// Whether every value is finite, without an early exit (so the scan
/// vectorises): $0 \cdot v$ is 0 for a finite $v$ and NaN for an infinite or NaN one.
/// Inlined, so a per-sample loop compiled for wider vectors takes it along.
#[inline(always)]
pub(crate) fn all_finite(x: &[f64]) -> bool {
    x.iter().fold(true, |ok, &v| ok & (v * 0.0 == 0.0))
}
