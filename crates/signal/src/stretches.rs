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

/// Per-sample local periodicity `rho` in `[-1, 1]`.
pub(crate) fn periodicity(d: &[f64], lag: f64, out: &mut Vec<f64>) {
    let n = d.len();
    out.clear();
    out.resize(n, 0.0);
    let l = lag.max(2.0);
    let k_lo = ((0.8 * l).floor() as usize).max(1);
    let k_hi = (1.25 * l).ceil() as usize;
    let w = ((1.5 * l).ceil() as usize).max(3);
    let step = (k_lo / 20).max(1);
    let k_mid = l.round() as usize;
    let stride = (k_lo / 32).max(1);
    let mut e = vec![0.0; n + 1]; // prefix sums of d^2
    let mut s = 0.0;
    for (ej, &v) in e[1..].iter_mut().zip(d) {
        s += v * v;
        *ej = s;
    }
    let mut best: Vec<f64> = vec![f64::NEG_INFINITY; n];
    // Largest lag that fits; window pairs start where every lag fits.
    let k_top = k_hi.min(n.saturating_sub(w + 1));
    let lags: Vec<usize> = (k_lo..=k_top).step_by(step).collect();
    // Window sums read the prefix sums up to index `n - k_top - 1` only.
    let len = n.saturating_sub(k_top);
    let mut p = [
        vec![0.0; len + 1],
        vec![0.0; len + 1],
        vec![0.0; len + 1],
        vec![0.0; len + 1],
    ];
    // Four lags at a time: four independent running sums (each in the same
    // order as alone); a short last group repeats its last lag.
    for group in lags.chunks(4) {
        let k: [usize; 4] = std::array::from_fn(|q| group[q.min(group.len() - 1)]);
        let [p0, p1, p2, p3] = &mut p;
        // Every slice `len` long, so the loop needs no bounds checks.
        let (p0, p1, p2, p3) = (
            &mut p0[1..=len],
            &mut p1[1..=len],
            &mut p2[1..=len],
            &mut p3[1..=len],
        );
        let (d0, d1, d2, d3) = (
            &d[k[0]..k[0] + len],
            &d[k[1]..k[1] + len],
            &d[k[2]..k[2] + len],
            &d[k[3]..k[3] + len],
        );
        let mut acc = [0.0; 4];
        let lanes = d[..len].iter().zip(d0).zip(d1).zip(d2).zip(d3);
        let sums = p0
            .iter_mut()
            .zip(p1.iter_mut())
            .zip(p2.iter_mut())
            .zip(p3.iter_mut());
        for (((((&a, b0), b1), b2), b3), (((s0, s1), s2), s3)) in lanes.zip(sums) {
            acc[0] += a * b0;
            acc[1] += a * b1;
            acc[2] += a * b2;
            acc[3] += a * b3;
            (*s0, *s1, *s2, *s3) = (acc[0], acc[1], acc[2], acc[3]);
        }
        for (pk, &k) in p.iter().zip(&k).take(group.len()) {
            // Window pairs of every lag share the centre st + (w + L) / 2;
            // evaluated every `stride` samples and filled linearly below.
            for st in (0..n - k_top - w).step_by(stride) {
                let num = pk[st + w] - pk[st];
                let e1 = e[st + w] - e[st];
                let e2 = e[st + k + w] - e[st + k];
                let den = (e1 * e2).sqrt();
                let r = if den > 0.0 { num / den } else { 0.0 };
                let c = st + (w + k_mid) / 2;
                if c < n && r > best[c] {
                    best[c] = r;
                }
            }
        }
    }
    // Linear between the evaluated centres, held towards the ends.
    let known: Vec<usize> = (0..n).filter(|&i| best[i].is_finite()).collect();
    let (Some(&first), Some(&last)) = (known.first(), known.last()) else {
        return;
    };
    out[..=first].fill(best[first]);
    out[last..].fill(best[last]);
    // Segment by segment: samples `a + 1 ..= b` from the segment `a, b`
    // (the last one up to, not including, `last`).
    for pair in known.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        let end = if b == last { b } else { b + 1 };
        let (ba, bb) = (best[a], best[b]);
        for (i, o) in (a + 1..end).zip(&mut out[a + 1..end]) {
            *o = ba + (bb - ba) * (i - a) as f64 / (b - a) as f64;
        }
    }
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
            let mut end = i;
            while end + 1 < n && rho[end + 1] > stay {
                end += 1;
            }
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
}
