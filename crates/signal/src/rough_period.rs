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
//!
//! A window's line and energy are summed in four independent lanes (one
//! vector operation per four samples), which rounds differently from sums
//! in sample order by a few units in the last place of the window's
//! scale: the rough period of every demonstration under `fixtures/` is
//! within $2 \cdot 10^{-14}$ relative of the in-order sums' (tested: the
//! prepared window within $10^{-13}$ of its largest value of the in-order
//! one).

use std::borrow::Cow;
use std::cell::Cell;
use std::ops::ControlFlow;

use crate::error::{Error, Result};
use crate::fft::Autocorrelation;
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
    /// The sample offsets from a window's middle.
    offsets: Vec<f64>,
    /// The numbers of terms of the lag sums.
    terms: Vec<f64>,
    /// The averaged autocorrelations, one per level.
    acc: Vec<Vec<f64>>,
    /// The lag sums of the windows of a pair.
    sums: Vec<f64>,
    sums_b: Vec<f64>,
    /// The lags of a level's local maxima.
    maxima: Vec<usize>,
    /// The transforms' buffers.
    fft: Autocorrelation,
}

impl Buffers {
    /// Empty buffers.
    const fn new() -> Self {
        Self {
            averaged: Vec::new(),
            data: Vec::new(),
            windows: Vec::new(),
            scratch: Vec::new(),
            offsets: Vec::new(),
            terms: Vec::new(),
            acc: Vec::new(),
            sums: Vec::new(),
            sums_b: Vec::new(),
            maxima: Vec::new(),
            fft: Autocorrelation::empty(),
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
        block_average(&uniform, factor, &mut b.averaged);
        &b.averaged
    };
    let dt_eff = dt * factor as f64;
    let scale = max_abs(y);
    let n = y.len();
    let no_period = Error::NoPeriod {
        threshold,
        max_lag_seconds: (n / 3) as f64 * dt_eff,
    };
    if n < MIN_WINDOW {
        return Err(no_period);
    }
    // Every window of every level, prepared, one after another in `data`
    // (grown, never shrunk or cleared: each window is written before it
    // is read).
    let (data, windows, scratch, offsets) =
        (&mut b.data, &mut b.windows, &mut b.scratch, &mut b.offsets);
    windows.clear();
    let n_levels = (0..levels)
        .take_while(|&level| n >> level >= MIN_WINDOW)
        .count();
    let total: usize = (0..n_levels)
        .map(|level| window_starts(n, n >> level).count() * (n >> level))
        .sum();
    if data.len() < total {
        data.resize(total, 0.0);
    }
    let mut offset = 0;
    for level in 0..n_levels {
        let w = n >> level;
        let offsets = fill_offsets(offsets, w);
        for s in window_starts(n, w) {
            let buf = &mut data[offset..offset + w];
            let energy = prepare_window(&y[s..s + w], offsets, buf, scratch) / w as f64;
            // A residue at rounding level (a straight line, a constant) is
            // no signal, and its place is taken by the next window.
            if energy > (1e-10 * scale) * (1e-10 * scale) {
                windows.push(Window {
                    level,
                    offset,
                    energy,
                });
                offset += w;
            }
        }
    }
    // Averaged autocorrelations per level: windows go through the FFT in
    // pairs (real and imaginary part), consecutive windows together, so a
    // level's odd window shares a transform with the next level's first.
    // A level's first window writes its sums, the later ones add theirs.
    if b.acc.len() < n_levels {
        b.acc.resize_with(n_levels, Vec::new);
    }
    let acc = &mut b.acc[..n_levels];
    for (l, a) in acc.iter_mut().enumerate() {
        a.resize((n >> l) / 3 + 1, 0.0);
    }
    // At most `log2(MAX_ACF_SAMPLES / MIN_WINDOW) + 1` levels.
    let mut count = [0usize; LEVELS];
    let count = &mut count[..n_levels];
    // Lag sums, written in full by each transform before they are read.
    let (sums, sums_b) = (&mut b.sums, &mut b.sums_b);
    sums.resize(n / 3 + 1, 0.0);
    sums_b.resize(n / 3 + 1, 0.0);
    let (data, terms) = (&*data, fill_terms(&mut b.terms, n));
    // In the dispatched code, so the lag sums' deposits run in vectors.
    let fft = &mut b.fft;
    let slice = |win: &Window| &data[win.offset..win.offset + (n >> win.level)];
    for pair in windows.chunks(2) {
        match pair {
            [a, b] => {
                let (la, lb) = (acc[a.level].len(), acc[b.level].len());
                fft.sums_pair(slice(a), slice(b), &mut sums[..la], &mut sums_b[..lb]);
                if a.level == b.level {
                    let (ea, eb) = (a.energy, b.energy);
                    let first = count[a.level] == 0;
                    for (((acc_k, sa), sb), t) in acc[a.level]
                        .iter_mut()
                        .zip(&*sums)
                        .zip(&*sums_b)
                        .zip(a.terms(terms))
                    {
                        deposit(acc_k, (sa / ea + sb / eb) / t, first);
                    }
                } else {
                    a.add(&mut acc[a.level], sums, terms, count[a.level] == 0);
                    b.add(&mut acc[b.level], sums_b, terms, count[b.level] == 0);
                }
                count[a.level] += 1;
                count[b.level] += 1;
            }
            [a] => {
                let la = acc[a.level].len();
                fft.sums(slice(a), &mut sums[..la]);
                a.add(&mut acc[a.level], sums, terms, count[a.level] == 0);
                count[a.level] += 1;
            }
            _ => {}
        }
    }
    let mut estimates = [0.0; LEVELS];
    let mut found = 0;
    for (acc, &count) in acc.iter_mut().zip(&*count) {
        if count == 0 {
            continue;
        }
        for a in acc.iter_mut() {
            *a /= count as f64;
        }
        if let Some(lag) = pick_lag(acc, threshold, &mut b.maxima) {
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
    /// `s_k`) to `acc` (writes it if `first`); `terms` the table of
    /// [`fill_terms`].
    #[inline(always)]
    fn add(&self, acc: &mut [f64], sums: &[f64], terms: &[f64], first: bool) {
        for ((acc_k, sa), t) in acc.iter_mut().zip(sums).zip(self.terms(terms)) {
            deposit(acc_k, sa / self.energy / t, first);
        }
    }

    /// The numbers of terms `W - k` of the window's lag sums, from lag 0
    /// on, out of the table `terms` of [`fill_terms`].
    #[inline(always)]
    fn terms<'t>(&self, terms: &'t [f64]) -> &'t [f64] {
        &terms[terms.len() - (terms.len() >> self.level)..]
    }
}

/// Writes `r` to `acc` if `first` (the level's first window; its old value
/// is stale), adds it otherwise.
#[inline(always)]
fn deposit(acc: &mut f64, r: f64, first: bool) {
    *acc = if first { r } else { *acc + r };
}

/// The numbers `n - j`, `j = 0 .. n`, written to the start of `buf` (grown
/// if shorter) and returned: from `n - w` on, the numbers of terms `w - k`
/// of the lag sums of a window of `w <= n` samples (as floats, so the lag
/// loops need no conversions).
#[inline(always)]
fn fill_terms(buf: &mut Vec<f64>, n: usize) -> &[f64] {
    fill_steps(buf, n, n as f64, -1.0)
}

/// The starts of the windows of `w` samples in `n`: consecutive ones, and
/// one aligned to the end if they leave a remainder.
fn window_starts(n: usize, w: usize) -> impl Iterator<Item = usize> {
    let full = n / w;
    (0..full)
        .map(move |k| k * w)
        .chain((full * w < n).then_some(n - w))
}

/// Writes `y` into `buf` (as long) with its least-squares line removed and
/// clipped to three robust standard deviations; returns the sum of the
/// squares of the written values.
///
/// With offsets $d_i = i - (W-1)/2$ the line is $\bar y + b\,d_i$, with
/// $b = \sum_i d_i (y_i - \bar y) / \sum_i d_i^2$ and
/// $\sum_i d_i^2 = W (W^2 - 1) / 12$ (exact). The sums run in four lanes
/// (samples `i = q mod 4` in lane `q`, the remainder after the lanes'
/// total), so they round differently from a sum in sample order, by a few
/// units in the last place of the window's scale; the residuals' largest
/// magnitude and squares are formed in the same pass.
#[inline(always)]
fn prepare_window(y: &[f64], offsets: &[f64], buf: &mut [f64], scratch: &mut Vec<f64>) -> f64 {
    let w = y.len() as f64;
    let mean_y = sum_in_lanes(y) / w;
    let sxy = {
        let (chunks, rest) = y.as_chunks::<4>();
        let (d_chunks, d_rest) = offsets.as_chunks::<4>();
        let mut lanes = [0.0; 4];
        for (c, d) in chunks.iter().zip(d_chunks) {
            for q in 0..4 {
                lanes[q] += d[q] * (c[q] - mean_y);
            }
        }
        rest.iter()
            .zip(d_rest)
            .fold(lane_total(lanes), |s, (&v, &d)| s + d * (v - mean_y))
    };
    let sxx = w * (w * w - 1.0) / 12.0;
    let slope = sxy / sxx;
    let (max_abs, squares) = write_residuals(y, offsets, mean_y, slope, buf);
    if clip_is_idle(buf, max_abs) {
        return squares;
    }
    scratch.clear();
    scratch.extend(buf.iter().map(|v| v.abs()));
    let mad = median_in_place(scratch);
    let limit = CLIP * mad;
    if limit > 0.0 {
        for v in buf.iter_mut() {
            *v = v.clamp(-limit, limit);
        }
        return sum_of_squares(buf);
    }
    squares
}

/// Writes the residuals `y_i - mean_y - slope d_i` into `buf` (`d` the
/// `offsets`, all as long as `y`); returns their largest magnitude and the
/// sum of their squares (in four lanes, as [`sum_of_squares`]).
#[inline(always)]
fn write_residuals(
    y: &[f64],
    offsets: &[f64],
    mean_y: f64,
    slope: f64,
    buf: &mut [f64],
) -> (f64, f64) {
    let (chunks, rest) = y.as_chunks::<4>();
    let (d_chunks, d_rest) = offsets.as_chunks::<4>();
    let (out_chunks, out_rest) = buf.as_chunks_mut::<4>();
    let (mut max, mut squares) = ([0.0_f64; 4], [0.0; 4]);
    for ((o, c), d) in out_chunks.iter_mut().zip(chunks).zip(d_chunks) {
        let r: [f64; 4] = std::array::from_fn(|q| c[q] - mean_y - slope * d[q]);
        *o = r;
        for q in 0..4 {
            max[q] = larger(max[q], r[q].abs());
            squares[q] += r[q] * r[q];
        }
    }
    let (mut max_rest, mut total) = (0.0_f64, lane_total(squares));
    for ((o, &v), &d) in out_rest.iter_mut().zip(rest).zip(d_rest) {
        let r = v - mean_y - slope * d;
        *o = r;
        max_rest = larger(max_rest, r.abs());
        total += r * r;
    }
    (max.into_iter().fold(max_rest, larger), total)
}

/// The larger of `a` and `b` (`a` if they compare equal or either is NaN;
/// one vector instruction, unlike [`f64::max`]).
#[inline(always)]
fn larger(a: f64, b: f64) -> f64 {
    if b > a { b } else { a }
}

/// The largest magnitude in `v` (0 if empty), in four lanes (exact, so in
/// any order).
#[inline(always)]
fn max_abs(v: &[f64]) -> f64 {
    fold_in_lanes(
        v,
        |m, x| larger(m, x.abs()),
        |l| l.into_iter().fold(0.0, larger),
    )
}

/// The sum of `v` in four lanes: lane `q` adds the samples `i = q mod 4` in
/// order, the lanes are totalled as `(l0 + l1) + (l2 + l3)`, then the
/// remainder is added in order.
#[inline(always)]
fn sum_in_lanes(v: &[f64]) -> f64 {
    fold_in_lanes(v, |s, x| s + x, lane_total)
}

/// The sum of the squares of `v`, in four lanes as [`sum_in_lanes`].
#[inline(always)]
fn sum_of_squares(v: &[f64]) -> f64 {
    fold_in_lanes(v, |s, x| s + x * x, lane_total)
}

/// `v` folded by `step` in four lanes from 0 (lane `q` takes the samples
/// `i = q mod 4` in order), the lanes joined by `join`, then the remainder
/// folded on in order: independent lanes, so one vector operation per four
/// samples.
#[inline(always)]
fn fold_in_lanes(v: &[f64], step: impl Fn(f64, f64) -> f64, join: impl Fn([f64; 4]) -> f64) -> f64 {
    let (chunks, rest) = v.as_chunks::<4>();
    let mut lanes = [0.0; 4];
    for c in chunks {
        for q in 0..4 {
            lanes[q] = step(lanes[q], c[q]);
        }
    }
    rest.iter().fold(join(lanes), |s, &x| step(s, x))
}

/// The total of four lanes, `(l0 + l1) + (l2 + l3)`.
///
/// Kept out of line on purpose: inlined, this order of additions leads the
/// vectoriser to hold the lanes of the loops before it as two pairs of two
/// (`l0, l2` and `l1, l3`), with shuffles on every step, instead of one
/// vector of four (about 350 k more instructions per 21 painting rough
/// periods). The call is once per window.
#[inline(never)]
fn lane_total(l: [f64; 4]) -> f64 {
    (l[0] + l[1]) + (l[2] + l[3])
}

/// The means of consecutive blocks of `factor` samples of `x` (a partial
/// last block dropped) into `out`, each summed in order and divided by
/// `factor`; the common factors have their block length fixed at compile
/// time, so the sums unroll (the same operations).
#[inline(always)]
fn block_average(x: &[f64], factor: usize, out: &mut Vec<f64>) {
    out.clear();
    match factor {
        2 => block_average_of::<2>(x, out),
        3 => block_average_of::<3>(x, out),
        4 => block_average_of::<4>(x, out),
        _ => out.extend(
            x.chunks_exact(factor)
                .map(|c| c.iter().sum::<f64>() / factor as f64),
        ),
    }
}

/// [`block_average`] with blocks of `F` samples.
#[inline(always)]
fn block_average_of<const F: usize>(x: &[f64], out: &mut Vec<f64>) {
    let (blocks, _) = x.as_chunks::<F>();
    out.extend(blocks.iter().map(|c| c.iter().sum::<f64>() / F as f64));
}

/// The offsets $d_i = i - (W - 1)/2$ of a window of `w` samples, written
/// to the start of `buf` (grown if shorter) and returned: whole or half
/// numbers, so exact.
#[inline(always)]
fn fill_offsets(buf: &mut Vec<f64>, w: usize) -> &[f64] {
    let mean_i = (w as f64 - 1.0) / 2.0;
    fill_steps(buf, w, -mean_i, 1.0)
}

/// The `len` values `start + j step`, written to the start of `buf` (grown
/// if shorter, never shrunk, so no filling before each write) and
/// returned. Four at a time, each vector the one before plus `4 step`: for
/// whole or half numbers `start` and `step = ±1` far below $2^{52}$ every
/// value is exact, so it is the value formed from `j` itself, without an
/// integer-to-float conversion per value.
#[inline(always)]
fn fill_steps(buf: &mut Vec<f64>, len: usize, start: f64, step: f64) -> &[f64] {
    let out = crate::util::stale_prefix(buf, len, 0.0);
    let (chunks, rest) = out.as_chunks_mut::<4>();
    let mut next: [f64; 4] = std::array::from_fn(|q| start + step * q as f64);
    for c in chunks {
        *c = next;
        next = next.map(|v| v + 4.0 * step);
    }
    for (v, r) in rest.iter_mut().zip(next) {
        *v = r;
    }
    out
}

/// Clipping limit in robust standard deviations times the MAD's scale, `3 * 1.4826`.
const CLIP: f64 = 3.0 * 1.4826;

/// Whether clipping `buf` at `CLIP * median |v|` would change nothing, known
/// without the median (`max_abs` the largest `|v|`): if at least half the
/// values (so the median) reach `c` with `CLIP * c >= max |v|`, the limit
/// is at least the largest value. (A cycle's values stay far below three
/// robust deviations; only spikes need the median.)
#[inline(always)]
fn clip_is_idle(buf: &[f64], max_abs: f64) -> bool {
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
/// `threshold` times the highest such maximum, as a sub-sample lag;
/// `maxima` holds the maxima's lags meanwhile (a caller's buffer kept from
/// call to call, so no allocation). Compiled into the caller's dispatched
/// code, so its scans compare four lags per vector instruction.
#[inline(always)]
fn pick_lag(r: &[f64], threshold: f64, maxima: &mut Vec<usize>) -> Option<f64> {
    let n = r.len();
    if n < 4 {
        return None;
    }
    let maxima = maxima_after_first_min(r, maxima)?;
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

/// The lags of the positive local maxima of `r` after its first local
/// minimum, in order, written to `out` (cleared first) and returned
/// (`None` without a minimum). Lag `k` is the middle of the triple
/// `r[k - 1 ..= k + 1]` (the same comparisons as by index).
#[inline(always)]
fn maxima_after_first_min<'m>(r: &[f64], out: &'m mut Vec<usize>) -> Option<&'m [usize]> {
    let mut first_min = None;
    scan_triples(
        r,
        1,
        |a, b, c| (b <= a) & (b <= c),
        |k| {
            first_min = Some(k);
            ControlFlow::Break(())
        },
    );
    out.clear();
    scan_triples(
        r,
        first_min? + 1,
        |a, b, c| (b > a) & (b >= c) & (b > 0.0),
        |k| {
            out.push(k);
            ControlFlow::Continue(())
        },
    );
    Some(out)
}

/// Hands the middles `k >= start` (`start >= 1`) of the triples
/// `r[k - 1], r[k], r[k + 1]` that pass `test` to `found`, in order, until
/// it breaks. Four triples at a time: one vector comparison each, and the
/// lags one by one only where one of the four passed (rarely, for the
/// extrema of a correlation).
#[inline(always)]
fn scan_triples(
    r: &[f64],
    start: usize,
    test: impl Fn(f64, f64, f64) -> bool,
    mut found: impl FnMut(usize) -> ControlFlow<()>,
) {
    let Some(rest) = r.get(start.saturating_sub(1)..) else {
        return;
    };
    // Triples `before[i], at[i], after[i]`, `m` of them.
    let m = rest.len().saturating_sub(2);
    if m == 0 {
        return;
    }
    let (before, at, after) = (&rest[..m], &rest[1..=m], &rest[2..]);
    let (before, before_rest) = before.as_chunks::<4>();
    let (at, at_rest) = at.as_chunks::<4>();
    let (after, after_rest) = after.as_chunks::<4>();
    for (j, ((a, b), c)) in before.iter().zip(at).zip(after).enumerate() {
        let pass: [bool; 4] = std::array::from_fn(|q| test(a[q], b[q], c[q]));
        if pass.contains(&true) {
            for (q, _) in pass.iter().enumerate().filter(|(_, p)| **p) {
                if found(start + 4 * j + q).is_break() {
                    return;
                }
            }
        }
    }
    let base = start + 4 * before.len();
    let rest = before_rest.iter().zip(at_rest).zip(after_rest);
    for (i, ((&a, &b), &c)) in rest.enumerate() {
        if test(a, b, c) && found(base + i).is_break() {
            return;
        }
    }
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

    /// The window preparation spelled out, with sums in sample order: line
    /// removed, then clipped at `CLIP` times the median absolute value.
    /// The prepared window is within `1e-13` of the largest residual of it
    /// (the lanes' sums round differently), and its returned sum of squares
    /// is [`sum_of_squares`] of it, to the bit.
    fn reference_window(y: &[f64]) -> Vec<f64> {
        let (mut buf, mut scratch) = (vec![f64::NAN; y.len()], Vec::new());
        let mut offsets = vec![7.5; 3];
        let offsets = fill_offsets(&mut offsets, y.len());
        let squares = prepare_window(y, offsets, &mut buf, &mut scratch);
        assert_eq!(squares.to_bits(), sum_of_squares(&buf).to_bits());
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
        let largest = r.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        for (i, (a, b)) in buf.iter().zip(&r).enumerate() {
            assert!((a - b).abs() <= 1e-13 * largest, "{i}: {a} vs {b}");
        }
        let plain: f64 = r.iter().map(|v| v * v).sum();
        assert!(
            (squares - plain).abs() <= 1e-13 * plain,
            "{squares} vs {plain}"
        );
        // Over stale values and with stale scratch: the same bits.
        let mut stale: Vec<f64> = (0..y.len()).map(|i| 1e3 * i as f64 - 2.5e3).collect();
        prepare_window(y, offsets, &mut stale, &mut vec![9.0; 3]);
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&stale), bits(&buf));
        buf
    }

    #[test]
    fn clipping_matches_the_median_rule() {
        let wave: Vec<f64> = (0..301).map(|i| 2.0 + (i as f64 * 0.07).sin()).collect();
        let (mut detrended, mut offsets) = (vec![0.0; wave.len()], Vec::new());
        let offsets = fill_offsets(&mut offsets, wave.len());
        prepare_window(&wave, offsets, &mut detrended, &mut Vec::new());
        assert!(clip_is_idle(&detrended, max_abs(&detrended)));
        reference_window(&wave);
        // Spikes are clipped, so the median is needed.
        let mut spiky = wave.clone();
        spiky[40] += 30.0;
        spiky[200] -= 25.0;
        let clipped = reference_window(&spiky);
        assert!(clipped.iter().all(|v| v.abs() < 5.0));
        reference_window(&spiky[..300]);
        // Every remainder of the four lanes.
        for len in 29..=36 {
            reference_window(&wave[..len]);
            reference_window(&spiky[..len + 12]);
        }
    }

    /// The lanes' sums spelled out: lane `q` sums `f(v_i)`, `i = q mod 4`,
    /// in order; `(l0 + l1) + (l2 + l3)`, then the rest in order.
    fn lanes_spelled_out(v: &[f64], f: impl Fn(f64) -> f64) -> f64 {
        let whole = v.len() / 4 * 4;
        let lane = |q: usize| (q..whole).step_by(4).fold(0.0, |s, i| s + f(v[i]));
        let total = (lane(0) + lane(1)) + (lane(2) + lane(3));
        v[whole..].iter().fold(total, |s, &x| s + f(x))
    }

    /// The sums and the largest magnitude in lanes are the spelled-out
    /// ones to the bit (and the sums within `1e-15` of the sums in sample
    /// order), every remainder of four; the residuals' pass gives the same
    /// largest magnitude and sum of squares as the separate ones.
    #[test]
    fn lane_sums_are_the_spelled_out_bits() {
        let v: Vec<f64> = (0..41)
            .map(|i| (i as f64 * 0.37).sin() * 1e3 + 0.1)
            .collect();
        let bits = |x: f64| x.to_bits();
        for len in 0..=v.len() {
            let v = &v[..len];
            let squares = sum_of_squares(v);
            assert_eq!(
                bits(squares),
                bits(lanes_spelled_out(v, |x| x * x)),
                "{len}"
            );
            assert_eq!(
                bits(sum_in_lanes(v)),
                bits(lanes_spelled_out(v, |x| x)),
                "{len}"
            );
            let plain: f64 = v.iter().map(|x| x * x).sum();
            assert!((squares - plain).abs() <= 1e-15 * plain, "{len}");
            let largest = v.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
            assert_eq!(bits(max_abs(v)), bits(largest), "{len}");
            let mut buf = vec![0.0; len];
            let offsets: Vec<f64> = (0..len).map(|i| i as f64 - 5.5).collect();
            let (m, s) = write_residuals(v, &offsets, 0.3, -1.7, &mut buf);
            assert_eq!(
                (bits(m), bits(s)),
                (bits(max_abs(&buf)), bits(sum_of_squares(&buf)))
            );
            let want: Vec<f64> = (0..len)
                .map(|i| v[i] - 0.3 - -1.7 * (i as f64 - 5.5))
                .collect();
            assert_eq!(buf, want, "{len}");
        }
    }

    /// The block means with the block length fixed are the plain ones'
    /// bits, partial last blocks dropped.
    #[test]
    fn block_means_are_the_plain_bits() {
        let x: Vec<f64> = (0..47)
            .map(|i| (i as f64 * 0.91).cos() * 7.3 + 0.01)
            .collect();
        let mut out = Vec::new();
        for factor in 1..=6 {
            for len in [0, 1, factor, 2 * factor + 1, 40, 47] {
                block_average(&x[..len], factor, &mut out);
                let plain: Vec<f64> = x[..len]
                    .chunks_exact(factor)
                    .map(|c| c.iter().sum::<f64>() / factor as f64)
                    .collect();
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&out), bits(&plain), "{factor} {len}");
            }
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

    /// The maxima found on the triples, four at a time, are the index
    /// formulation's: cosines (the first minimum at every remainder of
    /// four), plateaus and ties, NaN, a minimum or maximum at the last
    /// triple, every length from 0 to 70, into a buffer kept from before.
    #[test]
    fn maxima_are_the_index_forms() {
        let levels = [0.9, 0.9, 0.2, -0.3, 0.5, 0.5, 0.8, f64::NAN, 0.35, 0.0];
        let shapes: [Box<dyn Fn(usize) -> f64>; 6] = [
            Box::new(|k| (k as f64 * 0.61).cos() * (1.0 - k as f64 * 0.01)),
            Box::new(|k| (k as f64 * 0.23 + 1.0).sin()),
            Box::new(|k| (k as f64 * 0.9 + 2.0).cos() - 0.2),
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
        let (mut found, mut buf) = (0, vec![7; 5]);
        for f in &shapes {
            for len in 0..=70 {
                let r: Vec<f64> = (0..len).map(f).collect();
                let a = maxima_after_first_min(&r, &mut buf).map(<[usize]>::to_vec);
                let b = maxima_by_index(&r);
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

    /// A window's numbers of terms out of the shared table are `W - k`,
    /// for every level of recordings of odd and even lengths (the table
    /// kept from a longer recording to a shorter one).
    #[test]
    fn lag_terms_are_the_windows() {
        let mut buf = Vec::new();
        for n in [32, 33, 100, 1024, 935, 37] {
            let table = fill_terms(&mut buf, n);
            assert_eq!(table.len(), n);
            for level in 0..5 {
                let w = n >> level;
                let window = Window {
                    level,
                    offset: 0,
                    energy: 1.0,
                };
                let terms = window.terms(table);
                assert_eq!(terms.len(), w);
                for (k, &t) in terms.iter().enumerate().take(w / 3 + 1) {
                    assert_eq!(t.to_bits(), ((w - k) as f64).to_bits(), "{n} {level} {k}");
                }
            }
        }
    }

    /// The offsets formed by steps are the converted indices' bits, for
    /// every length up to 70 (every remainder of four) and the longest
    /// window, over a longer table kept from before.
    #[test]
    fn window_offsets_are_the_converted_indices() {
        let mut buf = vec![f64::NAN; 2000];
        for w in (0..=70).chain([1023, 1024]).rev() {
            let mean_i = (w as f64 - 1.0) / 2.0;
            let want: Vec<u64> = (0..w).map(|i| (i as f64 - mean_i).to_bits()).collect();
            let got: Vec<u64> = fill_offsets(&mut buf, w)
                .iter()
                .map(|d| d.to_bits())
                .collect();
            assert_eq!(got, want, "{w}");
        }
        let mut short = Vec::new();
        assert_eq!(fill_offsets(&mut short, 5), [-2.0, -1.0, 0.0, 1.0, 2.0]);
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
