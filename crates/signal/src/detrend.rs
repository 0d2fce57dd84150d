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

/// The centred windows of one period: sample `i` averages (or ranges over)
/// the samples `lo[i] ..= hi[i]`, those with $|t_j - t_i| \le T/2$. Found once
/// and shared by the running means and the running range.
pub(crate) struct Windows {
    lo: Vec<usize>,
    hi: Vec<usize>,
    /// `(a, b)` when every window is `i - a ..= i + b` cut to the samples
    /// (one width throughout, as on a uniform grid).
    fixed: Option<(usize, usize)>,
}

impl Windows {
    /// The windows of `period` on the time stamps `t` (increasing).
    pub(crate) fn new(t: &[f64], period: f64) -> Self {
        let half = 0.5 * period;
        let (mut l, mut h) = (0usize, 0usize);
        // First sample with t_j >= t_i - T/2, last with t_j <= t_i + T/2
        // (both move forward only).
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
        let fixed = fixed_reach(&lo, &hi);
        Self { lo, hi, fixed }
    }
}

/// `(a, b)` if `lo[i] = max(i - a, 0)` and `hi[i] = min(i + b, n - 1)` for
/// every sample, `a` read off the last sample and `b` off the first.
fn fixed_reach(lo: &[usize], hi: &[usize]) -> Option<(usize, usize)> {
    let n = lo.len();
    let (last, b) = (*lo.last()?, *hi.first()?);
    let a = (n - 1).checked_sub(last)?;
    let lo_ok = lo
        .iter()
        .enumerate()
        .all(|(i, &l)| l == i.saturating_sub(a));
    let hi_ok = hi.iter().enumerate().all(|(i, &h)| h == (i + b).min(n - 1));
    (lo_ok && hi_ok).then_some((a, b))
}

/// `out = M_T(M_T(x))`, the running mean over the windows `w` applied twice.
pub(crate) fn trend(w: &Windows, x: &[f64], out: &mut Vec<f64>) {
    let mut once = Vec::with_capacity(x.len());
    let mut prefix = Vec::with_capacity(x.len() + 1);
    running_mean(w, x, &mut prefix, &mut once);
    running_mean(w, &once, &mut prefix, out);
}

fn running_mean(w: &Windows, x: &[f64], prefix: &mut Vec<f64>, out: &mut Vec<f64>) {
    let x0 = x[0];
    // prefix[k] = sum of (x_j - x0) for j < k
    prefix.clear();
    prefix.push(0.0);
    let mut s = 0.0;
    prefix.extend(x.iter().map(|&v| {
        s += v - x0;
        s
    }));
    out.clear();
    out.extend(w.lo.iter().zip(&w.hi).map(|(&lo, &hi)| {
        let count = (hi + 1 - lo) as f64;
        x0 + (prefix[hi + 1] - prefix[lo]) / count
    }));
}

/// Half the running range of `d` over the windows `w` (of one period).
pub(crate) fn local_amplitude(w: &Windows, d: &[f64], out: &mut Vec<f64>) {
    match w.fixed {
        Some((a, b)) if d.len() > a + b => cyclic_simd::vectorized(
            #[inline(always)]
            || block_range(d, a, b, out),
        ),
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
fn block_range(d: &[f64], a: usize, b: usize, out: &mut Vec<f64>) {
    let n = d.len();
    let k = a + b + 1;
    // Each written once (no zeroing pass): prefix maxima and minima in
    // sample order, suffix ones in reverse order (`rev[n - 1 - j]` for
    // sample `j`).
    let mut pre_max = Vec::with_capacity(n);
    let mut pre_min = Vec::with_capacity(n);
    for blk in d.chunks(k) {
        let (mut hi, mut lo) = (blk[0], blk[0]);
        pre_max.extend(blk.iter().map(|&v| {
            hi = later_max(v, hi);
            hi
        }));
        pre_min.extend(blk.iter().map(|&v| {
            lo = later_min(v, lo);
            lo
        }));
    }
    let mut rev_max = Vec::with_capacity(n);
    let mut rev_min = Vec::with_capacity(n);
    for blk in d.chunks(k).rev() {
        let last = blk[blk.len() - 1];
        let (mut hi, mut lo) = (last, last);
        // Backwards, the running value is the later sample's.
        rev_max.extend(blk.iter().rev().map(|&v| {
            hi = later_max(hi, v);
            hi
        }));
        rev_min.extend(blk.iter().rev().map(|&v| {
            lo = later_min(lo, v);
            lo
        }));
    }
    out.clear();
    out.reserve(n);
    // Cut at the start: `0 ..= i + b`, within the first block.
    out.extend(
        pre_max[b..a + b]
            .iter()
            .zip(&pre_min[b..a + b])
            .map(|(x, m)| 0.5 * (x - m)),
    );
    // Full windows `i - a ..= i + b`.
    let full = n - k + 1;
    let (suf_max, suf_min) = (&rev_max[n - full..], &rev_min[n - full..]);
    out.extend(
        (suf_max.iter().rev().zip(suf_min.iter().rev()))
            .zip(pre_max[k - 1..].iter().zip(&pre_min[k - 1..]))
            .map(|((&sx, &sn), (&px, &pn))| 0.5 * (later_max(px, sx) - later_min(pn, sn))),
    );
    // Cut at the end: `i - a ..= n - 1`.
    let last_start = (n - 1) / k * k;
    let (px, pn) = (pre_max[n - 1], pre_min[n - 1]);
    out.extend((full..n - a).map(|first| {
        let (sx, sn) = (rev_max[n - 1 - first], rev_min[n - 1 - first]);
        if first >= last_start {
            0.5 * (sx - sn)
        } else {
            0.5 * (later_max(px, sx) - later_min(pn, sn))
        }
    }));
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

    /// Windows `i - a ..= i + b` cut to `n` samples.
    fn fixed_windows(n: usize, a: usize, b: usize) -> Windows {
        let lo: Vec<usize> = (0..n).map(|i| i.saturating_sub(a)).collect();
        let hi: Vec<usize> = (0..n).map(|i| (i + b).min(n - 1)).collect();
        let fixed = fixed_reach(&lo, &hi);
        Windows { lo, hi, fixed }
    }

    #[test]
    fn block_range_gives_the_queues_bits() {
        // Few distinct values (many ties), signed zeros among them.
        let levels = [-0.0, 0.0, 1.5, -2.25, 0.0, -0.0, 3.0, 1.5];
        for n in [7, 8, 30, 31, 97] {
            let d: Vec<f64> = (0..n).map(|i| levels[(i * i + 3 * i) % 8]).collect();
            for (a, b) in [(0, 0), (1, 1), (2, 3), (3, 2), (5, 5), (0, 4), (4, 0)] {
                if n <= a + b {
                    continue;
                }
                let w = fixed_windows(n, a, b);
                assert_eq!(w.fixed, Some((a, b)));
                let (mut fast, mut slow) = (Vec::new(), Vec::new());
                local_amplitude(&w, &d, &mut fast);
                queue_range(&w, &d, &mut slow);
                assert_eq!(fast.len(), n);
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&fast), bits(&slow), "n {n} a {a} b {b}");
            }
        }
        // Irregular windows are not taken for fixed ones.
        let t = [0.0, 1.0, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0];
        assert_eq!(Windows::new(&t, 2.0).fixed, None);
        let u: Vec<f64> = (0..20).map(f64::from).collect();
        assert_eq!(Windows::new(&u, 4.0).fixed, Some((2, 2)));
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
