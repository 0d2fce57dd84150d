//! Baselines: constant, per-cycle median, line through the peaks, and
//! piecewise-constant segments with change detection.
//!
//! - Constant: the median of the signal.
//! - Per-cycle median: for the samples of each peak-to-peak cycle
//!   $[t_{p_k}, t_{p_{k+1}})$ the median of the signal over that cycle (the
//!   paper's first option for a translating coordinate; it steps at every
//!   peak). Samples before the first / after the last peak take the nearest
//!   cycle's value.
//! - [`PeakLine`]: least-squares lines through the peak values, against time,
//!   $g(t) = a + s\\,t$, and against the peak count,
//!   $g(k) = a_c + s_c\\,k$ ($k = 0, 1, \dots$; $s_c$ is the advance per stroke, the
//!   form the translation section of the design uses with $k = \phi / 2\pi$).
//! - [`Segments`]: a baseline or amplitude change is a jump of more than
//!   `threshold` $\cdot A$ between consecutive extrema of one kind ($A$ the
//!   current segment's mean half peak-to-valley). Each segment gets
//!   $b = \tfrac12(\bar P + \bar V)$ and $A = \tfrac12(\bar P - \bar V)$ from the
//!   means of its peak and valley values.

use crate::error::{Error, Result};
use crate::extrema::Extremum;
use crate::util::median_of_slice;

/// The median of `x` (`NaN` for an empty slice).
pub fn constant_baseline(x: &[f64]) -> f64 {
    median_of_slice(x)
}

/// Per-sample median of `x` over each peak-to-peak cycle (see the module doc);
/// the constant median if there are fewer than two peaks. `peaks` must be in
/// time order with indices into `x` (others leave the affected samples at 0).
pub fn per_cycle_median(x: &[f64], peaks: &[Extremum]) -> Vec<f64> {
    let n = x.len();
    if peaks.len() < 2 {
        return vec![constant_baseline(x); n];
    }
    let mut out = vec![0.0; n];
    let last = peaks.len() - 2;
    for (k, w) in peaks.windows(2).enumerate() {
        let (a, b) = (w[0].index.min(n), w[1].index.min(n));
        let m = median_of_slice(&x[a..b.max(a + 1).min(n)]);
        let from = if k == 0 { 0 } else { a };
        let to = if k == last { n } else { b };
        if from < to {
            for o in &mut out[from..to] {
                *o = m;
            }
        }
    }
    out
}

/// Lines fitted through the peaks (see the module doc).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PeakLine {
    /// Value of the time line at `t = 0`.
    pub intercept: f64,
    /// Slope of the time line, value per unit of `t`.
    pub slope: f64,
    /// Value of the count line at the first peak (`k = 0`).
    pub cycle_intercept: f64,
    /// Slope of the count line: advance per stroke (per peak-to-peak cycle).
    pub slope_per_cycle: f64,
}

impl PeakLine {
    /// Fits both lines through `peaks`.
    ///
    /// # Errors
    /// [`Error::TooFewExtrema`] with fewer than two peaks.
    pub fn fit(peaks: &[Extremum]) -> Result<Self> {
        if peaks.len() < 2 {
            return Err(Error::TooFewExtrema {
                found: peaks.len(),
                required: 2,
            });
        }
        let (intercept, slope) = line_fit(peaks.iter().map(|p| (p.t, p.value)));
        let (cycle_intercept, slope_per_cycle) =
            line_fit(peaks.iter().enumerate().map(|(k, p)| (k as f64, p.value)));
        Ok(Self {
            intercept,
            slope,
            cycle_intercept,
            slope_per_cycle,
        })
    }

    /// The time line at `t`.
    pub fn at_time(&self, t: f64) -> f64 {
        self.intercept + self.slope * t
    }

    /// The count line at (fractional) cycle count `k`.
    pub fn at_cycle(&self, k: f64) -> f64 {
        self.cycle_intercept + self.slope_per_cycle * k
    }
}

/// Least-squares `(intercept, slope)` of `y = a + s u` through `(u, y)`
/// points, centred for precision; slope 0 when every `u` is equal.
pub fn line_fit(points: impl Iterator<Item = (f64, f64)> + Clone) -> (f64, f64) {
    let n = points.clone().count() as f64;
    let (su, sy) = points
        .clone()
        .fold((0.0, 0.0), |(a, b), (u, y)| (a + u, b + y));
    let (mu, my) = (su / n, sy / n);
    let (mut suu, mut suy) = (0.0, 0.0);
    for (u, y) in points {
        suu += (u - mu) * (u - mu);
        suy += (u - mu) * (y - my);
    }
    let s = if suu > 0.0 { suy / suu } else { 0.0 };
    (my - s * mu, s)
}

/// A detected baseline or amplitude change.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BaselineChange {
    /// Time of the change: midway between the last extremum of the old
    /// segment and the first of the new one.
    pub t: f64,
    /// First sample at or after `t`.
    pub index: usize,
    /// Baseline of the segment before.
    pub old_baseline: f64,
    /// Baseline of the segment after.
    pub new_baseline: f64,
    /// Amplitude of the segment before.
    pub old_amplitude: f64,
    /// Amplitude of the segment after.
    pub new_amplitude: f64,
}

/// Piecewise-constant baseline and amplitude with their change points.
#[derive(Debug, Clone, PartialEq)]
pub struct Segments {
    /// The changes, in time order.
    pub changes: Vec<BaselineChange>,
    /// Per-sample baseline of the segment each sample lies in.
    pub baseline: Vec<f64>,
    /// Per-sample amplitude of the segment each sample lies in.
    pub amplitude: Vec<f64>,
}

#[derive(Default)]
struct SegAcc {
    peaks: Vec<f64>,
    valleys: Vec<f64>,
    half_swings: f64,
    n_swings: usize,
}

impl SegAcc {
    fn amplitude(&self) -> Option<f64> {
        (self.n_swings > 0).then(|| self.half_swings / self.n_swings as f64)
    }
}

/// Segments the signal at jumps of more than `threshold` times the current
/// amplitude between consecutive extrema of one kind.
///
/// # Errors
/// [`Error::TooFewExtrema`] without at least one peak and one valley;
/// [`Error::InvalidParameter`] for a non-positive `threshold`.
pub fn segments(
    t: &[f64],
    peaks: &[Extremum],
    valleys: &[Extremum],
    threshold: f64,
) -> Result<Segments> {
    if peaks.is_empty() || valleys.is_empty() {
        return Err(Error::TooFewExtrema {
            found: peaks.len() + valleys.len(),
            required: 2,
        });
    }
    if !(threshold.is_finite() && threshold > 0.0) {
        return Err(Error::InvalidParameter {
            name: "change_threshold",
            value: threshold,
            expected: "a positive fraction of the amplitude",
        });
    }
    // Merge in time order: (time, value, is_peak).
    let mut all: Vec<(f64, f64, bool)> = peaks.iter().map(|e| (e.t, e.value, true)).collect();
    all.extend(valleys.iter().map(|e| (e.t, e.value, false)));
    all.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut segs: Vec<SegAcc> = vec![SegAcc::default()];
    let mut change_times: Vec<f64> = Vec::new();
    let mut prev: Option<(f64, f64, bool)> = None;
    for &(te, v, is_peak) in &all {
        let cur = segs.last_mut().expect("at least one segment");
        let same = if is_peak {
            cur.peaks.last()
        } else {
            cur.valleys.last()
        };
        if let (Some(&last), Some(a)) = (same, cur.amplitude())
            && (v - last).abs() > threshold * a
        {
            let tp = prev.map_or(te, |p| p.0);
            change_times.push(0.5 * (tp + te));
            segs.push(SegAcc::default());
            prev = None;
        }
        let cur = segs.last_mut().expect("at least one segment");
        if let Some((_, pv, pk)) = prev
            && pk != is_peak
        {
            cur.half_swings += 0.5 * (v - pv).abs();
            cur.n_swings += 1;
        }
        if is_peak {
            cur.peaks.push(v);
        } else {
            cur.valleys.push(v);
        }
        prev = Some((te, v, is_peak));
    }
    let mean = |v: &[f64]| (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64);
    let fallback_amp = segs.iter().find_map(SegAcc::amplitude).unwrap_or(0.0);
    let mut stats: Vec<(f64, f64)> = Vec::with_capacity(segs.len());
    for s in &segs {
        let stat = match (mean(&s.peaks), mean(&s.valleys)) {
            (Some(p), Some(q)) => (0.5 * (p + q), 0.5 * (p - q)),
            (Some(p), None) => {
                let a = stats.last().map_or(fallback_amp, |x| x.1);
                (p - a, a)
            }
            (None, Some(q)) => {
                let a = stats.last().map_or(fallback_amp, |x| x.1);
                (q + a, a)
            }
            (None, None) => stats.last().copied().unwrap_or((0.0, fallback_amp)),
        };
        stats.push(stat);
    }
    let changes: Vec<BaselineChange> = change_times
        .iter()
        .enumerate()
        .map(|(k, &tc)| BaselineChange {
            t: tc,
            index: t.partition_point(|&s| s < tc),
            old_baseline: stats[k].0,
            new_baseline: stats[k + 1].0,
            old_amplitude: stats[k].1,
            new_amplitude: stats[k + 1].1,
        })
        .collect();
    // Sample `i` lies in the segment after every change, in order, whose
    // index is at most `i`: segment `k` runs from where segment `k - 1`
    // ends to the later of that and change `k`'s index (so a change whose
    // index lies behind an earlier one's has an empty segment before it).
    let n = t.len();
    let mut baseline = Vec::with_capacity(n);
    let mut amplitude = Vec::with_capacity(n);
    for (k, &(level, amp)) in stats.iter().enumerate() {
        let from = baseline.len();
        let to = changes.get(k).map_or(n, |c| c.index.clamp(from, n));
        baseline.resize(to, level);
        amplitude.resize(to, amp);
    }
    Ok(Segments {
        changes,
        baseline,
        amplitude,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Alternating extrema of a wave about `level(k)` with half-swing
    /// `swing(k)` at cycle `k`, a half cycle apart.
    fn extrema(
        cycles: usize,
        level: impl Fn(usize) -> f64,
        swing: impl Fn(usize) -> f64,
    ) -> (Vec<Extremum>, Vec<Extremum>) {
        let at = |index: usize, value: f64| Extremum {
            index,
            t: index as f64 * 0.01,
            value,
        };
        let peaks = (0..cycles)
            .map(|k| at(100 * k + 20, level(k) + swing(k)))
            .collect();
        let valleys = (0..cycles)
            .map(|k| at(100 * k + 70, level(k) - swing(k)))
            .collect();
        (peaks, valleys)
    }

    /// A value per cycle.
    type PerCycle = dyn Fn(usize) -> f64;

    /// The per-sample baseline and amplitude are those of the segment after
    /// every change, in order, whose index the sample has reached: the
    /// sample-by-sample walk's values, with no, one and several changes, and
    /// time stamps that end before or after the extrema.
    #[test]
    fn per_sample_segments_are_the_walks() {
        let steps = |k: usize| [0.0, 0.0, 0.0, 3.0, 3.0, 3.0, -2.0, -2.0][k.min(7)];
        let cases: [(&PerCycle, &PerCycle, usize); 4] = [
            (&|_| 1.0, &|_| 0.5, 0),
            (&steps, &|_| 0.5, 2),
            (&|_| 0.0, &|k| if k < 4 { 0.5 } else { 2.0 }, 1),
            (&steps, &|k| if k < 5 { 0.5 } else { 1.5 }, 3),
        ];
        let mut seen = 0;
        for (level, swing, expected_changes) in cases {
            let (peaks, valleys) = extrema(8, level, swing);
            for n in [850, 500, 5] {
                let t: Vec<f64> = (0..n).map(|i| i as f64 * 0.01).collect();
                let s = segments(&t, &peaks, &valleys, 0.25).unwrap();
                if n == 850 {
                    assert_eq!(s.changes.len(), expected_changes);
                }
                let stat = |k: usize| {
                    if k == 0 {
                        (s.changes[0].old_baseline, s.changes[0].old_amplitude)
                    } else {
                        (
                            s.changes[k - 1].new_baseline,
                            s.changes[k - 1].new_amplitude,
                        )
                    }
                };
                let mut k = 0;
                for i in 0..n {
                    while k < s.changes.len() && i >= s.changes[k].index {
                        k += 1;
                    }
                    if s.changes.is_empty() {
                        assert_eq!(s.baseline[i].to_bits(), s.baseline[0].to_bits());
                        assert_eq!(s.amplitude[i].to_bits(), s.amplitude[0].to_bits());
                    } else {
                        let (b, a) = stat(k);
                        assert_eq!(s.baseline[i].to_bits(), b.to_bits(), "sample {i}");
                        assert_eq!(s.amplitude[i].to_bits(), a.to_bits(), "sample {i}");
                    }
                }
                assert_eq!((s.baseline.len(), s.amplitude.len()), (n, n));
                seen += s.changes.len();
            }
        }
        assert!(seen >= 18, "{seen}");
    }
}
