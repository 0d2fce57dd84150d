//! The dense linear algebra, through faer, sequential (`Par::Seq`) for
//! bit-for-bit determinism.

use faer::{
    Conj, Mat, Par,
    diag::Diag,
    dyn_stack::{MemBuffer, MemStack},
    linalg::{cholesky::llt, evd, triangular_inverse},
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

/// The trace of $A^{-1}$ from the Cholesky factor of $A = L L^\top$ in the
/// lower triangle of `l` (as [`cholesky_solve`] leaves it):
/// $\operatorname{tr} A^{-1} = \lVert L^{-1} \rVert_F^2 = \sum_i \mu_i^{-1}
/// \in [\mu_{min}^{-1}, N \mu_{min}^{-1}]$, a looser upper bound on
/// $\lVert A^{-1} \rVert_2$ than [`inverse_frobenius`] for half its work:
/// the triangular inverse alone ($N^3 / 6$ multiply-adds), without the
/// product $L^{-\top} L^{-1}$. Its computed value is within about
/// $N \kappa_2(A)\,\varepsilon$ relative of the exact trace.
pub(crate) fn inverse_trace(l: &Mat<f64>) -> f64 {
    let n = l.nrows();
    let mut inv = Mat::<f64>::zeros(n, n);
    triangular_inverse::invert_lower_triangular(inv.as_mut(), l.as_ref(), Par::Seq);
    let mut sum = 0.0;
    for j in 0..n {
        for &v in inv.col(j).iter().skip(j) {
            sum += v * v;
        }
    }
    sum
}

/// An upper bound on $\lVert A^{-1} \rVert_2$ from the Cholesky factor of
/// $A = L L^\top$ in the lower triangle of `l` (as [`cholesky_solve`]
/// leaves it): the Frobenius norm
/// $\lVert A^{-1} \rVert_F = (\sum_i \mu_i^{-2})^{1/2} \in
/// [\mu_{min}^{-1}, \sqrt{N} \mu_{min}^{-1}]$, with $A^{-1} = L^{-\top}
/// L^{-1}$ formed by faer ($N^3 / 3$ multiply-adds, a third of a symmetric
/// eigenvalue solve's). Its computed value is within about
/// $N \kappa_2(A)\,\varepsilon$ relative of the exact norm.
pub(crate) fn inverse_frobenius(l: &Mat<f64>) -> f64 {
    let n = l.nrows();
    let mut inv = Mat::<f64>::zeros(n, n);
    let mut buf = MemBuffer::new(llt::inverse::inverse_scratch::<f64>(n, Par::Seq));
    llt::inverse::inverse(inv.as_mut(), l.as_ref(), Par::Seq, MemStack::new(&mut buf));
    // The lower triangle holds A^{-1}; each off-diagonal entry counts twice.
    let mut sum = 0.0;
    for j in 0..n {
        let column = inv.col(j);
        sum += column[j] * column[j];
        for i in j + 1..n {
            sum += 2.0 * (column[i] * column[i]);
        }
    }
    sum.sqrt()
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
