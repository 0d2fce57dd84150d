//! The exact residual diagnostics of fits, from a pass over the samples.

use crate::{
    Error, Fit, Result,
    fit::{TargetStats, check_sample, check_weights},
};

/// Second pass over the samples of solved fits: the exact
/// $\text{SSE}_k = \sum_j (f_{jk} - w_k^\top \bar\psi_j)^2$ of each
/// right-hand side $k$, from which [`Residuals::finish`] sets the
/// diagnostics' `residual_rms` and `r_squared` (the normal equations' own
/// estimate cancels, see [`NormalEquations::solve`](crate::NormalEquations::solve)).
///
/// Samples come as windows of features, as in
/// [`NormalEquations::add_window`](crate::NormalEquations::add_window) (a
/// dense sample is the window of all $N$ kernels from kernel 0). Each
/// prediction sums its window in order; consecutive samples with the same
/// window start are buffered (up to 16) and predicted side by side, with the
/// same bits. Nothing is allocated per sample.
#[derive(Debug, Clone, PartialEq)]
pub struct Residuals {
    fits: Vec<Fit>,
    n: usize,
    /// Per right-hand side, the weights unrolled past $N$ ($w_{i \bmod N}$,
    /// $i < 2N - 1$), so a window indexes them without a modulo.
    unrolled: Vec<Vec<f64>>,
    /// Consecutive samples with the same window not yet predicted.
    run: ResidualRun,
    stats: Vec<TargetStats>,
    sse: Vec<f64>,
}

/// Up to [`RUN`] samples with the same window start and length, stored
/// kernel-major (`psi[a * RUN + s]`) so the predictions of [`LANES`]
/// samples are summed side by side, each over its window in order as one
/// sample alone would be (the same bits); lanes past the run's samples hold
/// stale values whose predictions are dropped.
#[derive(Debug, Clone, PartialEq, Default)]
struct ResidualRun {
    first: usize,
    len: usize,
    count: usize,
    psi: Vec<f64>,
    /// `RUN x m` row-major: the targets.
    targets: Vec<f64>,
}

/// Samples a residual run holds at most.
const RUN: usize = 16;

/// Samples predicted side by side.
const LANES: usize = 8;

impl Residuals {
    /// Starts the pass for `fits` (one per right-hand side, all with the same
    /// number of kernels).
    ///
    /// # Errors
    /// [`Error::EmptyDimension`] if `fits` is empty or has no kernels;
    /// [`Error::FeatureLength`] if the fits' kernel counts differ;
    /// [`Error::NonFiniteWeights`].
    pub fn new(fits: Vec<Fit>) -> Result<Self> {
        let n = fits.first().map_or(0, |f| f.weights.len());
        crate::fit::check_dims(n, fits.len())?;
        if let Some(f) = fits.iter().find(|f| f.weights.len() != n) {
            return Err(Error::FeatureLength {
                found: f.weights.len(),
                expected: n,
            });
        }
        check_weights(fits.iter().map(|f| f.weights.as_slice()))?;
        let unrolled = fits
            .iter()
            .map(|f| (0..2 * n - 1).map(|i| f.weights[i % n]).collect())
            .collect();
        let m = fits.len();
        Ok(Self {
            fits,
            n,
            unrolled,
            run: ResidualRun {
                targets: vec![0.0; RUN * m],
                ..ResidualRun::default()
            },
            stats: vec![TargetStats::default(); m],
            sse: vec![0.0; m],
        })
    }

    /// Adds one sample: `psi[a]` the normalised feature of kernel
    /// $(\text{first} + a) \bmod N$ (every other one 0) and one target per
    /// right-hand side.
    ///
    /// # Errors
    /// As [`NormalEquations::add_window`](crate::NormalEquations::add_window);
    /// on error nothing is added.
    pub fn add_window(&mut self, first: usize, psi: &[f64], targets: &[f64]) -> Result<()> {
        let samples = self.stats.first().map_or(0, |s| s.count);
        check_window(first, psi, self.n)?;
        check_sample(psi, psi.len(), targets, self.fits.len(), samples)?;
        self.add_window_checked(first, psi, targets);
        Ok(())
    }

    /// [`Residuals::add_window`] after the checks.
    pub(crate) fn add_window_checked(&mut self, first: usize, psi: &[f64], targets: &[f64]) {
        let l = psi.len();
        let run = &mut self.run;
        if run.count > 0 && (first != run.first || l != run.len || run.count == RUN) {
            self.flush();
        }
        let run = &mut self.run;
        if run.count == 0 {
            run.first = first;
            if l != run.len {
                run.len = l;
                run.psi.clear();
                run.psi.resize(l * RUN, 0.0);
            }
        }
        let c = run.count;
        for (column, &x) in run.psi.chunks_exact_mut(RUN).zip(psi) {
            column[c] = x;
        }
        let m = targets.len();
        run.targets[c * m..(c + 1) * m].copy_from_slice(targets);
        run.count += 1;
        for (s, &f) in self.stats.iter_mut().zip(targets) {
            s.add(f);
        }
    }

    /// Predicts the buffered run and adds its squared residuals in sample order.
    fn flush(&mut self) {
        let run = &mut self.run;
        let (count, first, l) = (run.count, run.first, run.len);
        if count == 0 {
            return;
        }
        let m = self.sse.len();
        let lanes = count.div_ceil(LANES) * LANES;
        for (k, (w, e)) in self.unrolled.iter().zip(&mut self.sse).enumerate() {
            let w = &w[first..first + l];
            for lane in (0..lanes).step_by(LANES) {
                let mut prediction = [0.0; LANES];
                for (&wa, column) in w.iter().zip(run.psi.chunks_exact(RUN)) {
                    for (p, &x) in prediction.iter_mut().zip(&column[lane..lane + LANES]) {
                        *p += wa * x;
                    }
                }
                let samples = (count - lane).min(LANES);
                for (s, &p) in prediction[..samples].iter().enumerate() {
                    let r = run.targets[(lane + s) * m + k] - p;
                    *e += r * r;
                }
            }
        }
        run.count = 0;
    }

    /// Adds another pass of the same fits over other samples: its squared
    /// residuals and target statistics (a pass split into parts, each part
    /// accumulated on its own, and merged in a fixed order, so the result
    /// does not depend on how the parts were scheduled).
    ///
    /// # Errors
    /// [`Error::TargetLength`] for a different number of right-hand sides,
    /// [`Error::DifferentFits`] if any weight differs (bit for bit); on
    /// error nothing is merged.
    pub fn merge(&mut self, mut other: Residuals) -> Result<()> {
        if other.fits.len() != self.fits.len() {
            return Err(Error::TargetLength {
                found: other.fits.len(),
                expected: self.fits.len(),
            });
        }
        let same = |a: &Fit, b: &Fit| {
            a.weights.len() == b.weights.len()
                && a.weights
                    .iter()
                    .zip(&b.weights)
                    .all(|(x, y)| x.to_bits() == y.to_bits())
        };
        if let Some(rhs) = self
            .fits
            .iter()
            .zip(&other.fits)
            .position(|(a, b)| !same(a, b))
        {
            return Err(Error::DifferentFits { rhs });
        }
        self.flush();
        other.flush();
        for (e, o) in self.sse.iter_mut().zip(&other.sse) {
            *e += o;
        }
        for (s, o) in self.stats.iter_mut().zip(&other.stats) {
            s.merge(o);
        }
        Ok(())
    }

    /// The fits with `residual_rms` and `r_squared` from the samples added.
    #[must_use]
    pub fn finish(mut self) -> Vec<Fit> {
        self.flush();
        for ((fit, s), e) in self.fits.iter_mut().zip(&self.stats).zip(&self.sse) {
            let (residual_rms, r_squared) = s.quality(*e);
            fit.diagnostics.residual_rms = residual_rms;
            fit.diagnostics.r_squared = r_squared;
        }
        self.fits
    }
}

/// Err unless a window of `psi.len()` features from kernel `first` fits
/// $N$ = `n` kernels ($1 \le L \le N$, `first < n`).
pub(crate) fn check_window(first: usize, psi: &[f64], n: usize) -> Result<()> {
    if psi.is_empty() || psi.len() > n {
        return Err(Error::FeatureLength {
            found: psi.len(),
            expected: n,
        });
    }
    if first >= n {
        return Err(Error::WindowStart {
            first,
            n_kernels: n,
        });
    }
    Ok(())
}
