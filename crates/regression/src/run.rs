//! Runs of consecutive windowed samples that share their first kernel,
//! buffered so their products are summed in registers.
//!
//! At 100 Hz with 50 kernels over a period of ~380 samples, about 8
//! consecutive samples start their window at the same kernel. Their
//! contributions to an entry of the normal equations are summed in sample
//! order starting from the entry itself, each product and sum one fused
//! multiply-add, $g \leftarrow \mathrm{fma}(\psi_a, \psi_b, g)$, exactly as
//! sample-by-sample accumulation does: the same bits, with each entry
//! loaded and stored once per run instead of once per sample, and the inner
//! loop over a whole row of up to three [`LANES`] chunks in one pass
//! (longer rows in passes of two).

/// Samples a run holds at most.
pub(crate) const RUN: usize = 16;

/// Entries summed side by side in the inner loops.
const LANES: usize = 8;

/// Side $E$ of the unrolled accumulators that runs of windows of `l`
/// features on `n` kernels add to: every window's row, padded to a whole
/// number of [`LANES`], stays inside. The padding adds exact zeros, which
/// change no entry's value (and an entry no window reaches stays 0).
pub(crate) fn unrolled_side(n: usize, l: usize) -> usize {
    n + l + LANES - 2
}

/// The window length whose [`unrolled_side`] on `n` kernels is `e` (the
/// widest window accumulators of side `e` have taken).
pub(crate) fn widest(n: usize, e: usize) -> usize {
    (e + 2).saturating_sub(n + LANES)
}

/// Entries per row of the banded accumulators of side `e` on `n` kernels:
/// the [`padded`] row of the widest window they have taken, which every
/// row a run writes fits (row $I$ holds the entries $(I, J)$ for $J$ from
/// $I$ on, at $I W + J - I$; entries further from the diagonal are never
/// reached).
pub(crate) fn band_width(n: usize, e: usize) -> usize {
    padded(widest(n, e))
}

/// `len` rounded up to whole chunks of [`LANES`] entries, the last one
/// half as wide when that covers the rest: the entries of a row that a
/// run of windows of `len` features writes.
pub(crate) fn padded(len: usize) -> usize {
    let full = len / LANES * LANES;
    match len - full {
        0 => full,
        rest if rest <= LANES / 2 => full + LANES / 2,
        _ => full + LANES,
    }
}

/// Up to [`RUN`] buffered samples with the same window start and length.
#[derive(Debug, Clone, PartialEq, Default)]
pub(crate) struct Run {
    first: usize,
    len: usize,
    /// Row stride of `psi`: `len + LANES - 1`.
    stride: usize,
    count: usize,
    /// `RUN x stride` row-major: the buffered windows, each followed by
    /// zeros.
    psi: Vec<f64>,
    /// `RUN x m` row-major: the buffered targets.
    targets: Vec<f64>,
    /// The instruction set [`Run::add_to`] runs on, detected once (a fit
    /// adds a run every few samples).
    simd: cyclic_simd::Dispatch,
}

impl Run {
    /// Number of buffered samples.
    pub(crate) fn count(&self) -> usize {
        self.count
    }

    /// Whether a window of `len` features from kernel `first` can join the run.
    pub(crate) fn accepts(&self, first: usize, len: usize) -> bool {
        self.count == 0 || (first == self.first && len == self.len && self.count < RUN)
    }

    /// Buffers a sample (the caller has checked [`Run::accepts`]); the
    /// buffers grow only when the window or target count is larger than
    /// every one before.
    #[inline(always)]
    pub(crate) fn push(&mut self, first: usize, psi: &[f64], targets: &[f64]) {
        let (l, m) = (psi.len(), targets.len());
        if self.count == 0 {
            self.first = first;
            if l != self.len {
                // Zeros past every window of the new length.
                self.len = l;
                self.stride = l + LANES - 1;
                self.psi.clear();
                self.psi.resize(RUN * self.stride, 0.0);
            }
        }
        if self.targets.len() < RUN * m {
            self.targets.resize(RUN * m, 0.0);
        }
        let (c, stride) = (self.count, self.stride);
        self.psi[c * stride..c * stride + l].copy_from_slice(psi);
        self.targets[c * m..(c + 1) * m].copy_from_slice(targets);
        self.count += 1;
    }

    /// Adds the targets of the buffered samples from `from` on to `stats`
    /// (one per target), in sample order: the bits of
    /// [`TargetStats::add`](crate::fit::TargetStats) sample by sample.
    pub(crate) fn add_stats(&self, from: usize, stats: &mut [crate::fit::TargetStats]) {
        let m = stats.len();
        if from >= self.count || self.targets.len() < self.count * m {
            return;
        }
        let rows = &self.targets[from * m..self.count * m];
        self.simd.run(
            #[inline(always)]
            || crate::fit::TargetStats::add_rows(stats, rows),
        );
    }

    /// Empties the run.
    pub(crate) fn clear(&mut self) {
        self.count = 0;
    }

    /// Adds the run to the unrolled accumulators of
    /// [`NormalEquations`](crate::NormalEquations): `gram` (banded, $E$ rows
    /// of `w` entries from the diagonal on, $E$ at least [`unrolled_side`]
    /// and `w` at least [`padded`] of the run's window) `+= psi_a psi_b`
    /// and `rhs` ($m \times E$ row-major) `+= psi_a f_k` for each sample in
    /// order. The lanes are independent, so the wider vectors of
    /// [`cyclic_simd::Dispatch::run`] halve the instructions with the same bits.
    pub(crate) fn add_to(&self, gram: &mut [f64], w: usize, rhs: &mut [f64], e: usize, m: usize) {
        self.simd.run(
            #[inline(always)]
            || self.add_to_baseline(gram, 0, w, rhs, e, m),
        );
    }

    /// The rows of the unrolled Gram matrix the run adds to.
    pub(crate) fn rows(&self) -> std::ops::Range<usize> {
        self.first..self.first + self.len
    }

    /// [`Run::add_to`] with only [`Run::rows`] of the Gram matrix in `band`
    /// (`len` rows of `w`, from row `first`): the same sums.
    pub(crate) fn add_to_rows(
        &self,
        band: &mut [f64],
        w: usize,
        rhs: &mut [f64],
        e: usize,
        m: usize,
    ) {
        self.simd.run(
            #[inline(always)]
            || self.add_to_baseline(band, self.first, w, rhs, e, m),
        );
    }

    /// Adds the run to `gram` (rows of `w` from the diagonal on), whose
    /// first row is row `row0` of the unrolled matrix.
    ///
    /// Row `a` of the run writes [`padded`]`(len - a)` entries, a width that
    /// falls by `LANES / 2` every `LANES / 2` rows: the rows are taken from
    /// the widest in groups of one width, each group with the width fixed
    /// (one test per row, no dispatch on its length).
    #[inline(always)]
    fn add_to_baseline(
        &self,
        gram: &mut [f64],
        row0: usize,
        w: usize,
        rhs: &mut [f64],
        e: usize,
        m: usize,
    ) {
        let (l, first, stride) = (self.len, self.first, self.stride);
        // The samples' rows, split once for every row of the run.
        let samples = self.psi[..self.count * stride].chunks_exact(stride);
        let rows = Rows {
            gram,
            at: (first - row0) * w,
            step: w,
            len: l,
            samples,
        };
        let (mut rows, mut a) = (rows, 0);
        // Rows longer than one pass, in passes of two chunks.
        while a < l && padded(l - a) > 3 * LANES {
            let at = rows.at + a * rows.step;
            let row = &mut rows.gram[at..at + padded(l - a)];
            // Sample s contributes psi[s][a] * psi[s][a + b] to row[b].
            accumulate(row, rows.samples.clone().map(|s| (s[a], &s[a..])));
            a += 1;
        }
        a = rows.of_width::<24>(a);
        a = rows.of_width::<20>(a);
        a = rows.of_width::<16>(a);
        a = rows.of_width::<12>(a);
        a = rows.of_width::<8>(a);
        rows.of_width::<4>(a);
        let targets = self.targets[..self.count * m].chunks_exact(m);
        let width = padded(l);
        for k in 0..m {
            let at = k * e + first;
            let row = &mut rhs[at..at + width];
            accumulate(
                row,
                rows.samples
                    .clone()
                    .zip(targets.clone())
                    .map(|(s, f)| (f[k], s)),
            );
        }
    }
}

/// The Gram rows of a run: row `a` starts at `at + a * step` of `gram`.
struct Rows<'g, 'p> {
    gram: &'g mut [f64],
    at: usize,
    step: usize,
    /// The run's window length.
    len: usize,
    samples: std::slice::ChunksExact<'p, f64>,
}

impl Rows<'_, '_> {
    /// Adds the samples to rows `a..` while their [`padded`] width is `W`
    /// (the caller has taken every wider row); returns the first row left.
    #[inline(always)]
    fn of_width<const W: usize>(&mut self, mut a: usize) -> usize {
        // padded(len - a) == W for len - a in (W - LANES / 2, W].
        while a < self.len && self.len - a > W - LANES / 2 {
            let at = self.at + a * self.step;
            // Sample s contributes psi[s][a] * psi[s][a + b] to row[b].
            lanes::<W, _>(
                &mut self.gram[at..at + W],
                0,
                self.samples.clone().map(|s| (s[a], &s[a..])),
            );
            a += 1;
        }
        a
    }
}

/// `row[b] += c_s * v_s[b]` for each `(c_s, v_s)` of `samples` in order
/// (`row` as long as [`padded`] gives, `v_s` at least as long), each entry
/// summed in a register.
#[inline(always)]
fn accumulate<'a, I>(row: &mut [f64], samples: I)
where
    I: Iterator<Item = (f64, &'a [f64])> + Clone,
{
    // A row of up to three chunks of LANES in one pass over the samples
    // (its entries side by side in registers), longer ones in passes of two
    // chunks while they fit: each sample's coefficient and loop step serve
    // the whole pass.
    match row.len() {
        4 => return lanes::<4, _>(row, 0, samples),
        8 => return lanes::<8, _>(row, 0, samples),
        12 => return lanes::<12, _>(row, 0, samples),
        16 => return lanes::<16, _>(row, 0, samples),
        20 => return lanes::<20, _>(row, 0, samples),
        24 => return lanes::<24, _>(row, 0, samples),
        _ => {}
    }
    let mut at = 0;
    while at + 2 * LANES <= row.len() {
        lanes::<{ 2 * LANES }, _>(&mut row[at..at + 2 * LANES], at, samples.clone());
        at += 2 * LANES;
    }
    if at + LANES <= row.len() {
        lanes::<LANES, _>(&mut row[at..at + LANES], at, samples.clone());
        at += LANES;
    }
    if at < row.len() {
        lanes::<{ LANES / 2 }, _>(&mut row[at..], at, samples);
    }
}

/// `chunk[t] += c_s * v_s[at + t]` for the `W` entries of `chunk`.
#[inline(always)]
fn lanes<'a, const W: usize, I>(chunk: &mut [f64], at: usize, samples: I)
where
    I: Iterator<Item = (f64, &'a [f64])>,
{
    let mut acc = [0.0; W];
    acc.copy_from_slice(chunk);
    for (c, v) in samples {
        let v = &v[at..at + W];
        for (t, &x) in acc.iter_mut().zip(v) {
            // One rounding instead of two, and one instruction on the
            // dispatched paths (as built, the C library's correctly rounded
            // `fma`: the same bits on every path).
            *t = c.mul_add(x, *t);
        }
    }
    chunk.copy_from_slice(&acc);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A run gives the bits of sample-by-sample accumulation, for windows
    /// whose rows take every pass width (4 to 24 entries in one pass, and
    /// longer rows in passes of 16, 8 and 4), down to one kernel (a row of
    /// 4) and at each width's ends (4, 5, 8, 9, 24, 25 kernels).
    #[test]
    fn run_matches_sample_by_sample_bits() {
        for l in [1, 2, 4, 5, 7, 8, 9, 13, 21, 24, 25, 40] {
            run_matches_sample_by_sample_bits_for(l);
        }
    }

    fn run_matches_sample_by_sample_bits_for(l: usize) {
        let (m, first) = (3, 2);
        let e = unrolled_side(first + 1, l);
        let w = band_width(first + 1, e);
        assert_eq!(w, padded(l));
        let mut reference_gram = vec![0.0; e * w];
        let mut reference_rhs = vec![0.0; m * e];
        // Non-trivial starting values, so the entry-first order matters.
        for (i, g) in reference_gram.iter_mut().enumerate() {
            *g = (i as f64 * 0.37).sin();
        }
        for (i, r) in reference_rhs.iter_mut().enumerate() {
            *r = (i as f64 * 0.11).cos();
        }
        let (mut gram, mut rhs) = (reference_gram.clone(), reference_rhs.clone());
        let mut run = Run::default();
        for s in 0..RUN {
            let psi: Vec<f64> = (0..l)
                .map(|a| ((s * l + a) as f64 * 0.7).sin().abs())
                .collect();
            let f: Vec<f64> = (0..m)
                .map(|k| ((s * m + k) as f64 * 1.3).cos() * 10.0)
                .collect();
            for a in 0..l {
                for b in a..l {
                    let g = &mut reference_gram[(first + a) * w + b - a];
                    *g = psi[a].mul_add(psi[b], *g);
                }
                for k in 0..m {
                    let r = &mut reference_rhs[k * e + first + a];
                    *r = psi[a].mul_add(f[k], *r);
                }
            }
            assert!(run.accepts(first, l));
            run.push(first, &psi, &f);
        }
        assert!(!run.accepts(first, l), "a full run takes no more");
        run.add_to(&mut gram, w, &mut rhs, e, m);
        assert!(
            gram.iter()
                .zip(&reference_gram)
                .all(|(a, b)| a.to_bits() == b.to_bits())
        );
        assert!(
            rhs.iter()
                .zip(&reference_rhs)
                .all(|(a, b)| a.to_bits() == b.to_bits())
        );
        run.clear();
        assert!(run.accepts(first + 1, l) && run.count() == 0);
    }
}
