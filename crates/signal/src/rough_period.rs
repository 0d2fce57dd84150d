//! Rough period from averaged, normalised, clipped autocorrelations.
//!
//! The signal is resampled onto a uniform grid of its median step `dt` (and
//! block-averaged down to at most [`MAX_ACF_SAMPLES`] samples). For each window
//! size $W = N, N/2, N/4, \dots$ (at least [`MIN_WINDOW`] samples) the recording
//! is cut into consecutive windows (the last one aligned to the end); in each window the least-squares line
//! is removed, values are clipped to $\pm 3 \cdot 1.4826\,\mathrm{MAD}$ (so a sensor
//! spike cannot dominate) and the unbiased normalised autocorrelation
//!
//! $$r_w(k) = \frac{\frac{1}{W-k}\sum_{i<W-k} y_i\\,y_{i+k}}{\frac{1}{W}\sum_i y_i^2}, \quad k \le W/3$$
//!
//! is formed (by FFT). The windows' $r_w$ are averaged with equal weight, so the loudest
//! stretch cannot capture the estimate. On the average, the local maxima after
//! the first local minimum are candidates (the highest must reach 0.3); the
//! *first* one reaching
//! `threshold` (0.7) times the highest is the period of that window size
//! (refined between lags by the cosine through three lags, exact for a
//! harmonic's autocorrelation). The rough period is the median
//! over the window sizes that found one. It is rough (about 0.1-0.3 % on a
//! pure cosine, from the few cycles in the smallest windows); the
//! instantaneous period from the extrema is the precise one.

use std::borrow::Cow;
use std::cell::Cell;

use crate::error::{Error, Result};
use crate::fft::with_autocorrelation;
use crate::util::{Grid, median_in_place, resample_uniform};

/// Largest number of (block-averaged) samples the autocorrelation works on.
pub(crate) const MAX_ACF_SAMPLES: usize = 1024;
/// Lowest averaged autocorrelation a period maximum must reach (noise stays
/// far below; a recorded cycle reaches 0.5 to 1).
pub(crate) const MIN_CORRELATION: f64 = 0.3;
/// Smallest window, in (block-averaged) samples.
pub(crate) const MIN_WINDOW: usize = 32;
/// Most window sizes a signal has: `MAX_ACF_SAMPLES >> level` is at least
/// [`MIN_WINDOW`] up to this many levels.
const LEVELS: usize = (MAX_ACF_SAMPLES / MIN_WINDOW).ilog2() as usize + 1;

/// Rough period of `(t, x)` in the unit of `t`, `grid` that of `t`;
/// inputs must be validated.
pub(crate) fn rough_period(
    t: &[f64],
    x: &[f64],
    grid: Grid,
    threshold: f64,
    levels: usize,
) -> Result<f64> {
    // This thread's buffers, kept from call to call (each cleared and
    // filled before it is read, so the same values as fresh ones).
    thread_local! {
        static BUFFERS: Cell<Buffers> = const { Cell::new(Buffers::new()) };
    }
    let mut b = BUFFERS.take();
    // The windows' maps and the averaging of their correlations are
    // independent lanes.
    let r = cyclic_simd::vectorized(
        #[inline(always)]
        || rough_period_in(t, x, grid, threshold, levels, &mut b),
    );
    BUFFERS.set(b);
    r
}

/// This thread's buffers of [`rough_period`], kept from call to call
/// (cleared and filled before they are read).
#[derive(Default)]
struct Buffers {
    /// The block-averaged signal.
    averaged: Vec<f64>,
    /// Every prepared window, one after another.
    data: Vec<f64>,
    /// The prepared windows.
    windows: Vec<Window>,
    /// The absolute values of a window to be clipped.
    scratch: Vec<f64>,
    /// The averaged autocorrelations, one per level.
    acc: Vec<Vec<f64>>,
    /// The lag sums of the windows of a pair.
    sums: Vec<f64>,
    sums_b: Vec<f64>,
}

impl Buffers {
    /// Empty buffers.
    const fn new() -> Self {
        Self {
            averaged: Vec::new(),
            data: Vec::new(),
            windows: Vec::new(),
            scratch: Vec::new(),
            acc: Vec::new(),
            sums: Vec::new(),
            sums_b: Vec::new(),
        }
    }
}

/// [`rough_period`] as built, with the buffers `b`.
#[inline(always)]
fn rough_period_in(
    t: &[f64],
    x: &[f64],
    grid: Grid,
    threshold: f64,
    levels: usize,
    b: &mut Buffers,
) -> Result<f64> {
    let dt = grid.dt;
    let uniform: Cow<'_, [f64]> = if grid.uniform {
        Cow::Borrowed(x)
    } else {
        Cow::Owned(resample_uniform(t, x, dt))
    };
    let factor = uniform.len().div_ceil(MAX_ACF_SAMPLES).max(1);
    let y: &[f64] = if factor == 1 {
        &uniform
    } else {
        b.averaged.clear();
        b.averaged.extend(
            uniform
                .chunks_exact(factor)
                .map(|c| c.iter().sum::<f64>() / factor as f64),
        );
        &b.averaged
    };
    let dt_eff = dt * factor as f64;
    let scale = y.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let n = y.len();
    let no_period = Error::NoPeriod {
        threshold,
        max_lag_seconds: (n / 3) as f64 * dt_eff,
    };
    if n < MIN_WINDOW {
        return Err(no_period);
    }
    // Every window of every level, prepared, one after another in `data`.
    let (data, windows, scratch) = (&mut b.data, &mut b.windows, &mut b.scratch);
    data.clear();
    windows.clear();
    let mut n_levels = 0;
    for level in 0..levels {
        let w = n >> level;
        if w < MIN_WINDOW {
            break;
        }
        n_levels = level + 1;
        let full = n / w;
        let starts = (0..full)
            .map(|k| k * w)
            .chain((full * w < n).then_some(n - w));
        for s in starts {
            // Prepared in place at the end of `data`, taken off again if
            // it is no signal.
            let offset = data.len();
            prepare_window(&y[s..s + w], data, scratch);
            let energy = sum_of_squares(&data[offset..]) / w as f64;
            // A residue at rounding level (a straight line, a constant) is no signal.
            if energy > (1e-10 * scale) * (1e-10 * scale) {
                windows.push(Window {
                    level,
                    offset,
                    energy,
                });
            } else {
                data.truncate(offset);
            }
        }
    }
    // Averaged autocorrelations per level: windows go through the FFT in
    // pairs (real and imaginary part), consecutive windows together, so a
    // level's odd window shares a transform with the next level's first.
    if b.acc.len() < n_levels {
        b.acc.resize_with(n_levels, Vec::new);
    }
    let acc = &mut b.acc[..n_levels];
    for (l, a) in acc.iter_mut().enumerate() {
        a.clear();
        a.resize((n >> l) / 3 + 1, 0.0);
    }
    // At most `log2(MAX_ACF_SAMPLES / MIN_WINDOW) + 1` levels.
    let mut count = [0usize; LEVELS];
    let count = &mut count[..n_levels];
    let (sums, sums_b) = (&mut b.sums, &mut b.sums_b);
    sums.clear();
    sums.resize(n / 3 + 1, 0.0);
    sums_b.clear();
    sums_b.resize(n / 3 + 1, 0.0);
    let data = &*data;
    with_autocorrelation(n, |fft| {
        let slice = |win: &Window| &data[win.offset..win.offset + (n >> win.level)];
        for pair in windows.chunks(2) {
            match pair {
                [a, b] => {
                    let (la, lb) = (acc[a.level].len(), acc[b.level].len());
                    fft.sums_pair(slice(a), slice(b), &mut sums[..la], &mut sums_b[..lb]);
                    if a.level == b.level {
                        let w = n >> a.level;
                        let (ea, eb) = (a.energy, b.energy);
                        for (k, ((acc_k, sa), sb)) in acc[a.level]
                            .iter_mut()
                            .zip(&*sums)
                            .zip(&*sums_b)
                            .enumerate()
                        {
                            *acc_k += (sa / ea + sb / eb) / (w - k) as f64;
                        }
                    } else {
                        a.add(&mut acc[a.level], sums, n);
                        b.add(&mut acc[b.level], sums_b, n);
                    }
                    count[a.level] += 1;
                    count[b.level] += 1;
                }
                [a] => {
                    let la = acc[a.level].len();
                    fft.sums(slice(a), &mut sums[..la]);
                    a.add(&mut acc[a.level], sums, n);
                    count[a.level] += 1;
                }
                _ => {}
            }
        }
    });
    let mut estimates = [0.0; LEVELS];
    let mut found = 0;
    for (acc, &count) in acc.iter_mut().zip(&*count) {
        if count == 0 {
            continue;
        }
        for a in acc.iter_mut() {
            *a /= count as f64;
        }
        if let Some(lag) = pick_lag(acc, threshold) {
            estimates[found] = lag * dt_eff;
            found += 1;
        }
    }
    if found == 0 {
        return Err(no_period);
    }
    Ok(median_in_place(&mut estimates[..found]))
}

/// A prepared window: its level (length `n >> level`), where it starts in
/// the shared buffer, and its mean energy.
struct Window {
    level: usize,
    offset: usize,
    energy: f64,
}

impl Window {
    /// Adds the window's normalised, unbiased autocorrelation (from the sums
    /// `s_k`) to `acc`; `n` the length of level 0.
    #[inline(always)]
    fn add(&self, acc: &mut [f64], sums: &[f64], n: usize) {
        let w = n >> self.level;
        for (k, (acc_k, sa)) in acc.iter_mut().zip(sums).enumerate() {
            *acc_k += sa / self.energy / (w - k) as f64;
        }
    }
}

/// Appends `y` to `out` with its least-squares line removed and clipped to
/// three robust standard deviations (the entries before are left alone).
#[inline(always)]
fn prepare_window(y: &[f64], out: &mut Vec<f64>, scratch: &mut Vec<f64>) {
    let w = y.len() as f64;
    let mean_i = (w - 1.0) / 2.0;
    let mean_y = y.iter().sum::<f64>() / w;
    // The offsets `i - mean_i` are whole or half numbers, kept as running
    // values four side by side (exact), and their squares sum exactly to
    // `w (w^2 - 1) / 12`. The products four at a time, summed one by one in
    // sample order.
    let (chunks, rest) = y.as_chunks::<4>();
    let mut sxy = 0.0;
    let mut di = first_offsets(mean_i);
    for c in chunks {
        let p: [f64; 4] = std::array::from_fn(|q| di[q] * (c[q] - mean_y));
        sxy = sxy + p[0] + p[1] + p[2] + p[3];
        di = di.map(|d| d + 4.0);
    }
    let mut d = di[0];
    for &v in rest {
        sxy += d * (v - mean_y);
        d += 1.0;
    }
    let sxx = w * (w * w - 1.0) / 12.0;
    let slope = sxy / sxx;
    let start = out.len();
    // The residuals four at a time with the same exact offsets.
    out.reserve(y.len());
    let mut di = first_offsets(mean_i);
    for c in chunks {
        let r: [f64; 4] = std::array::from_fn(|q| c[q] - mean_y - slope * di[q]);
        out.extend_from_slice(&r);
        di = di.map(|d| d + 4.0);
    }
    let mut d = di[0];
    out.extend(rest.iter().map(|&v| {
        let r = v - mean_y - slope * d;
        d += 1.0;
        r
    }));
    let buf = &mut out[start..];
    if clip_is_idle(buf) {
        return;
    }
    scratch.clear();
    scratch.extend(buf.iter().map(|v| v.abs()));
    let mad = median_in_place(scratch);
    let limit = CLIP * mad;
    if limit > 0.0 {
        for v in buf.iter_mut() {
            *v = v.clamp(-limit, limit);
        }
    }
}

/// The sum of the squares of `v`, added one by one in order (the squares
/// formed four at a time), from `-0.0` as the library's sum.
#[inline(always)]
fn sum_of_squares(v: &[f64]) -> f64 {
    let (chunks, rest) = v.as_chunks::<4>();
    let mut s = -0.0;
    for c in chunks {
        let p = c.map(|x| x * x);
        s = s + p[0] + p[1] + p[2] + p[3];
    }
    rest.iter().fold(s, |s, x| s + x * x)
}

/// The offsets `i - mean_i` of samples 0 to 3, exact (whole or half
/// numbers), stepped by 4 (exactly) for each later chunk of four.
#[inline(always)]
fn first_offsets(mean_i: f64) -> [f64; 4] {
    std::array::from_fn(|q| q as f64 - mean_i)
}

/// Clipping limit in robust standard deviations times the MAD's scale, `3 * 1.4826`.
const CLIP: f64 = 3.0 * 1.4826;

/// Whether clipping `buf` at `CLIP * median |v|` would change nothing, known
/// without the median: if at least half the values (so the median) reach
/// `c` with `CLIP * c >= max |v|`, the limit is at least the largest value.
/// (A cycle's values stay far below three robust deviations; only spikes
/// need the median.)
#[inline(always)]
fn clip_is_idle(buf: &[f64]) -> bool {
    // The maximum in lanes (exact, so in any order).
    let (chunks, rest) = buf.as_chunks::<4>();
    let lanes = chunks.iter().fold([0.0_f64; 4], |mut m, c| {
        for (m, v) in m.iter_mut().zip(c) {
            *m = m.max(v.abs());
        }
        m
    });
    let max_abs = rest
        .iter()
        .chain(&lanes)
        .fold(0.0_f64, |m, v| m.max(v.abs()));
    if !(max_abs > 0.0 && max_abs.is_finite()) {
        return false;
    }
    let mut c = max_abs / CLIP;
    while CLIP * c < max_abs {
        c = c.next_up();
    }
    let len = buf.len();
    // The median is at least `c` when ranks `len / 2` (odd length) or
    // `len / 2 - 1` and `len / 2` (even length) are.
    let need = len - len / 2 + usize::from(len.is_multiple_of(2));
    buf.iter().filter(|v| v.abs() >= c).count() >= need
}

/// The first local maximum after the first local minimum of `r` that reaches
/// `threshold` times the highest such maximum, as a sub-sample lag.
fn pick_lag(r: &[f64], threshold: f64) -> Option<f64> {
    let n = r.len();
    if n < 4 {
        return None;
    }
    let maxima = maxima_after_first_min(r)?;
    let highest = maxima
        .iter()
        .map(|&k| r[k])
        .fold(f64::NEG_INFINITY, f64::max);
    if highest < MIN_CORRELATION {
        return None;
    }
    let k = *maxima.iter().find(|&&k| r[k] >= threshold * highest)?;
    Some(k as f64 + peak_offset(r[k - 1], r[k], r[k + 1]))
}

/// The positive local maxima of `r` after its first local minimum (`None`
/// without one). Lag `k` is the middle of the triple `r[k - 1 ..= k + 1]`,
/// the `k - 1`st (the same comparisons as by index, without bounds checks).
#[inline(always)]
fn maxima_after_first_min(r: &[f64]) -> Option<Vec<usize>> {
    let first_min = 1 + r.windows(3).position(|w| w[1] <= w[0] && w[1] <= w[2])?;
    Some(
        (first_min + 1..)
            .zip(r[first_min..].windows(3))
            .filter(|(_, w)| w[1] > w[0] && w[1] >= w[2] && w[1] > 0.0)
            .map(|(k, _)| k)
            .collect(),
    )
}

/// Sub-lag offset of a maximum from three samples `a, b, c`: exact for a
/// cosine-shaped peak `b cos(omega (k - delta))` (the autocorrelation of a
/// harmonic), with `cos omega = (a + c) / 2b` and
/// `tan(omega delta) = (c - a) / (2 b sin omega)`; a parabola otherwise.
fn peak_offset(a: f64, b: f64, c: f64) -> f64 {
    let cos_w = (a + c) / (2.0 * b);
    if b > 0.0 && cos_w > -1.0 && cos_w < 1.0 {
        let w = cos_w.acos();
        let delta = ((c - a) / (2.0 * b * w.sin())).atan() / w;
        return delta.clamp(-0.5, 0.5);
    }
    let denom = a - 2.0 * b + c;
    if denom < 0.0 {
        (0.5 * (a - c) / denom).clamp(-0.5, 0.5)
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cosine_period_is_found() {
        let period = 1.7;
        let t: Vec<f64> = (0..1000).map(|i| i as f64 * 0.01).collect();
        let x: Vec<f64> = t
            .iter()
            .map(|&s| (2.0 * std::f64::consts::PI * s / period).cos())
            .collect();
        let p = rough_period(&t, &x, crate::util::grid(&t), 0.7, 4).unwrap();
        assert!((p - period).abs() < 0.01 * period, "{p}");
    }

    /// The window preparation spelled out: line removed, then clipped at
    /// `CLIP` times the median absolute value.
    fn reference_window(y: &[f64]) -> Vec<f64> {
        let (mut buf, mut scratch) = (Vec::new(), Vec::new());
        prepare_window(y, &mut buf, &mut scratch);
        let w = y.len() as f64;
        let mean_i = (w - 1.0) / 2.0;
        let mean_y = y.iter().sum::<f64>() / w;
        let (mut sxy, mut sxx) = (0.0, 0.0);
        for (i, &v) in y.iter().enumerate() {
            let di = i as f64 - mean_i;
            sxy += di * (v - mean_y);
            sxx += di * di;
        }
        let slope = sxy / sxx;
        let mut r: Vec<f64> = y
            .iter()
            .enumerate()
            .map(|(i, &v)| v - mean_y - slope * (i as f64 - mean_i))
            .collect();
        let mut abs: Vec<f64> = r.iter().map(|v| v.abs()).collect();
        let limit = CLIP * median_in_place(&mut abs);
        for v in r.iter_mut() {
            *v = v.clamp(-limit, limit);
        }
        assert_eq!(buf, r);
        // Appended after other windows' values: those left alone, the
        // window's the same bits.
        let prefix: Vec<f64> = (0..7).map(|i| 1e3 * f64::from(i) - 2.5e3).collect();
        let mut appended = prefix.clone();
        prepare_window(y, &mut appended, &mut vec![9.0; 3]);
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&appended[..7]), bits(&prefix));
        assert_eq!(bits(&appended[7..]), bits(&buf));
        buf
    }

    #[test]
    fn clipping_matches_the_median_rule() {
        let wave: Vec<f64> = (0..301).map(|i| 2.0 + (i as f64 * 0.07).sin()).collect();
        let mut detrended = Vec::new();
        prepare_window(&wave, &mut detrended, &mut Vec::new());
        assert!(clip_is_idle(&detrended));
        reference_window(&wave);
        // Spikes are clipped, so the median is needed.
        let mut spiky = wave.clone();
        spiky[40] += 30.0;
        spiky[200] -= 25.0;
        let clipped = reference_window(&spiky);
        assert!(clipped.iter().all(|v| v.abs() < 5.0));
        reference_window(&spiky[..300]);
        // Every remainder of the four side-by-side offsets.
        for len in 29..=36 {
            reference_window(&wave[..len]);
            reference_window(&spiky[..len + 12]);
        }
    }

    /// The squares' sum is the plain in-order sum's, every remainder of
    /// four.
    #[test]
    fn sum_of_squares_is_the_plain_sums_bits() {
        let v: Vec<f64> = (0..41)
            .map(|i| (i as f64 * 0.37).sin() * 1e3 + 0.1)
            .collect();
        for len in 0..=v.len() {
            let plain: f64 = v[..len].iter().map(|x| x * x).sum();
            assert_eq!(
                sum_of_squares(&v[..len]).to_bits(),
                plain.to_bits(),
                "{len}"
            );
        }
    }

    /// [`maxima_after_first_min`] as written by index.
    fn maxima_by_index(r: &[f64]) -> Option<Vec<usize>> {
        let n = r.len();
        let first_min = (1..n.saturating_sub(1)).find(|&k| r[k] <= r[k - 1] && r[k] <= r[k + 1])?;
        Some(
            (first_min + 1..n - 1)
                .filter(|&k| r[k] > r[k - 1] && r[k] >= r[k + 1] && r[k] > 0.0)
                .collect(),
        )
    }

    /// The maxima found on the triples are the index formulation's:
    /// cosines, plateaus and ties, NaN, a minimum or maximum at the last
    /// triple, every length from 0 to 40.
    #[test]
    fn maxima_are_the_index_forms() {
        let levels = [0.9, 0.9, 0.2, -0.3, 0.5, 0.5, 0.8, f64::NAN, 0.35, 0.0];
        let shapes: [Box<dyn Fn(usize) -> f64>; 4] = [
            Box::new(|k| (k as f64 * 0.61).cos() * (1.0 - k as f64 * 0.01)),
            Box::new(|k| levels[(k * k + 3 * k) % 10]),
            Box::new(|k| ((k / 3) as f64 * 1.3).cos()),
            Box::new(|k| {
                if k % 7 == 6 {
                    0.95
                } else {
                    0.1 * (k % 3) as f64
                }
            }),
        ];
        let mut found = 0;
        for f in &shapes {
            for len in 0..=40 {
                let r: Vec<f64> = (0..len).map(f).collect();
                let (a, b) = (maxima_after_first_min(&r), maxima_by_index(&r));
                assert_eq!(a, b, "{len} {r:?}");
                found += a.map_or(0, |m| m.len());
            }
        }
        assert!(found > 100, "{found}");
    }

    #[test]
    fn cosine_offset_is_exact() {
        let (w, delta) = (0.55_f64, 0.3_f64);
        let f = |k: f64| 0.8 * (w * (k - delta)).cos();
        assert!((peak_offset(f(-1.0), f(0.0), f(1.0)) - delta).abs() < 1e-12);
    }

    /// Recordings at the window and averaging boundaries: the shortest
    /// (32 samples, one window), one level more at 64, the longest
    /// correlated as is (1024) and one sample more (averaged in pairs down
    /// to 512), levels whose windows take transforms of five times a power
    /// of two: the period of a cosine of 8 samples found within 1 %, or
    /// none below the shortest.
    #[test]
    fn recordings_at_the_window_boundaries() {
        let period = 8.0;
        for n in [
            31, 32, 33, 63, 64, 65, 100, 241, 483, 967, 1023, 1024, 1025, 2048, 2049,
        ] {
            let t: Vec<f64> = (0..n).map(|i| i as f64).collect();
            let x: Vec<f64> = t
                .iter()
                .map(|&s| (2.0 * std::f64::consts::PI * s / period).cos() + 0.01 * s)
                .collect();
            match rough_period(&t, &x, crate::util::grid(&t), 0.7, 4) {
                Ok(p) => assert!((p - period).abs() < 0.01 * period, "{n}: {p}"),
                Err(e) => {
                    assert!(n < MIN_WINDOW, "{n}: {e}");
                    assert!(matches!(e, Error::NoPeriod { .. }));
                }
            }
        }
    }

    /// The buffers kept from call to call give a fresh thread's bits,
    /// after longer and shorter signals, with all sixteen levels asked for.
    #[test]
    fn reused_buffers_give_a_fresh_threads_bits() {
        let signal = |n: usize, period: f64| {
            let t: Vec<f64> = (0..n).map(|i| i as f64 * 0.01).collect();
            let x: Vec<f64> = t
                .iter()
                .map(|&s| (2.0 * std::f64::consts::PI * s / period).sin() + 0.3 * s)
                .collect();
            (t, x)
        };
        let cases = [
            (3000, 0.7, 4),
            (200, 0.25, 16),
            (1024, 1.1, 3),
            (5000, 0.4, 16),
            (64, 0.1, 2),
        ];
        let run = |&(n, period, levels): &(usize, f64, usize)| {
            let (t, x) = signal(n, period);
            rough_period(&t, &x, crate::util::grid(&t), 0.7, levels).map(f64::to_bits)
        };
        let reused: Vec<_> = cases.iter().map(run).collect();
        for (case, got) in cases.iter().zip(&reused) {
            let fresh = std::thread::scope(|s| s.spawn(|| run(case)).join().unwrap());
            assert_eq!(got.as_ref().ok(), fresh.as_ref().ok(), "{case:?}");
            assert!(got.is_ok(), "{case:?}");
        }
    }

    #[test]
    fn flat_signal_has_no_period() {
        let t: Vec<f64> = (0..200).map(|i| i as f64).collect();
        let x = vec![1.0; 200];
        assert!(matches!(
            rough_period(&t, &x, crate::util::grid(&t), 0.7, 4),
            Err(Error::NoPeriod { .. })
        ));
    }
}
