//! Detrending by a running mean applied twice, and the local amplitude.
//!
//! With $M_T$ the centred running mean over one period $T$ (samples with
//! $|t_j - t_i| \le T/2$, truncated at the ends),
//! $$b = M_T(M_T(x)),$$
//! a triangle-weighted mean over two periods: it removes the oscillation
//! (a full period averages a harmonic to zero) but keeps a linear translation
//! intact in the interior, which a running median would not. The detrended
//! signal is $x - b$.
//!
//! The local amplitude is half the running range over one period,
//! $a_i = \tfrac12(\max_{|t_j - t_i| \le T/2} d_j - \min_{|t_j - t_i| \le T/2} d_j)$,
//! computed in linear time: for windows of one width throughout (a uniform
//! grid) by the van Herk / Gil-Werman block maxima and minima, otherwise with
//! monotone queues. Both take the same values (a maximum or minimum rounds
//! nothing), so they give the same bits.

use std::cell::Cell;

use crate::util::{stale_prefix, with_stale_buffer};

/// The centred windows of one period: sample `i` averages (or ranges over)
/// the samples `lo[i] ..= hi[i]`, those with $|t_j - t_i| \le T/2$. Found once
/// and shared by the running means and the running range.
pub(crate) struct Windows {
    /// `lo[i]`, `hi[i]` for windows not of one width (empty otherwise).
    lo: Vec<usize>,
    hi: Vec<usize>,
    /// `(a, b)` when every window is `i - a ..= i + b` cut to the samples
    /// (one width throughout, as on a uniform grid) and `n > a + b`.
    fixed: Option<(usize, usize)>,
}

impl Windows {
    /// The windows of `period` on the time stamps `t` (increasing).
    pub(crate) fn new(t: &[f64], period: f64) -> Self {
        let half = 0.5 * period;
        if let Some(reach) = fixed_reach(t, half) {
            return Self {
                lo: Vec::new(),
                hi: Vec::new(),
                fixed: Some(reach),
            };
        }
        let (lo, hi) = bounds(t, half);
        Self {
            lo,
            hi,
            fixed: None,
        }
    }
}

/// `lo[i]`, the first sample with `t_j >= t_i - half`, and `hi[i]`, the
/// last with `t_j <= t_i + half` (both move forward only).
fn bounds(t: &[f64], half: f64) -> (Vec<usize>, Vec<usize>) {
    let (mut l, mut h) = (0usize, 0usize);
    let lo: Vec<usize> = t
        .iter()
        .map(|&ti| {
            let a = ti - half;
            l += t[l..].iter().take_while(|&&tj| tj < a).count();
            l
        })
        .collect();
    let hi: Vec<usize> = t
        .iter()
        .map(|&ti| {
            let b = ti + half;
            h += t[h + 1..].iter().take_while(|&&tj| tj <= b).count();
            h
        })
        .collect();
    (lo, hi)
}

/// `(a, b)` if the window of every sample is `max(i - a, 0) ..= min(i + b,
/// n - 1)` and `n > a + b`: `b` read off the first sample and `a` off the
/// last, then every bound checked by its two neighbours (the same
/// comparisons that find it: `t_lo >= t_i - T/2 > t_{lo - 1}` and
/// `t_hi <= t_i + T/2 < t_{hi + 1}`), branch-free.
fn fixed_reach(t: &[f64], half: f64) -> Option<(usize, usize)> {
    let n = t.len();
    let (&first, &last) = (t.first()?, t.last()?);
    let b = t[1..].iter().take_while(|&&tj| tj <= first + half).count();
    let a = n - 1 - t.partition_point(|&tj| tj < last - half);
    if n <= a + b {
        return None;
    }
    cyclic_simd::vectorized(
        #[inline(always)]
        || {
            let mut ok = true;
            // Low bounds: 0 for `i <= a`, `i - a` after.
            for &ti in &t[..=a] {
                ok &= first >= ti - half;
            }
            for ((&ti, &tl), &tb) in t[a + 1..].iter().zip(&t[1..]).zip(t) {
                let lim = ti - half;
                ok &= (tl >= lim) & (tb < lim);
            }
            // High bounds: `i + b` while `i + b < n - 1`, then `n - 1`.
            let inner = n - 1 - b;
            for ((&ti, &th), &tn) in t[..inner].iter().zip(&t[b..]).zip(&t[b + 1..]) {
                let lim = ti + half;
                ok &= (th <= lim) & (tn > lim);
            }
            for &ti in &t[inner..] {
                ok &= last <= ti + half;
            }
            ok.then_some((a, b))
        },
    )
}

/// `out = M_T(M_T(x))`, the running mean over the windows `w` applied twice.
pub(crate) fn trend(w: &Windows, x: &[f64], out: &mut Vec<f64>) {
    // The first pass (or the second pass's prefix sums) and the prefix
    // sums in this thread's buffers, kept from call to call (each entry
    // written before it is read).
    thread_local! {
        static ONCE: Cell<Vec<f64>> = const { Cell::new(Vec::new()) };
        static PREFIX: Cell<Vec<f64>> = const { Cell::new(Vec::new()) };
    }
    with_stale_buffer(&ONCE, |once| {
        with_stale_buffer(&PREFIX, |prefix| {
            cyclic_simd::vectorized(
                #[inline(always)]
                || {
                    if let Some((a, b)) = w.fixed {
                        twice_fixed(x, a, b, prefix, once, out);
                    } else {
                        once.reserve(x.len());
                        prefix.reserve(x.len() + 1);
                        running_mean(w, x, prefix, once);
                        running_mean(w, once, prefix, out);
                    }
                },
            );
        });
    });
}

/// [`trend`] for the windows `max(i - a, 0) ..= min(i + b, n - 1)`
/// (`n > a + b`), with the bits of [`running_mean`] twice: the first
/// mean's value at `j` needs its prefix sums up to `j + b + 1` only, so
/// both passes' prefix sums (`p1`, `p2`) advance in one loop, the second
/// `b + 1` samples behind. Each prefix sum is a chain of additions that
/// waits on the previous one; side by side the two chains overlap.
#[inline(always)]
fn twice_fixed(
    x: &[f64],
    a: usize,
    b: usize,
    p1: &mut Vec<f64>,
    p2: &mut Vec<f64>,
    out: &mut Vec<f64>,
) {
    let n = x.len();
    let x0 = x[0];
    let kf = (a + b + 1) as f64;
    // Every entry is written before it is read (kept from call to call,
    // not zeroed).
    let p1 = stale_prefix(p1, n + 1, 0.0);
    let p2 = stale_prefix(p2, n + 1, 0.0);
    (p1[0], p2[0]) = (0.0, 0.0);
    // The first pass's prefix sums up to the first window's end.
    let mut s1 = 0.0;
    for (p, &v) in p1[1..=b + 1].iter_mut().zip(&x[..=b]) {
        s1 += v - x0;
        *p = s1;
    }
    // The first mean at `j` (its window cut at the start for `j < a`),
    // and the second pass's prefix sums over it, `y0` its first value.
    let y0 = x0 + (p1[b + 1] - p1[0]) / (b + 1) as f64;
    let mut s2 = 0.0;
    // The second pass's first difference, as `running_mean` forms it (0,
    // or NaN for a first mean that overflowed).
    #[allow(clippy::eq_op)]
    {
        s2 += y0 - y0;
    }
    p2[1] = s2;
    for j in 1..a.min(n - b) {
        s1 += x[j + b] - x0;
        p1[j + b + 1] = s1;
        let y = x0 + (s1 - p1[0]) / (j + b + 1) as f64;
        s2 += y - y0;
        p2[j + 1] = s2;
    }
    for j in a.max(1)..n - b {
        s1 += x[j + b] - x0;
        p1[j + b + 1] = s1;
        let y = x0 + (s1 - p1[j - a]) / kf;
        s2 += y - y0;
        p2[j + 1] = s2;
    }
    // Windows cut at the end.
    let total = p1[n];
    for j in n - b..n {
        let lo = j - a;
        let y = x0 + (total - p1[lo]) / (n - lo) as f64;
        s2 += y - y0;
        p2[j + 1] = s2;
    }
    out.clear();
    fixed_means(a, b, y0, &p2[..=n], out);
}

#[inline(always)]
fn running_mean(w: &Windows, x: &[f64], prefix: &mut Vec<f64>, out: &mut Vec<f64>) {
    let x0 = x[0];
    // prefix[k] = sum of (x_j - x0) for j < k: the differences first
    // (independent lanes), then summed in order in place.
    prefix.clear();
    prefix.push(0.0);
    prefix.extend(x.iter().map(|&v| v - x0));
    let mut s = 0.0;
    for p in &mut prefix[1..] {
        s += *p;
        *p = s;
    }
    out.clear();
    let Some((a, b)) = w.fixed else {
        out.extend(w.lo.iter().zip(&w.hi).map(|(&lo, &hi)| {
            let count = (hi + 1 - lo) as f64;
            x0 + (prefix[hi + 1] - prefix[lo]) / count
        }));
        return;
    };
    fixed_means(a, b, x0, prefix, out);
}

/// The means `x0 + (prefix[hi + 1] - prefix[lo]) / (hi + 1 - lo)` of the
/// windows `lo ..= hi`, `max(i - a, 0) ..= min(i + b, n - 1)`, appended to
/// `out`, from the prefix sums of `x_j - x0` (`n + 1` of them, `n > a +
/// b`): cut at the start, full (`k` samples), cut at the end.
#[inline(always)]
fn fixed_means(a: usize, b: usize, x0: f64, prefix: &[f64], out: &mut Vec<f64>) {
    let n = prefix.len() - 1;
    let k = a + b + 1;
    out.reserve(n);
    out.extend(
        (b + 1..a + b + 1)
            .zip(&prefix[b + 1..a + b + 1])
            .map(|(count, &p)| x0 + (p - prefix[0]) / count as f64),
    );
    let kf = k as f64;
    out.extend(
        prefix[k..]
            .iter()
            .zip(&prefix[..=n - k])
            .map(|(&hi, &lo)| x0 + (hi - lo) / kf),
    );
    let total = prefix[n];
    out.extend(
        (n + 1 - k..n - a)
            .zip(&prefix[n + 1 - k..n - a])
            .map(|(lo, &p)| x0 + (total - p) / (n - lo) as f64),
    );
}

/// Half the running range of `d` over the windows `w` (of one period).
pub(crate) fn local_amplitude(w: &Windows, d: &[f64], out: &mut Vec<f64>) {
    // The blocks' scans in this thread's buffers, kept from call to call
    // (each entry read is written first in the same call).
    thread_local! {
        static SCANS: Cell<Scans> = const { Cell::new(Scans::new()) };
    }
    match w.fixed {
        Some((a, b)) => {
            let mut scans = SCANS.take();
            cyclic_simd::vectorized(
                #[inline(always)]
                || block_range(d, a, b, &mut scans, out),
            );
            SCANS.set(scans);
        }
        _ => queue_range(w, d, out),
    }
}

/// Larger of `p` (the later samples') and `s` (the earlier ones'), the
/// later on a tie, as the monotone queue keeps it.
#[inline(always)]
fn later_max(p: f64, s: f64) -> f64 {
    if p >= s { p } else { s }
}

/// Smaller of `p` (the later samples') and `s` (the earlier ones'), the
/// later on a tie.
#[inline(always)]
fn later_min(p: f64, s: f64) -> f64 {
    if p <= s { p } else { s }
}

/// [`local_amplitude`] for the windows `i - a ..= i + b` (cut to the
/// samples, `n > a + b`) by the van Herk / Gil-Werman scheme: with blocks of
/// the window width `k = a + b + 1`, a full window spans at most two blocks,
/// so its maximum is that of the suffix maximum (to its block's end) at its
/// first sample and the prefix maximum (from its block's start) at its
/// last; a window cut at the start is a prefix of the first block, one cut
/// at the end ends on the last sample. On ties the later sample's value is
/// taken (the queues' choice; it matters only for the sign of a zero).
#[inline(always)]
fn block_range(d: &[f64], a: usize, b: usize, scans: &mut Scans, out: &mut Vec<f64>) {
    let n = d.len();
    let k = a + b + 1;
    scans.scan(d, k);
    let (pre_hi, pre_lo) = (&scans.pre_hi[..n], &scans.pre_lo[..n]);
    let (suf_hi, suf_lo) = (&scans.suf_hi[..n], &scans.suf_lo[..n]);
    out.clear();
    out.reserve(n);
    // Cut at the start: `0 ..= i + b`, within the first block.
    out.extend(
        pre_hi[b..a + b]
            .iter()
            .zip(&pre_lo[b..a + b])
            .map(|(&x, &m)| 0.5 * (x - m)),
    );
    // Full windows `i - a ..= i + b`, from their first sample `i - a`.
    let full = n - k + 1;
    out.extend(
        suf_hi[..full]
            .iter()
            .zip(&suf_lo[..full])
            .zip(&pre_hi[k - 1..])
            .zip(&pre_lo[k - 1..])
            .map(|(((&sx, &sn), &px), &pn)| 0.5 * (later_max(px, sx) - later_min(pn, sn))),
    );
    // Cut at the end: `i - a ..= n - 1`.
    let last_start = (n - 1) / k * k;
    let (px, pn) = (pre_hi[n - 1], pre_lo[n - 1]);
    out.extend((full..n - a).map(|first| {
        let (sx, sn) = (suf_hi[first], suf_lo[first]);
        if first >= last_start {
            0.5 * (sx - sn)
        } else {
            0.5 * (later_max(px, sx) - later_min(pn, sn))
        }
    }));
}

/// Most blocks [`Scans::scan`] scans in one loop.
const LANES: usize = 4;
// The leftover whole blocks below are scanned by an arm per count under four.
const _: () = assert!(LANES == 4);

/// The running maxima and minima of a signal within its blocks of `k`
/// samples ([`block_range`]), by sample: from the first sample of its
/// block to it (`pre_*`) and from it to the last sample of its block
/// (`suf_*`).
#[derive(Default)]
struct Scans {
    pre_hi: Vec<f64>,
    pre_lo: Vec<f64>,
    suf_hi: Vec<f64>,
    suf_lo: Vec<f64>,
}

impl Scans {
    const fn new() -> Self {
        Self {
            pre_hi: Vec::new(),
            pre_lo: Vec::new(),
            suf_hi: Vec::new(),
            suf_lo: Vec::new(),
        }
    }

    /// The scans of the blocks of `k` samples of `d` (the last may be
    /// short) into the first `d.len()` entries: the whole blocks [`LANES`]
    /// at a time and the rest of them together, then the short one. The
    /// buffers grow when short and are never shortened (no zero fill from
    /// call to call).
    #[inline(always)]
    fn scan(&mut self, d: &[f64], k: usize) {
        let n = d.len();
        for v in [
            &mut self.pre_hi,
            &mut self.pre_lo,
            &mut self.suf_hi,
            &mut self.suf_lo,
        ] {
            if v.len() < n {
                v.resize(n, 0.0);
            }
        }
        let whole = n / k;
        let grouped = whole / LANES * LANES;
        for first in (0..grouped).step_by(LANES) {
            self.scan_run::<LANES>(d, first * k, k);
        }
        match whole - grouped {
            1 => self.scan_run::<1>(d, grouped * k, k),
            2 => self.scan_run::<2>(d, grouped * k, k),
            3 => self.scan_run::<3>(d, grouped * k, k),
            _ => {}
        }
        let short = whole * k;
        if short < n {
            self.scan_run::<1>(d, short, n - short);
        }
    }

    /// [`scan_blocks`] of the `L` blocks of `len` samples from `at` on.
    #[inline(always)]
    fn scan_run<const L: usize>(&mut self, d: &[f64], at: usize, len: usize) {
        let r = at..at + L * len;
        scan_blocks::<L>(
            &d[r.clone()],
            len,
            [&mut self.pre_hi[r.clone()], &mut self.pre_lo[r.clone()]],
            [&mut self.suf_hi[r.clone()], &mut self.suf_lo[r]],
        );
    }
}

/// The `L` slices of `len` entries that `v` (`L len` long) splits into.
#[inline(always)]
fn blocks_of<const L: usize>(v: &mut [f64], len: usize) -> [&mut [f64]; L] {
    let mut blocks = v.chunks_exact_mut(len);
    // Each of exactly `len` entries (so the scans' indices need no checks).
    std::array::from_fn(|_| {
        let block = blocks.next().unwrap_or_default();
        &mut block[..len]
    })
}

/// [`Scans`] of the `L` consecutive blocks of `len` samples that `d`
/// holds, side by side in one loop forwards and one backwards: `[hi, lo]`
/// of the prefix scans into `pre` and of the suffix scans into `suf`, each
/// at its sample's place. Each block takes the comparisons of a block
/// scanned alone, in the same order.
#[inline(always)]
fn scan_blocks<const L: usize>(d: &[f64], len: usize, pre: [&mut [f64]; 2], suf: [&mut [f64]; 2]) {
    let src: [&[f64]; L] = std::array::from_fn(|q| &d[q * len..][..len]);
    let [pre_hi, pre_lo] = pre.map(|v| blocks_of::<L>(v, len));
    let mut run: [[f64; 2]; L] = std::array::from_fn(|q| [src[q][0]; 2]);
    for j in 0..len {
        for q in 0..L {
            let [hi, lo] = &mut run[q];
            let v = src[q][j];
            (*hi, *lo) = (later_max(v, *hi), later_min(v, *lo));
            (pre_hi[q][j], pre_lo[q][j]) = (*hi, *lo);
        }
    }
    let [suf_hi, suf_lo] = suf.map(|v| blocks_of::<L>(v, len));
    run = std::array::from_fn(|q| [src[q][len - 1]; 2]);
    for j in (0..len).rev() {
        for q in 0..L {
            // Backwards, the running value is the later samples'.
            let [hi, lo] = &mut run[q];
            let v = src[q][j];
            (*hi, *lo) = (later_max(*hi, v), later_min(*lo, v));
            (suf_hi[q][j], suf_lo[q][j]) = (*hi, *lo);
        }
    }
}

/// [`local_amplitude`] for any windows, by monotone queues.
fn queue_range(w: &Windows, d: &[f64], out: &mut Vec<f64>) {
    let n = d.len();
    // Monotone queues of sample indices: `q[head..]` is the queue, pushed at
    // the back and popped at both ends (every index enters once, so a buffer
    // of `n` never moves).
    let mut maxq: Vec<usize> = Vec::with_capacity(n);
    let mut minq: Vec<usize> = Vec::with_capacity(n);
    let (mut max_head, mut min_head) = (0usize, 0usize);
    out.clear();
    out.reserve(n);
    let mut next = 0usize;
    for (&lo, &hi) in w.lo.iter().zip(&w.hi) {
        while next <= hi {
            let v = d[next];
            while maxq.len() > max_head && maxq.last().is_some_and(|&j| d[j] <= v) {
                maxq.pop();
            }
            maxq.push(next);
            while minq.len() > min_head && minq.last().is_some_and(|&j| d[j] >= v) {
                minq.pop();
            }
            minq.push(next);
            next += 1;
        }
        while maxq.get(max_head).is_some_and(|&j| j < lo) {
            max_head += 1;
        }
        while minq.get(min_head).is_some_and(|&j| j < lo) {
            min_head += 1;
        }
        let hi_v = maxq.get(max_head).map_or(0.0, |&j| d[j]);
        let lo_v = minq.get(min_head).map_or(0.0, |&j| d[j]);
        out.push(0.5 * (hi_v - lo_v));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Windows `i - a ..= i + b` cut to `n` samples, as bounds and as
    /// one width.
    fn fixed_windows(n: usize, a: usize, b: usize) -> (Windows, Windows) {
        let lo: Vec<usize> = (0..n).map(|i| i.saturating_sub(a)).collect();
        let hi: Vec<usize> = (0..n).map(|i| (i + b).min(n - 1)).collect();
        let fixed = Windows {
            lo: Vec::new(),
            hi: Vec::new(),
            fixed: Some((a, b)),
        };
        (
            Windows {
                lo,
                hi,
                fixed: None,
            },
            fixed,
        )
    }

    #[test]
    fn one_width_gives_the_bounds_bits() {
        // Few distinct values (many ties), signed zeros among them.
        let levels = [-0.0, 0.0, 1.5, -2.25, 0.0, -0.0, 3.0, 1.5];
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        for n in [7, 8, 30, 31, 97] {
            let d: Vec<f64> = (0..n).map(|i| levels[(i * i + 3 * i) % 8]).collect();
            let x: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin() * 1e3).collect();
            for (a, b) in [(0, 0), (1, 1), (2, 3), (3, 2), (5, 5), (0, 4), (4, 0)] {
                if n <= a + b {
                    continue;
                }
                let (general, fixed) = fixed_windows(n, a, b);
                let (mut fast, mut slow) = (Vec::new(), Vec::new());
                local_amplitude(&fixed, &d, &mut fast);
                local_amplitude(&general, &d, &mut slow);
                assert_eq!(fast.len(), n);
                assert_eq!(bits(&fast), bits(&slow), "range n {n} a {a} b {b}");
                trend(&fixed, &x, &mut fast);
                trend(&general, &x, &mut slow);
                assert_eq!(fast.len(), n);
                assert_eq!(bits(&fast), bits(&slow), "trend n {n} a {a} b {b}");
            }
        }
    }

    /// The scans of one block alone, sample by sample: `[hi, lo]` from
    /// the block's first sample and from its last.
    fn block_scans(blk: &[f64]) -> (Vec<[f64; 2]>, Vec<[f64; 2]>) {
        let (mut hi, mut lo) = (blk[0], blk[0]);
        let pre = blk
            .iter()
            .map(|&v| {
                (hi, lo) = (later_max(v, hi), later_min(v, lo));
                [hi, lo]
            })
            .collect();
        let last = blk[blk.len() - 1];
        (hi, lo) = (last, last);
        let mut suf: Vec<[f64; 2]> = blk
            .iter()
            .rev()
            .map(|&v| {
                (hi, lo) = (later_max(hi, v), later_min(lo, v));
                [hi, lo]
            })
            .collect();
        suf.reverse();
        (pre, suf)
    }

    /// Blocks scanned side by side (four, then the rest of the whole ones
    /// together, then the short one) have the bits of each block scanned
    /// alone: `NaN`s, signed zeros and infinities among the values, one to
    /// nine whole blocks with and without a short one.
    #[test]
    fn blocks_side_by_side_are_each_scanned_alone() {
        let levels = [
            -0.0,
            0.0,
            f64::NAN,
            1.5,
            -2.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
            1.5,
            -0.0,
        ];
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        let mut scans = Scans::new();
        let mut lanes = 0;
        for k in [1usize, 2, 3, 7, 16] {
            for n in (k..10 * k + 3).step_by(k.div_ceil(2)) {
                let d: Vec<f64> = (0..n)
                    .map(|i| {
                        if i % 5 == 3 {
                            levels[(i * 7 + k) % levels.len()]
                        } else {
                            ((i * i + 3 * k) % 11) as f64 - 5.0
                        }
                    })
                    .collect();
                // Stale entries from a longer signal must not show.
                scans.scan(&vec![f64::NAN; 2 * n], k);
                scans.scan(&d, k);
                let (mut pre, mut suf) = (Vec::new(), Vec::new());
                for blk in d.chunks(k) {
                    let (p, s) = block_scans(blk);
                    pre.extend(p);
                    suf.extend(s);
                }
                let split = |v: &[[f64; 2]], side: usize| -> Vec<f64> {
                    v.iter().map(|pair| pair[side]).collect()
                };
                let key = format!("k {k} n {n}");
                assert_eq!(bits(&scans.pre_hi[..n]), bits(&split(&pre, 0)), "{key}");
                assert_eq!(bits(&scans.pre_lo[..n]), bits(&split(&pre, 1)), "{key}");
                assert_eq!(bits(&scans.suf_hi[..n]), bits(&split(&suf, 0)), "{key}");
                assert_eq!(bits(&scans.suf_lo[..n]), bits(&split(&suf, 1)), "{key}");
                lanes += usize::from(n / k >= LANES);
            }
        }
        assert!(lanes > 20, "{lanes}");
    }

    /// [`running_mean`] as first written: each window's mean from prefix
    /// sums formed sample by sample, `s += x_j - x_0`.
    fn running_mean_reference(lo: &[usize], hi: &[usize], x: &[f64]) -> Vec<f64> {
        let x0 = x[0];
        let mut s = 0.0;
        let prefix: Vec<f64> = std::iter::once(0.0)
            .chain(x.iter().map(|&v| {
                s += v - x0;
                s
            }))
            .collect();
        lo.iter()
            .zip(hi)
            .map(|(&l, &h)| x0 + (prefix[h + 1] - prefix[l]) / (h + 1 - l) as f64)
            .collect()
    }

    /// The trend has the bits of the running means as first written, for
    /// windows of one width (both passes in one loop) and of any widths:
    /// windows cut at one end only or at neither, down to as many samples
    /// as a full window.
    #[test]
    fn trend_is_the_running_means_as_first_written() {
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        for n in [1, 2, 7, 8, 13, 31, 200] {
            let x: Vec<f64> = (0..n)
                .map(|i| 1e3 + (i as f64 * 0.37).sin() * 10.0 + 1e-3 * i as f64)
                .collect();
            for (a, b) in [(0, 0), (1, 1), (2, 3), (4, 0), (0, 5), (6, 6)] {
                if n <= a + b {
                    continue;
                }
                let (general, fixed) = fixed_windows(n, a, b);
                let once = running_mean_reference(&general.lo, &general.hi, &x);
                let want = running_mean_reference(&general.lo, &general.hi, &once);
                for w in [&general, &fixed] {
                    let mut got = Vec::new();
                    trend(w, &x, &mut got);
                    assert_eq!(bits(&got), bits(&want), "n {n} a {a} b {b}");
                }
            }
        }
    }

    /// The trend's buffers kept from call to call carry nothing over: a
    /// signal's trend after longer and shorter ones on this thread (of
    /// either kind of windows) has the bits it has on a fresh thread.
    #[test]
    fn reused_trend_buffers_give_a_fresh_threads_bits() {
        let signal = |n: usize, scale: f64| -> Vec<f64> {
            (0..n)
                .map(|i| scale * (i as f64 * 0.29).cos() + 0.01 * i as f64)
                .collect()
        };
        let x = signal(60, 1.0);
        let (_, fixed) = fixed_windows(60, 4, 5);
        let fresh = std::thread::scope(|sc| {
            sc.spawn(|| {
                let mut out = Vec::new();
                trend(&fixed, &x, &mut out);
                out
            })
            .join()
            .unwrap()
        });
        for (n, a, b) in [(400, 9, 9), (20, 1, 2), (300, 30, 29)] {
            let (general, other) = fixed_windows(n, a, b);
            let mut scratch = Vec::new();
            trend(&other, &signal(n, 1e6), &mut scratch);
            trend(&general, &signal(n, -3.0), &mut scratch);
            let mut again = Vec::new();
            trend(&fixed, &x, &mut again);
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&again), bits(&fresh), "after n {n}");
        }
    }

    #[test]
    fn one_width_is_found_exactly_where_the_bounds_have_it() {
        // A decimal grid (steps off by rounding), an exact one, a jittered
        // one, and periods putting `T/2` on or next to a sample.
        let grids: [Vec<f64>; 3] = [
            (0..400).map(|i| f64::from(i) * 0.01).collect(),
            (0..400).map(f64::from).collect(),
            (0..400)
                .map(|i| f64::from(i) + 0.3 * f64::from((i * 7) % 3))
                .collect(),
        ];
        let (mut found, mut general) = (0, 0);
        for t in &grids {
            let n = t.len();
            let dt = t[1] - t[0];
            for period in [0.5, 2.0, 3.0, 7.5, 20.0, 21.0, 100.0, 350.0, 900.0] {
                let period = period * dt;
                let (lo, hi) = bounds(t, 0.5 * period);
                let (a, b) = (n - 1 - lo[n - 1], hi[0]);
                let fits = n > a + b
                    && (0..n).all(|i| lo[i] == i.saturating_sub(a) && hi[i] == (i + b).min(n - 1));
                let fixed = Windows::new(t, period).fixed;
                assert_eq!(fixed, fits.then_some((a, b)), "{period}");
                if fits {
                    found += 1;
                } else {
                    general += 1;
                }
            }
        }
        assert!(general >= 9, "{general}");
        assert!(found >= 12, "{found}");
    }

    #[test]
    fn line_plus_cosine_keeps_the_line_in_the_interior() {
        let period = 2.0;
        let t: Vec<f64> = (0..2000).map(|i| i as f64 * 0.01).collect();
        let x: Vec<f64> = t
            .iter()
            .map(|&s| 3.0 + 0.4 * s + (std::f64::consts::PI * s).cos())
            .collect();
        let w = Windows::new(&t, period);
        let mut b = Vec::new();
        trend(&w, &x, &mut b);
        for i in 300..1700 {
            // A sampled running mean leaves a residue of order dt / T.
            assert!((b[i] - (3.0 + 0.4 * t[i])).abs() < 0.01, "{i} {}", b[i]);
        }
        let d: Vec<f64> = x.iter().zip(&b).map(|(a, c)| a - c).collect();
        let mut a = Vec::new();
        local_amplitude(&w, &d, &mut a);
        assert!((a[1000] - 1.0).abs() < 0.02);
    }
}
