//! One-call fits from a basis, phases and targets.

use cyclic_basis::Basis;

use crate::{
    Error, Fit, FitDiagnostics, Lwr, Mode, NormalEquations, RegressionConfig, Result, Rls,
    fit::TargetStats, normal::validate_demo,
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
    let mut fits = fit_multi(basis, phases, &[targets], cfg)?;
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
    cfg.validate()?;
    let n = basis.n_kernels();
    let m = targets.len();
    crate::fit::check_dims(n, m)?;
    validate_demo(basis, n, m, phases, targets, 0)?;
    if phases.is_empty() {
        return Err(Error::NoSamples);
    }
    let cache = feature_cache(basis, phases)?;
    let mut psi = vec![0.0; n];
    let mut f = vec![0.0; m];
    let gather = |j: usize, f: &mut [f64]| {
        for (fk, t) in f.iter_mut().zip(targets) {
            *fk = t[j];
        }
    };
    let mut fits = match cfg.mode {
        Mode::Batch => {
            let mut ne = NormalEquations::new(n, m)?;
            match &cache {
                Some(rows) => {
                    for (j, row) in rows.chunks_exact(n).enumerate() {
                        gather(j, &mut f);
                        ne.add_sample(row, &f)?;
                    }
                }
                None => ne.add_demo(basis, phases, targets)?,
            }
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
            let mut rls = (0..m)
                .map(|_| Rls::new(n, cfg))
                .collect::<Result<Vec<_>>>()?;
            for (j, &x) in phases.iter().enumerate() {
                let row = normalized(basis, cache.as_deref(), j, x, &mut psi)?;
                for (r, t) in rls.iter_mut().zip(targets) {
                    r.update(row, t[j])?;
                }
            }
            rls.iter()
                .map(|r| {
                    Ok(Fit {
                        weights: r.weights().to_vec(),
                        diagnostics: diagnostics(
                            r.condition_estimate()?,
                            r.samples(),
                            1.0 / r.p0(),
                        ),
                    })
                })
                .collect::<Result<Vec<_>>>()?
        }
    };
    crate::fit::check_weights(fits.iter().map(|f| f.weights.as_slice()))?;
    // Exact residuals: second pass.
    let mut stats = vec![TargetStats::default(); m];
    let mut sse = vec![0.0; m];
    for (j, &x) in phases.iter().enumerate() {
        let row = normalized(basis, cache.as_deref(), j, x, &mut psi)?;
        for (k, fit) in fits.iter().enumerate() {
            let mut prediction = 0.0;
            for (w, p) in fit.weights.iter().zip(row) {
                prediction += w * p;
            }
            let r = targets[k][j] - prediction;
            sse[k] += r * r;
            stats[k].add(targets[k][j]);
        }
    }
    for ((fit, s), e) in fits.iter_mut().zip(&stats).zip(&sse) {
        let (residual_rms, r_squared) = s.quality(*e);
        fit.diagnostics.residual_rms = residual_rms;
        fit.diagnostics.r_squared = r_squared;
    }
    Ok(fits)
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

/// The normalised features of sample `j` (phase `x`): from the cache, or
/// evaluated into `psi`.
fn normalized<'a, B: Basis + ?Sized>(
    basis: &B,
    cache: Option<&'a [f64]>,
    j: usize,
    x: f64,
    psi: &'a mut [f64],
) -> Result<&'a [f64]> {
    let n = psi.len();
    match cache {
        Some(rows) => Ok(&rows[j * n..(j + 1) * n]),
        None => {
            basis.normalized_into(x, psi)?;
            Ok(psi)
        }
    }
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
