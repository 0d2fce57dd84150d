//! The dense linear algebra, through faer, sequential (`Par::Seq`) for
//! bit-for-bit determinism.

use faer::{
    Conj, Mat, Par,
    diag::Diag,
    dyn_stack::{MemBuffer, MemStack},
    linalg::{cholesky::llt, evd},
};

use crate::{Error, Result};

/// Smallest and largest eigenvalue of the symmetric matrix `a` (both triangles set).
pub(crate) fn eigen_range(a: &Mat<f64>) -> Result<(f64, f64)> {
    let n = a.nrows();
    let mut s = Diag::<f64>::zeros(n);
    let mut buf = MemBuffer::new(evd::self_adjoint_evd_scratch::<f64>(
        n,
        evd::ComputeEigenvectors::No,
        Par::Seq,
        Default::default(),
    ));
    evd::self_adjoint_evd(
        a.as_ref(),
        s.as_mut(),
        None,
        Par::Seq,
        MemStack::new(&mut buf),
        Default::default(),
    )
    .map_err(|_| Error::EigenNoConvergence)?;
    let values = s.column_vector();
    let min = values.iter().copied().fold(f64::INFINITY, f64::min);
    let max = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    Ok((min, max))
}

/// Solves `a x = b` in place of `b` by Cholesky, $a = L L^\top$, one factorisation
/// for all columns. Each column is solved on its own, so a column's result has the
/// same bits as a solve with that column alone (blocked multi-column solves round
/// differently). `a` must be symmetric positive definite; its lower triangle is
/// overwritten.
/// Returns `false` if the factorisation met a non-positive pivot.
pub(crate) fn cholesky_solve(a: &mut Mat<f64>, b: &mut Mat<f64>) -> bool {
    let n = a.nrows();
    let mut buf = MemBuffer::new(llt::factor::cholesky_in_place_scratch::<f64>(
        n,
        Par::Seq,
        Default::default(),
    ));
    let stack = MemStack::new(&mut buf);
    if llt::factor::cholesky_in_place(
        a.as_mut(),
        Default::default(),
        Par::Seq,
        stack,
        Default::default(),
    )
    .is_err()
    {
        return false;
    }
    for k in 0..b.ncols() {
        let column = b.as_mut().subcols_mut(k, 1);
        llt::solve::solve_in_place_with_conj(a.as_ref(), Conj::No, column, Par::Seq, stack);
    }
    true
}
