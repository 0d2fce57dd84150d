//! The forcing term (eq. 4).

use crate::error::{Error, Result};

/// Forcing term of eq. 4 from normalised features:
///
/// $$f = A \sum_i w_i \bar\psi_i, \quad \bar\psi_i = \frac{\psi_i}{\sum_j \psi_j}.$$
///
/// The caller passes the normalised features `psi_normalized` (as the basis
/// crate writes them); this function forms the dot product, summed
/// sequentially in index order (deterministic), and scales it by the
/// amplitude `A`. Allocation-free.
///
/// `Err(Error::LengthMismatch)` if the slices differ in length: the check is
/// one comparison, cheap enough for the real-time path. Use
/// [`forcing_unchecked`] where the lengths were validated once (a runner does
/// so at construction).
pub fn forcing(weights: &[f64], psi_normalized: &[f64], amplitude: f64) -> Result<f64> {
    if weights.len() != psi_normalized.len() {
        return Err(Error::LengthMismatch {
            weights: weights.len(),
            features: psi_normalized.len(),
        });
    }
    Ok(forcing_unchecked(weights, psi_normalized, amplitude))
}

/// [`forcing`] without the length check, for callers that validated the
/// lengths once. With different lengths it uses the common prefix (it never
/// panics).
pub fn forcing_unchecked(weights: &[f64], psi_normalized: &[f64], amplitude: f64) -> f64 {
    let mut sum = 0.0;
    for (w, psi) in weights.iter().zip(psi_normalized) {
        sum += w * psi;
    }
    amplitude * sum
}

/// Columns per block of a [`ForcingTable`]: the lanes of one pass.
const LANES: usize = 4;

/// Partial sums per column of a [`ForcingTable`]: row `j` of the window is
/// added to partial sum `j mod PARTIAL`, and the partial sums are added in
/// order at the end. Three independent add chains of about $L / 3$ instead
/// of one of $L$: the step waits on the latency of this sum.
const PARTIAL: usize = 3;

/// `acc[q] += row[q] * p` for every lane.
#[inline(always)]
fn accumulate(acc: &mut [f64; LANES], row: &[f64], p: f64) {
    for (a, &w) in acc.iter_mut().zip(row) {
        *a += w * p;
    }
}

/// The column sums of [`ForcingTable::weighted_into`]: block `b`'s window
/// of `len` entries starts at `start + b stride`.
#[inline(always)]
fn column_sums(
    table: &[f64],
    stride: usize,
    start: usize,
    len: usize,
    psi: &[f64],
    sums: &mut [f64],
) {
    let mut start = start;
    let groups = psi.chunks_exact(PARTIAL);
    let psi_rest = groups.remainder();
    for sums in sums.chunks_exact_mut(LANES) {
        let run = table.get(start..start + len).unwrap_or(&[]);
        start += stride;
        // Row j of the window goes to partial sum j mod PARTIAL.
        let mut acc = [[0.0; LANES]; PARTIAL];
        let rows = run.chunks_exact(PARTIAL * LANES);
        let rest = rows.remainder();
        for (rows, p) in rows.zip(groups.clone()) {
            for ((a, row), &p) in acc.iter_mut().zip(rows.chunks_exact(LANES)).zip(p) {
                accumulate(a, row, p);
            }
        }
        for ((a, row), &p) in acc.iter_mut().zip(rest.chunks_exact(LANES)).zip(psi_rest) {
            accumulate(a, row, p);
        }
        for (q, sum) in sums.iter_mut().enumerate() {
            *sum = acc.iter().fold(0.0, |s, a| s + a[q]);
        }
    }
}

/// The weights of several DOFs over one von Mises basis, laid out so that one
/// pass over a window of relative kernel values (as
/// `cyclic_basis::VonMisesBasis::window_into` writes them) gives the
/// normalised sums $\sum_i w_{d,i} \bar\psi_i = \sum_i w_{d,i} \psi_i / \sum_j \psi_j$
/// of eq. 4 for every DOF `d`.
///
/// Columns are the DOFs and one column of ones (its sum is the normaliser
/// $\sum_j \psi_j$), kernel-major in blocks of four columns and periodically
/// extended by $L - 1$ kernels ($L$ the window length), so a window that
/// wraps past kernel $N - 1$ is still one contiguous run:
/// `table[(b (N + L - 1) + i) 4 + q]` $= w_{4b + q,\, i \bmod N}$ (1 for the
/// column of ones, 0 for padding). Each column's sum is formed in a fixed
/// order (deterministic, no parallel float sums): three partial sums over
/// the window rows $j \equiv 0, 1, 2 \pmod 3$, each in window order, then
/// added in that order; the four columns of a block are independent lanes,
/// which the compiler vectorises.
/// Allocation-free after construction.
#[derive(Debug, Clone, PartialEq)]
pub struct ForcingTable {
    n_dofs: usize,
    n_kernels: usize,
    window_len: usize,
    /// Entries per block of the table, `(N + L - 1) 4`.
    stride: usize,
    table: Vec<f64>,
    /// Column sums of the last evaluation (DOFs, then the ones).
    sums: Vec<f64>,
    /// A block's four lanes are one AVX2 vector where the processor has it
    /// (same bits).
    simd: cyclic_simd::Dispatch,
}

impl ForcingTable {
    /// A table for `weights[d]` (one slice of `n_kernels` weights per DOF)
    /// evaluated over windows of `window_len` kernels.
    ///
    /// # Errors
    /// [`Error::LengthMismatch`] if a DOF does not have `n_kernels` weights,
    /// [`Error::WindowOutOfRange`] unless `1 <= window_len <= n_kernels`.
    pub fn new(weights: &[&[f64]], n_kernels: usize, window_len: usize) -> Result<Self> {
        if window_len == 0 || window_len > n_kernels {
            return Err(Error::WindowOutOfRange {
                first: 0,
                window: window_len,
                n_kernels,
            });
        }
        if let Some(w) = weights.iter().find(|w| w.len() != n_kernels) {
            return Err(Error::LengthMismatch {
                weights: w.len(),
                features: n_kernels,
            });
        }
        let rows = n_kernels + window_len - 1;
        let columns = weights.len() + 1;
        let blocks = columns.div_ceil(LANES);
        let mut table = vec![0.0; blocks * rows * LANES];
        for c in 0..columns {
            let (b, q) = (c / LANES, c % LANES);
            for i in 0..rows {
                table[(b * rows + i) * LANES + q] =
                    weights.get(c).map_or(1.0, |w| w[i % n_kernels]);
            }
        }
        Ok(Self {
            n_dofs: weights.len(),
            n_kernels,
            window_len,
            stride: rows * LANES,
            table,
            sums: vec![0.0; blocks * LANES],
            simd: cyclic_simd::Dispatch::detect(),
        })
    }

    /// Number of DOFs.
    pub fn n_dofs(&self) -> usize {
        self.n_dofs
    }

    /// `out[d]` $= \sum_j w_{d,\,(\text{first} + j) \bmod N}\, \psi_j / \sum_j \psi_j$
    /// for the window `psi` of relative kernel values starting at kernel
    /// `first`: the normalised weighted sum of eq. 4 (multiply by the
    /// amplitude for the forcing term).
    ///
    /// # Errors
    /// [`Error::BufferLength`] if `psi` is not one window long or `out` not
    /// one entry per DOF, [`Error::WindowOutOfRange`] if `first >= N`.
    #[inline]
    pub fn weighted_into(&mut self, first: usize, psi: &[f64], out: &mut [f64]) -> Result<()> {
        let check = |what, found, expected| {
            if found == expected {
                Ok(())
            } else {
                Err(Error::BufferLength {
                    what,
                    found,
                    expected,
                })
            }
        };
        check("psi", psi.len(), self.window_len)?;
        check("out", out.len(), self.n_dofs)?;
        if first >= self.n_kernels {
            return Err(Error::WindowOutOfRange {
                first,
                window: self.window_len,
                n_kernels: self.n_kernels,
            });
        }
        self.weighted_into_unchecked(first, psi, out);
        Ok(())
    }

    /// [`ForcingTable::weighted_into`] without its argument checks, for a
    /// caller that holds `psi` and `out` at the lengths it requires (checked
    /// once, e.g. at construction) and passes a `first` below $N$ (as
    /// `cyclic_basis::VonMisesBasis::fast_window_into` returns it): the same
    /// values, bit for bit. Other arguments give meaningless values (a
    /// `first` of $N$ or more: values that are not finite), never a panic.
    #[inline(always)]
    pub fn weighted_into_unchecked(&mut self, first: usize, psi: &[f64], out: &mut [f64]) {
        let simd = self.simd;
        simd.run(
            #[inline(always)]
            || self.window_sums(first, psi),
        );
        self.normalize_into(out);
    }

    /// [`ForcingTable::weighted_into_unchecked`] compiled into the caller's
    /// code, without its own vector dispatch: for a caller already inside
    /// one (`cyclic_basis::VonMisesBasis::fast_window_with` runs its
    /// consumer there), so the window is summed in the same dispatched code
    /// that formed it. The same values, bit for bit, on every instruction
    /// set, and the same contract: the arguments are not checked (wrong
    /// ones give meaningless values, never a panic).
    #[inline(always)]
    pub fn weighted_into_undispatched(&mut self, first: usize, psi: &[f64], out: &mut [f64]) {
        self.window_sums(first, psi);
        self.normalize_into(out);
    }

    /// Every column's sum over the window from kernel `first` into `sums`.
    #[inline(always)]
    fn window_sums(&mut self, first: usize, psi: &[f64]) {
        let (table, stride, len) = (&self.table, self.stride, self.window_len * LANES);
        column_sums(table, stride, first * LANES, len, psi, &mut self.sums);
    }

    /// `out[d]` = the DOF's column sum over the ones' column sum.
    #[inline(always)]
    fn normalize_into(&self, out: &mut [f64]) {
        let total = self.sums.get(self.n_dofs).copied().unwrap_or(f64::NAN);
        // Two at a time, each pair read before it is written: for the few
        // DOFs, no overlap test and no peeled iterations around the vector
        // divisions (the same divisions, same bits).
        let m = out.len().min(self.sums.len());
        let (out, sums) = (out.split_at_mut(m).0, self.sums.split_at(m).0);
        let mut outs = out.chunks_exact_mut(2);
        let mut pairs = sums.chunks_exact(2);
        for (o, s) in outs.by_ref().zip(pairs.by_ref()) {
            if let ([o0, o1], &[s0, s1]) = (o, s) {
                (*o0, *o1) = (s0 / total, s1 / total);
            }
        }
        for (o, &s) in outs.into_remainder().iter_mut().zip(pairs.remainder()) {
            *o = s / total;
        }
    }
}
