//! Batch least squares through the normal equations (the paper's method).

use cyclic_basis::Basis;
use faer::{
    Accum, ColRef, Mat, MatRef, Par,
    linalg::matmul::{
        matmul,
        triangular::{self, BlockStructure},
    },
};

use std::borrow::Cow;

use crate::{
    Error, Fit, FitDiagnostics, RegressionConfig, Result,
    dense::{cholesky_solve, eigen_range, inverse_frobenius, inverse_trace},
    fit::{TargetStats, check_dims, check_sample, check_weights},
    run::Run,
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
/// **Blocked accumulation.** Samples are buffered in a block of [`Self::BLOCK`]
/// feature columns $\Psi_b$ (allocated once, at the first dense sample; memory
/// $O(\text{BLOCK} \cdot N)$, never $O(\text{samples} \cdot N)$); a full block
/// is folded in as $G \mathrel{+}= \Psi_b \Psi_b^\top$ (upper triangle) and
/// $r_k \mathrel{+}= \Psi_b f_{b,k}$ by faer's sequential matrix products, one
/// right-hand side at a time. Block boundaries fall at fixed multiples of
/// `BLOCK` in the stack, whatever the demonstrations' lengths, so adding
/// demonstrations one by one gives the same bits as adding their concatenation,
/// and a right-hand side's result does not depend on the others. The sums are
/// grouped differently from a sample-by-sample accumulation: same $G$ to
/// rounding, and weights that agree to about $\kappa_2(G)\,\varepsilon$ (measured
/// $1.1 \cdot 10^{-11}$ relative at $\kappa_2 = 1.2 \cdot 10^5$ for 16,500 samples
/// of 50 kernels).
///
/// **Windowed samples.** [`NormalEquations::add_window`] takes a sample's
/// features on the window of kernels where they are not negligible (from a
/// [`WindowedBasis`](crate::WindowedBasis): 21 of 50 von Mises kernels) and
/// adds only those $L (L + 1) / 2$ products, sample by sample, each with its
/// sum as one fused multiply-add (one rounding, and a single instruction on
/// the dispatched vector paths); the bound on
/// what the left-out kernels change is in [`WindowedBasis`](crate::WindowedBasis)'s
/// docs. [`NormalEquations::select_rhs`] and [`NormalEquations::merge`] let
/// problems that share most of their samples accumulate the common Gram
/// matrix once.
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
    /// $N \times N$; only the upper triangle ($j \ge i$) is accumulated.
    gram: Mat<f64>,
    /// $N \times m$.
    rhs: Mat<f64>,
    /// $N \times$ `BLOCK`: column $j$ holds the features of buffered sample $j$.
    block: Mat<f64>,
    /// `BLOCK` $\times m$: row $j$ holds the targets of buffered sample $j$.
    block_targets: Mat<f64>,
    /// Buffered samples not yet folded into `gram` and `rhs`.
    pending: usize,
    /// Side $E$ of the windowed accumulators (0 before the first window).
    wide: usize,
    /// Entries $W$ per row of `wide_gram`: [`run::band_width`](crate::run::band_width)
    /// of the side (kept beside it: every run's flush reads it).
    band: usize,
    /// The windowed samples' Gram matrix on the kernel indices unrolled
    /// past $N$ (kernel $I \bmod N$), upper triangle, banded: $E$ rows of
    /// [`run::band_width`](crate::run::band_width) $W$ entries, entry
    /// $(I, J)$ at $I W + J - I$ (no window reaches further from the
    /// diagonal; a full $E \times E$ matrix would be about three times
    /// larger to zero, merge and fold).
    wide_gram: Vec<f64>,
    /// $m \times E$ row-major: the windowed samples' right-hand sides.
    wide_rhs: Vec<f64>,
    /// Windowed samples not yet added to `wide_gram` and `wide_rhs`.
    run: Run,
    /// The targets' statistics, without the buffered run's samples from
    /// `run_stats` on ([`NormalEquations::stats`] adds them).
    stats: Vec<TargetStats>,
    /// Buffered run samples whose targets are already in `stats`.
    run_stats: usize,
    /// Whether the windowed runs' targets enter `stats` (see
    /// [`NormalEquations::without_target_stats`]).
    target_stats: bool,
    samples: usize,
}

/// Adds a row of the unrolled Gram matrix to the upper triangle of $G$
/// (`columns`, column-major): `row[t]` is the entry of kernels $i$ and
/// $j = (i + t) \bmod N$, added at $(\min, \max)$ where it is not 0, in
/// order. A row shorter than $N$ wraps past the last kernel at most once:
/// its entries up to the wrap go to row $i$ of the columns from $i$ on, the
/// rest to column $i$ from row 0 (the same additions in the same order as
/// the modular walk longer rows take).
#[inline(always)]
fn fold_row(columns: &mut [&mut [f64]], i: usize, row: &[f64]) {
    let n = columns.len();
    if row.len() <= n {
        let (upper, wrapped) = row.split_at(row.len().min(n - i));
        for (&v, column) in upper.iter().zip(&mut columns[i..]) {
            if v != 0.0 {
                column[i] += v;
            }
        }
        for (&v, c) in wrapped.iter().zip(columns[i].iter_mut()) {
            if v != 0.0 {
                *c += v;
            }
        }
        return;
    }
    let mut j = i;
    for &v in row {
        if v != 0.0 {
            columns[i.max(j)][i.min(j)] += v;
        }
        j += 1;
        if j == n {
            j = 0;
        }
    }
}

/// Folds the first `pending` buffered samples into `gram` (upper triangle) and `rhs`.
fn fold_block(
    gram: &mut Mat<f64>,
    rhs: &mut Mat<f64>,
    block: &Mat<f64>,
    block_targets: &Mat<f64>,
    pending: usize,
) {
    if pending == 0 {
        return;
    }
    fold(gram, rhs, block.subcols(0, pending), |k| {
        block_targets.col(k).subrows(0, pending)
    });
}

/// `gram += psi psi^T` (upper triangle), `rhs[:, k] += psi f_k`, with the
/// features of a block of samples in the columns of `psi`.
fn fold<'a>(
    gram: &mut Mat<f64>,
    rhs: &mut Mat<f64>,
    psi: MatRef<'_, f64>,
    targets: impl Fn(usize) -> ColRef<'a, f64>,
) {
    triangular::matmul(
        gram.as_mut(),
        BlockStructure::TriangularUpper,
        Accum::Add,
        psi,
        BlockStructure::Rectangular,
        psi.transpose(),
        BlockStructure::Rectangular,
        1.0,
        Par::Seq,
    );
    for k in 0..rhs.ncols() {
        matmul(
            rhs.as_mut().col_mut(k).as_mat_mut(),
            Accum::Add,
            psi,
            targets(k).as_mat(),
            1.0,
            Par::Seq,
        );
    }
}

/// Whether every feature and target of a windowed sample is finite, in one
/// scan of four lanes without an early exit: $0 \cdot v$ is $\pm 0$ for a
/// finite $v$ and NaN otherwise, and a sum of them is 0 exactly when every
/// one is.
#[inline(always)]
fn window_finite(psi: &[f64], targets: &[f64]) -> bool {
    let mut acc = [0.0; 4];
    for values in [psi, targets] {
        let chunks = values.chunks_exact(4);
        let rest = chunks.remainder();
        for chunk in chunks {
            for (a, &v) in acc.iter_mut().zip(chunk) {
                *a += v * 0.0;
            }
        }
        for (a, &v) in acc.iter_mut().zip(rest) {
            *a += v * 0.0;
        }
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3]) == 0.0
}

/// Smallest residual sum of squares, as a fraction of the targets' sum of
/// squares, for which the normal equations' own residual diagnostics are
/// trusted ([`NormalEquations::gram_residuals_accurate`]): `1e-6`.
pub const GRAM_RESIDUAL_FLOOR: f64 = 1e-6;

impl NormalEquations {
    /// Samples per block of the blocked accumulation (see the type's docs).
    pub const BLOCK: usize = 256;

    /// Empty normal equations for `n_kernels` kernels and `n_rhs` right-hand sides.
    ///
    /// # Errors
    /// [`Error::EmptyDimension`] if either is zero.
    pub fn new(n_kernels: usize, n_rhs: usize) -> Result<Self> {
        check_dims(n_kernels, n_rhs)?;
        Ok(Self {
            n: n_kernels,
            m: n_rhs,
            gram: Mat::zeros(n_kernels, n_kernels),
            rhs: Mat::zeros(n_kernels, n_rhs),
            // Allocated at the first dense sample: windowed equations never
            // touch them.
            block: Mat::zeros(0, 0),
            block_targets: Mat::zeros(0, 0),
            pending: 0,
            wide: 0,
            band: 0,
            wide_gram: Vec::new(),
            wide_rhs: Vec::new(),
            run: Run::default(),
            stats: vec![TargetStats::default(); n_rhs],
            run_stats: 0,
            target_stats: true,
            samples: 0,
        })
    }

    /// [`NormalEquations::new`] for a pass whose residual diagnostics are
    /// recomputed exactly or not wanted: the windowed samples' targets are
    /// left out of the statistics that [`NormalEquations::solve`]'s
    /// `residual_rms` and `r_squared` come from (each target's running
    /// mean and spread cost a division per sample), so those two are not
    /// meaningful; the weights, the condition and the ridge are unchanged.
    ///
    /// # Errors
    /// As [`NormalEquations::new`].
    pub(crate) fn without_target_stats(n_kernels: usize, n_rhs: usize) -> Result<Self> {
        Ok(Self {
            target_stats: false,
            ..Self::new(n_kernels, n_rhs)?
        })
    }

    /// Equations holding the given totals: the upper triangle of `gram`
    /// ($N \times N$), `rhs` ($N \times m$), the targets' statistics and
    /// the sample count (from [`PhaseMoments`](crate::PhaseMoments)).
    pub(crate) fn from_totals(
        gram: Mat<f64>,
        rhs: Mat<f64>,
        stats: Vec<TargetStats>,
        samples: usize,
    ) -> Result<Self> {
        let mut out = Self::new(gram.nrows(), rhs.ncols())?;
        out.gram = gram;
        out.rhs = rhs;
        out.stats = stats;
        out.samples = samples;
        Ok(out)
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

    /// Whether the residual diagnostics that [`NormalEquations::solve`] gave
    /// `fits` (solved from these equations, one per right-hand side) are
    /// accurate: for every right-hand side the residual sum of squares
    /// $\sum f^2 - 2 w^\top r + w^\top G w$ is at least
    /// [`GRAM_RESIDUAL_FLOOR`] times $\sum f^2$. Its three terms are each of
    /// the size of $\sum f^2$, so the rounding of their sums (a few hundred
    /// ulp of $\sum f^2$ over $10^4$ samples) is amplified by at most
    /// $1 / $ [`GRAM_RESIDUAL_FLOOR`], to about $10^{-8}$ relative. Where it
    /// is `false`, [`Residuals`](crate::Residuals) recomputes them exactly.
    #[must_use]
    pub fn gram_residuals_accurate(&self, fits: &[Fit]) -> bool {
        fits.len() == self.m
            && fits.iter().zip(self.stats().iter()).all(|(fit, s)| {
                #[allow(clippy::cast_precision_loss)] // sample counts are far below 2^53
                let sse = fit.diagnostics.residual_rms.powi(2) * s.count as f64;
                sse >= GRAM_RESIDUAL_FLOOR * s.sum_sq && sse.is_finite()
            })
    }

    /// Adds one sample: features $\bar\psi_j$ (length $N$) and one target per
    /// right-hand side. Allocation-free after the first (which allocates
    /// the block buffer); on error nothing is added.
    ///
    /// # Errors
    /// [`Error::FeatureLength`], [`Error::TargetLength`], [`Error::NonFiniteFeature`],
    /// [`Error::NonFiniteTarget`] (naming the sample's index in the stack).
    pub fn add_sample(&mut self, psi: &[f64], targets: &[f64]) -> Result<()> {
        check_sample(psi, self.n, targets, self.m, self.samples)?;
        self.sync_run_stats();
        if self.block.ncols() == 0 {
            self.block = Mat::zeros(self.n, Self::BLOCK);
            self.block_targets = Mat::zeros(Self::BLOCK, self.m);
        }
        let p = self.pending;
        match self.block.col_mut(p).try_as_col_major_mut() {
            Some(column) => column.as_slice_mut().copy_from_slice(psi),
            None => {
                for (b, &v) in self.block.col_mut(p).iter_mut().zip(psi) {
                    *b = v;
                }
            }
        }
        for (k, (s, &f)) in self.stats.iter_mut().zip(targets).enumerate() {
            self.block_targets[(p, k)] = f;
            s.add(f);
        }
        self.samples += 1;
        self.pending += 1;
        if self.pending == Self::BLOCK {
            fold_block(
                &mut self.gram,
                &mut self.rhs,
                &self.block,
                &self.block_targets,
                self.pending,
            );
            self.pending = 0;
        }
        Ok(())
    }

    /// Adds checked samples: `rows` row-major (`samples x N`, finite), and
    /// `targets[k]` (finite, one per sample). Whole blocks are folded straight
    /// from `rows` without copying them into the buffer; the block boundaries
    /// and values are those of [`NormalEquations::add_sample`] one by one, so
    /// the bits are the same.
    pub(crate) fn add_rows_checked(&mut self, rows: &[f64], targets: &[&[f64]]) -> Result<()> {
        let n = self.n;
        let samples = rows.len() / n;
        self.sync_run_stats();
        let mut start = 0;
        while self.pending == 0 && start + Self::BLOCK <= samples {
            let end = start + Self::BLOCK;
            let psi = MatRef::from_column_major_slice(&rows[start * n..end * n], n, Self::BLOCK);
            fold(&mut self.gram, &mut self.rhs, psi, |k| {
                ColRef::from_slice(&targets[k][start..end])
            });
            for (s, t) in self.stats.iter_mut().zip(targets) {
                for &f in &t[start..end] {
                    s.add(f);
                }
            }
            self.samples += Self::BLOCK;
            start = end;
        }
        let mut f = vec![0.0; self.m];
        for j in start..samples {
            for (fk, t) in f.iter_mut().zip(targets) {
                *fk = t[j];
            }
            self.add_sample(&rows[j * n..(j + 1) * n], &f)?;
        }
        Ok(())
    }

    /// Adds one sample whose normalised features vanish outside a window of
    /// consecutive kernels: `psi[a]` is $\bar\psi_i$ for kernel
    /// $i = (\text{first} + a) \bmod N$, every other feature is 0 (as a
    /// [`WindowedBasis`](crate::WindowedBasis) gives them); `targets` has one
    /// value per right-hand side.
    ///
    /// Only the $L (L + 1) / 2$ products of the window enter $G$ (231 for
    /// $L = 21$, instead of $N (N + 1) / 2 = 1275$ for a dense sample), added
    /// sample by sample in a fixed order into accumulators indexed by the
    /// unrolled kernel index $\text{first} + a < N + L - 1$, which
    /// [`NormalEquations::solve`] folds onto $G$ (indices mod $N$) in a fixed
    /// order: deterministic, and no product is formed twice. Consecutive
    /// samples with the same `first` (a run, up to 16) are buffered and
    /// added together, each entry summed in a register in sample order from
    /// its value before the run, one fused multiply-add per product
    /// ($g \leftarrow \mathrm{fma}(\psi_a, \psi_b, g)$, one rounding): the
    /// bits of adding them one by one. Windowed and
    /// dense samples may be mixed. Allocation-free except when `psi` is
    /// longer than every window before it (the accumulators grow once).
    ///
    /// # Errors
    /// [`Error::FeatureLength`] unless $1 \le L \le N$;
    /// [`Error::WindowStart`] if `first >= N`; [`Error::TargetLength`];
    /// [`Error::NonFiniteFeature`] (index within the window) and
    /// [`Error::NonFiniteTarget`], naming the sample's index in the stack.
    /// On error nothing is added.
    ///
    /// Inlined, so that a caller's per-sample loop compiled for wider
    /// vectors ([`cyclic_simd::vectorized`]) takes the checks and the copies
    /// into the run with it.
    #[inline(always)]
    pub fn add_window(&mut self, first: usize, psi: &[f64], targets: &[f64]) -> Result<()> {
        crate::residuals::check_window(first, psi, self.n)?;
        // The checks' common outcome decided in one branch-free scan; the
        // full checks (the same first error) only when it fails.
        if targets.len() != self.m || !window_finite(psi, targets) {
            check_sample(psi, psi.len(), targets, self.m, self.samples)?;
        }
        self.add_window_checked(first, psi, targets);
        Ok(())
    }

    /// [`NormalEquations::add_window`] after the checks (inlined into the
    /// callers' per-sample loops: the call's own cost is a good part of a
    /// sample's bookkeeping).
    #[inline(always)]
    pub(crate) fn add_window_checked(&mut self, first: usize, psi: &[f64], targets: &[f64]) {
        let l = psi.len();
        if !self.run.accepts(first, l) {
            self.flush_run();
        }
        self.grow(crate::run::unrolled_side(self.n, l));
        self.run.push(first, psi, targets);
        self.samples += 1;
    }

    /// The targets' statistics over every sample added, the buffered run's
    /// included.
    fn stats(&self) -> Cow<'_, [TargetStats]> {
        if !self.target_stats || self.run_stats >= self.run.count() {
            return Cow::Borrowed(&self.stats);
        }
        let mut stats = self.stats.clone();
        self.run.add_stats(self.run_stats, &mut stats);
        Cow::Owned(stats)
    }

    /// Adds the buffered run's targets not yet in the statistics to them
    /// (before samples that come after the run's are added to them), unless
    /// the windowed targets are left out of the statistics.
    fn sync_run_stats(&mut self) {
        if self.target_stats {
            self.run.add_stats(self.run_stats, &mut self.stats);
        }
        self.run_stats = self.run.count();
    }

    /// Adds the buffered run to the windowed accumulators (its targets to
    /// the statistics once per run).
    fn flush_run(&mut self) {
        if self.run.count() > 0 {
            self.sync_run_stats();
            self.run_stats = 0;
            self.run.add_to(
                &mut self.wide_gram,
                self.band,
                &mut self.wide_rhs,
                self.wide,
                self.m,
            );
            self.run.clear();
        }
    }

    /// Makes the windowed accumulators at least `side` wide, moving the
    /// entries (exactly) to the same unrolled indices (the check inline in
    /// the per-sample loops, the move out of line).
    #[inline(always)]
    fn grow(&mut self, side: usize) {
        if side > self.wide {
            self.widen(side);
        }
    }

    /// [`NormalEquations::grow`] to a `side` wider than the accumulators.
    #[cold]
    #[inline(never)]
    fn widen(&mut self, side: usize) {
        let old = self.wide;
        // The band only widens with the side (both grow with the window).
        let (old_w, w) = (self.band, crate::run::band_width(self.n, side));
        let mut gram = vec![0.0; side * w];
        if old > 0 {
            for (to, from) in gram
                .chunks_exact_mut(w)
                .zip(self.wide_gram.chunks_exact(old_w))
            {
                to[..old_w].copy_from_slice(from);
            }
        }
        let mut rhs = vec![0.0; self.m * side];
        for k in 0..self.m {
            rhs[k * side..k * side + old].copy_from_slice(&self.wide_rhs[k * old..(k + 1) * old]);
        }
        self.wide = side;
        self.band = w;
        self.wide_gram = gram;
        self.wide_rhs = rhs;
    }

    /// Equations with the same Gram matrix and only the right-hand sides
    /// `rhs` (indices into this one's): a Gram matrix accumulated once over
    /// samples that several problems share serves each of them, and each
    /// goes on with samples of its own ([`NormalEquations::add_window`],
    /// [`NormalEquations::merge`]). The accumulators are folded: the copy
    /// holds the same sums, grouped once more.
    ///
    /// # Errors
    /// [`Error::EmptyDimension`] if `rhs` is empty; [`Error::TargetLength`]
    /// if it reaches past the right-hand sides.
    pub fn select_rhs(&self, rhs: std::ops::Range<usize>) -> Result<Self> {
        if rhs.end > self.m {
            return Err(Error::TargetLength {
                found: rhs.end,
                expected: self.m,
            });
        }
        let mut out = Self::new(self.n, rhs.len())?;
        let (g, r) = self.upper_totals();
        out.gram = g;
        for (k, from) in rhs.clone().enumerate() {
            for i in 0..self.n {
                out.rhs[(i, k)] = r[(i, from)];
            }
        }
        out.stats = self.stats()[rhs].to_vec();
        out.samples = self.samples;
        Ok(out)
    }

    /// Adds the samples of `other` (same kernels and right-hand sides): its
    /// Gram matrix, right-hand sides and target statistics (Chan's pairwise
    /// update), as one more group of the sums.
    ///
    /// # Errors
    /// [`Error::FeatureLength`] or [`Error::TargetLength`] if the dimensions differ.
    pub fn merge(&mut self, other: &Self) -> Result<()> {
        if other.n != self.n {
            return Err(Error::FeatureLength {
                found: other.n,
                expected: self.n,
            });
        }
        if other.m != self.m {
            return Err(Error::TargetLength {
                found: other.m,
                expected: self.m,
            });
        }
        let (g, r) = other.upper_totals();
        // Entry by entry, each its own lane: the same sums in wide vectors.
        let (gram, rhs) = (&mut self.gram, &mut self.rhs);
        cyclic_simd::vectorized(
            #[inline(always)]
            || {
                for j in 0..gram.ncols() {
                    let column = &mut gram.col_as_slice_mut(j)[..=j];
                    for (a, &b) in column.iter_mut().zip(&g.col_as_slice(j)[..=j]) {
                        *a += b;
                    }
                }
                for k in 0..rhs.ncols() {
                    for (a, &b) in rhs.col_as_slice_mut(k).iter_mut().zip(r.col_as_slice(k)) {
                        *a += b;
                    }
                }
            },
        );
        self.sync_run_stats();
        for (s, o) in self.stats.iter_mut().zip(other.stats().iter()) {
            s.merge(o);
        }
        self.samples += other.samples;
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

    /// The full symmetric Gram matrix $G$ and the right-hand sides $r$, with
    /// the buffered samples folded in.
    pub(crate) fn totals(&self) -> (Mat<f64>, Mat<f64>) {
        let (upper, rhs) = self.upper_totals();
        let g = Mat::from_fn(self.n, self.n, |i, j| {
            if i <= j { upper[(i, j)] } else { upper[(j, i)] }
        });
        (g, rhs)
    }

    /// [`NormalEquations::totals`] with only the upper triangle of $G$ set
    /// (what [`NormalEquations::merge`] and [`NormalEquations::select_rhs`]
    /// read; the lower one is left as accumulated).
    fn upper_totals(&self) -> (Mat<f64>, Mat<f64>) {
        let mut upper = self.gram.clone();
        let mut rhs = self.rhs.clone();
        fold_block(
            &mut upper,
            &mut rhs,
            &self.block,
            &self.block_targets,
            self.pending,
        );
        // The windowed samples (with the buffered run), folded onto kernel
        // indices mod N in a fixed order (row by row of the unrolled upper
        // triangle).
        let (n, e) = (self.n, self.wide);
        if e == 0 {
            return (upper, rhs);
        }
        // The buffered run is added to a copy of only the rows it reaches.
        // Rows of the band's width: no entry further from the diagonal was
        // ever written.
        let reach = self.band;
        let (band, band_gram, wide_rhs) = if self.run.count() > 0 {
            let rows = self.run.rows();
            let mut g = self.wide_gram[rows.start * reach..rows.end * reach].to_vec();
            let mut r = self.wide_rhs.clone();
            self.run.add_to_rows(&mut g, reach, &mut r, e, self.m);
            (rows, g, Cow::Owned(r))
        } else {
            (0..0, Vec::new(), Cow::Borrowed(&self.wide_rhs))
        };
        let mut columns: Vec<&mut [f64]> = upper
            .as_mut()
            .col_iter_mut()
            .filter_map(|c| c.try_as_col_major_mut().map(|c| c.as_slice_mut()))
            .collect();
        for big_i in 0..e {
            let row = if band.contains(&big_i) {
                &band_gram[(big_i - band.start) * reach..(big_i - band.start + 1) * reach]
            } else {
                &self.wide_gram[big_i * reach..(big_i + 1) * reach]
            };
            let i = big_i % n;
            // Entries (big_i, J) for J from big_i up to the side.
            let end = e.min(big_i + reach);
            fold_row(&mut columns, i, &row[..end - big_i]);
        }
        for (k, row) in wide_rhs.chunks_exact(e).enumerate() {
            let column = rhs.col_as_slice_mut(k);
            let mut i = 0;
            for &v in row {
                column[i] += v;
                i += 1;
                if i == n {
                    i = 0;
                }
            }
        }
        (upper, rhs)
    }

    /// The checks [`NormalEquations::solve`] starts with, then
    /// [`NormalEquations::totals`].
    fn checked_totals(&self, cfg: &RegressionConfig) -> Result<(Mat<f64>, Mat<f64>)> {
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
        let (g, rhs) = self.totals();
        if !(0..self.n).all(|j| g.col(j).iter().all(|v| v.is_finite())) {
            return Err(Error::Singular {
                largest_eigenvalue: f64::INFINITY,
            });
        }
        Ok((g, rhs))
    }

    /// The weights of [`NormalEquations::solve`] alone, one vector per
    /// right-hand side: the same bits and the same errors, for a fit whose
    /// diagnostics are not wanted.
    ///
    /// The eigenvalue solve only decides whether the ridge is raised, so it
    /// is skipped when a cheaper bound already decides it: with the Cholesky
    /// factor of $A = G + \lambda I$ (the unraised $\lambda$; the one the
    /// weights are solved with when no raise is due),
    /// $\kappa_2(A) \le (\lVert G \rVert_\infty + \lambda)\,\lVert A^{-1}
    /// \rVert_F$ ($\mu_{max}(G) \le \lVert G \rVert_\infty$ and
    /// $\mu_{min}(A)^{-1} \le \lVert A^{-1} \rVert_F \le \sqrt{N}\,
    /// \mu_{min}(A)^{-1}$), tried first with the looser
    /// $\operatorname{tr} A^{-1} = \lVert L^{-1} \rVert_F^2 \in
    /// [\mu_{min}(A)^{-1}, N \mu_{min}(A)^{-1}]$ in place of the Frobenius
    /// norm, which needs only the triangular inverse. When a bound is at
    /// most half of [`RegressionConfig::max_condition`] no raise is due: the
    /// rounding of the bound (about $N \kappa\,\varepsilon$ relative) and of
    /// the eigenvalues `solve` compares (about $N \varepsilon\,\mu_{max}$
    /// absolute, below $10^{-6}$ of $\mu_{min} + \lambda$ at that
    /// condition) are far inside the factor 2, so `solve` would keep
    /// $\lambda$ and factor the same matrix: the same weights, whichever
    /// bound decides. Otherwise (a condition above about
    /// $\kappa / (2 \sqrt{N})$, or a failed factorisation) it is `solve`'s
    /// own path. Costs $N^3 / 6$ multiply-adds for the trace bound
    /// ($N^3 / 3$ with the Frobenius one) instead of the eigenvalue solve.
    ///
    /// # Errors
    /// As [`NormalEquations::solve`] (except that an eigenvalue solve that
    /// would not converge is not run where the bound decides).
    pub fn solve_weights(&self, cfg: &RegressionConfig) -> Result<Vec<Vec<f64>>> {
        let (g, rhs) = self.checked_totals(cfg)?;
        if let Some(columns) = bounded_weights(&g, &rhs, cfg)? {
            return Ok(columns);
        }
        Ok(self
            .solve_totals(&g, &rhs, cfg)?
            .into_iter()
            .map(|fit| fit.weights)
            .collect())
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
        let (g, rhs) = self.checked_totals(cfg)?;
        self.solve_totals(&g, &rhs, cfg)
    }

    /// [`NormalEquations::solve`] from the checked totals `g` and `rhs`.
    fn solve_totals(
        &self,
        g: &Mat<f64>,
        rhs: &Mat<f64>,
        cfg: &RegressionConfig,
    ) -> Result<Vec<Fit>> {
        let n = self.n;
        let (mu_min, mu_max) = eigen_range(g)?;
        if !(mu_max > 0.0 && mu_max.is_finite()) {
            return Err(Error::Singular {
                largest_eigenvalue: mu_max,
            });
        }
        let mu_min = mu_min.max(0.0);
        let mut lambda = base_ridge(g, cfg);
        let kappa = cfg.max_condition;
        if mu_max + lambda > kappa * (mu_min + lambda) {
            lambda = (mu_max - kappa * mu_min) / (kappa - 1.0);
        }
        let condition = (mu_max + lambda) / (mu_min + lambda);

        let Some((_, columns)) = ridge_solve(g, rhs, lambda) else {
            return Err(Error::Singular {
                largest_eigenvalue: mu_max,
            });
        };
        check_weights(columns.iter().map(Vec::as_slice))?;
        let stats = self.stats();
        let fits = columns
            .into_iter()
            .enumerate()
            .map(|(k, weights)| {
                // SSE = sum f^2 - 2 w.r + w.G w
                let mut wr = 0.0;
                let mut wgw = 0.0;
                for i in 0..n {
                    wr += weights[i] * rhs[(i, k)];
                    let mut gw = 0.0;
                    for (j, wj) in weights.iter().enumerate() {
                        gw += g[(i, j)] * wj;
                    }
                    wgw += weights[i] * gw;
                }
                let sse = stats[k].sum_sq - 2.0 * wr + wgw;
                let (residual_rms, r_squared) = stats[k].quality(sse);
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

/// [`NormalEquations::solve_weights`] from the checked totals `g` and
/// `rhs` where the condition bound decides that no raise is due; `None` where the eigenvalues must decide.
fn bounded_weights(
    g: &Mat<f64>,
    rhs: &Mat<f64>,
    cfg: &RegressionConfig,
) -> Result<Option<Vec<Vec<f64>>>> {
    let lambda = base_ridge(g, cfg);
    let Some((factor, columns)) = ridge_solve(g, rhs, lambda) else {
        return Ok(None);
    };
    let mut norm_inf = 0.0_f64;
    for i in 0..g.nrows() {
        let mut row = 0.0;
        for j in 0..g.ncols() {
            row += g[(i, j)].abs();
        }
        norm_inf = norm_inf.max(row);
    }
    // The cheaper trace bound first (within N of the condition, where the
    // Frobenius one is within sqrt(N)); either decides with the same
    // weights, so only the cost depends on which does.
    let decides = |inverse_norm: f64| (norm_inf + lambda) * inverse_norm <= 0.5 * cfg.max_condition;
    if decides(inverse_trace(&factor)) || decides(inverse_frobenius(&factor)) {
        check_weights(columns.iter().map(Vec::as_slice))?;
        Ok(Some(columns))
    } else {
        Ok(None)
    }
}

/// $\lambda = \text{ridge} \cdot \operatorname{tr}(G) / N$, before any raise.
fn base_ridge(g: &Mat<f64>, cfg: &RegressionConfig) -> f64 {
    let n = g.nrows();
    #[allow(clippy::cast_precision_loss)]
    let trace_mean = (0..n).map(|i| g[(i, i)]).sum::<f64>() / n as f64;
    cfg.ridge * trace_mean
}

/// The Cholesky solve of $(G + \lambda I) w_k = r_k$ for every column of
/// `rhs`: the factor (in the lower triangle) and the weights, one vector
/// per right-hand side; `None` if the factorisation met a non-positive pivot.
fn ridge_solve(g: &Mat<f64>, rhs: &Mat<f64>, lambda: f64) -> Option<(Mat<f64>, Vec<Vec<f64>>)> {
    let n = g.nrows();
    let mut a = g.clone();
    for i in 0..n {
        a[(i, i)] += lambda;
    }
    let mut w = rhs.clone();
    if !cholesky_solve(&mut a, &mut w) {
        return None;
    }
    let columns = (0..rhs.ncols())
        .map(|k| (0..n).map(|i| w[(i, k)]).collect())
        .collect();
    Some((a, columns))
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

#[cfg(test)]
mod tests {
    use super::*;
    use cyclic_basis::{GaussianBasis, GaussianConfig};

    /// The one-scan check of a windowed sample agrees with the value by
    /// value checks for a NaN or an infinity at every position of windows
    /// and target rows of every length up to 9 (every remainder of four),
    /// with signed zeros and the largest finite values passing; and
    /// `add_window` reports the same first error as the full checks.
    #[test]
    fn window_finite_is_the_value_by_value_check() {
        for l in 1..=9 {
            for m in 1..=9 {
                let psi: Vec<f64> = (0..l).map(|a| [-0.0, f64::MAX, 0.5][a % 3]).collect();
                let f: Vec<f64> = (0..m).map(|k| [f64::MIN, 0.0, -2.5][k % 3]).collect();
                assert!(window_finite(&psi, &f));
                for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                    for at in 0..l + m {
                        let (mut p, mut t) = (psi.clone(), f.clone());
                        if at < l {
                            p[at] = bad;
                        } else {
                            t[at - l] = bad;
                        }
                        assert!(!window_finite(&p, &t), "l {l} m {m} at {at}");
                        assert_eq!(all_finite_pair(&p, &t), window_finite(&p, &t));
                        // A second offender later on: the first is reported.
                        if at + 1 < l {
                            p[at + 1] = f64::NAN;
                        }
                        t[m - 1] = f64::NAN;
                        let mut ne = NormalEquations::new(9, m).unwrap();
                        let expected = check_sample(&p, l, &t, m, 0).unwrap_err();
                        // Debug forms: a NaN value is not equal to itself.
                        assert_eq!(
                            format!("{:?}", ne.add_window(0, &p, &t).unwrap_err()),
                            format!("{expected:?}")
                        );
                        assert_eq!(ne.samples(), 0);
                    }
                }
            }
        }
    }

    fn all_finite_pair(psi: &[f64], f: &[f64]) -> bool {
        crate::fit::all_finite(psi) && crate::fit::all_finite(f)
    }

    /// The targets' statistics added once per run (chunks of 4, 2 and 1
    /// targets) have the bits of adding each sample's targets in order, with
    /// runs pending, dense samples between runs, merges and selections.
    #[test]
    fn run_statistics_have_sample_by_sample_bits() {
        let n = 10;
        for m in 1..=9 {
            let mut ne = NormalEquations::new(n, m).unwrap();
            let mut other = NormalEquations::new(n, m).unwrap();
            let mut reference = vec![TargetStats::default(); m];
            let target = |j: usize, k: usize| ((j * m + k) as f64 * 0.73).sin() * 3.0 + 1.0;
            for j in 0..83_usize {
                let f: Vec<f64> = (0..m).map(|k| target(j, k)).collect();
                let first = (j / 5) % n;
                if j % 29 == 17 {
                    ne.add_sample(&[0.1; 10], &f).unwrap();
                } else {
                    ne.add_window(first, &[0.25, 0.5, 0.25], &f).unwrap();
                }
                for (s, &v) in reference.iter_mut().zip(&f) {
                    s.add(v);
                }
                let same = |a: &[TargetStats], b: &[TargetStats]| {
                    a.iter().zip(b).all(|(a, b)| {
                        a.count == b.count
                            && [a.sum_sq, a.mean, a.m2]
                                .iter()
                                .zip([b.sum_sq, b.mean, b.m2])
                                .all(|(x, y)| x.to_bits() == y.to_bits())
                    })
                };
                assert!(same(&ne.stats(), &reference), "m {m} sample {j}");
                if j % 13 == 6 {
                    let g: Vec<f64> = (0..m).map(|k| target(j + 1000, k)).collect();
                    other.add_window(2, &[1.0], &g).unwrap();
                    let theirs = other.stats();
                    assert!(theirs.iter().all(|s| s.count > 0));
                    for (s, o) in reference.iter_mut().zip(theirs.iter()) {
                        s.merge(o);
                    }
                    ne.merge(&other).unwrap();
                    assert!(same(&ne.stats(), &reference), "m {m} merge at {j}");
                    let selected = ne.select_rhs(m - 1..m).unwrap();
                    assert!(same(&selected.stats(), &reference[m - 1..]));
                }
            }
        }
    }

    /// Normal equations of a Gaussian basis of `width` on `[0, 1]`, from
    /// `samples` uniform phases and two right-hand sides.
    fn equations(width: f64, samples: usize) -> NormalEquations {
        let cfg = GaussianConfig {
            width_factor: width,
            ..GaussianConfig::default()
        };
        let basis = GaussianBasis::new(cfg, 0.0, 1.0).unwrap();
        let phases: Vec<f64> = (0..samples)
            .map(|j| j as f64 / (samples.max(2) - 1) as f64)
            .collect();
        let a: Vec<f64> = phases.iter().map(|&s| (7.0 * s).sin()).collect();
        let b: Vec<f64> = phases.iter().map(|&s| (3.0 * s).cos() + s).collect();
        let mut ne = NormalEquations::new(basis.n_kernels(), 2).unwrap();
        ne.add_demo(&basis, &phases, &[&a, &b]).unwrap();
        ne
    }

    fn bits(w: &[Vec<f64>]) -> Vec<u64> {
        w.iter().flatten().map(|v| v.to_bits()).collect()
    }

    /// Merged equations hold each entry's sum in merge order, `(0 + a) + b`:
    /// upper triangle and right-hand sides, for sample counts whose folds
    /// differ.
    #[test]
    fn merges_sum_entry_by_entry() {
        let (a, b) = (equations(1.0, 1337), equations(0.7, 401));
        let mut merged = NormalEquations::new(a.n, a.m).unwrap();
        merged.merge(&a).unwrap();
        merged.merge(&b).unwrap();
        let ((ga, ra), (gb, rb)) = (a.upper_totals(), b.upper_totals());
        let (gm, rm) = merged.upper_totals();
        for j in 0..a.n {
            for i in 0..=j {
                let sum = (0.0 + ga[(i, j)]) + gb[(i, j)];
                assert_eq!(gm[(i, j)].to_bits(), sum.to_bits(), "({i}, {j})");
            }
        }
        for k in 0..a.m {
            for i in 0..a.n {
                let sum = (0.0 + ra[(i, k)]) + rb[(i, k)];
                assert_eq!(rm[(i, k)].to_bits(), sum.to_bits(), "rhs ({i}, {k})");
            }
        }
    }

    /// The weights alone have `solve`'s bits: through the bound where the
    /// condition is low (the bound is within a factor of sqrt(N) of the
    /// condition, so it decides there), through `solve` where the ridge is
    /// raised (wide kernels); the bound never decides when `solve` raises.
    #[test]
    fn weights_alone_are_the_solves() {
        let cfg = RegressionConfig::default();
        for (width, bounded) in [(0.5, true), (1.0, true), (3.0, false)] {
            let ne = equations(width, 2000);
            let fits = ne.solve(&cfg).unwrap();
            let full: Vec<Vec<f64>> = fits.iter().map(|f| f.weights.clone()).collect();
            let condition = fits[0].diagnostics.condition_estimate;
            let (g, rhs) = ne.checked_totals(&cfg).unwrap();
            let decided = bounded_weights(&g, &rhs, &cfg).unwrap();
            assert_eq!(
                decided.is_some(),
                bounded,
                "width {width}: condition {condition}"
            );
            if let Some(w) = &decided {
                assert_eq!(bits(w), bits(&full));
                // No raise: the ridge is the configured one.
                let lambda = fits[0].diagnostics.ridge_used;
                let g = ne.totals().0;
                assert_eq!(lambda.to_bits(), base_ridge(&g, &cfg).to_bits());
            } else {
                assert!(condition >= cfg.max_condition / (2.0 * 50.0_f64.sqrt()));
            }
            assert_eq!(bits(&ne.solve_weights(&cfg).unwrap()), bits(&full));
        }
    }

    /// The bound is an upper bound on the condition `solve` reports, and
    /// within the factor its docs give.
    #[test]
    fn condition_bound_brackets_the_condition() {
        let cfg = RegressionConfig::default();
        for width in [0.3, 0.5, 0.8, 1.0, 1.2, 1.5] {
            let ne = equations(width, 3000);
            let diagnostics = ne.solve(&cfg).unwrap()[0].diagnostics.clone();
            let condition = diagnostics.condition_estimate;
            let (g, rhs) = ne.totals();
            let lambda = base_ridge(&g, &cfg);
            let (factor, _) = ridge_solve(&g, &rhs, lambda).unwrap();
            let mut norm_inf = 0.0_f64;
            for i in 0..50 {
                norm_inf = norm_inf.max((0..50).map(|j| g[(i, j)].abs()).sum::<f64>());
            }
            let bound = (norm_inf + lambda) * inverse_frobenius(&factor);
            let trace_bound = (norm_inf + lambda) * inverse_trace(&factor);
            // ||A^-1||_F <= tr(A^-1) for a positive definite A.
            assert!(trace_bound >= bound * (1.0 - 1e-9), "width {width}");
            if diagnostics.ridge_used.to_bits() != lambda.to_bits() {
                // Raised: the unraised matrix's condition exceeds the limit.
                assert!(bound > cfg.max_condition, "width {width}: {bound}");
                continue;
            }
            assert!(
                bound >= condition * (1.0 - 1e-9),
                "width {width}: {bound} < {condition}"
            );
            // ||G||_inf <= sqrt(N) mu_max, ||A^-1||_F <= sqrt(N) / mu_min,
            // tr(A^-1) <= N / mu_min.
            assert!(
                bound <= 50.0 * condition,
                "width {width}: {bound} vs {condition}"
            );
            assert!(
                trace_bound <= 50.0 * 50.0_f64.sqrt() * condition,
                "width {width}: {trace_bound} vs {condition}"
            );
        }
    }

    /// The trace from the triangular inverse is the trace of the full
    /// inverse (the diagonal of `L^-T L^-1`), to the rounding of a
    /// condition of up to about 10^5.
    #[test]
    fn inverse_trace_is_the_full_inverse_trace() {
        for width in [0.3, 0.5, 1.0, 1.5] {
            let ne = equations(width, 3000);
            let (g, rhs) = ne.totals();
            let lambda = base_ridge(&g, &RegressionConfig::default());
            let (factor, _) = ridge_solve(&g, &rhs, lambda).unwrap();
            let mut inv = Mat::<f64>::zeros(50, 50);
            let mut buf = faer::dyn_stack::MemBuffer::new(
                faer::linalg::cholesky::llt::inverse::inverse_scratch::<f64>(50, Par::Seq),
            );
            faer::linalg::cholesky::llt::inverse::inverse(
                inv.as_mut(),
                factor.as_ref(),
                Par::Seq,
                faer::dyn_stack::MemStack::new(&mut buf),
            );
            let full: f64 = (0..50).map(|i| inv[(i, i)]).sum();
            let trace = inverse_trace(&factor);
            assert!(
                (trace - full).abs() <= 1e-9 * full,
                "width {width}: {trace} vs {full}"
            );
        }
    }

    /// The weights alone fail as `solve` does.
    #[test]
    fn weights_alone_fail_as_the_solve() {
        let cfg = RegressionConfig::default();
        let err = |ne: &NormalEquations| {
            (
                ne.solve(&cfg).err().map(|e| e.to_string()),
                ne.solve_weights(&cfg).err().map(|e| e.to_string()),
            )
        };
        let empty = NormalEquations::new(50, 2).unwrap();
        let few = equations(1.0, 20);
        for ne in [&empty, &few] {
            let (a, b) = err(ne);
            assert!(a.is_some());
            assert_eq!(a, b);
        }
        let bad = RegressionConfig {
            max_condition: 0.5,
            ..RegressionConfig::default()
        };
        let ne = equations(1.0, 500);
        assert_eq!(
            ne.solve(&bad).err().map(|e| e.to_string()),
            ne.solve_weights(&bad).err().map(|e| e.to_string())
        );
        assert!(ne.solve_weights(&bad).is_err());
    }

    /// The folded totals have the bits of a plain fold of the whole
    /// unrolled accumulators (every entry, through a kernel table, the
    /// buffered run added to a full copy), for windows that grow the
    /// accumulators, wrap past the last kernel, and a run left buffered;
    /// with rows of the band shorter than the kernel count (one wrap at
    /// most) and longer (5 kernels, rows of 8).
    #[test]
    fn folded_totals_are_the_plain_folds() {
        for (n, short, long) in [(12, 5, 9), (5, 3, 5)] {
            folded_totals_are_the_plain_folds_for(n, short, long);
        }
    }

    fn folded_totals_are_the_plain_folds_for(n: usize, short: usize, long: usize) {
        for pending in [false, true] {
            let mut ne = NormalEquations::new(n, 2).unwrap();
            for j in 0..97_usize {
                let l = if j < 40 { short } else { long };
                let first = (j / 3) % n;
                let psi: Vec<f64> = (0..l)
                    .map(|a| ((j * l + a) as f64 * 0.61).sin().abs() + 0.01)
                    .collect();
                let f = [(j as f64 * 0.3).cos(), -(j as f64 * 0.7).sin()];
                ne.add_window(first, &psi, &f).unwrap();
            }
            if !pending {
                ne.flush_run();
            }
            assert_eq!(ne.run.count() > 0, pending);
            let e = ne.wide;
            let w = crate::run::band_width(n, e);
            assert_eq!(ne.band, w);
            let (mut g, mut r) = (ne.wide_gram.clone(), ne.wide_rhs.clone());
            ne.run.add_to(&mut g, w, &mut r, e, 2);
            let kernel: Vec<usize> = (0..e).map(|big| big % n).collect();
            let mut upper = ne.gram.clone();
            let mut rhs = ne.rhs.clone();
            for (big_i, row) in g.chunks_exact(w).enumerate() {
                let i = kernel[big_i];
                // Entries past the side were never reached.
                for (&v, &j) in row.iter().zip(&kernel[big_i..e]) {
                    if v != 0.0 {
                        upper[(i.min(j), i.max(j))] += v;
                    }
                }
            }
            for (k, row) in r.chunks_exact(e).enumerate() {
                for (&v, &i) in row.iter().zip(&kernel) {
                    rhs[(i, k)] += v;
                }
            }
            let (got_upper, got_rhs) = ne.upper_totals();
            for j in 0..n {
                for i in 0..=j {
                    assert_eq!(got_upper[(i, j)].to_bits(), upper[(i, j)].to_bits());
                }
                for k in 0..2 {
                    assert_eq!(got_rhs[(j, k)].to_bits(), rhs[(j, k)].to_bits());
                }
            }
            assert!(
                upper[(0, n - 1)] != 0.0,
                "a window wraps past the last kernel"
            );
        }
    }
}
