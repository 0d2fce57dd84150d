//! Instantaneous period, amplitude and midline from the extrema.
//!
//! Period: every interval between consecutive peaks, and between consecutive
//! valleys, of one cyclic stretch gives a sample
//! $T = t_{k+1} - t_k$ placed at the interval's midpoint
//! $\tfrac12(t_k + t_{k+1})$; the samples of both kinds are merged in time
//! order and linearly interpolated to every time stamp, held constant before
//! the first and after the last. Extrema on the first or last sample are
//! left out (their true time may lie outside the recording). An interval differing by more than
//! [`OUTLIER_FRACTION`] from the median of the intervals whose midpoints lie
//! within 1.5 rough periods of its own is left out (a knee angle's deeper
//! valley can alternate between its two valleys, giving intervals of 0.6 and
//! 1.4 periods).
//!
//! Amplitude and midline: the peak envelope $P(t)$ and the valley envelope
//! $V(t)$ interpolate the extremum values linearly (held at the ends);
//! $$A(t) = \tfrac12\left(P(t) - V(t)\right), \qquad m(t) = \tfrac12\left(P(t) + V(t)\right).$$
//! $A$ is half the peak-to-valley distance; $m$ is the instantaneous centre
//! that a phase estimator subtracts ($x - m$). Envelopes through the extrema
//! keep a translating coordinate's amplitude free of the translation.

use crate::extrema::Extremum;
use crate::stretches::Stretch;
use crate::util::{interpolate_points, median_in_place};

/// Relative deviation from the local median beyond which an interval is left out.
pub(crate) const OUTLIER_FRACTION: f64 = 0.25;

fn stretch_of(stretches: &[Stretch], index: usize) -> Option<usize> {
    stretches
        .iter()
        .position(|s| (s.start..=s.end).contains(&index))
}

/// Consecutive intervals `(midpoint, length)` of one kind within one stretch,
/// leaving out extrema on the first or last of the `n` samples (their true
/// time may lie outside the recording).
pub(crate) fn intervals(ext: &[Extremum], stretches: &[Stretch], n: usize) -> Vec<(f64, f64)> {
    let inner = |e: &Extremum| e.index > 0 && e.index + 1 < n;
    ext.windows(2)
        .filter(|w| {
            let a = stretch_of(stretches, w[0].index);
            inner(&w[0]) && inner(&w[1]) && a.is_some() && a == stretch_of(stretches, w[1].index)
        })
        .map(|w| (0.5 * (w[0].t + w[1].t), w[1].t - w[0].t))
        .collect()
}

/// Per-sample period; `false` if there is no interval at all.
pub(crate) fn period(
    t: &[f64],
    peaks: &[Extremum],
    valleys: &[Extremum],
    stretches: &[Stretch],
    rough: f64,
    out: &mut Vec<f64>,
) -> bool {
    let mut pts = intervals(peaks, stretches, t.len());
    pts.extend(intervals(valleys, stretches, t.len()));
    if pts.is_empty() {
        return false;
    }
    pts.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    let mut window = Vec::new();
    let keep: Vec<bool> = pts
        .iter()
        .map(|&(m, v)| {
            window.clear();
            window.extend(
                pts.iter()
                    .filter(|p| (p.0 - m).abs() <= 1.5 * rough)
                    .map(|p| p.1),
            );
            let med = median_in_place(&mut window);
            (v - med).abs() <= OUTLIER_FRACTION * med
        })
        .collect();
    let mut kept = keep.iter();
    pts.retain(|_| kept.next().copied().unwrap_or(true));
    if pts.is_empty() {
        return false;
    }
    // Merge equal midpoints so the interpolation nodes increase strictly.
    let mut pt: Vec<f64> = Vec::with_capacity(pts.len());
    let mut pv: Vec<f64> = Vec::with_capacity(pts.len());
    let mut count = 0.0;
    for (m, v) in pts {
        if pt.last().is_some_and(|&l| l >= m) {
            let k = pv.len() - 1;
            count += 1.0;
            pv[k] += (v - pv[k]) / count;
        } else {
            pt.push(m);
            pv.push(v);
            count = 1.0;
        }
    }
    interpolate_points(&pt, &pv, t, out);
    true
}

/// Per-sample envelope of one kind of extrema (needs at least one).
pub(crate) fn envelope(t: &[f64], ext: &[Extremum], out: &mut Vec<f64>) {
    let pt: Vec<f64> = ext.iter().map(|e| e.t).collect();
    let pv: Vec<f64> = ext.iter().map(|e| e.value).collect();
    interpolate_points(&pt, &pv, t, out);
}
