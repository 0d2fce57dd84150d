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
    let mut prefix = vec![0.0; n + 1];
    let mut s = 0.0;
    for (p, &v) in prefix[1..].iter_mut().zip(x) {
        s += v - x0;
        *p = s;
    }
    out.clear();
    out.resize(n, 0.0);
    let (mut lo, mut hi) = (0usize, 0usize);
    for (o, &ti) in out.iter_mut().zip(t) {
        let (a, b) = (ti - half, ti + half);
        while t[lo] < a {
            lo += 1;
        }
        while hi + 1 < n && t[hi + 1] <= b {
            hi += 1;
        }
        let count = (hi + 1 - lo) as f64;
        *o = x0 + (prefix[hi + 1] - prefix[lo]) / count;
    }
}

/// Half the running range of `d` over a centred window of one `period`.
pub(crate) fn local_amplitude(t: &[f64], d: &[f64], period: f64, out: &mut Vec<f64>) {
    let n = d.len();
    let half = 0.5 * period;
    // Monotone queues of sample indices: `q[head..]` is the queue, pushed at
    // the back and popped at both ends (every index enters once, so a buffer
    // of `n` never moves).
    let mut maxq: Vec<usize> = Vec::with_capacity(n);
    let mut minq: Vec<usize> = Vec::with_capacity(n);
    let (mut max_head, mut min_head) = (0usize, 0usize);
    out.clear();
    out.reserve(n);
    let mut next = 0usize;
    for &ti in t {
        while next < n && t[next] <= ti + half {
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
        let lo_t = ti - half;
        while maxq.get(max_head).is_some_and(|&j| t[j] < lo_t) {
            max_head += 1;
        }
        while minq.get(min_head).is_some_and(|&j| t[j] < lo_t) {
            min_head += 1;
        }
        let hi = maxq.get(max_head).map_or(0.0, |&j| d[j]);
        let lo = minq.get(min_head).map_or(0.0, |&j| d[j]);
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
