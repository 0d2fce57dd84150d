//! Normal equations of a windowed basis from the samples' Chebyshev
//! moments, one set per nearest center.

use cyclic_basis::{MAX_NODES, QuadratureKey, WindowQuadrature};
use faer::Mat;

use crate::error::{Error, Result};
use crate::fit::{TargetStats, all_finite, check_dims};
use crate::normal::NormalEquations;

/// Lanes the per-sample sums are padded to (one AVX2 vector).
const LANES: usize = 4;

/// The sums that [`NormalEquations::add_window`] would take from the
/// normalised windows of a basis with uniform centers, kept as moments of
/// the samples' offsets from their nearest centers instead (the quadrature
/// of [`WindowQuadrature`], whose docs have the equations and the accuracy):
///
/// for each nearest center $k$, the Chebyshev moments
/// $M_{k,p} = \sum_s T_p(x_s)$ of its samples' offsets $x_s$, and for each
/// right-hand side $t$ the moments $R_{k,t,p} = \sum_s y_{s,t} T_p(x_s)$.
/// [`PhaseMoments::equations`] turns them into the Gram matrix and
/// right-hand sides of the window of $k$ (first kernel $f$, table class $c$,
/// [`WindowQuadrature::window_of`]),
///
/// $$G_{f+a,\, f+b} \mathrel{+}= \sum_{p < q_G} C^{(c)}_{ab,p} M_{k,p}, \qquad
///   r_{f+a,\, t} \mathrel{+}= \sum_{p < q_R} A^{(c)}_{a,p} R_{k,t,p}$$
///
/// (indices mod $N$ on the circle). A sample costs $q_G$ Chebyshev values
/// (17 for the default von Mises basis) and their sums into $1 + m$ rows,
/// instead of a window of $L = 21$ kernels and its $L (L + 1) / 2 + L m$
/// products. Consecutive samples with one nearest center (a run, about 8 at
/// 100 Hz) are summed apart and added to the totals when the center
/// changes, so each total's rounding grows with its runs rather than its
/// samples. The targets' statistics (for [`NormalEquations::solve`]'s
/// residual diagnostics) come from each run's sums shifted by its first
/// target, joined by Chan's update: no division per sample, no
/// cancellation for a target far from zero. Deterministic: the same
/// samples in the same order and the same merges give the same bits.
#[derive(Debug, Clone, PartialEq)]
pub struct PhaseMoments {
    /// The tables the moments are for (equal keys: equal tables, so equal
    /// node counts and widths).
    key: QuadratureKey,
    m: usize,
    /// Gram moments per center, padded to [`LANES`].
    gram_width: usize,
    /// Moments per right-hand side, padded to [`LANES`].
    rhs_width: usize,
    /// Per nearest center: `gram_width` Gram moments, then `m` rows of
    /// `rhs_width` right-hand-side moments.
    sums: Vec<f64>,
    /// The current run's sums (consecutive samples with one nearest
    /// center), added to `sums` when the center changes.
    run: Vec<f64>,
    /// The current run's center (`None` before the first sample).
    run_center: Option<usize>,
    /// The current run's target statistics, per right-hand side: the
    /// shift (the run's first target), the sums of the shifted targets
    /// $d = y - y_0$ and of $d^2$, and of $y^2$ (joined to `stats` by
    /// Chan's update when the run ends: the shift keeps the centred sum
    /// free of cancellation, and a sample costs no division).
    run_shift: Vec<f64>,
    run_shifted: Vec<f64>,
    run_shifted_sq: Vec<f64>,
    run_sq: Vec<f64>,
    run_count: usize,
    stats: Vec<TargetStats>,
    samples: usize,
}

impl PhaseMoments {
    /// Empty moments for the basis of `quadrature` and `n_rhs` right-hand
    /// sides.
    ///
    /// # Errors
    /// [`Error::EmptyDimension`] if `n_rhs` is zero.
    pub fn new(quadrature: &WindowQuadrature, n_rhs: usize) -> Result<Self> {
        let n = quadrature.n_kernels();
        check_dims(n, n_rhs)?;
        let gram_width = quadrature.gram_order().next_multiple_of(LANES);
        let rhs_width = quadrature.rhs_order().next_multiple_of(LANES);
        Ok(Self {
            key: quadrature.key(),
            m: n_rhs,
            gram_width,
            rhs_width,
            sums: vec![0.0; n * (gram_width + n_rhs * rhs_width)],
            run: vec![0.0; gram_width + n_rhs * rhs_width],
            run_center: None,
            run_shift: vec![0.0; n_rhs],
            run_shifted: vec![0.0; n_rhs],
            run_shifted_sq: vec![0.0; n_rhs],
            run_sq: vec![0.0; n_rhs],
            run_count: 0,
            stats: vec![TargetStats::default(); n_rhs],
            samples: 0,
        })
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

    /// Adds one sample: its nearest center `center` and offset `x` (from
    /// `window_offset` of [`cyclic_basis::VonMisesBasis`] or [`cyclic_basis::GaussianBasis`]) and one target per
    /// right-hand side. Allocation-free; on error nothing is added.
    ///
    /// Inlined, so that a caller's per-sample loop compiled for wider
    /// vectors ([`cyclic_simd::vectorized`]) takes the sums with it.
    ///
    /// # Errors
    /// [`Error::CenterIndex`] if `center >= N`; [`Error::TargetLength`];
    /// [`Error::OffsetRange`] for an offset outside $[-1, 1]$ (beyond
    /// [`OFFSET_SLACK`]; a non-finite one too), where the tables do not
    /// hold (an input further than half a spacing beyond an interval's ends:
    /// add its window to [`NormalEquations`] instead), and
    /// [`Error::NonFiniteTarget`], naming the sample's index.
    #[inline(always)]
    pub fn add(&mut self, center: usize, x: f64, targets: &[f64]) -> Result<()> {
        if center >= self.key.n_kernels
            || targets.len() != self.m
            || !offset_in_range(x)
            || !all_finite(targets)
        {
            return Err(self.rejection(center, x, targets));
        }
        let t = chebyshev(x, self.gram_width.max(self.rhs_width));
        if self.run_center != Some(center) {
            self.flush();
            self.run_center = Some(center);
            self.run_shift.copy_from_slice(targets);
        }
        let (gram, rhs) = self.run.split_at_mut(self.gram_width);
        for (s, &v) in gram.iter_mut().zip(&t) {
            *s += v;
        }
        for (row, &y) in rhs.chunks_exact_mut(self.rhs_width).zip(targets) {
            for (s, &v) in row.iter_mut().zip(&t) {
                *s += y * v;
            }
        }
        for ((((&y, &shift), d_sum), d_sq), y_sq) in targets
            .iter()
            .zip(&self.run_shift)
            .zip(&mut self.run_shifted)
            .zip(&mut self.run_shifted_sq)
            .zip(&mut self.run_sq)
        {
            let d = y - shift;
            *d_sum += d;
            *d_sq += d * d;
            *y_sq += y * y;
        }
        self.run_count += 1;
        self.samples += 1;
        Ok(())
    }

    /// Adds the current run to its center's sums (inlined into the
    /// callers' vector-compiled loops).
    #[inline(always)]
    fn flush(&mut self) {
        if self.run_count > 0 {
            let count = self.run_count;
            #[allow(clippy::cast_precision_loss)] // sample counts are far below 2^53
            let n = count as f64;
            for (t, stats) in self.stats.iter_mut().enumerate() {
                let (d_sum, d_sq) = (self.run_shifted[t], self.run_shifted_sq[t]);
                let run = TargetStats {
                    count,
                    sum_sq: self.run_sq[t],
                    mean: self.run_shift[t] + d_sum / n,
                    m2: (d_sq - d_sum * d_sum / n).max(0.0),
                };
                stats.merge(&run);
            }
            self.run_shifted.fill(0.0);
            self.run_shifted_sq.fill(0.0);
            self.run_sq.fill(0.0);
            self.run_count = 0;
        }
        if let Some(center) = self.run_center.take() {
            let stride = self.run.len();
            for (s, r) in self.sums[center * stride..(center + 1) * stride]
                .iter_mut()
                .zip(self.run.iter_mut())
            {
                *s += *r;
                *r = 0.0;
            }
        }
    }

    /// The error [`PhaseMoments::add`] reports for a sample it refuses.
    #[cold]
    fn rejection(&self, center: usize, x: f64, targets: &[f64]) -> Error {
        if center >= self.key.n_kernels {
            return Error::CenterIndex {
                center,
                n_kernels: self.key.n_kernels,
            };
        }
        if targets.len() != self.m {
            return Error::TargetLength {
                found: targets.len(),
                expected: self.m,
            };
        }
        if !offset_in_range(x) {
            return Error::OffsetRange {
                sample: self.samples,
                offset: x,
            };
        }
        let (rhs, &value) = targets
            .iter()
            .enumerate()
            .find(|(_, v)| !v.is_finite())
            .unwrap_or((0, &f64::NAN));
        Error::NonFiniteTarget {
            sample: self.samples,
            rhs,
            value,
        }
    }

    /// Adds the samples of `other` (same basis and right-hand sides): its
    /// moments entry by entry, its target statistics by Chan's update.
    ///
    /// # Errors
    /// [`Error::QuadratureMismatch`] if `other` is of another basis' tables,
    /// [`Error::TargetLength`] if the right-hand sides differ.
    pub fn merge(&mut self, mut other: Self) -> Result<()> {
        if other.key != self.key {
            return Err(Error::QuadratureMismatch {
                found: Some(other.key),
                expected: Some(self.key),
            });
        }
        if other.m != self.m {
            return Err(Error::TargetLength {
                found: other.m,
                expected: self.m,
            });
        }
        self.flush();
        other.flush();
        for (a, &b) in self.sums.iter_mut().zip(&other.sums) {
            *a += b;
        }
        for (s, o) in self.stats.iter_mut().zip(&other.stats) {
            s.merge(o);
        }
        self.samples += other.samples;
        Ok(())
    }

    /// The normal equations of the samples added (the type's docs), to be
    /// merged with others and solved as any. The open run is added to the
    /// totals first (as the next sample of another center would add it), so
    /// more samples may follow.
    ///
    /// # Errors
    /// [`Error::QuadratureMismatch`] if `quadrature` is not the one the
    /// moments were made for; nothing changes then.
    pub fn equations(&mut self, quadrature: &WindowQuadrature) -> Result<NormalEquations> {
        if quadrature.key() != self.key {
            return Err(Error::QuadratureMismatch {
                found: Some(quadrature.key()),
                expected: Some(self.key),
            });
        }
        // The open run joins the totals (the same sums as merging it later).
        self.flush();
        let (qg, qr) = (quadrature.gram_order(), quadrature.rhs_order());
        let (n, l) = (self.key.n_kernels, quadrature.window_len());
        let pairs = l * (l + 1) / 2;
        // Column-major N x N (upper triangle) and N x m.
        let mut upper = vec![0.0; n * n];
        let mut rhs = vec![0.0; n * self.m];
        let mut pair_sums = vec![0.0; pairs];
        let mut sums = vec![0.0; l];
        let stride = self.run.len();
        // Compiled for the widest vectors (per-lane multiplies and adds,
        // each entry's terms in moment order: the same bits).
        cyclic_simd::vectorized(
            #[inline(always)]
            || {
                for (center, block) in self.sums.chunks_exact(stride).enumerate() {
                    let (moments, rhs_moments) = block.split_at(self.gram_width);
                    // M_0 counts the samples: a center no sample had adds nothing.
                    if moments[0] == 0.0 {
                        continue;
                    }
                    let (first, class) = quadrature.window_of(center);
                    combine(
                        &moments[..qg],
                        quadrature.gram_coefficients(class),
                        &mut pair_sums,
                    );
                    // Entry (a, b) of the window is kernel pair (first + a,
                    // first + b) mod N, added to the upper triangle.
                    let mut pair = 0;
                    for a in 0..l {
                        let i = wrap(first + a, n);
                        for b in a..l {
                            let j = wrap(first + b, n);
                            upper[i.min(j) + n * i.max(j)] += pair_sums[pair];
                            pair += 1;
                        }
                    }
                    for (t, row) in rhs_moments.chunks_exact(self.rhs_width).enumerate() {
                        combine(&row[..qr], quadrature.rhs_coefficients(class), &mut sums);
                        for (a, &e) in sums.iter().enumerate() {
                            rhs[wrap(first + a, n) + n * t] += e;
                        }
                    }
                }
            },
        );
        let gram = Mat::from_fn(n, n, |i, j| upper[i + n * j]);
        let rhs = Mat::from_fn(n, self.m, |i, t| rhs[i + n * t]);
        NormalEquations::from_totals(gram, rhs, self.stats.clone(), self.samples)
    }
}

/// `out = sum_p moments[p] * coefficients[p]`, row $p$ of `coefficients`
/// being `out.len()` long, the terms added in moment order.
#[inline(always)]
fn combine(moments: &[f64], coefficients: &[f64], out: &mut [f64]) {
    out.fill(0.0);
    for (&m, row) in moments.iter().zip(coefficients.chunks_exact(out.len())) {
        for (o, &c) in out.iter_mut().zip(row) {
            *o += m * c;
        }
    }
}

/// $T_0(x), \dots, T_{w-1}(x)$ for `width` $w$ a multiple of [`LANES`] of at
/// least 8 (up to [`MAX_NODES`] rounded up), zeros after: $T_0 \dots T_4$ from
/// $T_2 = 2x^2 - 1$, $T_3 = 2x T_2 - x$, $T_4 = 2 T_2^2 - 1$, then four at a
/// time by $T_{p+4} = 2 T_4 T_p - T_{|p-4|}$ (from $2 T_m T_n = T_{m+n} +
/// T_{|m-n|}$), a recurrence along vectors instead of along one chain.
#[inline(always)]
fn chebyshev(x: f64, width: usize) -> [f64; MAX_NODES.next_multiple_of(LANES)] {
    let mut t = [0.0; MAX_NODES.next_multiple_of(LANES)];
    let t2 = 2.0 * x * x - 1.0;
    let t3 = 2.0 * x * t2 - x;
    let t4 = 2.0 * t2 * t2 - 1.0;
    let two_t4 = t4 + t4;
    t[..LANES].copy_from_slice(&[1.0, x, t2, t3]);
    let first_back = [t4, t3, t2, x];
    for i in 0..LANES {
        t[LANES + i] = two_t4 * t[i] - first_back[i];
    }
    let mut p = 2 * LANES;
    while p < width.min(t.len()) {
        for i in p..p + LANES {
            t[i] = two_t4 * t[i - LANES] - t[i - 2 * LANES];
        }
        p += LANES;
    }
    t
}

/// How far past $\pm 1$ an offset may be (the rounding of a phase half a
/// spacing from two centers): $10^{-9}$.
pub const OFFSET_SLACK: f64 = 1e-9;

/// Whether `x` is an offset from a nearest center, $|x| \le 1$ within
/// [`OFFSET_SLACK`] (`false` for NaN).
#[inline(always)]
fn offset_in_range(x: f64) -> bool {
    x.abs() <= 1.0 + OFFSET_SLACK
}

/// `index mod n` for `index < 2 n` (a window index past the last kernel).
#[inline(always)]
fn wrap(index: usize, n: usize) -> usize {
    if index >= n { index - n } else { index }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::WindowedBasis;
    use cyclic_basis::{BasisConfig, VonMisesBasis};

    /// A deterministic stream of uniform values in [0, 1).
    fn uniform(seed: u64) -> impl FnMut() -> f64 {
        let mut state = seed;
        move || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            #[allow(clippy::cast_precision_loss)]
            let v = (state >> 11) as f64 / (1u64 << 53) as f64;
            v
        }
    }

    /// The moments' and the windows' equations of the same samples (phases
    /// on the circle, a few hundred samples per cycle), each against
    /// compensated sums of the exact windows' products: the largest
    /// difference of the Gram entries relative to the largest entry, and of
    /// the right-hand sides relative to theirs.
    fn agreement(n: usize, width_factor: f64, samples: usize) -> ((f64, f64), (f64, f64)) {
        let basis = VonMisesBasis::new(BasisConfig {
            n_kernels: n,
            width_factor,
            ..Default::default()
        })
        .unwrap();
        let quadrature = basis.window_quadrature().unwrap();
        let mut next = uniform(7 + n as u64);
        let mut moments = PhaseMoments::new(&quadrature, 2).unwrap();
        let mut windows = NormalEquations::new(n, 2).unwrap();
        let mut psi = vec![0.0; basis.window_len()];
        // Compensated (Neumaier) sums of the same products: the reference.
        let mut reference = vec![(0.0_f64, 0.0_f64); n * n + 2 * n];
        let add = |cell: &mut (f64, f64), v: f64| {
            let (s, c) = *cell;
            let t = s + v;
            let c = if s.abs() >= v.abs() {
                c + ((s - t) + v)
            } else {
                c + ((v - t) + s)
            };
            *cell = (t, c);
        };
        let mut phi = 0.0;
        for _ in 0..samples {
            // Steps of a few hundred samples per cycle, as in a recording.
            phi = (phi + 0.03 * next()) % std::f64::consts::TAU;
            let targets = [phi.sin() + 0.3 * next(), 2.0 * (3.0 * phi).cos()];
            let (center, x) = basis.window_offset(phi).unwrap();
            moments.add(center, x, &targets).unwrap();
            let first = basis.normalized_window_into(phi, &mut psi).unwrap();
            assert_eq!(quadrature.window_of(center).0, first);
            windows.add_window(first, &psi, &targets).unwrap();
            let l = psi.len();
            for a in 0..l {
                let i = (first + a) % n;
                for b in 0..l {
                    let j = (first + b) % n;
                    add(&mut reference[i * n + j], psi[a] * psi[b]);
                }
                for (t, &y) in targets.iter().enumerate() {
                    add(&mut reference[n * n + t * n + i], psi[a] * y);
                }
            }
        }
        let g_ref = Mat::from_fn(n, n, |i, j| reference[i * n + j].0 + reference[i * n + j].1);
        let r_ref = Mat::from_fn(n, 2, |i, t| {
            let (s, c) = reference[n * n + t * n + i];
            s + c
        });
        let (g_m, r_m) = moments.equations(&quadrature).unwrap().totals();
        let (g_w, r_w) = windows.totals();
        let largest = |m: &Mat<f64>| {
            (0..m.nrows())
                .flat_map(|i| (0..m.ncols()).map(move |j| (i, j)))
                .map(|(i, j)| m[(i, j)].abs())
                .fold(0.0, f64::max)
        };
        let difference = |a: &Mat<f64>, b: &Mat<f64>| {
            (0..a.nrows())
                .flat_map(|i| (0..a.ncols()).map(move |j| (i, j)))
                .map(|(i, j)| (a[(i, j)] - b[(i, j)]).abs())
                .fold(0.0, f64::max)
        };
        (
            (
                difference(&g_m, &g_ref) / largest(&g_ref),
                difference(&r_m, &r_ref) / largest(&r_ref),
            ),
            (
                difference(&g_w, &g_ref) / largest(&g_ref),
                difference(&r_w, &r_ref) / largest(&r_ref),
            ),
        )
    }

    /// Over 50,000 samples the moments' Gram entries and right-hand sides
    /// are within a few dozen units of rounding of exactly summed products
    /// of the exact windows (relative to the largest entry), closer than
    /// the windowed sums themselves (measured: Gram 8-18 against 33-81,
    /// right-hand sides 3-7 against 43-147 units).
    #[test]
    fn moments_give_the_sums_of_the_windows_products() {
        for (n, wf) in [
            (50, 1.0),
            (50, 2.5),
            (25, 1.0),
            (100, 1.0),
            (50, 0.5),
            (30, 3.0),
        ] {
            let ((gram, rhs), (gram_windows, rhs_windows)) = agreement(n, wf, 50_000);
            let units = |v: f64| v / f64::EPSILON;
            assert!(units(gram) < 40.0, "{n} {wf}: Gram {}", units(gram));
            assert!(units(rhs) < 16.0, "{n} {wf}: rhs {}", units(rhs));
            assert!(gram < gram_windows && rhs < rhs_windows, "{n} {wf}");
        }
    }

    fn default_basis() -> (VonMisesBasis, WindowQuadrature) {
        let basis = VonMisesBasis::new(BasisConfig::default()).unwrap();
        let quadrature = basis.window_quadrature().unwrap();
        (basis, quadrature)
    }

    /// Samples of two cycles' worth of phases with targets `f(phi)`.
    fn fill(
        basis: &VonMisesBasis,
        moments: &mut PhaseMoments,
        windows: &mut NormalEquations,
        phases: impl Iterator<Item = f64>,
        f: impl Fn(f64) -> [f64; 2],
    ) {
        let mut psi = vec![0.0; basis.window_len()];
        for phi in phases {
            let targets = f(phi);
            let (center, x) = basis.window_offset(phi).unwrap();
            moments.add(center, x, &targets).unwrap();
            let first = basis.normalized_window_into(phi, &mut psi).unwrap();
            windows.add_window(first, &psi, &targets).unwrap();
        }
    }

    /// The solved weights and diagnostics agree with the windowed
    /// equations' (the diagnostics where the normal equations' residuals are
    /// accurate; an exact fit's are recomputed by the exact pass either way).
    #[test]
    fn solves_like_the_windowed_equations() {
        let (basis, quadrature) = default_basis();
        let mut moments = PhaseMoments::new(&quadrature, 2).unwrap();
        let mut windows = NormalEquations::new(50, 2).unwrap();
        let phases = (0..4000).map(|j| 0.0031 * f64::from(j));
        let wave = |phi: f64| 3.0 + phi.sin() + 0.2 * (5.0 * phi).cos() + 0.01 * (37.0 * phi).sin();
        fill(&basis, &mut moments, &mut windows, phases, |phi| {
            [wave(phi), basis_target(&basis, phi)]
        });
        let cfg = crate::RegressionConfig::default();
        let equations = moments.equations(&quadrature).unwrap();
        let from_moments = equations.solve(&cfg).unwrap();
        let from_windows = windows.solve(&cfg).unwrap();
        for (a, b) in from_moments.iter().zip(&from_windows) {
            let scale = b.weights.iter().fold(0.0_f64, |m, w| m.max(w.abs()));
            for (wa, wb) in a.weights.iter().zip(&b.weights) {
                assert!((wa - wb).abs() <= 1e-9 * scale, "{wa} vs {wb}");
            }
        }
        let (da, db) = (&from_moments[0].diagnostics, &from_windows[0].diagnostics);
        assert!(
            (da.r_squared - db.r_squared).abs() < 1e-9,
            "{da:?} vs {db:?}"
        );
        assert!(
            (da.residual_rms - db.residual_rms).abs() <= 1e-6 * db.residual_rms,
            "{da:?} vs {db:?}"
        );
        assert_eq!(da.samples, 4000);
        assert_eq!(moments.samples(), 4000);
    }

    /// The targets' statistics from the runs' shifted sums: the mean and
    /// centred sum of squares of a target far from zero, against two exact
    /// passes.
    #[test]
    fn statistics_of_a_target_far_from_zero() {
        let (basis, quadrature) = default_basis();
        let mut moments = PhaseMoments::new(&quadrature, 1).unwrap();
        let values: Vec<f64> = (0..5000)
            .map(|j| 1e6 + (0.01 * f64::from(j)).sin())
            .collect();
        for (j, &y) in values.iter().enumerate() {
            let (center, x) = basis
                .window_offset(0.004 * f64::from(u16::try_from(j).unwrap()))
                .unwrap();
            moments.add(center, x, &[y]).unwrap();
        }
        moments.flush();
        let n = 5000.0;
        let mean = values.iter().map(|y| y - 1e6).sum::<f64>() / n + 1e6;
        let m2: f64 = values.iter().map(|y| (y - mean) * (y - mean)).sum();
        let s = moments.stats[0];
        assert_eq!(s.count, 5000);
        assert!((s.mean - mean).abs() < 1e-9, "{} vs {mean}", s.mean);
        assert!((s.m2 - m2).abs() < 1e-9 * m2, "{} vs {m2}", s.m2);
    }

    /// A target the basis represents exactly: weights 0.1 i.
    fn basis_target(basis: &VonMisesBasis, phi: f64) -> f64 {
        let mut psi = vec![0.0; 50];
        basis.normalized_into(phi, &mut psi).unwrap();
        psi.iter()
            .enumerate()
            .map(|(i, p)| 0.1 * f64::from(u8::try_from(i).unwrap()) * p)
            .sum()
    }

    /// Split and merged, or with the last run still open, the sums are
    /// those of one pass to rounding, whatever the split.
    #[test]
    fn merged_parts_and_open_runs_give_the_whole() {
        let (basis, quadrature) = default_basis();
        let phases: Vec<f64> = (0..3000).map(|j| 0.0047 * f64::from(j)).collect();
        let targets = |phi: f64| [phi.cos(), 0.5 * (2.0 * phi).sin() - 3.0];
        let mut whole = PhaseMoments::new(&quadrature, 2).unwrap();
        let mut unused = NormalEquations::new(50, 2).unwrap();
        fill(
            &basis,
            &mut whole,
            &mut unused,
            phases.iter().copied(),
            targets,
        );
        let mut merged = PhaseMoments::new(&quadrature, 2).unwrap();
        for part in phases.chunks(777) {
            let mut piece = PhaseMoments::new(&quadrature, 2).unwrap();
            let mut unused = NormalEquations::new(50, 2).unwrap();
            fill(
                &basis,
                &mut piece,
                &mut unused,
                part.iter().copied(),
                targets,
            );
            merged.merge(piece).unwrap();
        }
        assert_eq!(merged.samples(), whole.samples());
        // `whole` still has its last run open: `equations` adds it first.
        let (g_a, r_a) = whole.equations(&quadrature).unwrap().totals();
        let (g_b, r_b) = merged.equations(&quadrature).unwrap().totals();
        for i in 0..50 {
            for j in i..50 {
                assert!((g_a[(i, j)] - g_b[(i, j)]).abs() < 1e-12 * g_a[(i, i)].max(1.0));
            }
            for t in 0..2 {
                assert!((r_a[(i, t)] - r_b[(i, t)]).abs() < 1e-11, "{i} {t}");
            }
        }
        // The targets' statistics: the same to rounding however grouped.
        for (a, b) in whole.stats.iter().zip(&merged.stats) {
            assert_eq!(a.count, b.count);
            assert!((a.mean - b.mean).abs() < 1e-13, "{a:?} {b:?}");
            assert!((a.m2 - b.m2).abs() < 1e-12 * a.m2, "{a:?} {b:?}");
            assert!(
                (a.sum_sq - b.sum_sq).abs() < 1e-12 * a.sum_sq,
                "{a:?} {b:?}"
            );
        }
    }

    #[test]
    fn bad_samples_and_mismatched_tables_are_typed_errors() {
        let (_, quadrature) = default_basis();
        let mut moments = PhaseMoments::new(&quadrature, 2).unwrap();
        moments.add(3, 0.25, &[1.0, 2.0]).unwrap();
        assert!(matches!(
            moments.add(50, 0.0, &[1.0, 2.0]),
            Err(Error::CenterIndex {
                center: 50,
                n_kernels: 50
            })
        ));
        assert!(matches!(
            moments.add(0, 0.0, &[1.0]),
            Err(Error::TargetLength {
                found: 1,
                expected: 2
            })
        ));
        // Offsets outside [-1, 1], where the tables do not hold.
        for x in [f64::NAN, 1.5, -1.0 - 1e-6, 3.0] {
            assert!(matches!(
                moments.add(0, x, &[1.0, 2.0]),
                Err(Error::OffsetRange { sample: 1, .. })
            ));
        }
        // Within rounding of the ends is an offset.
        let mut edge = moments.clone();
        edge.add(0, 1.0 + 1e-12, &[1.0, 2.0]).unwrap();
        assert!(matches!(
            moments.add(0, 0.0, &[1.0, f64::INFINITY]),
            Err(Error::NonFiniteTarget {
                sample: 1,
                rhs: 1,
                ..
            })
        ));
        // Nothing of a refused sample was added.
        assert_eq!(moments.samples(), 1);
        assert!(matches!(
            PhaseMoments::new(&quadrature, 0),
            Err(Error::EmptyDimension { .. })
        ));
        let other = PhaseMoments::new(&quadrature, 3).unwrap();
        assert!(matches!(
            moments.merge(other),
            Err(Error::TargetLength { .. })
        ));
        let narrow = VonMisesBasis::new(BasisConfig {
            width_factor: 2.5,
            ..Default::default()
        })
        .unwrap()
        .window_quadrature()
        .unwrap();
        assert!(matches!(
            moments.equations(&narrow),
            Err(Error::QuadratureMismatch { .. })
        ));
        let elsewhere = PhaseMoments::new(&narrow, 2).unwrap();
        assert!(matches!(
            moments.merge(elsewhere),
            Err(Error::QuadratureMismatch { .. })
        ));
        // A slightly other width with the same window length and node counts
        // is another basis too.
        let close = VonMisesBasis::new(BasisConfig {
            width_factor: 1.01,
            ..Default::default()
        })
        .unwrap();
        let close_q = close.window_quadrature().unwrap();
        assert_eq!(close.window_len(), quadrature.window_len());
        assert_eq!(
            (close_q.gram_order(), close_q.rhs_order()),
            (quadrature.gram_order(), quadrature.rhs_order())
        );
        assert!(matches!(
            moments.equations(&close_q),
            Err(Error::QuadratureMismatch { .. })
        ));
        // The refused calls changed nothing.
        assert_eq!(moments.samples(), 1);
        assert!(moments.equations(&quadrature).is_ok());
    }

    /// `fit_moment_weights` gives the windows' weights to rounding, on an
    /// interval with samples past its ends (those within half a spacing of
    /// it through the end classes' tables, those further through their
    /// windows) and
    /// on the circle, and refuses another basis' quadrature.
    #[test]
    fn moment_weights_match_the_windowed_weights() {
        use crate::{Mode, RegressionConfig, fit_moment_weights, fit_windowed_weights};
        use cyclic_basis::{GaussianBasis, GaussianConfig};
        let cfg = RegressionConfig::default();
        let close = |a: &[f64], b: &[f64]| {
            let scale = b.iter().fold(0.0_f64, |m, w| m.max(w.abs()));
            a.iter().zip(b).all(|(x, y)| (x - y).abs() <= 1e-9 * scale)
        };
        let gaussian = GaussianBasis::new(GaussianConfig::default(), 0.5, 6.5).unwrap();
        let q = gaussian.window_quadrature().unwrap();
        // Samples from before the interval to past its end.
        let s: Vec<f64> = (0..2600).map(|j| 0.3 + 0.0025 * f64::from(j)).collect();
        let f: Vec<f64> = s
            .iter()
            .map(|&v| (1.3 * v).sin() * v + 0.1 * v * v)
            .collect();
        let by_moments = fit_moment_weights(&gaussian, &q, &s, &f, &cfg).unwrap();
        let by_windows = fit_windowed_weights(&gaussian, &s, &f, &cfg).unwrap();
        assert!(
            close(&by_moments, &by_windows),
            "{by_moments:?}\n{by_windows:?}"
        );
        let (basis, circle) = default_basis();
        let phases: Vec<f64> = (0..3000).map(|j| 0.0041 * f64::from(j)).collect();
        let targets: Vec<f64> = phases.iter().map(|p| (2.0 * p).cos() + 0.3).collect();
        let by_moments = fit_moment_weights(&basis, &circle, &phases, &targets, &cfg).unwrap();
        let by_windows = fit_windowed_weights(&basis, &phases, &targets, &cfg).unwrap();
        assert!(close(&by_moments, &by_windows));
        // Another basis' tables (a Gaussian basis with the von Mises
        // window length too); the other modes go through the windows.
        assert!(matches!(
            fit_moment_weights(&basis, &q, &phases, &targets, &cfg),
            Err(Error::QuadratureMismatch { .. })
        ));
        let same_length = GaussianBasis::new(
            GaussianConfig {
                n_kernels: 50,
                width_factor: 1.15,
            },
            0.0,
            7.0,
        )
        .unwrap();
        assert_eq!(same_length.window_len(), basis.window_len());
        let same_length_q = same_length.window_quadrature().unwrap();
        assert!(matches!(
            fit_moment_weights(&basis, &same_length_q, &phases, &targets, &cfg),
            Err(Error::QuadratureMismatch { .. })
        ));
        let lwr = RegressionConfig {
            mode: Mode::Lwr,
            ..cfg.clone()
        };
        assert_eq!(
            fit_moment_weights(&basis, &circle, &phases, &targets, &lwr).unwrap(),
            fit_windowed_weights(&basis, &phases, &targets, &lwr).unwrap()
        );
        // The inputs' checks are the windowed fit's.
        let mut bad = targets.clone();
        bad[7] = f64::NAN;
        assert_eq!(
            fit_moment_weights(&basis, &circle, &phases, &bad, &cfg)
                .unwrap_err()
                .to_string(),
            fit_windowed_weights(&basis, &phases, &bad, &cfg)
                .unwrap_err()
                .to_string()
        );
    }

    /// The vector recurrence gives the Chebyshev values (against cos(p acos x)).
    #[test]
    fn chebyshev_values() {
        for step in 0..=100 {
            let x = -1.0 + 0.02 * f64::from(step);
            let t = chebyshev(x, 20);
            for (p, &v) in t.iter().enumerate().take(20) {
                let exact = (f64::from(u8::try_from(p).unwrap()) * x.acos()).cos();
                assert!((v - exact).abs() < 1e-13, "T{p}({x}) = {v} vs {exact}");
            }
            assert!(t[20..].iter().all(|&v| v == 0.0));
        }
    }
}
