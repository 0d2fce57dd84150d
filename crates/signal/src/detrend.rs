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
//! computed with monotone queues in linear time.

/// The centred windows of one period: sample `i` averages (or ranges over)
/// the samples `lo[i] ..= hi[i]`, those with $|t_j - t_i| \le T/2$. Found once
/// and shared by the running means and the running range.
pub(crate) struct Windows {
    lo: Vec<usize>,
    hi: Vec<usize>,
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
        Self { lo, hi }
    }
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
