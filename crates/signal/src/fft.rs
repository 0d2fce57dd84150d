//! Autocorrelation sums by FFT.
//!
//! The autocorrelation sums $s_k = \sum_{i < W - k} y_i\\,y_{i+k}$, $k \le K$,
//! come from the circular ones of $y$ zero-padded to a length $n \ge W$:
//! the inverse transform of $|Y|^2$ is
//! $c_k = \sum_i y_i\\,y_{(i+k) \bmod n} = s_k + s_{n-k}$, and the wrapped
//! part $s_{n-k} = \sum_{j < W + k - n} y_j\\,y_{j+n-k}$ (no term at all when
//! $W + k \le n$) is summed directly and taken off. The length is the power
//! of two at least $W$ or five times a power of two, whichever the estimated
//! instructions of the transforms and the wrapped terms favour: for the
//! rough period's lags $K \le W/3$ at most two thirds of the length a
//! linear correlation by padding to $2W$ would need. Two real windows share
//! one complex transform (real and imaginary part).
//!
//! The transforms are [`rustfft`]'s: its radix-4, radix-5 and split kernels,
//! with AVX where the processor has it, take about a third of the
//! instructions of a plain radix-2 transform (1024 points: about 20 k
//! instructions forwards). Its plan for a length is fixed (the same
//! algorithms, in the same order, on one machine), so the same input gives
//! the same bits; the wrapped terms are summed in index order. Its AVX
//! kernels are chosen at run time and may fuse multiplies and adds, so a
//! processor without AVX can give other last bits of the sums (about
//! $10^{-16}$ of $s_0$), and so the rough period may differ in its last
//! bits between machines (it sets window lengths, rounded to whole samples,
//! and relative thresholds; `cyclic analyze` reports it). Same machine, same
//! bits still holds. Why a dependency: a transform of comparable speed is
//! several hundred lines of hand-written kernels.

use std::sync::{Arc, Mutex, OnceLock, PoisonError};

use rustfft::{Fft, FftPlanner, num_complex::Complex};

/// Largest transform length whose plans are made once per process and
/// shared (the rough period transforms at most `MAX_ACF_SAMPLES` samples);
/// a longer one is planned per [`Autocorrelation`].
const SHARED_SIZE: usize = crate::rough_period::MAX_ACF_SAMPLES;

/// Number of shared plans: lengths `1, 2, 4, ..., SHARED_SIZE`.
const SHARED_PLANS: usize = SHARED_SIZE.trailing_zeros() as usize + 1;

/// A forward and an inverse (unscaled) transform of one length.
#[derive(Clone)]
struct Plan {
    forward: Arc<dyn Fft<f64>>,
    inverse: Arc<dyn Fft<f64>>,
}

impl Plan {
    /// Plans both directions of length `n`, through one planner per process
    /// (so the lengths share their inner transforms and twiddles).
    fn new(n: usize) -> Self {
        static PLANNER: OnceLock<Mutex<FftPlanner<f64>>> = OnceLock::new();
        let mut planner = PLANNER
            .get_or_init(|| Mutex::new(FftPlanner::new()))
            .lock()
            .unwrap_or_else(PoisonError::into_inner);
        Self {
            forward: planner.plan_fft_forward(n),
            inverse: planner.plan_fft_inverse(n),
        }
    }

    /// Scratch both directions need at most.
    fn scratch_len(&self) -> usize {
        self.forward
            .get_inplace_scratch_len()
            .max(self.inverse.get_inplace_scratch_len())
    }
}

/// The plan of length `n` (a power of two or five times one): shared up to
/// [`SHARED_SIZE`] (five times: up to `5 / 4` of it), made on first use.
fn plan(n: usize) -> Plan {
    static POWERS: [OnceLock<Plan>; SHARED_PLANS] = [const { OnceLock::new() }; SHARED_PLANS];
    static FIVES: [OnceLock<Plan>; SHARED_PLANS] = [const { OnceLock::new() }; SHARED_PLANS];
    let table = if n.is_power_of_two() {
        &POWERS
    } else if n.is_multiple_of(5) && (n / 5).is_power_of_two() {
        &FIVES
    } else {
        return Plan::new(n);
    };
    match table.get(n.trailing_zeros() as usize) {
        Some(cell) if n <= 2 * SHARED_SIZE => cell.get_or_init(|| Plan::new(n)).clone(),
        _ => Plan::new(n),
    }
}

/// Transform length for two signals of lengths `len` with `lags` sums
/// each: the power of two at least the longer, or five times a power of
/// two at least it (`5/8` or `5/4` of that power), whichever costs the
/// fewest instructions by [`cost`].
fn transform_length(signals: [(usize, usize); 2]) -> usize {
    let longest = signals[0].0.max(signals[1].0);
    let power = longest.next_power_of_two().max(2);
    let mut best = (cost(power, signals), power);
    for five in [5 * power / 8, 5 * power / 4] {
        if five >= longest && five >= 2 && five.is_multiple_of(5) {
            best = best.min((cost(five, signals), five));
        }
    }
    best.1
}

/// Estimated instructions (times 100) of one pair's sums at transform
/// length `n` (a power of two or five times one): two transforms of about
/// `2 n log2 n` (`2.2 n log2 n` at five times a power of two; measured for
/// the AVX kernels) and one for each wrapped term of [`subtract_wrapped`].
/// Integers only, so the choice is the same on every machine.
fn cost(n: usize, signals: [(usize, usize); 2]) -> usize {
    let (per, log2) = if n.is_power_of_two() {
        (200, 100 * n.trailing_zeros() as usize)
    } else {
        (220, 100 * (n / 5).trailing_zeros() as usize + 232)
    };
    let transforms = 2 * per * n * log2 / 100;
    let wrapped: usize = signals
        .iter()
        .map(|&(len, lags)| {
            let h = (len + lags).saturating_sub(n + 1);
            h * (h + 1) / 2
        })
        .sum();
    transforms + 100 * wrapped
}

/// Reusable buffers for autocorrelations (grown to the longest signal
/// seen, a shorter signal uses the leading part); a caller keeps one from
/// call to call.
#[derive(Default)]
pub(crate) struct Autocorrelation {
    /// The transform's data.
    buf: Vec<Complex<f64>>,
    /// The transforms' scratch.
    scratch: Vec<Complex<f64>>,
}

impl Autocorrelation {
    /// No buffers yet (they grow on first use).
    pub(crate) const fn empty() -> Self {
        Self {
            buf: Vec::new(),
            scratch: Vec::new(),
        }
    }

    /// Writes `s_k` for `k = 0 .. out.len()` (`out.len()` at most
    /// `y.len()`).
    pub(crate) fn sums(&mut self, y: &[f64], out: &mut [f64]) {
        self.sums_pair(y, &[], out, &mut []);
    }

    /// Sums of two signals at once: `a` in the real and `b` in the imaginary
    /// part. Both power spectra are real and even, so one forward and one
    /// inverse transform give both autocorrelations:
    /// $|A_k|^2 + |B_k|^2 = \tfrac12(|Z_k|^2 + |Z_{N-k}|^2)$ split as
    /// $|A_k|^2 = \tfrac14|Z_k + \bar Z_{N-k}|^2$, $|B_k|^2 = \tfrac14|Z_k - \bar Z_{N-k}|^2$.
    pub(crate) fn sums_pair(&mut self, a: &[f64], b: &[f64], out_a: &mut [f64], out_b: &mut [f64]) {
        let n = transform_length([(a.len(), out_a.len()), (b.len(), out_b.len())]);
        let plan = self.load(n, a, b);
        let buf = &mut self.buf[..n];
        cyclic_simd::vectorized(
            #[inline(always)]
            || pair_power(buf),
        );
        plan.inverse.process_with_scratch(buf, &mut self.scratch);
        cyclic_simd::vectorized(
            #[inline(always)]
            || {
                let scale = 1.0 / n as f64;
                for (o, z) in out_a.iter_mut().zip(buf.iter()) {
                    *o = z.re * scale;
                }
                for (o, z) in out_b.iter_mut().zip(buf.iter()) {
                    *o = z.im * scale;
                }
                subtract_wrapped(a, n, out_a);
                subtract_wrapped(b, n, out_b);
            },
        );
    }

    /// `a` (real part) and `b` (imaginary part) zero-padded to `n`,
    /// transformed forwards (the buffers grown to `n` if shorter); the plan
    /// of length `n`.
    fn load(&mut self, n: usize, a: &[f64], b: &[f64]) -> Plan {
        let plan = plan(n);
        let buf = crate::util::stale_prefix(&mut self.buf, n, Complex::new(0.0, 0.0));
        cyclic_simd::vectorized(
            #[inline(always)]
            || {
                let zero = Complex::new(0.0, 0.0);
                let (a, b) = (&a[..a.len().min(n)], &b[..b.len().min(n)]);
                let (both, rest) = buf.split_at_mut(a.len().min(b.len()));
                for ((z, &va), &vb) in both.iter_mut().zip(a).zip(b) {
                    *z = Complex::new(va, vb);
                }
                // One of `a`, `b` goes on, then zeros.
                let longer = if a.len() > b.len() { a } else { b };
                let tail = longer.get(both.len()..).unwrap_or(&[]);
                let (some, zeros) = rest.split_at_mut(tail.len());
                for (z, &v) in some.iter_mut().zip(tail) {
                    *z = if a.len() > b.len() {
                        Complex::new(v, 0.0)
                    } else {
                        Complex::new(0.0, v)
                    };
                }
                zeros.fill(zero);
            },
        );
        let need = plan.scratch_len();
        if self.scratch.len() < need {
            self.scratch.resize(need, Complex::new(0.0, 0.0));
        }
        plan.forward.process_with_scratch(buf, &mut self.scratch);
        plan
    }
}

/// The two power spectra of [`Autocorrelation::sums_pair`] from the
/// transform `buf` of `a + i b`, in place as `|A|^2 + i |B|^2`.
///
/// With $s = Z_k + Z_{n-k}$ and $d = Z_k - Z_{n-k}$ (componentwise),
/// $A_k = (\mathrm{Re}\,s + i\,\mathrm{Im}\,d)/2$ and
/// $B_k = (\mathrm{Im}\,s - i\,\mathrm{Re}\,d)/2$, so
/// $|A_k|^2 = ((\mathrm{Re}\,s)^2 + (\mathrm{Im}\,d)^2)/4$ and
/// $|B_k|^2 = ((\mathrm{Im}\,s)^2 + (\mathrm{Re}\,d)^2)/4$ (halving and
/// quartering are exact while the squares neither overflow nor fall below
/// the normal range, i.e. for parts between about $10^{-146}$ and
/// $10^{154}$ in magnitude, so there these are the bits of squaring the
/// halved parts; beyond, either form loses the value to infinity or to
/// subnormal rounding). Bins `k` and `n - k` get the same value (the sums' terms
/// commute, the differences only change sign before they are squared), so
/// the spectra are exactly even; two bins are done side by side.
#[inline(always)]
fn pair_power(buf: &mut [Complex<f64>]) {
    let n = buf.len();
    // Bin 0 is its own partner, and so is bin n / 2 of an even length
    // (an odd one, 5 points, pairs every other bin).
    buf[0] = bin_power(buf[0], buf[0]);
    let half = n.div_ceil(2);
    if n.is_multiple_of(2) {
        buf[half] = bin_power(buf[half], buf[half]);
    }
    // Bins `k` and `n - k`, `0 < k < n / 2`: the lower half forwards
    // against the upper half backwards, two bins at a time.
    let (lo, hi) = buf.split_at_mut(half);
    let (lo, hi) = (&mut lo[1..], &mut hi[1 - n % 2..]);
    let (lo_pairs, lo_rest) = lo.as_chunks_mut::<2>();
    let (hi_rest, hi_pairs) = hi.as_rchunks_mut::<2>();
    // By index, so the loop has one count (the halves are equally long).
    let pairs = lo_pairs.len().min(hi_pairs.len());
    for i in 0..pairs {
        let (l, h) = (&mut lo_pairs[i], &mut hi_pairs[pairs - 1 - i]);
        let (p0, p1) = (bin_power(l[0], h[1]), bin_power(l[1], h[0]));
        *l = [p0, p1];
        *h = [p1, p0];
    }
    // At most one bin is left, the middle one of the pairs.
    for (zk, zm) in lo_rest.iter_mut().zip(hi_rest.iter_mut().rev()) {
        let p = bin_power(*zk, *zm);
        (*zk, *zm) = (p, p);
    }
}

/// `|A_k|^2 + i |B_k|^2` of [`pair_power`] from `z = Z_k` and `w = Z_{n-k}`.
#[inline(always)]
fn bin_power(z: Complex<f64>, w: Complex<f64>) -> Complex<f64> {
    let (sr, si) = (z.re + w.re, z.im + w.im);
    let (dr, di) = (z.re - w.re, z.im - w.im);
    Complex::new(0.25 * (sr * sr + di * di), 0.25 * (si * si + dr * dr))
}

/// Takes the wrapped part of the circular sums off `out` (`out[k]` holding
/// $c_k$ for `y` zero-padded to `n >= y.len()`, `out` at most `n` long):
///
/// $$s_k = c_k - \sum_{j < h_k} y_j\,y_{W - h_k + j}, \quad h_k = W + k - n,$$
///
/// the terms taken off one by one in order of `j` (lag `k` wraps from
/// `n + 1 - W` on, with one term more per lag). Four consecutive lags
/// `k .. k + 3` (`h, .., h + 3` terms) pair `y_j` with the four consecutive
/// values from `y_{W - h - 3 + j}` (the last lag's partner first), so they
/// run as four lanes of one vector over the `h` terms all four have; then
/// lag `k + q` takes its `q` terms more (`y_{h + t}` against the last
/// three values), and the lags short of a whole four their terms one by
/// one.
#[inline(always)]
fn subtract_wrapped(y: &[f64], n: usize, out: &mut [f64]) {
    let (w, lags) = (y.len(), out.len());
    // Lag `k` wraps when `w + k > n`, i.e. from `n + 1 - w` on.
    let Some(wrapped) = (w + lags).checked_sub(n + 1) else {
        return;
    };
    let (quads, rest) = out[lags - wrapped..].as_chunks_mut::<4>();
    let last = first_three(&y[w.saturating_sub(3)..]);
    for (i, o) in quads.iter_mut().enumerate() {
        let h = 4 * i + 1;
        // Lane `p` is the quad's lag `3 - p`.
        let mut lanes = [o[3], o[2], o[1], o[0]];
        for (&yj, v) in y[..h].iter().zip(y[w - h - 3..].array_windows::<4>()) {
            for p in 0..4 {
                lanes[p] -= yj * v[p];
            }
        }
        // The quad's lag `q` pairs `y_{h + t}`, `t < q`, with `y_{W - q + t}`.
        let more = first_three(&y[h..]);
        for q in 1..4 {
            for t in 0..q {
                lanes[3 - q] -= more[t] * last[3 - q + t];
            }
        }
        *o = [lanes[3], lanes[2], lanes[1], lanes[0]];
    }
    for (i, o) in rest.iter_mut().enumerate() {
        let h = 4 * quads.len() + i + 1;
        for (&a, &b) in y[..h].iter().zip(&y[w - h..]) {
            *o -= a * b;
        }
    }
}

/// The first three values of `v` (at least three long where called; zeros
/// stand in for missing ones).
#[inline(always)]
fn first_three(v: &[f64]) -> [f64; 3] {
    std::array::from_fn(|i| v.get(i).copied().unwrap_or(0.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `s_k` summed directly, `k < lags`.
    fn direct(y: &[f64], lags: usize) -> Vec<f64> {
        (0..lags)
            .map(|k| (0..y.len() - k).map(|i| y[i] * y[i + k]).sum())
            .collect()
    }

    /// Every sum within `1e-12` of `s_0` (the largest) of the direct one.
    fn assert_close(got: &[f64], y: &[f64]) {
        let want = direct(y, got.len());
        for (k, (g, d)) in got.iter().zip(&want).enumerate() {
            assert!((g - d).abs() <= 1e-12 * want[0], "lag {k}: {g} vs {d}");
        }
    }

    /// A deterministic rough signal: a cycle, a harmonic and a wobble.
    fn signal(len: usize, phase: f64) -> Vec<f64> {
        (0..len)
            .map(|i| {
                let s = i as f64;
                (s * 0.11 + phase).sin() + 0.3 * (s * 0.37).cos() + ((i * 7) % 5) as f64 * 0.05
            })
            .collect()
    }

    #[test]
    fn pair_matches_single() {
        let a: Vec<f64> = (0..30).map(|i| ((i * 7) % 5) as f64 - 2.0).collect();
        let b: Vec<f64> = (0..30).map(|i| (i as f64 * 0.3).sin()).collect();
        let mut ac = Autocorrelation::empty();
        let (mut sa, mut sb, mut pa, mut pb) =
            (vec![0.0; 30], vec![0.0; 30], vec![0.0; 30], vec![0.0; 30]);
        ac.sums(&a, &mut sa);
        ac.sums(&b, &mut sb);
        ac.sums_pair(&a, &b, &mut pa, &mut pb);
        for k in 0..30 {
            assert!(
                (sa[k] - pa[k]).abs() < 1e-12 * sa[0] && (sb[k] - pb[k]).abs() < 1e-12 * sb[0],
                "{k}"
            );
        }
        assert_close(&pa, &a);
        assert_close(&pb, &b);
    }

    #[test]
    fn matches_direct_sums() {
        let y: Vec<f64> = (0..37).map(|i| ((i * i) % 11) as f64 - 4.0).collect();
        // Buffers grown by a longer signal: a shorter one uses part of them.
        let mut ac = Autocorrelation::empty();
        ac.sums(&vec![1.5; 300], &mut [0.0; 100]);
        let mut out = vec![0.0; 37];
        ac.sums(&y, &mut out);
        assert_close(&out, &y);
    }

    /// The rough period's shapes: windows just below, at and above a power
    /// of two (lags up to a third, so most lags wrap or none do), alone and
    /// paired with a window of another length.
    #[test]
    fn wrapped_lags_match_direct_sums() {
        let mut ac = Autocorrelation::empty();
        for len in [32, 33, 63, 64, 65, 120, 241, 483, 512, 513, 935, 967, 1024] {
            let a = signal(len, 0.2);
            let b = signal(len / 2, 1.3);
            let (la, lb) = (len / 3 + 1, len / 2 / 3 + 1);
            let (mut sa, mut sb) = (vec![0.0; la], vec![0.0; lb]);
            ac.sums_pair(&a, &b, &mut sa, &mut sb);
            assert_close(&sa, &a);
            assert_close(&sb, &b);
            let mut single = vec![0.0; la];
            ac.sums(&a, &mut single);
            assert_close(&single, &a);
        }
    }

    /// Every short length (the shortest transforms, 5 points among them,
    /// odd) and every length around the power-of-two and five-times
    /// boundaries, with every lag and with a third of them, alone and paired.
    #[test]
    fn every_short_length_matches_direct_sums() {
        let mut ac = Autocorrelation::empty();
        let lengths = (1..=70).chain([79, 80, 81, 127, 128, 129, 159, 160, 161, 319, 320, 321]);
        for len in lengths {
            let a = signal(len, 0.4);
            let b = signal(len.div_ceil(2), 2.1);
            for la in [len, len / 3 + 1] {
                let lb = la.min(b.len());
                let mut single = vec![0.0; la];
                ac.sums(&a, &mut single);
                assert_close(&single, &a);
                let (mut sa, mut sb) = (vec![0.0; la], vec![0.0; lb]);
                ac.sums_pair(&a, &b, &mut sa, &mut sb);
                assert_close(&sa, &a);
                assert_close(&sb, &b);
                ac.sums_pair(&b, &a, &mut sb, &mut sa);
                assert_close(&sa, &a);
                assert_close(&sb, &b);
            }
        }
    }

    /// The power spectra as first written (halved parts squared, bin by
    /// bin).
    fn pair_power_by_bins(buf: &mut [Complex<f64>]) {
        let n = buf.len();
        let power = |z: Complex<f64>, w: Complex<f64>| {
            let (ar, ai) = (0.5 * (z.re + w.re), 0.5 * (z.im - w.im));
            let (br, bi) = (0.5 * (z.im + w.im), -0.5 * (z.re - w.re));
            Complex::new(ar * ar + ai * ai, br * br + bi * bi)
        };
        let spectrum: Vec<_> = (0..n).map(|k| power(buf[k], buf[(n - k) % n])).collect();
        buf.copy_from_slice(&spectrum);
    }

    /// Two bins side by side give the bin-by-bin bits, at every length
    /// from 1 to 70 (odd and even, every remainder of the pairs) and at the
    /// rough period's transform lengths.
    #[test]
    fn pair_power_is_the_bin_by_bins_bits() {
        for n in (1..=70).chain([128, 160, 320, 640, 1280]) {
            let z: Vec<Complex<f64>> = (0..n)
                .map(|k| {
                    let s = k as f64;
                    Complex::new(
                        (s * 0.73).sin() * 1e2 - 3.1,
                        (s * 1.9).cos() * 0.37 + 1e-3 * s,
                    )
                })
                .collect();
            let (mut got, mut want) = (z.clone(), z);
            pair_power(&mut got);
            pair_power_by_bins(&mut want);
            let bits = |v: &[Complex<f64>]| {
                v.iter()
                    .map(|c| (c.re.to_bits(), c.im.to_bits()))
                    .collect::<Vec<_>>()
            };
            assert_eq!(bits(&got), bits(&want), "{n}");
        }
    }

    /// The wrapped terms as first written: for each `j` in order, one pass
    /// over the lags it wraps into.
    fn subtract_wrapped_by_terms(y: &[f64], n: usize, out: &mut [f64]) {
        let (w, lags) = (y.len(), out.len());
        let Some(wrapped) = (w + lags).checked_sub(n + 1) else {
            return;
        };
        let back: Vec<f64> = y.iter().rev().take(wrapped).copied().collect();
        for (j, &yj) in y.iter().enumerate().take(wrapped) {
            let Some(dst) = out.get_mut(n + 1 - w + j..) else {
                return;
            };
            for (o, v) in dst.iter_mut().zip(&back) {
                *o -= yj * v;
            }
        }
    }

    /// The lags in fours and the leftover lags give the bits of the terms
    /// taken off pass by pass: every number of wrapped lags from none to
    /// 40 (every remainder of four, the triangles of each four), windows
    /// of 3 to 120 samples, and the rough period's shapes (a third of the
    /// window's lags, at the transform lengths it chooses).
    #[test]
    fn wrapped_terms_are_the_pass_by_pass_bits() {
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        let mut cases: Vec<(usize, usize, usize)> = Vec::new();
        for w in [3, 4, 5, 7, 8, 13, 32, 41, 120] {
            for wrapped in 0..=40.min(w - 1) {
                // `lags - (n + 1 - w) = wrapped`, with `n >= w` and `lags <= n`.
                for n in [w, w + 3] {
                    let lags = n + 1 - w + wrapped;
                    if lags <= n {
                        cases.push((w, n, lags));
                    }
                }
            }
        }
        for (w, lags) in [
            (967, 323),
            (483, 162),
            (241, 81),
            (233, 78),
            (116, 39),
            (1019, 340),
        ] {
            let n = transform_length([(w, lags), (w, lags)]);
            cases.push((w, n, lags));
        }
        for (w, n, lags) in cases {
            let y = signal(w, 0.7);
            let c: Vec<f64> = (0..lags).map(|k| 10.0 - (k as f64 * 0.31).sin()).collect();
            let (mut got, mut want) = (c.clone(), c);
            subtract_wrapped(&y, n, &mut got);
            subtract_wrapped_by_terms(&y, n, &mut want);
            assert_eq!(bits(&got), bits(&want), "{w} {n} {lags}");
        }
    }

    /// The costs choose five times a power of two where a power of two
    /// would leave many wrapped terms, and the power of two where none.
    #[test]
    fn lengths_follow_the_costs() {
        assert_eq!(transform_length([(967, 323), (483, 162)]), 1280);
        assert_eq!(transform_length([(475, 159), (475, 159)]), 640);
        assert_eq!(transform_length([(237, 80), (237, 80)]), 320);
        assert_eq!(transform_length([(118, 40), (118, 40)]), 128);
        assert_eq!(transform_length([(512, 1), (0, 0)]), 512);
        assert_eq!(transform_length([(1, 1), (0, 0)]), 2);
    }
}
