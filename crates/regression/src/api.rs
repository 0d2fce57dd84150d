//! One-call fits from a basis, phases and targets.

use cyclic_basis::{Basis, WindowQuadrature};

use crate::{
    Error, Fit, FitDiagnostics, Lwr, Mode, NormalEquations, OffsetBasis, PhaseMoments,
    RegressionConfig, Result, Rls, WindowedBasis, normal::validate_demo, residuals::Residuals,
    window::normalized_window,
};

/// Fits the weights of one target sequence in the configured [`Mode`].
///
/// `phases[j]` is the input of sample $j$ (all demonstrations concatenated; the
/// order does not matter for batch and LWR, it does for RLS), `targets[j]` its
/// target $f_j$ (already divided by the amplitude). See [`fit_multi`].
///
/// # Errors
/// As [`fit_multi`].
pub fn fit<B: Basis + ?Sized>(
    basis: &B,
    phases: &[f64],
    targets: &[f64],
    cfg: &RegressionConfig,
) -> Result<Fit> {
    only(fit_multi(basis, phases, &[targets], cfg)?)
}

/// The checks every basis fit starts with; returns the number of kernels
/// and of right-hand sides.
fn check_inputs<B: Basis + ?Sized>(
    basis: &B,
    phases: &[f64],
    targets: &[&[f64]],
    cfg: &RegressionConfig,
) -> Result<(usize, usize)> {
    cfg.validate()?;
    let n = basis.n_kernels();
    let m = targets.len();
    crate::fit::check_dims(n, m)?;
    validate_demo(basis, n, m, phases, targets, 0)?;
    if phases.is_empty() {
        return Err(Error::NoSamples);
    }
    Ok((n, m))
}

/// The one fit (or weights) of a single right-hand side.
fn only<T>(mut fits: Vec<T>) -> Result<T> {
    fits.pop().ok_or(Error::EmptyDimension {
        what: "right-hand side",
    })
}

/// Largest size in bytes of the normalised features (`samples * N * 8`) that
/// [`fit_multi`] keeps in memory instead of evaluating them twice: 16 MiB.
pub const FEATURE_CACHE_BYTES: usize = 16 << 20;

/// Fits several target sequences (DOFs) sharing the same phases.
///
/// Batch shares one Gram matrix and one factorisation across all of them; LWR
/// shares the kernel masses; RLS runs one estimator per DOF. The diagnostics'
/// `residual_rms` and `r_squared` are recomputed exactly in a second pass over the
/// samples. The normalised features are evaluated once and kept for that pass
/// when they take at most [`FEATURE_CACHE_BYTES`] (16 MiB: 40,000 samples of 50
/// kernels), else evaluated again; both give the same bits.
///
/// # Errors
/// [`Error::EmptyDimension`] if `targets` is empty; [`Error::TargetLength`] if a
/// target slice's length differs from `phases.len()`; [`Error::NoSamples`];
/// [`Error::Basis`] for a non-finite phase; [`Error::NonFiniteTarget`] naming the
/// sample; [`Error::InvalidConfig`]; and the mode's own errors
/// ([`NormalEquations::solve`], [`Rls::update`]); [`Error::NonFiniteWeights`] on overflow.
pub fn fit_multi<B: Basis + ?Sized>(
    basis: &B,
    phases: &[f64],
    targets: &[&[f64]],
    cfg: &RegressionConfig,
) -> Result<Vec<Fit>> {
    let (n, m) = check_inputs(basis, phases, targets, cfg)?;
    let cache = match cfg.mode {
        // LWR weighs the raw activations; it never uses the cache.
        Mode::Lwr => None,
        _ => feature_cache(basis, phases)?,
    };
    if let Some(rows) = &cache {
        return fit_rows_checked(n, rows, targets, cfg);
    }
    let mut psi = vec![0.0; n];
    let mut f = vec![0.0; m];
    let gather = |j: usize, f: &mut [f64]| {
        for (fk, t) in f.iter_mut().zip(targets) {
            *fk = t[j];
        }
    };
    let fits = match cfg.mode {
        Mode::Batch => {
            let mut ne = NormalEquations::new(n, m)?;
            ne.add_demo(basis, phases, targets)?;
            ne.solve(cfg)?
        }
        Mode::Lwr => {
            let mut lwr = Lwr::new(n, m)?;
            for (j, &x) in phases.iter().enumerate() {
                basis.evaluate_into(x, &mut psi)?;
                gather(j, &mut f);
                lwr.add_sample(&psi, &f)?;
            }
            let (weights, condition) = lwr.weights()?;
            weights
                .into_iter()
                .map(|weights| Fit {
                    weights,
                    diagnostics: diagnostics(condition, phases.len(), 0.0),
                })
                .collect()
        }
        Mode::Rls => {
            let mut rls = new_rls(n, m, cfg)?;
            for (j, &x) in phases.iter().enumerate() {
                basis.normalized_into(x, &mut psi)?;
                for (r, t) in rls.iter_mut().zip(targets) {
                    r.update(&psi, t[j])?;
                }
            }
            rls_fits(&rls)?
        }
    };
    finish(fits, targets, phases.len(), |j, psi| {
        basis.normalized_into(phases[j], psi)?;
        Ok(())
    })
}

/// [`fit`] through the windowed features of `basis` (see [`fit_multi_windowed`]).
///
/// # Errors
/// As [`fit_multi_windowed`].
pub fn fit_windowed<B: WindowedBasis + ?Sized>(
    basis: &B,
    phases: &[f64],
    targets: &[f64],
    cfg: &RegressionConfig,
) -> Result<Fit> {
    only(fit_multi_windowed(basis, phases, &[targets], cfg)?)
}

/// [`fit_multi`] for a basis evaluated on windows of kernels
/// ([`WindowedBasis`]): in [`Mode::Batch`] the normal equations are
/// accumulated in one pass over the samples from each sample's window
/// ([`NormalEquations::add_window`]: $L (L + 1) / 2$ products instead of
/// $N (N + 1) / 2$, no design matrix, no feature rows kept), one Gram matrix
/// for every right-hand side, and the diagnostics' residuals recomputed
/// exactly in a second pass over the windows, kept from the first pass when
/// they take at most [`FEATURE_CACHE_BYTES`] (`samples * L * 8`), else
/// evaluated again (same bits). Beyond that memory is $O((N + L)^2 + N m)$
/// whatever the number of samples; nothing is allocated per sample. Samples are added in input order, so the result is
/// deterministic. The weights agree with [`fit_multi`]'s to about
/// $\kappa_2(G)\,(N - L)\,\varepsilon$ relative (the truncation bound is in
/// [`WindowedBasis`]'s docs). [`Mode::Lwr`] and [`Mode::Rls`] use the dense
/// features, as [`fit_multi`].
///
/// # Errors
/// As [`fit_multi`].
pub fn fit_multi_windowed<B: WindowedBasis + ?Sized>(
    basis: &B,
    phases: &[f64],
    targets: &[&[f64]],
    cfg: &RegressionConfig,
) -> Result<Vec<Fit>> {
    if cfg.mode != Mode::Batch {
        return fit_multi(basis, phases, targets, cfg);
    }
    let l = basis.window_len();
    // The windows are kept for the residual pass when they take at most
    // FEATURE_CACHE_BYTES, else evaluated again; both give the same bits.
    let keep = phases.len().saturating_mul(l).saturating_mul(8) <= FEATURE_CACHE_BYTES;
    let (ne, kept) = windowed_equations(basis, phases, targets, cfg, keep)?;
    let fits = ne.solve(cfg)?;
    finish_windows(fits, targets, phases.len(), l, |j, psi| match &kept {
        Some((windows, firsts)) => {
            psi.copy_from_slice(&windows[j * l..(j + 1) * l]);
            Ok(firsts[j])
        }
        None => normalized_window(basis, phases[j], psi),
    })
}

/// The weights of [`fit_windowed`] alone, for a fit whose diagnostics are
/// not wanted: in [`Mode::Batch`] the same accumulation and solve (the same
/// bits and errors) without the second pass over the samples that makes
/// the residual diagnostics exact; the other modes as [`fit_windowed`].
///
/// # Errors
/// As [`fit_windowed`].
pub fn fit_windowed_weights<B: WindowedBasis + ?Sized>(
    basis: &B,
    phases: &[f64],
    targets: &[f64],
    cfg: &RegressionConfig,
) -> Result<Vec<f64>> {
    if cfg.mode != Mode::Batch {
        return fit_windowed(basis, phases, targets, cfg).map(|fit| fit.weights);
    }
    // The residual pass adds no error of its own: the solve has checked
    // the weights it would check.
    let (ne, _) = windowed_equations(basis, phases, &[targets], cfg, false)?;
    only(ne.solve_weights(cfg)?)
}

/// [`fit_windowed_weights`] through the basis' window quadrature: in
/// [`Mode::Batch`] each sample within reach of it (offset $|x| \le 1$ from its
/// nearest center: every sample on the circle, every one inside an
/// interval or within half a spacing of it) adds its Chebyshev moments
/// ([`PhaseMoments`]) instead of its window, any other (further beyond an
/// interval's ends) its window; the Gram matrix and right-hand sides agree
/// with the windowed ones to rounding (see [`PhaseMoments`]), not bit for
/// bit. The other modes as [`fit_windowed_weights`].
///
/// # Errors
/// As [`fit_windowed_weights`], and [`Error::QuadratureMismatch`] if
/// `quadrature` is not `basis`'s ([`OffsetBasis::quadrature_key`]).
pub fn fit_moment_weights<B: OffsetBasis + ?Sized>(
    basis: &B,
    quadrature: &WindowQuadrature,
    phases: &[f64],
    targets: &[f64],
    cfg: &RegressionConfig,
) -> Result<Vec<f64>> {
    if cfg.mode != Mode::Batch {
        return fit_windowed(basis, phases, targets, cfg).map(|fit| fit.weights);
    }
    let (n, _) = check_inputs(basis, phases, &[targets], cfg)?;
    let l = basis.window_len();
    if basis.quadrature_key() != Some(quadrature.key()) {
        return Err(Error::QuadratureMismatch {
            found: Some(quadrature.key()),
            expected: basis.quadrature_key(),
        });
    }
    let mut moments = PhaseMoments::new(quadrature, 1)?;
    let mut outside = NormalEquations::without_target_stats(n, 1)?;
    let mut psi = vec![0.0; l];
    // Compiled for the widest vectors (per-lane sums: the same bits).
    cyclic_simd::vectorized(
        #[inline(always)]
        || -> Result<()> {
            for (&s, &y) in phases.iter().zip(targets) {
                let (center, x) = basis.window_offset(s)?;
                if x.abs() <= 1.0 {
                    moments.add(center, x, &[y])?;
                } else {
                    let first = normalized_window(basis, s, &mut psi)?;
                    outside.add_window(first, &psi, &[y])?;
                }
            }
            Ok(())
        },
    )?;
    let mut ne = moments.equations(quadrature)?;
    ne.merge(&outside)?;
    only(ne.solve_weights(cfg)?)
}

/// The windows of a batch fit's samples, row-major, and their first kernels.
type KeptWindows = (Vec<f64>, Vec<usize>);

/// The checks and the batch accumulation of [`fit_multi_windowed`]; the
/// windows come back when `keep`. The targets' statistics are not kept
/// ([`NormalEquations::without_target_stats`]): [`fit_multi_windowed`]
/// recomputes the residual diagnostics exactly and
/// [`fit_windowed_weights`] has none.
fn windowed_equations<B: WindowedBasis + ?Sized>(
    basis: &B,
    phases: &[f64],
    targets: &[&[f64]],
    cfg: &RegressionConfig,
    keep: bool,
) -> Result<(NormalEquations, Option<KeptWindows>)> {
    let (n, m) = check_inputs(basis, phases, targets, cfg)?;
    let l = basis.window_len();
    if l == 0 || l > n {
        return Err(Error::FeatureLength {
            found: l,
            expected: n,
        });
    }
    let mut kept: Vec<f64> = Vec::with_capacity(if keep { phases.len() * l } else { 0 });
    let mut firsts: Vec<usize> = Vec::with_capacity(if keep { phases.len() } else { 0 });
    let mut psi = vec![0.0; l];
    let mut f = vec![0.0; m];
    let mut ne = NormalEquations::without_target_stats(n, m)?;
    // The pass compiled for the widest vectors (the window's division by its
    // sum, the copies into the run and the basis's own per-kernel loops are
    // per-lane operations: the same bits).
    cyclic_simd::vectorized(
        #[inline(always)]
        || -> Result<()> {
            for (j, &x) in phases.iter().enumerate() {
                let first = normalized_window(basis, x, &mut psi)?;
                if first >= n {
                    return Err(Error::WindowStart {
                        first,
                        n_kernels: n,
                    });
                }
                for (fk, t) in f.iter_mut().zip(targets) {
                    *fk = t[j];
                }
                ne.add_window_checked(first, &psi, &f);
                if keep {
                    kept.extend_from_slice(&psi);
                    firsts.push(first);
                }
            }
            Ok(())
        },
    )?;
    Ok((ne, keep.then_some((kept, firsts))))
}

/// Fits several target sequences from normalised features the caller has
/// evaluated: `rows` is row-major, `samples x n_kernels`, row $j$ holding
/// $\bar\psi(x_j)$, and `targets[k][j]` the target of sample $j$ for
/// right-hand side $k$. Batch and RLS give the same bits as [`fit_multi`]
/// with a basis producing these rows (both accumulate the same values in the
/// same order); evaluating the features once lets several fits over
/// overlapping samples share them.
///
/// # Errors
/// [`Error::EmptyDimension`] if `n_kernels` is zero or `targets` empty;
/// [`Error::FeatureLength`] if `rows.len()` is not a multiple of
/// `n_kernels`; [`Error::TargetLength`]; [`Error::NoSamples`];
/// [`Error::NonFiniteFeature`] and [`Error::NonFiniteTarget`] naming the
/// sample; [`Error::RowsWithoutActivations`] for [`Mode::Lwr`];
/// [`Error::InvalidConfig`]; and the mode's own errors as in [`fit_multi`].
pub fn fit_multi_rows(
    n_kernels: usize,
    rows: &[f64],
    targets: &[&[f64]],
    cfg: &RegressionConfig,
) -> Result<Vec<Fit>> {
    cfg.validate()?;
    crate::fit::check_dims(n_kernels, targets.len())?;
    if !rows.len().is_multiple_of(n_kernels) {
        return Err(Error::FeatureLength {
            found: rows.len() % n_kernels,
            expected: n_kernels,
        });
    }
    let samples = rows.len() / n_kernels;
    if let Some(t) = targets.iter().find(|t| t.len() != samples) {
        return Err(Error::TargetLength {
            found: t.len(),
            expected: samples,
        });
    }
    if samples == 0 {
        return Err(Error::NoSamples);
    }
    if let Some((k, &value)) = rows.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(Error::NonFiniteFeature {
            sample: k / n_kernels,
            index: k % n_kernels,
            value,
        });
    }
    for (rhs, t) in targets.iter().enumerate() {
        if let Some((sample, &value)) = t.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(Error::NonFiniteTarget { sample, rhs, value });
        }
    }
    fit_rows_checked(n_kernels, rows, targets, cfg)
}

/// [`fit_multi_rows`] after the checks.
fn fit_rows_checked(
    n: usize,
    rows: &[f64],
    targets: &[&[f64]],
    cfg: &RegressionConfig,
) -> Result<Vec<Fit>> {
    let m = targets.len();
    let samples = rows.len() / n;
    let fits = match cfg.mode {
        Mode::Batch => {
            let mut ne = NormalEquations::new(n, m)?;
            ne.add_rows_checked(rows, targets)?;
            ne.solve(cfg)?
        }
        Mode::Lwr => return Err(Error::RowsWithoutActivations),
        Mode::Rls => {
            let mut rls = new_rls(n, m, cfg)?;
            for (j, row) in rows.chunks_exact(n).enumerate() {
                for (r, t) in rls.iter_mut().zip(targets) {
                    r.update(row, t[j])?;
                }
            }
            rls_fits(&rls)?
        }
    };
    finish(fits, targets, samples, |j, psi| {
        psi.copy_from_slice(&rows[j * n..(j + 1) * n]);
        Ok(())
    })
}

fn new_rls(n: usize, m: usize, cfg: &RegressionConfig) -> Result<Vec<Rls>> {
    (0..m).map(|_| Rls::new(n, cfg)).collect()
}

fn rls_fits(rls: &[Rls]) -> Result<Vec<Fit>> {
    rls.iter()
        .map(|r| {
            Ok(Fit {
                weights: r.weights().to_vec(),
                diagnostics: diagnostics(r.condition_estimate()?, r.samples(), 1.0 / r.p0()),
            })
        })
        .collect()
}

/// Checks the weights and fills in the exact residual diagnostics in a
/// second pass over the samples; `features(j, psi)` writes the normalised
/// features of sample `j` into `psi`.
fn finish(
    fits: Vec<Fit>,
    targets: &[&[f64]],
    samples: usize,
    mut features: impl FnMut(usize, &mut [f64]) -> Result<()>,
) -> Result<Vec<Fit>> {
    let n = fits.first().map_or(0, |f| f.weights.len());
    finish_windows(fits, targets, samples, n, |j, psi| {
        features(j, psi)?;
        Ok(0)
    })
}

/// As [`finish`] with windows of `l` features: `window(j, psi)` writes the
/// window of sample `j` and returns its first kernel.
fn finish_windows(
    fits: Vec<Fit>,
    targets: &[&[f64]],
    samples: usize,
    l: usize,
    mut window: impl FnMut(usize, &mut [f64]) -> Result<usize>,
) -> Result<Vec<Fit>> {
    let mut residuals = Residuals::new(fits)?;
    let mut psi = vec![0.0; l];
    let mut f = vec![0.0; targets.len()];
    for j in 0..samples {
        let first = window(j, &mut psi)?;
        for (fk, t) in f.iter_mut().zip(targets) {
            *fk = t[j];
        }
        residuals.add_window_checked(first, &psi, &f);
    }
    Ok(residuals.finish())
}

/// The normalised features of every sample, row-major (`samples x N`), if they
/// fit in [`FEATURE_CACHE_BYTES`].
fn feature_cache<B: Basis + ?Sized>(basis: &B, phases: &[f64]) -> Result<Option<Vec<f64>>> {
    let n = basis.n_kernels();
    let len = phases.len().saturating_mul(n);
    if len.saturating_mul(std::mem::size_of::<f64>()) > FEATURE_CACHE_BYTES {
        return Ok(None);
    }
    let mut rows = vec![0.0; len];
    for (row, &x) in rows.chunks_exact_mut(n).zip(phases) {
        basis.normalized_into(x, row)?;
    }
    Ok(Some(rows))
}

/// Diagnostics whose residual fields the second pass fills in.
fn diagnostics(condition_estimate: f64, samples: usize, ridge_used: f64) -> FitDiagnostics {
    FitDiagnostics {
        residual_rms: 0.0,
        r_squared: 0.0,
        condition_estimate,
        samples,
        ridge_used,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use cyclic_basis::{BasisConfig, GaussianBasis, GaussianConfig, VonMisesBasis};

    /// The normal equations of samples added one by one through
    /// [`NormalEquations::add_window`], in the baseline build.
    fn sample_by_sample<B: WindowedBasis>(
        basis: &B,
        phases: &[f64],
        targets: &[&[f64]],
    ) -> NormalEquations {
        cyclic_simd::baseline(|| {
            let mut ne =
                NormalEquations::without_target_stats(basis.n_kernels(), targets.len()).unwrap();
            let mut psi = vec![0.0; basis.window_len()];
            for (j, &x) in phases.iter().enumerate() {
                let first = basis.normalized_window_into(x, &mut psi).unwrap();
                let f: Vec<f64> = targets.iter().map(|t| t[j]).collect();
                ne.add_window(first, &psi, &f).unwrap();
            }
            ne
        })
    }

    /// `m` target sequences over `phases`: right-hand side `k` is
    /// $\sin(r s + k) + a \cos(b s)$ with `ripple` $= (a, b)$.
    fn target_stacks(phases: &[f64], m: usize, r: f64, ripple: (f64, f64)) -> Vec<Vec<f64>> {
        let (a, b) = ripple;
        (0..m)
            .map(|k| {
                phases
                    .iter()
                    .map(|&s| (r * s + k as f64).sin() + a * (b * s).cos())
                    .collect()
            })
            .collect()
    }

    /// A visit of a sample's window (its first kernel and features) and targets.
    type WindowVisit<'a> = &'a mut dyn FnMut(usize, &[f64], &[f64]);

    /// The windowed pass of `basis` (compiled for the widest vectors) has
    /// the bits of [`sample_by_sample`], for one and three right-hand sides
    /// and sample counts that end runs part-way.
    fn assert_pass_bits<B: WindowedBasis>(basis: &B) {
        let cfg = RegressionConfig::default();
        let bits = |ne: &NormalEquations| -> Vec<u64> {
            let weights = ne.solve_weights(&cfg).unwrap();
            weights.iter().flatten().map(|w| w.to_bits()).collect()
        };
        for (samples, m) in [(1001, 1), (2717, 3)] {
            let phases: Vec<f64> = (0..samples)
                .map(|j| -0.3 + 7.1 * j as f64 / (samples - 1) as f64)
                .collect();
            let stacks = target_stacks(&phases, m, 1.3, (0.4, 4.2));
            let targets: Vec<&[f64]> = stacks.iter().map(Vec::as_slice).collect();
            let (wide, _) = windowed_equations(basis, &phases, &targets, &cfg, false).unwrap();
            let reference = sample_by_sample(basis, &phases, &targets);
            assert_eq!(wide, reference, "{samples} samples, {m} targets");
            assert_eq!(bits(&wide), bits(&reference));
        }
    }

    /// The windowed pass has the sample-by-sample bits: Gaussian bases of
    /// several widths (phases inside and past the interval, where the fast
    /// window falls back to the exact one) and a von Mises basis.
    #[test]
    fn the_vectorized_pass_has_the_sample_by_sample_bits() {
        for width in [0.7, 1.0, 1.3] {
            let config = GaussianConfig {
                width_factor: width,
                ..GaussianConfig::default()
            };
            assert_pass_bits(&GaussianBasis::new(config, 0.0, 6.5).unwrap());
        }
        assert_pass_bits(&VonMisesBasis::new(BasisConfig::default()).unwrap());
    }

    /// The windowed fits, accumulated without the targets' statistics, have
    /// every bit of fits solved from equations with them (weights,
    /// condition, ridge, samples) whose residual diagnostics are recomputed
    /// exactly, for one and three right-hand sides.
    #[test]
    fn windowed_fits_need_no_target_statistics() {
        let basis = GaussianBasis::new(GaussianConfig::default(), 0.5, 7.0).unwrap();
        let cfg = RegressionConfig::default();
        let fit_bits = |fits: &[Fit]| -> Vec<u64> {
            fits.iter()
                .flat_map(|f| {
                    let d = &f.diagnostics;
                    let values = [
                        d.residual_rms,
                        d.r_squared,
                        d.condition_estimate,
                        d.ridge_used,
                    ];
                    f.weights
                        .iter()
                        .chain(&values)
                        .map(|v| v.to_bits())
                        .collect::<Vec<_>>()
                })
                .chain(fits.iter().map(|f| f.diagnostics.samples as u64))
                .collect()
        };
        for m in [1, 3] {
            let phases: Vec<f64> = (0..2500).map(|j| 0.5 + 6.5 * j as f64 / 2499.0).collect();
            let stacks = target_stacks(&phases, m, 1.7, (0.3, 5.1));
            let targets: Vec<&[f64]> = stacks.iter().map(Vec::as_slice).collect();
            // Every sample's window and targets, in order.
            let windows = |visit: WindowVisit<'_>| {
                let mut psi = vec![0.0; basis.window_len()];
                for (j, &x) in phases.iter().enumerate() {
                    let first = basis.normalized_window_into(x, &mut psi).unwrap();
                    let f: Vec<f64> = targets.iter().map(|t| t[j]).collect();
                    visit(first, &psi, &f);
                }
            };
            let mut ne = NormalEquations::new(50, m).unwrap();
            windows(&mut |first, psi, f| ne.add_window(first, psi, f).unwrap());
            let mut residuals = Residuals::new(ne.solve(&cfg).unwrap()).unwrap();
            windows(&mut |first, psi, f| residuals.add_window(first, psi, f).unwrap());
            let expected = residuals.finish();
            let got = fit_multi_windowed(&basis, &phases, &targets, &cfg).unwrap();
            assert_eq!(fit_bits(&got), fit_bits(&expected), "{m} targets");
        }
    }

    /// The weights alone have the bits of the full fit's weights, and its
    /// errors.
    #[test]
    fn windowed_weights_are_the_full_fits() {
        let basis = GaussianBasis::new(GaussianConfig::default(), 0.5, 7.0).unwrap();
        let phases: Vec<f64> = (0..3000).map(|j| 0.5 + 6.5 * j as f64 / 2999.0).collect();
        let targets: Vec<f64> = phases
            .iter()
            .map(|&s| (1.7 * s).sin() + 0.3 * (5.1 * s).cos())
            .collect();
        let cfg = RegressionConfig::default();
        let full = fit_windowed(&basis, &phases, &targets, &cfg).unwrap();
        let weights = fit_windowed_weights(&basis, &phases, &targets, &cfg).unwrap();
        assert_eq!(weights.len(), 50);
        assert!(full.diagnostics.r_squared > 0.999, "{:?}", full.diagnostics);
        assert!(
            weights
                .iter()
                .zip(&full.weights)
                .all(|(a, b)| a.to_bits() == b.to_bits())
        );
        let mut bad = targets.clone();
        bad[17] = f64::INFINITY;
        let err = |r: Result<Vec<f64>>| r.err().map(|e| e.to_string());
        assert_eq!(
            err(fit_windowed_weights(&basis, &phases, &bad, &cfg)),
            err(fit_windowed(&basis, &phases, &bad, &cfg).map(|f| f.weights))
        );
        assert!(err(fit_windowed_weights(&basis, &phases, &bad, &cfg)).is_some());
        assert_eq!(
            err(fit_windowed_weights(
                &basis,
                &phases[..10],
                &targets[..10],
                &cfg
            )),
            err(fit_windowed(&basis, &phases[..10], &targets[..10], &cfg).map(|f| f.weights))
        );
    }
}
