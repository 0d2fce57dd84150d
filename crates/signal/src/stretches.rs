//! Cyclic stretches: local periodicity with hysteresis.
//!
//! On the detrended signal $d$ and with $L$ the rough period in (median)
//! samples, the local periodicity at the centre of a window pair is
//! $$\rho = \max_{k \in [0.8L,\\,1.25L]}
//!   \frac{\sum_{j=s}^{s+W-1} d_j d_{j+k}}
//!        {\sqrt{\sum_{j=s}^{s+W-1} d_j^2 \sum_{j=s}^{s+W-1} d_{j+k}^2}},
//!   \quad W = \lceil 1.5 L \rceil,$$
//! assigned to sample $s + (W + L)/2$ for every lag, evaluated every
//! $\max(1, \lfloor 0.8 L / 32 \rfloor)$ samples, interpolated linearly
//! between and held towards the ends. A stretch is
//! entered where $\rho$ exceeds `enter` and left where it falls below `stay`
//! (hysteresis, so a weak stretch is not cut out); stretches shorter than one
//! period are dropped.

use std::cell::Cell;

/// A cyclic stretch of the recording, sample indices `start ..= end`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stretch {
    /// First sample of the stretch.
    pub start: usize,
    /// Last sample of the stretch (inclusive).
    pub end: usize,
    /// Time of the first sample.
    pub t_start: f64,
    /// Time of the last sample.
    pub t_end: f64,
}

/// Samples whose products are formed before they are summed (a multiple
/// of the stride near this many; 8 kB per group of four lags, a pass's
/// groups kept in the L1 cache).
const PRODUCT_CHUNK: usize = 256;

/// Per-sample local periodicity `rho` in `[-1, 1]`.
pub(crate) fn periodicity(d: &[f64], lag: f64, out: &mut Vec<f64>) {
    // The products' buffer kept per thread from call to call (every entry
    // read is written first in the same call), so not zeroed per call.
    thread_local! {
        static PRODUCTS: Cell<Vec<[f64; 4]>> = const { Cell::new(Vec::new()) };
    }
    let mut prod = PRODUCTS.take();
    cyclic_simd::vectorized(
        #[inline(always)]
        || periodicity_baseline(d, lag, &mut prod, out),
    );
    PRODUCTS.set(prod);
}

/// [`periodicity`] as built; the lags' running sums and window ratios are
/// independent lanes.
#[inline(always)]
fn periodicity_baseline(d: &[f64], lag: f64, prod: &mut Vec<[f64; 4]>, out: &mut Vec<f64>) {
    let n = d.len();
    out.clear();
    let l = lag.max(2.0);
    let k_lo = ((0.8 * l).floor() as usize).max(1);
    let k_hi = (1.25 * l).ceil() as usize;
    let w = ((1.5 * l).ceil() as usize).max(3);
    let step = (k_lo / 20).max(1);
    let k_mid = l.round() as usize;
    let stride = (k_lo / 32).max(1);
    // Prefix sums of d^2.
    let mut e = Vec::with_capacity(n + 1);
    e.push(0.0);
    let mut s = 0.0;
    e.extend(d.iter().map(|&v| {
        s += v * v;
        s
    }));
    // Window energies `energy[s] = e[s + w] - e[s]` (a window's sum of
    // squares at its start `s`), in place of the prefix sums, `w` at a
    // time: each `e[s + w]` is read before it is overwritten.
    let mut energy = e;
    let windows = energy.len().saturating_sub(w);
    let mut s = 0;
    while s < windows {
        let m = (windows - s).min(w);
        let (head, ahead) = energy[s..].split_at_mut(w);
        for (x, y) in head[..m].iter_mut().zip(&ahead[..m]) {
            *x = y - *x;
        }
        s += m;
    }
    energy.truncate(windows);
    // Largest lag that fits; window pairs start where every lag fits.
    let k_top = k_hi.min(n.saturating_sub(w + 1));
    // Window pairs start at `st = j * stride`, `st < n - k_top - w`; all
    // lags share the centre `st + (w + k_mid) / 2`, the best over the lags
    // kept per start (those with a centre inside).
    let starts = n.saturating_sub(k_top + w);
    let offset = (w + k_mid) / 2;
    let evaluated = starts.div_ceil(stride);
    let centred = evaluated.min(n.saturating_sub(offset).div_ceil(stride));
    let mut best = vec![f64::NEG_INFINITY; centred];
    // Window sums read the prefix sums up to index `n - k_top - 1` only.
    let len = n.saturating_sub(k_top);
    // Lags four at a time, side by side in one vector (a short last group
    // repeats its last lag), and up to `GROUPS_PER_PASS` groups per pass
    // over the samples (see `LagPass`).
    let lags: Vec<usize> = (k_lo..=k_top).step_by(step).collect();
    let groups: Vec<[usize; 4]> = lags
        .chunks(4)
        .map(|g| std::array::from_fn(|q| g[q.min(g.len() - 1)]))
        .collect();
    let pass = LagPass {
        d,
        energy: &energy,
        len,
        w,
        stride,
    };
    for set in groups.chunks(GROUPS_PER_PASS) {
        match *set {
            [a, b, c, d] => pass.run([a, b, c, d], prod, &mut best),
            [a, b, c] => pass.run([a, b, c], prod, &mut best),
            [a, b] => pass.run([a, b], prod, &mut best),
            [a] => pass.run([a], prod, &mut best),
            _ => {}
        }
    }
    // Linear between the evaluated centres, held towards the ends.
    let centre = |j: usize| j * stride + offset;
    let mut known = best
        .iter()
        .enumerate()
        .filter(|(_, b)| b.is_finite())
        .map(|(j, &b)| (centre(j), b));
    let Some((first, b_first)) = known.next() else {
        out.resize(n, 0.0);
        return;
    };
    out.reserve(n);
    out.extend(std::iter::repeat_n(b_first, first + 1));
    // Segment by segment: samples `a + 1 ..= b` from the segment `a, b`
    // (the last one up to, not including, the last centre).
    let (mut a, mut ba) = (first, b_first);
    let mut pending: Option<(usize, f64)> = known.next();
    while let Some((b, bb)) = pending {
        pending = known.next();
        let end = if pending.is_none() { b } else { b + 1 };
        out.extend((a + 1..end).map(|i| ba + (bb - ba) * (i - a) as f64 / (b - a) as f64));
        (a, ba) = (b, bb);
    }
    out.extend(std::iter::repeat_n(ba, n - out.len()));
}

/// Lag groups summed in one pass over the samples: each group's running
/// sums are chains of additions, each waiting on the latency of the
/// previous one; the chains of several groups side by side overlap, so a
/// pass costs about what one group alone would. The lags from 0.8 to 1.25
/// periods, about one twentieth of a period apart, are 12 or 13 (three
/// or four groups, one pass) unless the period is under 50 samples.
const GROUPS_PER_PASS: usize = 4;
// Every chunk of groups has a `LagPass::run` arm in `periodicity_baseline`.
const _: () = assert!(GROUPS_PER_PASS >= 1 && GROUPS_PER_PASS <= 4);

/// One pass of the local periodicity's running sums over the detrended
/// signal `d`, for groups of four lags.
struct LagPass<'a> {
    /// The detrended signal.
    d: &'a [f64],
    /// Window energies by start (`energy[s]`, the sum of `d_j^2` for
    /// `s <= j < s + w`).
    energy: &'a [f64],
    /// Samples summed: window sums read the running sums up to here.
    len: usize,
    /// Window length.
    w: usize,
    /// Samples between evaluated starts.
    stride: usize,
}

impl LagPass<'_> {
    /// The best window correlation over the lags `k` (`G` groups of four)
    /// written into `best` where it beats the value there, per start
    /// `j * stride`, the lags in order (as lag by lag: each centre sees
    /// the lags in the same order); `prod` the products' buffer.
    ///
    /// The sum of `d_i d_{i + k}` for `i < m` is kept only where a window
    /// reads it: at the starts `m = j * stride` (`at_start[j]`) and the
    /// ends `m = j * stride + w` (`at_end[j - w / stride]`, the same
    /// residue `w % stride`). Each lag's sum runs in sample order, as it
    /// would alone.
    #[inline(always)]
    fn run<const G: usize>(&self, k: [[usize; 4]; G], prod: &mut Vec<[f64; 4]>, best: &mut [f64]) {
        let (d, len, w, stride) = (self.d, self.len, self.w, self.stride);
        let phase_end = w % stride;
        let checkpoints = len / stride + 2;
        let mut at_start: Vec<[[f64; 4]; G]> = Vec::with_capacity(checkpoints);
        let mut at_end: Vec<[[f64; 4]; G]> = Vec::with_capacity(checkpoints);
        // The products `d_i d_{i + k}` of a chunk of whole blocks, each
        // group's four lags side by side in its own part of `prod`, then
        // summed in order into the sums.
        let chunk = stride * (PRODUCT_CHUNK / stride).max(1);
        let rows = chunk.min(len).max(1);
        let prod = crate::util::stale_prefix(prod, G * rows, [0.0; 4]);
        let mut parts = prod.chunks_exact_mut(rows);
        let mut parts: [&mut [[f64; 4]]; G] =
            std::array::from_fn(|_| parts.next().unwrap_or_default());
        let mut acc = [[0.0; 4]; G];
        at_start.push(acc);
        let mut until = Countdown::new(stride, phase_end);
        let mut pos = 0;
        while pos < len {
            let c_len = (len - pos).min(chunk);
            for (part, k) in parts.iter_mut().zip(&k) {
                let r = pos..pos + c_len;
                let lanes = d[r.clone()]
                    .iter()
                    .zip(&d[k[0]..][r.clone()])
                    .zip(&d[k[1]..][r.clone()])
                    .zip(&d[k[2]..][r.clone()])
                    .zip(&d[k[3]..][r]);
                for (p, ((((&a, b0), b1), b2), b3)) in part.iter_mut().zip(lanes) {
                    *p = [a * b0, a * b1, a * b2, a * b3];
                }
            }
            let products = parts.each_ref().map(|part| &part[..c_len]);
            sum_in_order(&mut acc, products, &mut until, &mut at_start, &mut at_end);
            pos += c_len;
        }
        let ends = if phase_end == 0 { &at_start } else { &at_end };
        let ends = ends.get(w / stride..).unwrap_or(&[]);
        for (j, ((bj, p0), p1)) in best.iter_mut().zip(&at_start).zip(ends).enumerate() {
            let st = j * stride;
            let e1 = self.energy[st];
            for ((k, p0), p1) in k.iter().zip(p0).zip(p1) {
                let e2: [f64; 4] = std::array::from_fn(|q| self.energy[st + k[q]]);
                // Every lane divided, the zero energies' lanes then
                // replaced (branch-free); a short group's repeated last
                // lag compares as its first copy did, so all four lanes
                // are taken.
                let den: [f64; 4] = std::array::from_fn(|q| (e1 * e2[q]).sqrt());
                let r: [f64; 4] = std::array::from_fn(|q| {
                    let ratio = (p1[q] - p0[q]) / den[q];
                    let keep = u64::from(den[q] > 0.0).wrapping_neg();
                    f64::from_bits(ratio.to_bits() & keep)
                });
                for rq in r {
                    if rq > *bj {
                        *bj = rq;
                    }
                }
            }
        }
    }
}

/// Samples left until the next window end and the next window start of a
/// [`LagPass`]: blocks of `stride` samples from the first sample (each
/// chunk of products starts a block), ends
/// `phase_end` samples into a block (none when `phase_end` is 0, where a
/// start is also an end), starts at a block's end.
struct Countdown {
    stride: usize,
    to_end: usize,
    to_start: usize,
}

impl Countdown {
    fn new(stride: usize, phase_end: usize) -> Self {
        Self {
            stride,
            to_end: if phase_end > 0 { phase_end } else { usize::MAX },
            to_start: stride,
        }
    }
}

/// Adds the products `prod` (a whole number of blocks, or the last ones'
/// start; one part per group, all as long) to the running sums `acc`
/// sample by sample, in order, keeping them at the window ends and starts
/// `until` counts down to.
///
/// One loop over the samples with the sums held in registers from sample
/// to sample, in a function of its own: inlined into the periodicity's
/// large body (or as a loop per block), the compiler moved the sums
/// through memory or in and out of vectors at every sample. As built for
/// the baseline, three or four groups' sums are six or eight independent
/// two-lane chains, which keep the adders busy (a wider vector would not
/// add more) and fit in the vector registers.
#[inline(never)]
fn sum_in_order<const G: usize>(
    acc: &mut [[f64; 4]; G],
    prod: [&[[f64; 4]]; G],
    until: &mut Countdown,
    at_start: &mut Vec<[[f64; 4]; G]>,
    at_end: &mut Vec<[[f64; 4]; G]>,
) {
    let n = prod.iter().map(|p| p.len()).min().unwrap_or(0);
    let prod = prod.map(|p| &p[..n]);
    let mut a = *acc;
    for i in 0..n {
        for (a, p) in a.iter_mut().zip(&prod) {
            let p = &p[i];
            a[0] += p[0];
            a[1] += p[1];
            a[2] += p[2];
            a[3] += p[3];
        }
        until.to_end -= 1;
        if until.to_end == 0 {
            at_end.push(a);
            until.to_end = until.stride;
        }
        until.to_start -= 1;
        if until.to_start == 0 {
            at_start.push(a);
            until.to_start = until.stride;
        }
    }
    *acc = a;
}

/// Number of leading values of `rho` above `stay`: whole chunks of eight
/// tested together (no branch per sample), then one at a time.
fn staying_run(rho: &[f64], stay: f64) -> usize {
    let (chunks, _) = rho.as_chunks::<8>();
    let whole = chunks
        .iter()
        .position(|c| !c.iter().fold(true, |all, &r| all & (r > stay)))
        .unwrap_or(chunks.len());
    let rest = &rho[8 * whole..];
    8 * whole + rest.iter().take_while(|&&r| r > stay).count()
}

/// Stretches where `rho` enters above `enter` and stays above `stay`, at
/// least `min_len` samples long.
pub(crate) fn find_stretches(
    t: &[f64],
    rho: &[f64],
    enter: f64,
    stay: f64,
    min_len: usize,
) -> Vec<Stretch> {
    let mut out = Vec::new();
    let n = rho.len();
    let mut i = 0;
    while i < n {
        if rho[i] > enter {
            // Extend backwards and forwards while above `stay`.
            let mut start = i;
            while start > 0 && rho[start - 1] > stay {
                start -= 1;
            }
            let end = i + staying_run(&rho[i + 1..], stay);
            if end + 1 - start >= min_len {
                out.push(Stretch {
                    start,
                    end,
                    t_start: t[start],
                    t_end: t[end],
                });
            }
            i = end + 1;
        } else {
            i += 1;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cosine_with_silent_middle() {
        let n = 3000;
        let t: Vec<f64> = (0..n).map(|i| i as f64).collect();
        let d: Vec<f64> = (0..n)
            .map(|i| {
                if (1000..2000).contains(&i) {
                    0.0
                } else {
                    (i as f64 * 2.0 * std::f64::consts::PI / 100.0).cos()
                }
            })
            .collect();
        let mut rho = Vec::new();
        periodicity(&d, 100.0, &mut rho);
        assert!(rho[500] > 0.99);
        assert!(rho[1500] < 0.25);
        let s = find_stretches(&t, &rho, 0.6, 0.25, 100);
        assert_eq!(s.len(), 2);
        assert!(s[0].end > 950 && s[0].end < 1250, "{s:?}");
        assert!(s[1].start > 1750 && s[1].start < 2050, "{s:?}");
    }

    /// Signals shorter than, as long as and a little longer than the
    /// windows and lags (down to none and one sample), with strides of 1
    /// to 4 and windows on and off the stride: one value per sample, each
    /// a correlation.
    #[test]
    fn short_signals_give_one_value_per_sample() {
        for lag in [2.0, 3.3, 25.0, 40.0, 64.0, 100.0, 130.0] {
            for n in 0..400 {
                let d: Vec<f64> = (0..n)
                    .map(|i| (i as f64 * 0.7).sin() + 0.1 * ((i * 5) % 3) as f64)
                    .collect();
                let mut rho = vec![7.0; 3];
                periodicity(&d, lag, &mut rho);
                assert_eq!(rho.len(), n, "lag {lag} n {n}");
                assert!(
                    rho.iter().all(|r| (-1.0 - 1e-12..=1.0 + 1e-12).contains(r)),
                    "lag {lag} n {n}"
                );
            }
        }
    }

    /// Two incommensurate waves and a small repeating ramp.
    fn mixed_signal(n: usize) -> Vec<f64> {
        (0..n)
            .map(|i| {
                let x = i as f64;
                (x * 0.021).sin() + 0.3 * (x * 0.0537).cos() + 0.05 * ((i * i) % 7) as f64
            })
            .collect()
    }

    /// The lag grid [`periodicity`] evaluates for `lag` on `n` samples,
    /// derived here from its definition: lags `k_lo..=k_top` by `step`,
    /// window `w`, starts every `stride`, centres `offset` after a start.
    struct LagGrid {
        k_lo: usize,
        k_top: usize,
        w: usize,
        step: usize,
        stride: usize,
        offset: usize,
    }

    impl LagGrid {
        fn of(lag: f64, n: usize) -> Self {
            let k_lo = (0.8 * lag).floor() as usize;
            let w = (1.5 * lag).ceil() as usize;
            Self {
                k_lo,
                k_top: ((1.25 * lag).ceil() as usize).min(n - w - 1),
                w,
                step: (k_lo / 20).max(1),
                stride: (k_lo / 32).max(1),
                offset: (w + lag.round() as usize) / 2,
            }
        }

        /// The window starts whose centre is evaluated and interpolated
        /// from the next one.
        fn starts(&self, n: usize) -> impl Iterator<Item = usize> + '_ {
            (0..).step_by(self.stride).take_while(move |&st| {
                st + self.k_top + self.w < n && st + self.offset + 2 * self.stride < n
            })
        }
    }

    /// Each evaluated centre holds the best window correlation over the
    /// lags, summed directly: checks the running sums kept only at the
    /// windows' starts and ends, for strides of 1, 7 and 8 with the window's
    /// end on a start (`w % stride == 0`) and off it.
    #[test]
    fn centres_hold_the_direct_correlations() {
        let n = 2500;
        let d = mixed_signal(n);
        for lag in [10.0, 300.0, 320.0] {
            let mut rho = Vec::new();
            periodicity(&d, lag, &mut rho);
            let g = LagGrid::of(lag, n);
            let (k_lo, k_top, w, step, offset) = (g.k_lo, g.k_top, g.w, g.step, g.offset);
            assert_eq!(
                w.is_multiple_of(g.stride),
                (lag - 300.0).abs() > 1.0,
                "{lag}"
            );
            let dot = |a: usize, b: usize, len: usize| -> f64 {
                (0..len).map(|i| d[a + i] * d[b + i]).sum()
            };
            let mut checked = 0;
            for st in g.starts(n) {
                let e1 = dot(st, st, w);
                let best = (k_lo..=k_top)
                    .step_by(step)
                    .map(|k| dot(st, st + k, w) / (e1 * dot(st + k, st + k, w)).sqrt())
                    .fold(f64::NEG_INFINITY, f64::max);
                let got = rho[st + offset];
                assert!(
                    (got - best).abs() < 1e-9,
                    "lag {lag} start {st}: {got} vs {best}"
                );
                checked += 1;
            }
            assert!(checked > 100, "{checked}");
        }
    }

    /// Each evaluated centre holds, to the bit, the best over the lags of
    /// the running sums' differences `P(s + W) - P(s)` (each `P` summed
    /// sample by sample in order) over the root of the prefix-summed
    /// energies, as the end of the interpolation from the previous centre:
    /// the products formed chunk by chunk and summed block by block keep
    /// that order, across chunk ends (strides 1, 7 and 8), with one to four
    /// groups of lags summed side by side and in two passes (4, 6, 12, 13
    /// and 24 lags).
    #[test]
    fn centres_have_the_running_sums_bits() {
        let n = 1900;
        let d = mixed_signal(n);
        let mut e = vec![0.0];
        for v in &d {
            e.push(e[e.len() - 1] + v * v);
        }
        for lag in [3.3, 10.0, 49.0, 290.0, 320.0] {
            let mut rho = Vec::new();
            periodicity(&d, lag, &mut rho);
            let g = LagGrid::of(lag, n);
            let (k_lo, k_top, w, step, stride, offset) =
                (g.k_lo, g.k_top, g.w, g.step, g.stride, g.offset);
            let running = |k: usize| -> Vec<f64> {
                let mut p = vec![0.0];
                for i in 0..n - k {
                    p.push(p[i] + d[i] * d[i + k]);
                }
                p
            };
            let sums: Vec<(usize, Vec<f64>)> = (k_lo..=k_top)
                .step_by(step)
                .map(|k| (k, running(k)))
                .collect();
            let mut checked = 0;
            let mut prev: Option<f64> = None;
            for st in g.starts(n) {
                let e1 = e[st + w] - e[st];
                let mut best = f64::NEG_INFINITY;
                for (k, p) in &sums {
                    let den = (e1 * (e[st + k + w] - e[st + k])).sqrt();
                    let r = if den > 0.0 {
                        (p[st + w] - p[st]) / den
                    } else {
                        0.0
                    };
                    if r > best {
                        best = r;
                    }
                }
                // The interpolation's end: `a + (b - a) * stride / stride`.
                let want = prev.map_or(best, |a| a + (best - a) * stride as f64 / stride as f64);
                let got = rho[st + offset];
                assert_eq!(got.to_bits(), want.to_bits(), "lag {lag} start {st}");
                prev = Some(best);
                checked += 1;
            }
            assert!(checked > 30, "{checked}");
        }
    }

    /// The run above `stay` ends where a one-at-a-time scan ends: a first
    /// low value (or NaN) at every place of a chunk and of the tail, for
    /// lengths around the chunk width, and runs to the end.
    #[test]
    fn staying_run_is_the_scans_length() {
        let stay = 0.25;
        let scan = |rho: &[f64]| rho.iter().take_while(|&&r| r > stay).count();
        for len in 0..=21 {
            let high = vec![0.9; len];
            assert_eq!(staying_run(&high, stay), len);
            for low_at in 0..len {
                for low in [stay, -1.0, f64::NAN] {
                    let mut rho = high.clone();
                    rho[low_at] = low;
                    if low_at + 2 < len {
                        rho[low_at + 2] = -0.5;
                    }
                    assert_eq!(staying_run(&rho, stay), scan(&rho), "{len} {low_at} {low}");
                    assert_eq!(staying_run(&rho, stay), low_at);
                }
            }
        }
    }

    /// The products' buffer kept from call to call carries nothing over: a
    /// signal's periodicity after longer and shorter ones on this thread
    /// has the bits it has on a fresh thread.
    #[test]
    fn reused_products_give_a_fresh_threads_bits() {
        let d = mixed_signal(900);
        let fresh = std::thread::scope(|sc| {
            sc.spawn(|| {
                let mut out = Vec::new();
                periodicity(&d, 37.0, &mut out);
                out
            })
            .join()
            .unwrap()
        });
        for (n, lag) in [(3000, 130.0), (200, 9.0), (1200, 60.0)] {
            let mut other = Vec::new();
            periodicity(&mixed_signal(n), lag, &mut other);
            let mut again = Vec::new();
            periodicity(&d, 37.0, &mut again);
            assert_eq!(again, fresh);
        }
    }
}
