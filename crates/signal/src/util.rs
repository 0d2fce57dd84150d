//! Small numeric helpers shared by the analysis modules: input validation,
//! medians, uniform-grid detection, resampling and sparse-to-dense
//! interpolation.

use std::cell::Cell;
use std::thread::LocalKey;

use crate::error::{Error, Result};

/// Checks that `t` and `x` have equal length, at least `required` samples,
/// only finite values and strictly increasing time stamps.
pub(crate) fn validate(t: &[f64], x: &[f64], required: usize) -> Result<()> {
    if t.len() != x.len() {
        return Err(Error::SliceLengthMismatch {
            t_len: t.len(),
            x_len: x.len(),
        });
    }
    if t.len() < required {
        return Err(Error::TooFewSamples {
            found: t.len(),
            required,
        });
    }
    // One branch-free pass decides; the offending sample is looked for
    // only on failure.
    let fine = cyclic_simd::vectorized(
        #[inline(always)]
        || {
            let mut ok = true;
            for (&ti, &xi) in t.iter().zip(x) {
                ok &= ti.is_finite() & xi.is_finite();
            }
            for (a, b) in t.iter().zip(&t[1..]) {
                ok &= b > a;
            }
            ok
        },
    );
    if fine {
        return Ok(());
    }
    for (index, (&ti, &xi)) in t.iter().zip(x).enumerate() {
        if !ti.is_finite() {
            return Err(Error::NonFiniteSample {
                what: "time",
                index,
            });
        }
        if !xi.is_finite() {
            return Err(Error::NonFiniteSample {
                what: "value",
                index,
            });
        }
    }
    for (index, w) in t.windows(2).enumerate() {
        if w[1] <= w[0] {
            return Err(Error::NonIncreasingTime {
                index: index + 1,
                previous: w[0],
                current: w[1],
            });
        }
    }
    Ok(())
}

/// Median of `v` (possibly reordered, linear time); the mean of the two middle values for an
/// even length; `NaN` for an empty slice. The middle values are order
/// statistics under [`f64::total_cmp`], selected on integer keys of that
/// order for a long slice.
pub(crate) fn median_in_place(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    if v.len() >= KEYED_MIN {
        return keyed_median(v);
    }
    let m = v.len() / 2;
    let odd = v.len() % 2 == 1;
    let (lower, mid, _) = v.select_nth_unstable_by(m, f64::total_cmp);
    let mid = *mid;
    if odd {
        mid
    } else {
        let below = lower.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        0.5 * (below + mid)
    }
}

/// [`median_in_place`] of `v` without reordering it: a long slice is
/// only read (for its keys), a short one copied.
pub(crate) fn median_of_slice(v: &[f64]) -> f64 {
    if v.len() >= KEYED_MIN {
        keyed_median(v)
    } else {
        median_in_place(&mut v.to_vec())
    }
}

/// [`median_in_place`]'s median of at least [`KEYED_MIN`] values, selected
/// on integer keys in the same order (cheaper comparisons): from a band of
/// them ([`band_median`]) when it holds the middle, else from all of them.
fn keyed_median(v: &[f64]) -> f64 {
    with_stale_buffer(&KEYS, |keys| {
        if let Some(med) = band_median(v, keys) {
            return med;
        }
        median_of_keys(all_keys(v, keys))
    })
}

thread_local! {
    /// This thread's keys of a selection: a band ([`gather`]) or all of
    /// them, kept from call to call (written before it is read).
    static KEYS: Cell<Vec<u64>> = const { Cell::new(Vec::new()) };
}

/// This thread's buffer in `cell`, emptied (its capacity kept from call to
/// call, so no fresh memory per call), lent to `f` and put back.
#[inline(always)]
pub(crate) fn with_buffer<T, R>(
    cell: &'static LocalKey<Cell<Vec<T>>>,
    f: impl FnOnce(&mut Vec<T>) -> R,
) -> R {
    with_stale_buffer(cell, |buf| {
        buf.clear();
        f(buf)
    })
}

/// The [`total_order_key`]s of `values`, in the first entries of `buf`
/// (grown if short, never shortened: a buffer that keeps its length is not
/// cleared and refilled with zeros from call to call).
fn all_keys<'a>(values: &[f64], buf: &'a mut Vec<u64>) -> &'a mut [u64] {
    let keys = stale_prefix(buf, values.len(), 0);
    cyclic_simd::vectorized(
        #[inline(always)]
        || {
            for (k, &x) in keys.iter_mut().zip(values) {
                *k = total_order_key(x);
            }
        },
    );
    keys
}

/// The first `len` entries of `buf`, grown with `fill` if shorter and never
/// shortened: a buffer kept from call to call is not cleared and refilled,
/// so the caller writes every entry it reads.
#[inline(always)]
pub(crate) fn stale_prefix<T: Clone>(buf: &mut Vec<T>, len: usize, fill: T) -> &mut [T] {
    if buf.len() < len {
        buf.resize(len, fill);
    }
    &mut buf[..len]
}

/// This thread's buffer in `cell` as the last call left it (the caller
/// writes every entry it reads), lent to `f` and put back.
#[inline(always)]
pub(crate) fn with_stale_buffer<T, R>(
    cell: &'static LocalKey<Cell<Vec<T>>>,
    f: impl FnOnce(&mut Vec<T>) -> R,
) -> R {
    let mut buf = cell.take();
    let r = f(&mut buf);
    cell.set(buf);
    r
}

/// [`keyed_median`] of the values of all `keys` (reordered).
#[inline(always)]
fn median_of_keys(keys: &mut [u64]) -> f64 {
    let m = keys.len() / 2;
    let odd = keys.len() % 2 == 1;
    let (lower, mid, _) = keys.select_nth_unstable(m);
    let mid = from_total_order_key(*mid);
    if odd {
        mid
    } else {
        let below = lower
            .iter()
            .map(|&k| from_total_order_key(k))
            .fold(f64::NEG_INFINITY, f64::max);
        0.5 * (below + mid)
    }
}

/// Values at least this many are first narrowed to a band by a sample in
/// [`band_median`].
const MEDIAN_BAND_MIN: usize = 512;

/// [`BAND_MARGINS`] of [`band_median`].
const MEDIAN_BAND_MARGINS: [usize; 2] = [3, 10];

/// [`median_in_place`]'s median of `values` when a band of their keys
/// ([`bracket`], gathered into `buf`) holds the middle order statistics.
/// `None` when no band ([`MEDIAN_BAND_MARGINS`]) holds them, for fewer than
/// [`MEDIAN_BAND_MIN`] values, or when the lower middle value of an even
/// count is a zero or `NaN` (where `f64::max` over the lower half, which
/// [`median_in_place`] takes, need not be that order statistic).
fn band_median(values: &[f64], buf: &mut Vec<u64>) -> Option<f64> {
    let n = values.len();
    if n < MEDIAN_BAND_MIN {
        return None;
    }
    let m = n / 2;
    let odd = n % 2 == 1;
    // Ranks `first ..= m` are wanted.
    let first = if odd { m } else { m - 1 };
    let (next, mid) = MEDIAN_BAND_MARGINS
        .into_iter()
        .find_map(|margin| band_keys(values, first, m, margin, buf))?;
    let mid = from_total_order_key(mid);
    if odd {
        return Some(mid);
    }
    let next = from_total_order_key(next);
    (next != 0.0 && !next.is_nan()).then_some(0.5 * (next + mid))
}

/// Values at least this many are first narrowed to a band of keys by a
/// sample in [`ranked_keys`]; fewer are selected whole.
const BAND_MIN: usize = 1024;

/// About this many evenly spread values sampled to place the band.
const BAND_SAMPLE: usize = 128;
const _: () = assert!(BAND_MIN >= BAND_SAMPLE && MEDIAN_BAND_MIN >= BAND_SAMPLE);

/// Sample ranks a band reaches beyond the wanted ranks' expected places in
/// the sample (its share of the values is about twice this over the
/// sample's size), for a narrow band and a wide one tried in turn. The
/// values whose medians are taken (local amplitudes, envelopes, midlines)
/// mostly change slowly, so an evenly spread sample places their middle
/// within a few ranks and the narrow band (about 5 % of the values) holds
/// it; the wide one is tried before every value is selected (noise, or
/// values the sample aliases), with the same result.
const BAND_MARGINS: [usize; 2] = [3, 9];

/// The [`total_order_key`]s of the values at ranks `rank - 1` (with
/// `with_previous`; else `rank` again) and `rank` of a total-order sort of
/// `values` ([`f64::total_cmp`]), in linear time: an order statistic is one
/// of the values, so however it is found, it has the same bits. Long slices
/// are first narrowed to a band of keys bracketed by an evenly spread
/// sample. `None` when `rank` is not below `values.len()` or, with
/// `with_previous`, is zero.
///
/// The median of an odd count is `ranked_keys(v, v.len() / 2, false)`'s
/// second key; of an even count, the mean of the values of
/// `ranked_keys(v, v.len() / 2, true)`.
pub fn ranked_keys(values: &[f64], rank: usize, with_previous: bool) -> Option<(u64, u64)> {
    if rank >= values.len() || (with_previous && rank == 0) {
        return None;
    }
    let first = rank - usize::from(with_previous);
    with_stale_buffer(&KEYS, |keys| {
        if let Some(found) = banded_keys(values, first, rank, keys) {
            return Some(found);
        }
        let (lower, at, _) = all_keys(values, keys).select_nth_unstable(rank);
        let at = *at;
        let below = if with_previous {
            lower.iter().copied().max().unwrap_or(at)
        } else {
            at
        };
        Some((below, at))
    })
}

/// [`ranked_keys`] at ranks `first` and `last` from a band ([`band_keys`]
/// with [`BAND_MARGINS`]). `None` for fewer than [`BAND_MIN`] values or when
/// the wanted ranks fall outside every band.
fn banded_keys(
    values: &[f64],
    first: usize,
    last: usize,
    buf: &mut Vec<u64>,
) -> Option<(u64, u64)> {
    if values.len() < BAND_MIN {
        return None;
    }
    BAND_MARGINS
        .into_iter()
        .find_map(|margin| band_keys(values, first, last, margin, buf))
}

/// The keys at ranks `first` and `last` (`first == last` or `first + 1 ==
/// last`, `last < values.len()`) of `values` ([`ranked_keys`]) from the band
/// of a [`bracket`] with `margin`, gathered into `buf`. `None` when the
/// wanted ranks fall outside the band.
fn band_keys(
    values: &[f64],
    first: usize,
    last: usize,
    margin: usize,
    buf: &mut Vec<u64>,
) -> Option<(u64, u64)> {
    let (lo, width) = bracket(values, first, last, margin);
    let (below, band) = gather(values, lo, width, buf);
    select_band(band, below, first, last)
}

/// The lowest key of a band and its width: the order statistics of an
/// evenly spread sample of `values` (at least [`BAND_SAMPLE`]) bracket the
/// [`total_order_key`]s whose ranks in the
/// sample are within `margin` of ranks `first ..= last`'s expected places.
#[inline(always)]
fn bracket(values: &[f64], first: usize, last: usize, margin: usize) -> (u64, u64) {
    let n = values.len();
    let stride = n / BAND_SAMPLE;
    let mut sample: Vec<u64> = values
        .iter()
        .skip(stride / 2)
        .step_by(stride)
        .map(|&x| total_order_key(x))
        .collect();
    let size = sample.len();
    let from = (first * size / n).saturating_sub(margin);
    let to = (last * size / n + margin).min(size - 1);
    let (_, &mut lo, upper) = sample.select_nth_unstable(from);
    let hi = if to > from {
        *upper.select_nth_unstable(to - from - 1).1
    } else {
        lo
    };
    (lo, hi - lo)
}

/// The keys at ranks `first` and `last` (`first + 1 >= last`) of all the
/// values, from the `band` of them gathered above `below` others; `None`
/// when the band misses either rank.
fn select_band(band: &mut [u64], below: usize, first: usize, last: usize) -> Option<(u64, u64)> {
    if below > first || below + band.len() <= last {
        return None;
    }
    let (lower, &mut at, _) = band.select_nth_unstable(last - below);
    // `below <= first`: rank `first` is in the band too.
    let below_key = if first < last {
        lower.iter().copied().max().unwrap_or(at)
    } else {
        at
    };
    Some((below_key, at))
}

/// The sign bit of an `f64`, set in the [`total_order_key`] of every
/// non-negative value.
const SIGN: u64 = 1 << 63;

/// Values tested against the band together (a power of two, so that a mask
/// keeps an index inside a run's slots).
const RUN: usize = 8;
const _: () = assert!(RUN.is_power_of_two());

/// The number of `values` whose keys lie below the band of keys `lo ..= lo
/// + width` and the keys in it (in the values' order), in `buf`.
///
/// A run of [`RUN`] values is first compared with the band's ends as
/// floats: every value below the lower end's value or every value above
/// the upper end's is, in the total order, below or above the band (the
/// comparisons are false for a `NaN`, and a signed zero on a zero end
/// fails them, so such a run is placed value by value). A smooth signal's
/// runs are mostly wholly on one side. The others' values are placed one by
/// one ([`place_run`]).
fn gather<'a>(
    values: &[f64],
    lo: u64,
    width: u64,
    buf: &'a mut Vec<u64>,
) -> (usize, &'a mut [u64]) {
    let (lo_v, hi_v) = (from_total_order_key(lo), from_total_order_key(lo + width));
    // Room for a whole run's slots past the last key gathered; the slots
    // are written before they are read, so a buffer long enough already is
    // not cleared.
    let room = values.len() + RUN;
    if buf.len() < room {
        buf.resize(room, 0);
    }
    let (runs, rest) = values.as_chunks::<RUN>();
    let (below, len) = cyclic_simd::vectorized(
        #[inline(always)]
        || {
            let mut below = 0usize;
            let mut len = 0usize;
            for run in runs {
                let (mut under, mut over) = (true, true);
                for &x in run {
                    under &= x < lo_v;
                    over &= x > hi_v;
                }
                if under {
                    below += RUN;
                } else if !over {
                    len = place_run(run, lo, width, buf, len, &mut below);
                }
            }
            len = place_run(rest, lo, width, buf, len, &mut below);
            (below, len)
        },
    );
    (below, &mut buf[..len])
}

/// Places each of at most [`RUN`] `values` ([`gather`]): counted in `below`
/// when its key lies below `lo`, its key written to `buf[len..]` when it
/// lies in the band. Every key is written to the next free slot, which
/// advances only past a key in the band (no branch on the data); returns
/// the new `len`.
#[inline(always)]
fn place_run(
    values: &[f64],
    lo: u64,
    width: u64,
    buf: &mut [u64],
    len: usize,
    below: &mut usize,
) -> usize {
    let slots = &mut buf[len..len + RUN];
    let mut taken = 0usize;
    if lo >= SIGN {
        // A band of non-negative values (sign bit clear; their keys are
        // their bits with it set): every negative value, whose bits read as
        // a negative integer, lies below it, and the others order as their
        // bits; no key is formed to place a value.
        let lo_bits = lo ^ SIGN;
        for &x in values {
            let bits = x.to_bits();
            *below += usize::from((bits as i64) < lo_bits as i64);
            slots[taken & (RUN - 1)] = bits | SIGN;
            taken += usize::from(bits.wrapping_sub(lo_bits) <= width);
        }
    } else {
        for &x in values {
            let key = total_order_key(x);
            *below += usize::from(key < lo);
            slots[taken & (RUN - 1)] = key;
            taken += usize::from(key.wrapping_sub(lo) <= width);
        }
    }
    len + taken
}

/// Slices at least this long are selected by their [`total_order_key`]s.
const KEYED_MIN: usize = 64;

/// An integer whose unsigned order is the order [`f64::total_cmp`] gives
/// the values (a negative value's bits all flipped, a positive value's sign
/// bit set), for selecting order statistics with integer comparisons.
#[inline(always)]
pub fn total_order_key(x: f64) -> u64 {
    let b = x.to_bits();
    // total_cmp flips the magnitude bits of negative values (as i64); the
    // sign bit flipped as well gives the unsigned order.
    (b ^ ((((b as i64) >> 63) as u64) >> 1)) ^ (1 << 63)
}

/// The value of a [`total_order_key`].
#[inline(always)]
pub fn from_total_order_key(k: u64) -> f64 {
    let b = k ^ (1 << 63);
    f64::from_bits(b ^ ((((b as i64) >> 63) as u64) >> 1))
}

/// The median step of a time grid and whether every step is within `1e-6`
/// (relative) of it ([`is_uniform`]).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Grid {
    /// Median of the time steps.
    pub(crate) dt: f64,
    /// [`is_uniform`]`(t, dt)`.
    pub(crate) uniform: bool,
}

/// The [`Grid`] of a strictly increasing `t` (at least 2 samples). With few
/// distinct steps, uniformity is judged on those (the same comparisons of
/// the same step values as [`is_uniform`]'s, each once).
pub(crate) fn grid(t: &[f64]) -> Grid {
    if let Some((dt, uniform)) = few_valued_median(t) {
        return Grid { dt, uniform };
    }
    let mut steps: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    let dt = median_in_place(&mut steps);
    Grid {
        dt,
        uniform: is_uniform(t, dt),
    }
}

/// Longest recording whose time stamps [`remembered_grid`] keeps (512 KB
/// per thread): longer ones get a fresh grid every time.
const MAX_REMEMBERED_STAMPS: usize = 1 << 16;

/// The last time stamps this thread found a [`Grid`] for, and that grid.
struct GridMemo {
    t: Vec<f64>,
    grid: Grid,
}

/// [`grid`] of `t`, taken from the last call on this thread when `t` has the
/// same bits as the time stamps of that call (the coordinates of one
/// recording share their time stamps; comparing them is far cheaper than
/// counting their steps). Any other `t` gets a fresh grid, which is then
/// remembered, up to [`MAX_REMEMBERED_STAMPS`] of them (so a thread keeps
/// at most that many values).
pub(crate) fn remembered_grid(t: &[f64]) -> Grid {
    if t.len() > MAX_REMEMBERED_STAMPS {
        return grid(t);
    }
    thread_local! {
        static LAST: Cell<Option<GridMemo>> = const { Cell::new(None) };
    }
    let mut memo = LAST.take();
    let g = match &mut memo {
        Some(m) if same_bits(&m.t, t) => m.grid,
        Some(m) => {
            m.grid = grid(t);
            m.t.clear();
            m.t.extend_from_slice(t);
            m.grid
        }
        None => {
            let g = grid(t);
            memo = Some(GridMemo {
                t: t.to_vec(),
                grid: g,
            });
            g
        }
    };
    LAST.set(memo);
    g
}

/// Whether `a` and `b` hold the same values bit for bit: over equal
/// lengths, the union of the differing bits of every pair (an integer
/// reduction, which the vectoriser may reorder) is empty.
fn same_bits(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len()
        && cyclic_simd::vectorized(
            #[inline(always)]
            || {
                let mut differing = 0u64;
                for (x, y) in a.iter().zip(b) {
                    differing |= x.to_bits() ^ y.to_bits();
                }
                differing == 0
            },
        )
}

/// Median of the time steps of a strictly increasing `t` (at least 2 samples).
#[cfg(test)]
pub(crate) fn median_step(t: &[f64]) -> f64 {
    grid(t).dt
}

/// Distinct steps counted by [`few_valued_median`].
const FEW_STEPS: usize = 16;

/// Slots of the table that counts the distinct steps (a power of two, at
/// least twice [`FEW_STEPS`]).
const STEP_SLOTS: usize = 32;

/// Marks an empty slot: the bits of a `NaN` that no subtraction gives.
const EMPTY: u64 = u64::MAX;

/// The first slot a step's bits `s` are looked for in (rounded grids'
/// steps differ in their low mantissa bits).
#[inline(always)]
fn step_slot(s: u64) -> usize {
    ((s ^ (s >> 5) ^ (s >> 11)) as usize) & (STEP_SLOTS - 1)
}

/// The median step when the steps of `t` take at most [`FEW_STEPS`]
/// distinct values (a uniform grid up to rounding), from their counts: the
/// same order statistics as [`median_in_place`] without sorting. The steps
/// are counted in a small open-addressing table keyed by their bits. With
/// it, whether every distinct step is within `1e-6` (relative) of the median
/// ([`is_uniform`]'s test).
fn few_valued_median(t: &[f64]) -> Option<(f64, bool)> {
    let mut slots = [EMPTY; STEP_SLOTS];
    let mut counts = [0usize; STEP_SLOTS];
    let mut k = 0;
    // The last two distinct steps looked up, with their slots and the
    // counts not yet added to the table, tried before the table (a rounded
    // grid's steps repeat in short patterns); the `EMPTY` bits match no
    // step. A step not among them takes the first's place, the first the
    // second's, whose count goes into the table.
    let (mut s0, mut h0, mut n0) = (EMPTY, 0usize, 0usize);
    let (mut s1, mut h1, mut n1) = (EMPTY, 0usize, 0usize);
    for (a, b) in t.iter().zip(&t[1..]) {
        let s = (b - a).to_bits();
        if s == s0 {
            n0 += 1;
            continue;
        }
        if s == s1 {
            n1 += 1;
            continue;
        }
        counts[h1] += n1;
        let mut h = step_slot(s);
        loop {
            if slots[h] == s {
                break;
            }
            if slots[h] == EMPTY {
                if k == FEW_STEPS {
                    return None;
                }
                slots[h] = s;
                k += 1;
                break;
            }
            h = (h + 1) & (STEP_SLOTS - 1);
        }
        (s1, h1, n1) = (s0, h0, n0);
        (s0, h0, n0) = (s, h, 1);
    }
    counts[h0] += n0;
    counts[h1] += n1;
    let mut pairs: Vec<(f64, usize)> = slots
        .iter()
        .zip(&counts)
        .filter(|&(&b, _)| b != EMPTY)
        .map(|(&b, &c)| (f64::from_bits(b), c))
        .collect();
    pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
    let len = t.len() - 1;
    let rank = |r: usize| {
        let mut seen = 0;
        pairs
            .iter()
            .find(|p| {
                seen += p.1;
                seen > r
            })
            .map_or(f64::NAN, |p| p.0)
    };
    let m = len / 2;
    let dt = if len % 2 == 1 {
        rank(m)
    } else {
        0.5 * (rank(m - 1) + rank(m))
    };
    let tol = 1e-6 * dt;
    Some((dt, pairs.iter().all(|p| (p.0 - dt).abs() <= tol)))
}

/// Whether every time step is within `1e-6` (relative) of `dt`.
pub(crate) fn is_uniform(t: &[f64], dt: f64) -> bool {
    let tol = 1e-6 * dt;
    // Branch-free over all steps (the same comparisons).
    cyclic_simd::vectorized(
        #[inline(always)]
        || {
            let mut ok = true;
            for (a, b) in t.iter().zip(t.iter().skip(1)) {
                ok &= ((b - a) - dt).abs() <= tol;
            }
            ok
        },
    )
}

/// Linear resampling of `(t, x)` onto `t[0] + k dt`, `k = 0 .. floor((t_end - t_0) / dt)`.
pub(crate) fn resample_uniform(t: &[f64], x: &[f64], dt: f64) -> Vec<f64> {
    let n = ((t[t.len() - 1] - t[0]) / dt).floor() as usize + 1;
    let mut out = Vec::with_capacity(n);
    let mut j = 0;
    for k in 0..n {
        let tk = t[0] + k as f64 * dt;
        while j + 2 < t.len() && t[j + 1] < tk {
            j += 1;
        }
        let span = t[j + 1] - t[j];
        let u = ((tk - t[j]) / span).clamp(0.0, 1.0);
        out.push(x[j] + u * (x[j + 1] - x[j]));
    }
    out
}

/// Linear interpolation of the points `(pt[k], pv[k])` (increasing `pt`) at
/// every time stamp of `t`, held constant before the first and after the
/// last point. `pt` must not be empty.
pub(crate) fn interpolate_points(pt: &[f64], pv: &[f64], t: &[f64], out: &mut Vec<f64>) {
    // The segments' samples are independent lanes.
    cyclic_simd::vectorized(
        #[inline(always)]
        || interpolate_baseline(pt, pv, t, out),
    );
}

#[inline(always)]
fn interpolate_baseline(pt: &[f64], pv: &[f64], t: &[f64], out: &mut Vec<f64>) {
    let last = pt.len() - 1;
    // Held before the first point and from the last on; in between, each
    // sample on the first segment `(pt[k], pt[k + 1]]` that holds it.
    let start = t.partition_point(|&ti| ti <= pt[0]);
    let end = t.partition_point(|&ti| ti < pt[last]).max(start);
    // Written once each, in order.
    out.clear();
    out.reserve(t.len());
    out.extend(std::iter::repeat_n(pv[0], start));
    let mut i = start;
    for k in 0..last {
        if i >= end {
            break;
        }
        let (a, b) = (pt[k], pt[k + 1]);
        let span = b - a;
        let (v0, dv) = (pv[k], pv[k + 1] - pv[k]);
        let ts = &t[i..end];
        // `t` increases: the samples up to `b` found by bisection.
        let count = ts.partition_point(|&ti| ti <= b);
        out.extend(ts[..count].iter().map(|&ti| {
            let u = (ti - a) / span;
            v0 + u * dv
        }));
        i += count;
    }
    // Every sample before `end` is on a segment by now.
    out.extend(std::iter::repeat_n(pv[last], t.len() - i));
}

/// Vertex of the parabola through three points, returned as `(t, value)`,
/// with `t` clamped to `[t0, t2]`; the middle point if they are collinear.
pub(crate) fn parabola_vertex(t: [f64; 3], v: [f64; 3]) -> (f64, f64) {
    // Divided differences: p(s) = v1 + b (s - t1) + c (s - t1)^2.
    let d01 = (v[1] - v[0]) / (t[1] - t[0]);
    let d12 = (v[2] - v[1]) / (t[2] - t[1]);
    let c = (d12 - d01) / (t[2] - t[0]);
    let b = d01 + c * (t[1] - t[0]);
    if c == 0.0 || !c.is_finite() {
        return (t[1], v[1]);
    }
    let s = (-b / (2.0 * c)).clamp(t[0] - t[1], t[2] - t[1]);
    (t[1] + s, v[1] + b * s + c * s * s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parabola_vertex_of_exact_parabola() {
        let f = |s: f64| 2.0 - 3.0 * (s - 0.37) * (s - 0.37);
        let ts = [0.1, 0.35, 0.8];
        let (tv, vv) = parabola_vertex(ts, ts.map(f));
        assert!((tv - 0.37).abs() < 1e-12);
        assert!((vv - 2.0).abs() < 1e-12);
    }

    #[test]
    fn medians() {
        assert!((median_in_place(&mut [3.0, 1.0, 2.0]) - 2.0).abs() < 1e-15);
        assert!((median_in_place(&mut [4.0, 1.0, 3.0, 2.0]) - 2.5).abs() < 1e-15);
        assert!(median_in_place(&mut []).is_nan());
    }

    #[test]
    fn keyed_median_is_the_sorted_median() {
        // Signs, duplicates, infinities and subnormals, odd and even counts
        // either side of the keyed length.
        let levels = [-3.5, 0.0, 2.25, 1e-310, -1e-310, 7.0, f64::INFINITY, -0.5];
        for n in [63, 64, 65, 200, 201, 1001] {
            let v: Vec<f64> = (0..n)
                .map(|i| levels[(i * 7 + i / 3) % 8] * (1.0 + (i % 5) as f64))
                .collect();
            let mut sorted = v.clone();
            sorted.sort_by(f64::total_cmp);
            let m = n / 2;
            let want = if n % 2 == 1 {
                sorted[m]
            } else {
                0.5 * (sorted[m - 1] + sorted[m])
            };
            let got = median_in_place(&mut v.clone());
            assert_eq!(got.to_bits(), want.to_bits(), "{n}");
        }
        for x in [-0.0, 0.0, -1.5, 3.0, f64::MIN_POSITIVE, f64::NEG_INFINITY] {
            assert_eq!(
                from_total_order_key(total_order_key(x)).to_bits(),
                x.to_bits()
            );
        }
    }

    #[test]
    fn band_median_is_the_sorted_median() {
        // The middle pair of the sorted values (one value twice for an odd
        // count).
        let sorted_median = |v: &[f64]| {
            let mut s = v.to_vec();
            s.sort_by(f64::total_cmp);
            let (a, b) = (s[(s.len() - 1) / 2], s[s.len() / 2]);
            if s.len() % 2 == 1 { b } else { 0.5 * (a + b) }
        };
        let n_max = 4097;
        type Pattern = (&'static str, Box<dyn Fn(usize) -> f64>);
        let patterns: [Pattern; 6] = [
            ("smooth", Box::new(|i| 1.5 + (i as f64 * 0.01).sin())),
            ("ascending", Box::new(|i| i as f64 - 700.0)),
            ("descending", Box::new(move |i| (n_max - i) as f64 * 1e-3)),
            (
                "two values",
                Box::new(|i| if i % 3 == 0 { -2.0 } else { 5.0 }),
            ),
            // A period of the sample's stride.
            (
                "aliased",
                Box::new(|i| ((i % 8) as f64) * 0.5 + (i / 8) as f64 * 1e-9),
            ),
            ("runs", Box::new(|i| ((i / 37) % 11) as f64)),
        ];
        for n in [512, 513, 1000, 2001, 4096, 4097] {
            for (name, f) in &patterns {
                let v: Vec<f64> = (0..n).map(f).collect();
                let want = sorted_median(&v);
                let got = median_in_place(&mut v.clone());
                assert_eq!(got.to_bits(), want.to_bits(), "{name} {n}");
            }
        }
        // The band path itself answers a smooth signal.
        let v: Vec<f64> = (0..2000).map(|i| (i as f64 * 0.013).cos()).collect();
        let got = band_median(&v, &mut Vec::new()).unwrap();
        assert_eq!(got.to_bits(), sorted_median(&v).to_bits());
        // A sample that sees only the largest or only the smallest values
        // brackets a band that misses the middle ranks, above or below:
        // the full selection answers.
        for (n, sign) in [(1024, 1.0), (1024, -1.0), (1031, 1.0), (1031, -1.0)] {
            let stride = n / BAND_SAMPLE;
            let v: Vec<f64> = (0..n)
                .map(|i| {
                    let base = i as f64 * 0.5;
                    if i % stride == stride / 2 {
                        base + sign * 1e6
                    } else {
                        base
                    }
                })
                .collect();
            assert!(band_median(&v, &mut Vec::new()).is_none(), "{n} {sign}");
            let got = median_in_place(&mut v.clone());
            assert_eq!(got.to_bits(), sorted_median(&v).to_bits(), "{n} {sign}");
        }
        // An even count whose lower middle value is a zero is left to the
        // full selection.
        let v: Vec<f64> = (0..1000)
            .map(|i| if i < 500 { 0.0 } else { 1.0 + i as f64 })
            .collect();
        assert!(band_median(&v, &mut Vec::new()).is_none());
        assert_eq!(
            median_in_place(&mut v.clone()).to_bits(),
            250.5_f64.to_bits()
        );
    }

    /// Reproducible uniform values in `[0, 1)` from `seed` (a linear
    /// congruential generator).
    fn uniform(seed: u64) -> impl FnMut() -> f64 {
        let mut state = seed;
        move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// The gathered band is the value-by-value filter of the keys, in
    /// order, with its count below: runs wholly on one side skipped or not,
    /// bands of non-negative values (placed by their bits) and of any sign,
    /// ends on signed zeros and next to `NaN`, every remainder length.
    #[test]
    fn gather_is_the_filter_of_the_keys() {
        let levels = [
            -0.0,
            0.0,
            f64::NAN,
            -f64::NAN,
            1.0,
            -1.0,
            2.5,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::from_bits(1),
        ];
        let mut next = uniform(12345);
        let (mut skipped, mut placed) = (0, 0);
        for n in [0, 1, RUN - 1, RUN, RUN + 1, 5 * RUN + 3, 300] {
            let sets: [Vec<f64>; 4] = [
                // Slow waves: most runs on one side of a band.
                (0..n).map(|i| (i as f64 * 0.05).sin()).collect(),
                (0..n).map(|i| 1.5 + (i as f64 * 0.03).cos()).collect(),
                // Special values in runs and between smooth stretches.
                (0..n)
                    .map(|i| {
                        if (i / 3) % 4 == 0 {
                            levels[i % levels.len()]
                        } else {
                            (i as f64 * 0.1).sin()
                        }
                    })
                    .collect(),
                (0..n).map(|_| next() * 4.0 - 2.0).collect(),
            ];
            for values in &sets {
                let keys: Vec<u64> = values.iter().map(|&x| total_order_key(x)).collect();
                let mut ends: Vec<u64> = levels.iter().map(|&x| total_order_key(x)).collect();
                ends.extend(keys.iter().step_by(7));
                for &lo in &ends {
                    for &hi in &ends {
                        if hi < lo {
                            continue;
                        }
                        let width = hi - lo;
                        let below = keys.iter().filter(|&&k| k < lo).count();
                        let band: Vec<u64> = keys
                            .iter()
                            .copied()
                            .filter(|&k| (lo..=hi).contains(&k))
                            .collect();
                        let mut buf = vec![7; 3];
                        let (got_below, got_band) = gather(values, lo, width, &mut buf);
                        assert_eq!(
                            (got_below, &got_band[..]),
                            (below, &band[..]),
                            "{n} {lo} {hi}"
                        );
                        let runs = values.as_chunks::<RUN>().0;
                        let (lo_v, hi_v) = (from_total_order_key(lo), from_total_order_key(hi));
                        let outside = runs
                            .iter()
                            .filter(|r| r.iter().all(|&x| x < lo_v) || r.iter().all(|&x| x > hi_v))
                            .count();
                        skipped += outside;
                        placed += runs.len() - outside;
                    }
                }
            }
        }
        // Both kinds of runs were met often.
        assert!(skipped > 10_000 && placed > 10_000, "{skipped} {placed}");
    }

    /// A sample that places the middle a few ranks off: the narrow band
    /// misses it, the wide one holds it, and the median is a sort's.
    #[test]
    fn a_missed_narrow_band_is_widened() {
        let sorted_median = |v: &[f64]| {
            let mut s = v.to_vec();
            s.sort_by(f64::total_cmp);
            0.5 * (s[v.len() / 2 - 1] + s[v.len() / 2])
        };
        let n = 2048;
        let stride = n / BAND_SAMPLE;
        // Ascending values whose sampled ones are lifted a little: the
        // sample's middle lies a few ranks above the values' middle.
        let v: Vec<f64> = (0..n)
            .map(|i| {
                let lift = if i % stride == stride / 2 {
                    6.0 * stride as f64
                } else {
                    0.0
                };
                i as f64 + lift
            })
            .collect();
        let (m, mut buf) = (n / 2, Vec::new());
        let [narrow, wide] = MEDIAN_BAND_MARGINS;
        assert!(band_keys(&v, m - 1, m, narrow, &mut buf).is_none());
        assert!(band_keys(&v, m - 1, m, wide, &mut buf).is_some());
        let got = band_median(&v, &mut buf).unwrap();
        assert_eq!(got.to_bits(), sorted_median(&v).to_bits());
    }

    #[test]
    fn ranked_keys_out_of_range_are_none() {
        assert_eq!(ranked_keys(&[], 0, false), None);
        assert_eq!(ranked_keys(&[1.0], 1, false), None);
        assert_eq!(ranked_keys(&[1.0], 0, true), None);
        let keys = (total_order_key(1.0), total_order_key(2.0));
        assert_eq!(ranked_keys(&[2.0, 1.0], 1, true), Some(keys));
        assert_eq!(ranked_keys(&[2.0, 1.0], 0, false), Some((keys.0, keys.0)));
    }

    /// The median and upper median from [`ranked_keys`], as the
    /// learner's medians take them.
    fn median(values: &[f64]) -> f64 {
        let n = values.len();
        let (below, at) = ranked_keys(values, n / 2, n.is_multiple_of(2)).unwrap();
        if n % 2 == 1 {
            from_total_order_key(at)
        } else {
            0.5 * (from_total_order_key(below) + from_total_order_key(at))
        }
    }

    fn upper_median(values: &[f64]) -> Option<f64> {
        ranked_keys(values, values.len() / 2, false).map(|k| from_total_order_key(k.1))
    }

    /// The middle values of a total-order sort of `values`, as bits: the
    /// median, the upper median.
    fn sorted_medians(values: &[f64]) -> (u64, u64) {
        let mut sorted = values.to_vec();
        sorted.sort_by(f64::total_cmp);
        let n = sorted.len();
        let median = if n % 2 == 1 {
            sorted[n / 2]
        } else {
            0.5 * (sorted[n / 2 - 1] + sorted[n / 2])
        };
        (median.to_bits(), sorted[n / 2].to_bits())
    }

    /// The band's medians are a sort's, whether the band holds the middle
    /// ranks (a smooth signal always; noise, ties, signed zeros and NaN
    /// mostly) or misses them (a sample that sees only the largest values),
    /// either side of the banded length.
    #[test]
    fn banded_medians_are_the_sorted_ones() {
        let mut next = uniform(987654321);
        let (mut banded, mut random) = (0, 0);
        for n in [
            BAND_MIN - 1,
            BAND_MIN,
            BAND_MIN + 1,
            1500,
            2399,
            2400,
            4097,
            16_500,
        ] {
            let stride = n / BAND_SAMPLE.max(1);
            let sets: Vec<(Vec<f64>, Option<bool>)> = vec![
                // A slow sine with a drift: the sample brackets the middle.
                (
                    (0..n)
                        .map(|i| (i as f64 * 0.0123).sin() + 1e-4 * i as f64)
                        .collect(),
                    Some(true),
                ),
                // Noise with few levels: ties at the bracket's ends.
                (
                    (0..n).map(|_| (next() * 7.0).floor() * 0.5 - 1.5).collect(),
                    None,
                ),
                ((0..n).map(|_| next() - 0.5).collect(), None),
                // Signed zeros and NaN among the values.
                (
                    (0..n)
                        .map(|_| match (next() * 5.0) as usize {
                            0 => 0.0,
                            1 => -0.0,
                            2 => f64::NAN,
                            3 => -f64::NAN,
                            _ => next(),
                        })
                        .collect(),
                    None,
                ),
                // A bracket of positive values (placed by their bits), with
                // and without negative values, signed zeros and NaN below
                // and above it.
                (
                    (0..n).map(|i| 2.0 + (i as f64 * 0.0123).sin()).collect(),
                    Some(true),
                ),
                (
                    (0..n)
                        .map(|_| match (next() * 10.0) as usize {
                            0 => -next(),
                            1 => -0.0,
                            2 => -f64::NAN,
                            3 => 0.0,
                            4 => f64::NAN,
                            _ => next(),
                        })
                        .collect(),
                    None,
                ),
                // Every sampled value the largest: the band misses the middle.
                (
                    (0..n)
                        .map(|i| {
                            if stride > 0
                                && i >= stride / 2
                                && (i - stride / 2).is_multiple_of(stride)
                            {
                                1e9 + i as f64
                            } else {
                                next()
                            }
                        })
                        .collect(),
                    Some(false),
                ),
            ];
            for (values, in_band) in sets {
                let (median_bits, upper_bits) = sorted_medians(&values);
                assert_eq!(median(&values).to_bits(), median_bits, "n = {n}");
                assert_eq!(upper_median(&values).map(f64::to_bits), Some(upper_bits));
                let mid = n / 2;
                let band = banded_keys(&values, mid - 1, mid, &mut Vec::new());
                if n >= BAND_MIN {
                    if let Some(in_band) = in_band {
                        assert_eq!(band.is_some(), in_band, "n = {n}");
                    } else {
                        // Random values: the band usually holds the middle.
                        random += 1;
                        banded += usize::from(band.is_some());
                    }
                } else {
                    assert!(band.is_none());
                }
            }
        }
        assert_eq!(random, 28);
        assert!(banded >= 18, "{banded} of {random}");
    }

    #[test]
    fn validation_errors() {
        assert!(matches!(
            validate(&[0.0, 1.0], &[0.0], 1),
            Err(Error::SliceLengthMismatch { t_len: 2, x_len: 1 })
        ));
        assert!(matches!(
            validate(&[0.0, 1.0, 1.0], &[0.0; 3], 1),
            Err(Error::NonIncreasingTime { index: 2, .. })
        ));
        assert!(matches!(
            validate(&[0.0, 1.0], &[0.0, f64::NAN], 1),
            Err(Error::NonFiniteSample {
                what: "value",
                index: 1
            })
        ));
        assert!(matches!(
            validate(&[0.0, 1.0], &[0.0, 1.0], 3),
            Err(Error::TooFewSamples {
                found: 2,
                required: 3
            })
        ));
    }

    /// Steps repeating in patterns of one to five values (the last two
    /// steps' shortcut hit, swapped and missed in turn), a 17th distinct
    /// step right after a run of repeats, and dyadic steps whose counts
    /// decide the median: the counted median is the selected one.
    #[test]
    fn grid_uniformity_is_the_per_step_tests() {
        // Decimal grids (steps off by rounding), two steps within and
        // beyond the tolerance, jittered (many distinct steps), one gap.
        let mut grids: Vec<Vec<f64>> = vec![
            (0..500).map(|i| f64::from(i) * 0.01).collect(),
            (0..77).map(|i| 3.0 + f64::from(i) * 0.001).collect(),
            (0..200)
                .map(|i| f64::from(i) * (1.0 + 4e-7 * f64::from(i % 2)))
                .collect(),
            (0..200)
                .map(|i| f64::from(i) + 2e-6 * f64::from(i % 2))
                .collect(),
            (0..300)
                .map(|i| f64::from(i) + 1e-3 * (f64::from(i) * 0.7).sin())
                .collect(),
            (0..300)
                .map(|i| f64::from(i) + 1e-9 * (f64::from(i) * 0.7).sin())
                .collect(),
        ];
        let mut gap: Vec<f64> = (0..100).map(f64::from).collect();
        gap[60..].iter_mut().for_each(|v| *v += 0.5);
        grids.push(gap);
        let mut kinds = [0; 2];
        for t in &grids {
            let g = grid(t);
            assert_eq!(g.dt.to_bits(), median_step(t).to_bits());
            assert_eq!(g.uniform, is_uniform(t, g.dt), "{:?}", &t[..3]);
            kinds[usize::from(g.uniform)] += 1;
        }
        assert!(kinds[0] >= 3 && kinds[1] >= 3, "{kinds:?}");
    }

    /// The remembered grid is the fresh one for every `t`: a repeat, a
    /// different grid of the same length, one changed sample (in the
    /// middle, at either end, a sign of zero), a shorter prefix, and back.
    #[test]
    fn remembered_grid_is_never_stale() {
        let uniform: Vec<f64> = (0..400).map(|i| f64::from(i) * 0.01).collect();
        let coarse: Vec<f64> = (0..400).map(|i| f64::from(i) * 0.5).collect();
        let mut bumped = uniform.clone();
        bumped[200] += 0.004;
        let mut first = uniform.clone();
        first[0] = -0.0;
        let mut late = uniform.clone();
        late[399] += 1.0;
        let shifted: Vec<f64> = coarse.iter().map(|v| v + 1e-3).collect();
        let halved: Vec<f64> = uniform.iter().map(|v| 0.5 * v).collect();
        // Past the longest remembered recording: a fresh grid each time.
        let long = MAX_REMEMBERED_STAMPS + 1;
        let long_fine: Vec<f64> = (0..long).map(|i| i as f64 * 0.01).collect();
        let long_coarse: Vec<f64> = (0..long).map(|i| i as f64 * 0.5).collect();
        let sequence = [
            &uniform[..],
            &uniform,
            &coarse,
            &uniform,
            &bumped,
            &bumped,
            &uniform,
            &first,
            &late,
            &uniform[..300],
            &coarse,
            &shifted,
            &uniform,
            &halved,
            &long_fine,
            &long_coarse,
            &halved,
            &uniform,
        ];
        let key = |g: Grid| (g.dt.to_bits(), g.uniform);
        let mut distinct = std::collections::HashSet::new();
        for t in sequence {
            let fresh = key(grid(t));
            assert_eq!(key(remembered_grid(t)), fresh, "{:?}", &t[..3]);
            distinct.insert(fresh);
        }
        // The sequence changes the grid often enough to catch a stale one.
        assert!(distinct.len() >= 4, "{distinct:?}");
    }

    #[test]
    fn repeated_step_patterns_count_as_the_table() {
        let values = [0.25, 0.5, 0.125, 0.375, 0.0625];
        // The last ones' medians hang on every count (the two steps still
        // pending at the end, a step that comes back after eviction).
        let patterns: [&[usize]; 10] = [
            &[0],
            &[0, 1],
            &[0, 0, 1],
            &[0, 1, 2],
            &[0, 1, 0, 2],
            &[0, 1, 2, 3, 4],
            &[4, 4, 4, 3, 2, 1, 0, 1],
            &[1, 0, 0, 1, 1],
            &[2, 1, 2, 0, 1, 1, 3, 1],
            &[0, 2, 2, 0, 0, 4, 2, 2, 2],
        ];
        for pattern in patterns {
            for n in [2, 3, 10, 41, 100, 12, 13, 19] {
                let mut t = vec![1.0];
                for i in 0..n - 1 {
                    t.push(t[i] + values[pattern[i % pattern.len()]]);
                }
                let mut steps: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
                let fast = few_valued_median(&t).unwrap().0;
                let want = median_in_place(&mut steps);
                assert_eq!(fast.to_bits(), want.to_bits(), "{pattern:?} {n}");
            }
        }
        // Sixteen distinct steps, each repeated, then a seventeenth.
        let mut t = vec![0.0];
        for d in 1..=16 {
            for _ in 0..3 {
                t.push(t[t.len() - 1] + d as f64);
            }
        }
        assert!(few_valued_median(&t).is_some());
        t.push(t[t.len() - 1] + 17.0);
        assert!(few_valued_median(&t).is_none());
    }

    #[test]
    fn few_valued_median_is_the_selected_median() {
        // Steps of a rounded grid take a few values; odd and even counts.
        for n in [200, 201] {
            let t: Vec<f64> = (0..n).map(|i| 3.0 + i as f64 * 0.01).collect();
            let mut steps: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
            let fast = few_valued_median(&t).unwrap().0;
            assert_eq!(fast.to_bits(), median_in_place(&mut steps).to_bits());
        }
        // Time stamps read as two decimals: a dozen distinct steps.
        for n in [2900, 2901] {
            let t: Vec<f64> = (0..n)
                .map(|i| format!("{}.{:02}", i / 100, i % 100).parse().unwrap())
                .collect();
            let mut steps: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
            let mut distinct: Vec<u64> = steps.iter().map(|s| s.to_bits()).collect();
            distinct.sort_unstable();
            distinct.dedup();
            assert!(
                (5..=FEW_STEPS).contains(&distinct.len()),
                "{}",
                distinct.len()
            );
            let fast = few_valued_median(&t).unwrap().0;
            assert_eq!(fast.to_bits(), median_in_place(&mut steps).to_bits());
        }
        let jittered: Vec<f64> = (0..50)
            .map(|i| i as f64 + 0.01 * (i * i % 7) as f64)
            .collect();
        assert!(few_valued_median(&jittered).is_none());
        let (a, b) = (0.5, 0.75);
        // Two values, three of each: the mean of the middle pair.
        let t = [
            0.0,
            a,
            2.0 * a,
            3.0 * a,
            3.0 * a + b,
            3.0 * a + 2.0 * b,
            3.0 * a + 3.0 * b,
        ];
        assert!((median_step(&t) - 0.5 * (a + b)).abs() < 1e-15);
    }

    /// The step table at its limits: 1 to 20 distinct steps (16 counted,
    /// 17 on left to the full median), steps whose table slots collide, and
    /// collide on the last slots and wrap past them, subnormal steps, a single step, a lone
    /// step among equal ones, odd and even counts: always the sorted
    /// median of the steps.
    #[test]
    fn median_step_at_the_step_tables_limits() {
        let sorted_median = |t: &[f64]| {
            let mut s: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
            s.sort_by(f64::total_cmp);
            let (a, b) = (s[(s.len() - 1) / 2], s[s.len() / 2]);
            if s.len() % 2 == 1 { b } else { 0.5 * (a + b) }
        };
        let distinct_steps = |t: &[f64]| {
            let mut d: Vec<u64> = t.windows(2).map(|w| (w[1] - w[0]).to_bits()).collect();
            d.sort_unstable();
            d.dedup();
            d.len()
        };
        // Dyadic steps (exact sums, exact differences) in a scrambled order.
        let grid = |k: usize, n: usize, unit: f64| {
            let mut t = vec![0.0];
            for i in 0..n - 1 {
                let j = (i * 7 + i * i / 3) % k;
                t.push(t[i] + (j + 1) as f64 * unit);
            }
            t
        };
        for unit in [0.0625, 2.0_f64.powi(-30), 5e-324] {
            for k in 1..=20 {
                for n in [2, 3, k + 1, k + 2, 64, 65, 200, 201] {
                    let t = grid(k, n, unit);
                    let want = sorted_median(&t);
                    assert_eq!(median_step(&t).to_bits(), want.to_bits(), "{unit} {k} {n}");
                    let fast = few_valued_median(&t);
                    if distinct_steps(&t) <= FEW_STEPS {
                        assert_eq!(fast.map(|g| g.0.to_bits()), Some(want.to_bits()), "{k} {n}");
                    } else {
                        assert!(fast.is_none(), "{k} {n}");
                    }
                }
            }
        }
        // Steps that differ in their 12 top bits only land in the same slot.
        let steps: Vec<f64> = (0..16).map(|j| 2.0_f64.powi(j - 8)).collect();
        assert!(steps.iter().all(|v| step_slot(v.to_bits()) == 0));
        let mut t = vec![1.0];
        for i in 0..99 {
            t.push(t[i] + steps[i * 5 % 16]);
        }
        assert_eq!(distinct_steps(&t), 16);
        assert_eq!(
            few_valued_median(&t).map(|g| g.0.to_bits()),
            Some(sorted_median(&t).to_bits())
        );
        // Steps whose slots are the last two, probing on past the end of
        // the table to its first slots (which a step of their own holds).
        let m: Vec<f64> = [59, 63, 122, 51, 55, 0, 4]
            .iter()
            .map(|&o| (2.0_f64.powi(44) + f64::from(o)) * 2.0_f64.powi(-52))
            .collect();
        let slots: Vec<usize> = m.iter().map(|v| step_slot(v.to_bits())).collect();
        assert_eq!(slots, [31, 31, 31, 30, 30, 0, 0]);
        for n in [100, 101] {
            let mut t = vec![1.0];
            for i in 0..n - 1 {
                t.push(t[i] + m[(i * 3) % m.len()]);
            }
            assert_eq!(distinct_steps(&t), m.len());
            assert_eq!(
                few_valued_median(&t).map(|g| g.0.to_bits()),
                Some(sorted_median(&t).to_bits()),
                "{n}"
            );
        }
        // One step unlike the others, at the start and at the end.
        for at in [0, 98] {
            let t: Vec<f64> = (0..100)
                .map(|i| i as f64 * 0.25 + if i > at { 1000.0 } else { 0.0 })
                .collect();
            assert_eq!(median_step(&t).to_bits(), 0.25_f64.to_bits());
        }
    }

    /// Every sample by the pointwise rule: before, on and between the
    /// points and after them, a single point, samples all on one side.
    #[test]
    fn interpolation_matches_pointwise_rule() {
        let t: Vec<f64> = (0..60).map(|i| i as f64 * 0.1).collect();
        let cases: [(&[f64], &[f64], &[f64]); 5] = [
            (&[1.0, 2.0, 2.5, 4.0], &[10.0, 20.0, -5.0, 7.0], &t),
            (&[1.0, 2.0, 2.5, 4.0], &[10.0, 20.0, -5.0, 7.0], &t[..8]),
            (&[1.0, 2.0, 2.5, 4.0], &[10.0, 20.0, -5.0, 7.0], &t[45..]),
            (&[2.5], &[3.0], &t),
            (&[0.05, 5.95], &[1.0, -1.0], &t),
        ];
        for (pt, pv, t) in cases {
            let mut out = vec![9.0; 3];
            interpolate_points(pt, pv, t, &mut out);
            assert_eq!(out.len(), t.len());
            let last = pt.len() - 1;
            for (&ti, &o) in t.iter().zip(&out) {
                let want = if ti <= pt[0] {
                    pv[0]
                } else if ti >= pt[last] {
                    pv[last]
                } else {
                    let k = (0..last).find(|&k| pt[k + 1] >= ti).unwrap();
                    pv[k] + (ti - pt[k]) / (pt[k + 1] - pt[k]) * (pv[k + 1] - pv[k])
                };
                assert_eq!(o.to_bits(), want.to_bits(), "{ti}");
            }
        }
    }

    #[test]
    fn interpolation_holds_ends() {
        let mut out = Vec::new();
        interpolate_points(&[1.0, 2.0], &[10.0, 20.0], &[0.0, 1.5, 3.0], &mut out);
        assert_eq!(out, vec![10.0, 15.0, 20.0]);
    }
}
