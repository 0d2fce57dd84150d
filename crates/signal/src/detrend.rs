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

use std::collections::VecDeque;

/// `out = M_T(M_T(x))`, the running mean of window `period` applied twice.
pub(crate) fn trend(t: &[f64], x: &[f64], period: f64, out: &mut Vec<f64>) {
    let mut once = Vec::with_capacity(x.len());
    running_mean(t, x, period, &mut once);
    running_mean(t, &once, period, out);
}

fn running_mean(t: &[f64], x: &[f64], period: f64, out: &mut Vec<f64>) {
    let n = x.len();
    let half = 0.5 * period;
    let x0 = x[0];
    // prefix[k] = sum of (x_j - x0) for j < k
    let mut prefix = Vec::with_capacity(n + 1);
    prefix.push(0.0);
    let mut s = 0.0;
    for &v in x {
        s += v - x0;
        prefix.push(s);
    }
    out.clear();
    let (mut lo, mut hi) = (0usize, 0usize);
    for &ti in t {
        while t[lo] < ti - half {
            lo += 1;
        }
        while hi + 1 < n && t[hi + 1] <= ti + half {
            hi += 1;
        }
        let count = (hi + 1 - lo) as f64;
        out.push(x0 + (prefix[hi + 1] - prefix[lo]) / count);
    }
}

/// Half the running range of `d` over a centred window of one `period`.
pub(crate) fn local_amplitude(t: &[f64], d: &[f64], period: f64, out: &mut Vec<f64>) {
    let n = d.len();
    let half = 0.5 * period;
    let mut maxq: VecDeque<usize> = VecDeque::new();
    let mut minq: VecDeque<usize> = VecDeque::new();
    out.clear();
    let mut next = 0usize;
    for &ti in t {
        while next < n && t[next] <= ti + half {
            while maxq.back().is_some_and(|&j| d[j] <= d[next]) {
                maxq.pop_back();
            }
            maxq.push_back(next);
            while minq.back().is_some_and(|&j| d[j] >= d[next]) {
                minq.pop_back();
            }
            minq.push_back(next);
            next += 1;
        }
        while maxq.front().is_some_and(|&j| t[j] < ti - half) {
            maxq.pop_front();
        }
        while minq.front().is_some_and(|&j| t[j] < ti - half) {
            minq.pop_front();
        }
        let hi = maxq.front().map_or(0.0, |&j| d[j]);
        let lo = minq.front().map_or(0.0, |&j| d[j]);
        out.push(0.5 * (hi - lo));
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
        let mut b = Vec::new();
        trend(&t, &x, period, &mut b);
        for i in 300..1700 {
            // A sampled running mean leaves a residue of order dt / T.
            assert!((b[i] - (3.0 + 0.4 * t[i])).abs() < 0.01, "{i} {}", b[i]);
        }
        let d: Vec<f64> = x.iter().zip(&b).map(|(a, c)| a - c).collect();
        let mut a = Vec::new();
        local_amplitude(&t, &d, period, &mut a);
        assert!((a[1000] - 1.0).abs() < 0.02);
    }
}
