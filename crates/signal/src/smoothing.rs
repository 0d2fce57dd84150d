//! Zero-phase smoothing with derivatives: a Savitzky-Golay filter, i.e. a local
//! least-squares polynomial fit on the actual time stamps.
//!
//! Around sample $i$ the polynomial
//! $$p_i(s) = \sum_{k=0}^{q} c_k \left(\frac{s - t_i}{h_t}\right)^k$$
//! of order $q$ is fitted to the samples with $|t_j - t_i| \le h_t$,
//! $h_t = (h + \tfrac12)\\,\Delta t$ ($h$ the half width in samples, $\Delta t$ the
//! median step). Then position $= c_0$, velocity $= c_1 / h_t$, acceleration
//! $= 2 c_2 / h_t^2$. Irregular sampling is handled because the fit uses the real
//! $t_j$; near the ends the window keeps its width and slides inwards (the fit
//! is evaluated off-centre). The order is lowered to $2h$ when the window is
//! that small (a 3-sample window interpolates a parabola). For a uniform grid
//! the interior uses sliding moments of the window (see `sliding_moments`).
//!
//! Values enter the fit relative to $x_i$, so an offset of the signal does not
//! cost precision.

use std::cell::Cell;

use crate::error::{Error, Result};
use crate::util::{Grid, grid, validate};

/// Highest polynomial order accepted.
pub const MAX_ORDER: usize = 5;

/// The smoothing window that was used (all zero in an empty analysis).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SmoothingReport {
    /// Window length in samples, `2 h + 1`.
    pub window_samples: usize,
    /// Window length in the unit of `t`, `window_samples * median step`.
    pub window_seconds: f64,
    /// Polynomial order actually used (at most `window_samples - 1`).
    pub order: usize,
}

/// A smoothed signal with its first two time derivatives.
#[derive(Debug, Clone, PartialEq)]
pub struct Smoothed {
    /// Smoothed position, one per sample.
    pub position: Vec<f64>,
    /// First derivative, per unit of `t`.
    pub velocity: Vec<f64>,
    /// Second derivative, per unit of `t` squared.
    pub acceleration: Vec<f64>,
    /// The window that was used.
    pub report: SmoothingReport,
}

/// Smooths `x` sampled at `t` with a window of about `window_seconds` (rounded
/// to an odd number of median steps, at least 3) and polynomial order `order`
/// (`2 ..= 5`), returning position, velocity and acceleration.
///
/// Use this to smooth further coordinates of a demonstration with the window
/// chosen for its reference coordinate (see `Analysis::smoothing`).
///
/// # Errors
/// Input validation errors (length mismatch, fewer than 3 samples, non-finite
/// values, non-increasing `t`), or [`Error::InvalidParameter`] for a
/// non-positive window or an order outside `2 ..= 5`.
pub fn smooth_with_derivatives(
    t: &[f64],
    x: &[f64],
    window_seconds: f64,
    order: usize,
) -> Result<Smoothed> {
    validate(t, x, 3)?;
    if !(window_seconds.is_finite() && window_seconds > 0.0) {
        return Err(Error::InvalidParameter {
            name: "window_seconds",
            value: window_seconds,
            expected: "a positive finite window length",
        });
    }
    if !(2..=MAX_ORDER).contains(&order) {
        return Err(Error::InvalidParameter {
            name: "order",
            value: order as f64,
            expected: "an order from 2 to 5",
        });
    }
    Ok(smooth_validated(t, x, grid(t), window_seconds, order))
}

/// [`smooth_with_derivatives`] without the checks, `grid` that of `t`.
pub(crate) fn smooth_validated(
    t: &[f64],
    x: &[f64],
    grid: Grid,
    window_seconds: f64,
    order: usize,
) -> Smoothed {
    let mut out = Smoothed {
        position: Vec::new(),
        velocity: Vec::new(),
        acceleration: Vec::new(),
        report: SmoothingReport::default(),
    };
    out.report = smooth_validated_into(
        t,
        x,
        grid,
        window_seconds,
        order,
        [&mut out.position, &mut out.velocity, &mut out.acceleration],
    );
    out
}

/// [`smooth_validated`] into the vectors `[position, velocity,
/// acceleration]` (each emptied first, its capacity kept); returns the
/// window used.
pub(crate) fn smooth_validated_into(
    t: &[f64],
    x: &[f64],
    grid: Grid,
    window_seconds: f64,
    order: usize,
    [position, velocity, acceleration]: [&mut Vec<f64>; 3],
) -> SmoothingReport {
    let dt = grid.dt;
    let n = t.len();
    let max_half = (n - 1) / 2;
    let half =
        (((window_seconds / dt - 1.0) / 2.0).round().max(1.0) as usize).clamp(1, max_half.max(1));
    let order = order.min(2 * half);
    let report = SmoothingReport {
        window_samples: 2 * half + 1,
        window_seconds: (2 * half + 1) as f64 * dt,
        order,
    };
    // Filled in sample order, each value written once, in the given
    // vectors (lent to the fill and handed back).
    let mut out = Smoothed {
        position: std::mem::take(position),
        velocity: std::mem::take(velocity),
        acceleration: std::mem::take(acceleration),
        report,
    };
    // Room for the last group of side-by-side blocks, written in full
    // before it is cut to its samples.
    for v in [&mut out.position, &mut out.velocity, &mut out.acceleration] {
        v.clear();
        v.reserve(n + LANES * BLOCK);
    }
    let ht = (half as f64 + 0.5) * dt;
    if n > 2 * half && grid.uniform {
        smooth_uniform(t, x, half, order, ht, &mut out);
    } else {
        for i in 0..n {
            let (lo, hi) = window_at(t, i, ht, order);
            let c = fit(t, x, lo, hi, i, ht, order);
            store(&mut out, x[i], c, ht);
        }
    }
    (*position, *velocity, *acceleration) = (out.position, out.velocity, out.acceleration);
    report
}

/// Appends the next sample's position, velocity and acceleration.
#[inline(always)]
fn store(out: &mut Smoothed, xi: f64, c: [f64; 3], ht: f64) {
    let (p, v, a) = stored(xi, c, ht);
    out.position.push(p);
    out.velocity.push(v);
    out.acceleration.push(a);
}

/// Position, velocity and acceleration from the fit's `c_0, c_1, c_2`
/// relative to `xi`.
#[inline(always)]
fn stored(xi: f64, c: [f64; 3], ht: f64) -> (f64, f64, f64) {
    (xi + c[0], c[1] / ht, 2.0 * c[2] / (ht * ht))
}

/// Interior by sliding moments, the `half` samples at each end by direct fits.
fn smooth_uniform(t: &[f64], x: &[f64], half: usize, order: usize, ht: f64, out: &mut Smoothed) {
    let n = t.len();
    let w = MomentWeights::of_window(half, order);
    // In sample order: the start, the interior, the end.
    fit_end(t, x, 0..half, half, ht, order, out);
    // The lanes' buffers kept per thread from call to call (every entry
    // read is written first in the same call), so not zeroed per call.
    thread_local! {
        static BUFFERS: Cell<Option<Box<LaneBuffers>>> = const { Cell::new(None) };
    }
    let mut bufs = BUFFERS.take().unwrap_or_default();
    // The moments' updates are short independent lanes (one per power).
    cyclic_simd::vectorized(
        #[inline(always)]
        || match order {
            2 => sliding_moments::<2>(x, &w, ht, &mut bufs, out),
            3 => sliding_moments::<3>(x, &w, ht, &mut bufs, out),
            4 => sliding_moments::<4>(x, &w, ht, &mut bufs, out),
            _ => sliding_moments::<MAX_ORDER>(x, &w, ht, &mut bufs, out),
        },
    );
    BUFFERS.set(Some(bufs));
    fit_end(t, x, n - half..n, n - 1 - half, ht, order, out);
}

/// The weights of [`sliding_moments`] for a window of `2 half + 1` samples
/// and a fit of order `order`: $g_{mk}$ and $\sum_k g_{mk} Z_k$.
#[derive(Debug, Clone, Copy)]
struct MomentWeights {
    half: usize,
    order: usize,
    g: [[f64; MAX_ORDER + 1]; 3],
    gz: [f64; 3],
}

impl MomentWeights {
    /// The weights of the window, those of this thread's previous call
    /// when it had the same window and order (the coordinates of one
    /// recording usually do).
    fn of_window(half: usize, order: usize) -> Self {
        thread_local! {
            static LAST: Cell<Option<MomentWeights>> = const { Cell::new(None) };
        }
        if let Some(w) = LAST.get().filter(|w| (w.half, w.order) == (half, order)) {
            return w;
        }
        let w = Self::new(half, order);
        LAST.set(Some(w));
        w
    }

    fn new(half: usize, order: usize) -> Self {
        // Normal equations on the ideal offsets u_j = j dt / ht = j / (h + 1/2).
        let scale = 1.0 / (half as f64 + 0.5);
        let offsets: Vec<f64> = (0..2 * half + 1)
            .map(|j| (j as f64 - half as f64) * scale)
            .collect();
        let inv = normal_inverse(&offsets, order);
        // c_m = sum_k inv[m][k] scale^k sum_j j^k (x_{i+j} - x_i), m = 0, 1, 2.
        // The offsets are symmetric, so c_0 and c_2 take only the even moments
        // and c_1 only the odd ones: the other entries are zero (up to rounding
        // in the inverse, dropped).
        let mut g = [[0.0; MAX_ORDER + 1]; 3];
        for (m, (row, inv_row)) in g.iter_mut().zip(&inv).enumerate() {
            let mut p = 1.0;
            for (k, (gk, ik)) in row.iter_mut().zip(inv_row).enumerate().take(order + 1) {
                if (m + k) % 2 == 0 {
                    *gk = ik * p;
                }
                p *= scale;
            }
        }
        // `Z_k = sum_j j^k`, `k <= order`.
        let h = half as f64;
        let mut z = [0.0; MAX_ORDER + 1];
        for j in 0..2 * half + 1 {
            let u = j as f64 - h;
            let mut p = 1.0;
            for zk in z.iter_mut().take(order + 1) {
                *zk += p;
                p *= u;
            }
        }
        let gz = g.map(|gm| gm.iter().zip(&z).take(order + 1).map(|(a, b)| a * b).sum());
        Self { half, order, g, gz }
    }
}

/// The samples `ends` at one end of a uniform grid, whose windows are all
/// the same `2 h + 1` samples (slid inwards): one fit centred on the
/// window's middle sample `centre`, evaluated with its derivatives at each
/// sample, $p(u) = x_c + \sum_k c_k u^k$ with $u = (t_i - t_c) / h_t$.
fn fit_end(
    t: &[f64],
    x: &[f64],
    ends: std::ops::Range<usize>,
    centre: usize,
    ht: f64,
    order: usize,
    out: &mut Smoothed,
) {
    let Some(first) = ends.clone().next() else {
        return;
    };
    let c = fit_all(t, x, window_at(t, first, ht, order), centre, ht, order);
    for i in ends {
        let u = (t[i] - t[centre]) / ht;
        // Horner for the value and the first two derivatives in u.
        let (mut p0, mut p1, mut p2) = (c[order], 0.0, 0.0);
        for &ck in c[..order].iter().rev() {
            p2 = p2 * u + p1;
            p1 = p1 * u + p0;
            p0 = p0 * u + ck;
        }
        // `p2` is half the second derivative, as `c_2` is.
        store(out, x[centre], [p0, p1, p2], ht);
    }
}

/// Samples per block of [`sliding_moments`]: the moments are summed afresh
/// at the start of every block, so rounding in their updates cannot build up
/// over a long signal.
const BLOCK: usize = 64;

/// Interior samples `half .. n - half` of a uniform grid. With the block's
/// reference $r = x_b$ (its first sample) the moments
/// $$S_k(i) = \sum_{j=-h}^{h} j^k (x_{i+j} - r), \quad k \le q,$$
/// give $\sum_j j^k (x_{i+j} - x_i) = S_k(i) - (x_i - r) Z_k$ with
/// $Z_k = \sum_j j^k$, and the fit's coefficients
/// $c_m = \sum_k g_{mk} \left(S_k(i) - (x_i - r) Z_k\right)$. From one
/// centre to the next the window drops $x_{i-h}$, takes $x_{i+h+1}$ and its
/// offsets shift by one:
/// $$S_k(i+1) = \sum_{l \le k} \binom{k}{l} (-1)^{k-l} S_l(i) +
///   h^k (x_{i+h+1} - r) - (-h-1)^k (x_{i-h} - r),$$
/// the binomial sum by Pascal's rule (repeated differences), so $O(q^2)$
/// operations per sample whatever the window length. Values enter
/// relative to the block's reference, so an offset of the signal does not
/// cost precision.
#[inline(always)]
fn sliding_moments<const Q: usize>(
    x: &[f64],
    w: &MomentWeights,
    ht: f64,
    buffers: &mut LaneBuffers,
    out: &mut Smoothed,
) {
    let n = x.len();
    let half = w.half;
    let h = half as f64;
    // Powers of the dropped and of the taken offset.
    let (mut p_out, mut p_in) = ([1.0; MAX_ORDER + 1], [1.0; MAX_ORDER + 1]);
    for k in 1..Q + 1 {
        p_out[k] = p_out[k - 1] * (-h - 1.0);
        p_in[k] = p_in[k - 1] * h;
    }
    let sm = Sliding::<Q> {
        g: &w.g,
        gz: w.gz,
        p_in,
        p_out,
        half,
        ht,
    };
    let end = n - half;
    let mut from = half;
    while from < end {
        let count = (end - from).min(LANES * BLOCK);
        let len = out.position.len();
        if count > BLOCK {
            // Up to four blocks side by side, one per lane, each lane's
            // entries written in full (those past the samples cut off).
            sm.blocks(x, from, count, buffers, grow(out, LANES * BLOCK));
            for v in [&mut out.position, &mut out.velocity, &mut out.acceleration] {
                v.truncate(len + count);
            }
        } else {
            sm.block(x, from, from + count, grow(out, count));
        }
        from += count;
    }
}

/// The outputs each grown by `m` zeros, those new entries to be written.
#[inline(always)]
fn grow(out: &mut Smoothed, m: usize) -> [&mut [f64]; 3] {
    [&mut out.position, &mut out.velocity, &mut out.acceleration].map(|v| {
        let len = v.len();
        v.resize(len + m, 0.0);
        &mut v[len..]
    })
}

/// The fixed quantities of [`sliding_moments`].
struct Sliding<'a, const Q: usize> {
    g: &'a [[f64; MAX_ORDER + 1]; 3],
    gz: [f64; 3],
    p_in: [f64; MAX_ORDER + 1],
    p_out: [f64; MAX_ORDER + 1],
    half: usize,
    ht: f64,
}

impl<const Q: usize> Sliding<'_, Q> {
    /// The moments of the window centred on `from`, relative to `r = x[from]`.
    #[inline(always)]
    fn start(&self, x: &[f64], from: usize) -> [f64; MAX_ORDER + 1] {
        let (half, r) = (self.half, x[from]);
        // Pairs `j, -j`: their sum enters the even moments, their
        // difference the odd ones.
        let mut s = [0.0; MAX_ORDER + 1];
        s[0] = x[from] - r;
        let above = &x[from + 1..=from + half];
        let below = x[from - half..from].iter().rev();
        for (j, (xa, xb)) in above.iter().zip(below).enumerate() {
            let u = (j + 1) as f64;
            let (ya, yb) = (xa - r, xb - r);
            let (sum, diff) = (ya + yb, ya - yb);
            let mut p = 1.0;
            for (k, sk) in s.iter_mut().enumerate().take(Q + 1) {
                *sk += p * if k % 2 == 0 { sum } else { diff };
                p *= u;
            }
        }
        s
    }

    /// The moments moved from centre `i` to `i + 1`: Taylor shift by one
    /// (Pascal's rule, subtractions only), `y_out = x_{i-h} - r` dropped and
    /// `y_in = x_{i+h+1} - r` taken.
    #[inline(always)]
    fn shift(&self, s: &mut [f64; MAX_ORDER + 1], y_out: f64, y_in: f64) {
        for l in 0..Q {
            for k in (l + 1..Q + 1).rev() {
                s[k] -= s[k - 1];
            }
        }
        let powers = self.p_in.iter().zip(&self.p_out);
        for (sk, (pi, po)) in s.iter_mut().zip(powers).take(Q + 1) {
            *sk += pi * y_in - po * y_out;
        }
    }

    /// The samples `from .. to` (one block, at most [`BLOCK`]): position,
    /// velocity and acceleration into the leading entries of `outputs`.
    #[inline(always)]
    fn block(&self, x: &[f64], from: usize, to: usize, outputs: [&mut [f64]; 3]) {
        let half = self.half;
        let r = x[from];
        let mut s = self.start(x, from);
        let m = to - from;
        let mid = &x[from..to];
        // Dropped and taken samples of the steps `i -> i + 1`, `i < to - 1`.
        let dropped = &x[from - half..to - half - 1];
        let taken = &x[from + half + 1..to + half];
        let [pos, vel, acc] = outputs;
        let mut slots = pos.iter_mut().zip(vel.iter_mut()).zip(acc.iter_mut());
        for ((&xi, &xo), &xn) in mid.iter().zip(dropped).zip(taken) {
            if let Some(((p, v), a)) = slots.next() {
                let c = coefficients::<Q>(self.g, &self.gz, &s, xi - r);
                (*p, *v, *a) = stored(xi, c, self.ht);
            }
            self.shift(&mut s, xo - r, xn - r);
        }
        if let (Some(&xi), Some(((p, v), a))) = (mid.get(m - 1), slots.next()) {
            let c = coefficients::<Q>(self.g, &self.gz, &s, xi - r);
            (*p, *v, *a) = stored(xi, c, self.ht);
        }
    }
}

impl<const Q: usize> Sliding<'_, Q> {
    /// [`Sliding::start`] for the lanes' blocks from their `rows` (as
    /// [`Sliding::blocks`] lays them out): each lane's sums in its lone
    /// block's order.
    #[inline(always)]
    fn starts(&self, rows: &[[f64; LANES]]) -> [[f64; LANES]; MAX_ORDER + 1] {
        let half = self.half;
        let mut s = [[0.0; LANES]; MAX_ORDER + 1];
        s[0] = rows[half];
        let (below, above) = (&rows[..half], &rows[half + 1..=2 * half]);
        // `u = j + 1`, counted in floating point (exact).
        let mut u = 0.0;
        for (j, &ya) in above.iter().enumerate() {
            let yb = below[half - 1 - j];
            u += 1.0;
            let (sum, diff) = (add4(ya, yb), sub4(ya, yb));
            let mut p = 1.0;
            for (k, sk) in s.iter_mut().enumerate().take(Q + 1) {
                *sk = add4(*sk, scale4(p, if k % 2 == 0 { sum } else { diff }));
                p *= u;
            }
        }
        s
    }

    /// The `count` samples from `from` on (`BLOCK < count <= LANES
    /// BLOCK`) as up to [`LANES`] blocks side by side, block `l` starting at
    /// `from + l BLOCK`: each lane takes the operations of
    /// [`Sliding::block`] in the same order (so the same bits), the lanes
    /// together in one vector. Writes all `LANES BLOCK` entries of each of
    /// `outputs` (position, velocity, acceleration in sample order), those
    /// past `count` meaningless.
    #[inline(always)]
    fn blocks(
        &self,
        x: &[f64],
        from: usize,
        count: usize,
        buffers: &mut LaneBuffers,
        outputs: [&mut [f64]; 3],
    ) {
        let half = self.half;
        let [Some(pos), Some(vel), Some(acc)] =
            outputs.map(|o| o.first_chunk_mut::<{ LANES * BLOCK }>())
        else {
            return;
        };
        let LaneBuffers { rows, steps } = buffers;
        let rows = lane_rows(x, from, count, half, rows);
        let mut s = self.starts(rows);
        // A block's last sample takes no step, so the window never reads
        // past its last centre plus `half`.
        let centres = &rows[half..half + BLOCK];
        let dropped = &rows[..BLOCK - 1];
        let taken = &rows[2 * half + 1..2 * half + BLOCK];
        let g: [[[f64; LANES]; MAX_ORDER + 1]; 3] = self.g.map(|gm| gm.map(|v| [v; LANES]));
        let gz = self.gz.map(|v| [v; LANES]);
        let (p_in, p_out) = (
            self.p_in.map(|v| [v; LANES]),
            self.p_out.map(|v| [v; LANES]),
        );
        let ht = self.ht;
        for (i, &yi) in centres.iter().enumerate() {
            // `coefficients`, lane by lane.
            let mut c = [[0.0; LANES]; 3];
            for (m, cm) in c.iter_mut().enumerate() {
                let mut acc = [0.0; LANES];
                let mut k = m % 2;
                while k < Q + 1 {
                    acc = add4(acc, mul4(g[m][k], s[k]));
                    k += 2;
                }
                *cm = sub4(acc, mul4(gz[m], yi));
            }
            // `stored` but for the centre, added after the loop.
            steps[i] = [c[0], div4(c[1], ht), div4(scale4(2.0, c[2]), ht * ht)];
            let (Some(&y_out), Some(&y_in)) = (dropped.get(i), taken.get(i)) else {
                break;
            };
            // `shift`, lane by lane.
            for l in 0..Q {
                for k in (l + 1..Q + 1).rev() {
                    s[k] = sub4(s[k], s[k - 1]);
                }
            }
            for (sk, (&pi, &po)) in s.iter_mut().zip(p_in.iter().zip(&p_out)).take(Q + 1) {
                *sk = add4(*sk, sub4(mul4(pi, y_in), mul4(po, y_out)));
            }
        }
        transpose_steps(steps, [pos, vel, acc]);
        // `x_i + c_0` (addition commutes bit for bit).
        for (p, &xi) in pos.iter_mut().zip(&x[from..from + count]) {
            *p += xi;
        }
    }
}

/// [`Sliding::blocks`]' buffers kept from group to group (written before
/// they are read): the lanes' rows and their outputs by step.
struct LaneBuffers {
    /// The lanes' windows, see [`lane_rows`].
    rows: Vec<[f64; LANES]>,
    /// Per step the lanes' `c_0`, velocity and acceleration.
    steps: [[[f64; LANES]; 3]; BLOCK],
}

impl Default for LaneBuffers {
    /// No rows, all zeros.
    fn default() -> Self {
        Self {
            rows: Vec::new(),
            steps: [[[0.0; LANES]; 3]; BLOCK],
        }
    }
}

/// The `steps`' values in sample order: output `m`'s entry `l BLOCK + i`
/// is lane `l`'s value `m` at step `i`, moved four steps at a time.
#[inline(always)]
fn transpose_steps(steps: &[[[f64; LANES]; 3]; BLOCK], outputs: [&mut [f64; LANES * BLOCK]; 3]) {
    for (m, out) in outputs.into_iter().enumerate() {
        for q in 0..BLOCK / LANES {
            let i = q * LANES;
            for l in 0..LANES {
                for k in 0..LANES {
                    out[l * BLOCK + i + k] = steps[i + k][m][l];
                }
            }
        }
    }
}

/// The lanes' rows for [`Sliding::blocks`] in the leading `BLOCK + 2 half`
/// entries of `rows`: row `j` holds $x_{f_l - h + j} - r_l$ in lane `l`,
/// the block's first sample $f_l = $ `from + l BLOCK` and reference $r_l =
/// x_{f_l}$, for the lanes with samples among the `count`; zero past the
/// end of `x` and in lanes without samples.
#[inline(always)]
fn lane_rows<'a>(
    x: &[f64],
    from: usize,
    count: usize,
    half: usize,
    rows: &'a mut Vec<[f64; LANES]>,
) -> &'a [[f64; LANES]] {
    let m = BLOCK + 2 * half;
    let rows = crate::util::stale_prefix(rows, m, [0.0; LANES]);
    for l in 0..LANES {
        let f = from + l * BLOCK;
        let window = if l * BLOCK < count {
            &x[f - half..(f - half + m).min(x.len())]
        } else {
            &[]
        };
        let r = window.get(half).copied().unwrap_or(0.0);
        for (row, &xj) in rows.iter_mut().zip(window) {
            row[l] = xj - r;
        }
        for row in &mut rows[window.len()..] {
            row[l] = 0.0;
        }
    }
    rows
}

/// Lane by lane `a + b`.
#[inline(always)]
fn add4(a: [f64; LANES], b: [f64; LANES]) -> [f64; LANES] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2], a[3] + b[3]]
}

/// Lane by lane `a - b`.
#[inline(always)]
fn sub4(a: [f64; LANES], b: [f64; LANES]) -> [f64; LANES] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2], a[3] - b[3]]
}

/// Lane by lane `c b`.
#[inline(always)]
fn scale4(c: f64, b: [f64; LANES]) -> [f64; LANES] {
    [c * b[0], c * b[1], c * b[2], c * b[3]]
}

/// Lane by lane `a / c`.
#[inline(always)]
fn div4(a: [f64; LANES], c: f64) -> [f64; LANES] {
    [a[0] / c, a[1] / c, a[2] / c, a[3] / c]
}

/// Lane by lane `a b`.
#[inline(always)]
fn mul4(a: [f64; LANES], b: [f64; LANES]) -> [f64; LANES] {
    [a[0] * b[0], a[1] * b[1], a[2] * b[2], a[3] * b[3]]
}

/// Blocks of [`sliding_moments`] run side by side (one per vector lane).
const LANES: usize = 4;

/// `c_m = sum_k g_mk S_k - (x_i - r) sum_k g_mk Z_k`, `m = 0, 1, 2`, for
/// [`sliding_moments`].
#[inline(always)]
fn coefficients<const Q: usize>(
    g: &[[f64; MAX_ORDER + 1]; 3],
    gz: &[f64; 3],
    s: &[f64; MAX_ORDER + 1],
    yi: f64,
) -> [f64; 3] {
    // Only the moments of `m`'s parity (the others' entries are zero).
    std::array::from_fn(|m| {
        let mut acc = 0.0;
        let mut k = m % 2;
        while k < Q + 1 {
            acc += g[m][k] * s[k];
            k += 2;
        }
        acc - yi * gz[m]
    })
}

/// Index range `lo..=hi` of the window of width `2 ht` around `t[i]`, slid
/// inwards at the ends and widened to at least `order + 1` samples.
fn window_at(t: &[f64], i: usize, ht: f64, order: usize) -> (usize, usize) {
    let n = t.len();
    let dt_edge = ht / 1e6; // guards the half-step margins against rounding
    let first = t[0] - 0.5 * (t[1] - t[0]);
    let last = t[n - 1] + 0.5 * (t[n - 1] - t[n - 2]);
    let mut a = t[i] - ht;
    let mut b = t[i] + ht;
    if a < first {
        a = first;
        b = first + 2.0 * ht;
    } else if b > last {
        b = last;
        a = last - 2.0 * ht;
    }
    let mut lo = i;
    while lo > 0 && t[lo - 1] >= a - dt_edge {
        lo -= 1;
    }
    let mut hi = i;
    while hi + 1 < n && t[hi + 1] <= b + dt_edge {
        hi += 1;
    }
    while hi - lo < order {
        let left = if lo > 0 {
            t[i] - t[lo - 1]
        } else {
            f64::INFINITY
        };
        let right = if hi + 1 < n {
            t[hi + 1] - t[i]
        } else {
            f64::INFINITY
        };
        if left <= right {
            lo -= 1;
        } else {
            hi += 1;
        }
    }
    (lo, hi)
}

/// Least-squares fit of order `order` to `x[lo..=hi] - x[i]` against
/// `u = (t - t[i]) / ht`; returns `c_0, c_1, c_2`.
fn fit(t: &[f64], x: &[f64], lo: usize, hi: usize, i: usize, ht: f64, order: usize) -> [f64; 3] {
    let sol = fit_all(t, x, (lo, hi), i, ht, order);
    [sol[0], sol[1], sol[2]]
}

/// As [`fit`], all coefficients `c_0 ..= c_order` (zero beyond).
fn fit_all(
    t: &[f64],
    x: &[f64],
    window: (usize, usize),
    i: usize,
    ht: f64,
    order: usize,
) -> [f64; MAX_ORDER + 1] {
    let (lo, hi) = window;
    let m = order + 1;
    let (moments, rhs) = match order {
        2 => moments::<2>(t, x, lo, hi, i, ht),
        3 => moments::<3>(t, x, lo, hi, i, ht),
        4 => moments::<4>(t, x, lo, hi, i, ht),
        _ => moments::<MAX_ORDER>(t, x, lo, hi, i, ht),
    };
    let mut a = [[0.0; MAX_ORDER + 1]; MAX_ORDER + 1];
    for (r, row) in a.iter_mut().enumerate().take(m) {
        for (c, v) in row.iter_mut().enumerate().take(m) {
            *v = moments[r + c];
        }
    }
    solve(a, rhs, m)
}

/// Power sums $\sum_j u_j^k$, $k \le 2q$, and right-hand sides
/// $\sum_j u_j^k (x_j - x_i)$, $k \le q$, of the fit of order `Q`, with
/// $u_j = (t_j - t_i) / h_t$ (the order fixed at compile time so the powers
/// stay in registers).
fn moments<const Q: usize>(
    t: &[f64],
    x: &[f64],
    lo: usize,
    hi: usize,
    i: usize,
    ht: f64,
) -> ([f64; 2 * MAX_ORDER + 1], [f64; MAX_ORDER + 1]) {
    let mut moments = [0.0; 2 * MAX_ORDER + 1];
    let mut rhs = [0.0; MAX_ORDER + 1];
    let (ti, xi) = (t[i], x[i]);
    for (&tj, &xj) in t[lo..=hi].iter().zip(&x[lo..=hi]) {
        let u = (tj - ti) / ht;
        let d = xj - xi;
        let mut p = 1.0;
        for (k, mk) in moments.iter_mut().enumerate().take(2 * Q + 1) {
            *mk += p;
            if k <= Q {
                rhs[k] += p * d;
            }
            p *= u;
        }
    }
    (moments, rhs)
}

/// Rows of `(V^T V)^{-1}` for the Vandermonde matrix of `offsets`.
fn normal_inverse(offsets: &[f64], order: usize) -> [[f64; MAX_ORDER + 1]; MAX_ORDER + 1] {
    let m = order + 1;
    let mut a = [[0.0; MAX_ORDER + 1]; MAX_ORDER + 1];
    for &u in offsets {
        let mut pu = [1.0; MAX_ORDER + 1];
        for k in 1..m {
            pu[k] = pu[k - 1] * u;
        }
        for r in 0..m {
            for c in 0..m {
                a[r][c] += pu[r] * pu[c];
            }
        }
    }
    let mut inv = [[0.0; MAX_ORDER + 1]; MAX_ORDER + 1];
    for col in 0..m {
        let mut e = [0.0; MAX_ORDER + 1];
        e[col] = 1.0;
        let s = solve(a, e, m);
        for (r, row) in inv.iter_mut().enumerate().take(m) {
            row[col] = s[r];
        }
    }
    inv
}

/// Gaussian elimination with partial pivoting on the leading `m x m` block.
fn solve(
    mut a: [[f64; MAX_ORDER + 1]; MAX_ORDER + 1],
    mut b: [f64; MAX_ORDER + 1],
    m: usize,
) -> [f64; MAX_ORDER + 1] {
    for col in 0..m {
        let mut piv = col;
        for r in col + 1..m {
            if a[r][col].abs() > a[piv][col].abs() {
                piv = r;
            }
        }
        a.swap(col, piv);
        b.swap(col, piv);
        let p = a[col][col];
        if p == 0.0 {
            continue;
        }
        for r in col + 1..m {
            let f = a[r][col] / p;
            if f != 0.0 {
                let pivot_row = a[col];
                for (v, pv) in a[r][col..m].iter_mut().zip(&pivot_row[col..m]) {
                    *v -= f * pv;
                }
                b[r] -= f * b[col];
            }
        }
    }
    let mut xs = [0.0; MAX_ORDER + 1];
    for r in (0..m).rev() {
        let mut s = b[r];
        for c in r + 1..m {
            s -= a[r][c] * xs[c];
        }
        xs[r] = if a[r][r] == 0.0 { 0.0 } else { s / a[r][r] };
    }
    xs
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cubic_is_reproduced_with_derivatives_on_jittered_time() {
        // Order 3 reproduces a cubic exactly, ends included.
        let t: Vec<f64> = (0..200)
            .map(|i| i as f64 * 0.01 + 0.003 * ((i * 7919) % 13) as f64 / 13.0)
            .collect();
        let f = |s: f64| 1.0 + 2.0 * s - 3.0 * s * s + 0.5 * s * s * s;
        let x: Vec<f64> = t.iter().map(|&s| f(s)).collect();
        let sm = smooth_with_derivatives(&t, &x, 0.21, 3).unwrap();
        for (i, &s) in t.iter().enumerate() {
            assert!((sm.position[i] - f(s)).abs() < 1e-9);
            assert!((sm.velocity[i] - (2.0 - 6.0 * s + 1.5 * s * s)).abs() < 1e-7);
            assert!((sm.acceleration[i] - (-6.0 + 3.0 * s)).abs() < 1e-5);
        }
    }

    #[test]
    fn uniform_fast_path_equals_general_fit() {
        let t: Vec<f64> = (0..300).map(|i| i as f64 * 0.01).collect();
        let x: Vec<f64> = t
            .iter()
            .map(|&s| (3.0 * s).sin() + 0.1 * (17.0 * s).cos())
            .collect();
        let fast = smooth_validated(&t, &x, grid(&t), 0.31, 3);
        let ht = (15.0 + 0.5) * 0.01;
        for i in 0..t.len() {
            let (lo, hi) = window_at(&t, i, ht, 3);
            assert_eq!(hi - lo, 30);
            let c = fit(&t, &x, lo, hi, i, ht, 3);
            assert!((fast.position[i] - (x[i] + c[0])).abs() < 1e-12);
            assert!((fast.velocity[i] - c[1] / ht).abs() < 1e-10);
        }
        assert_eq!(fast.report.window_samples, 31);
    }

    /// Worst deviations of the fast path from the direct fit at the samples
    /// `skip ..= n - 1 - skip`, relative to `a`, `a w` and `a w^2`.
    fn deviation_from_direct(
        t: &[f64],
        x: &[f64],
        (win, order): (f64, usize),
        skip: usize,
        (a, w): (f64, f64),
    ) -> [f64; 3] {
        let fast = smooth_validated(t, x, grid(t), win, order);
        let half = (fast.report.window_samples - 1) / 2;
        let ht = (half as f64 + 0.5) * grid(t).dt;
        let mut worst = [0.0f64; 3];
        for i in skip..t.len() - skip {
            let (lo, hi) = window_at(t, i, ht, fast.report.order);
            let c = fit(t, x, lo, hi, i, ht, fast.report.order);
            let d = [
                (fast.position[i] - (x[i] + c[0])).abs() / a,
                (fast.velocity[i] - c[1] / ht).abs() / (a * w),
                (fast.acceleration[i] - 2.0 * c[2] / (ht * ht)).abs() / (a * w * w),
            ];
            for (m, dk) in worst.iter_mut().zip(d) {
                *m = m.max(dk);
            }
        }
        worst
    }

    #[test]
    fn side_by_side_blocks_have_each_blocks_bits() {
        fn check<const Q: usize>(x: &[f64], half: usize) {
            let g: [[f64; MAX_ORDER + 1]; 3] =
                std::array::from_fn(|m| std::array::from_fn(|k| 0.3 + 0.1 * (m * 7 + k) as f64));
            let h = half as f64;
            let (mut p_out, mut p_in) = ([1.0; MAX_ORDER + 1], [1.0; MAX_ORDER + 1]);
            for k in 1..Q + 1 {
                p_out[k] = p_out[k - 1] * (-h - 1.0);
                p_in[k] = p_in[k - 1] * h;
            }
            let sm = Sliding::<Q> {
                g: &g,
                gz: [0.7, -0.2, 1.1],
                p_in,
                p_out,
                half,
                ht: 0.37,
            };
            let from = half + 5;
            let whole = LANES * BLOCK;
            let mut buffers = LaneBuffers::default();
            // Whole groups (also with the last lane's window ending on the
            // last sample, and after rows of a longer window), and the
            // last groups of a signal: lanes cut short or without samples.
            let cases = [
                (x.len(), whole),
                (from + whole + half, whole),
                (x.len(), 3 * BLOCK + 1),
                (x.len(), 2 * BLOCK - 1),
                (x.len(), BLOCK + 1),
                (from + 3 * BLOCK + half, 3 * BLOCK),
                (from + 200 + half, 200),
            ];
            for (end, count) in cases {
                let x = &x[..end];
                let mut lanes = [
                    vec![f64::NAN; whole],
                    vec![f64::NAN; whole],
                    vec![f64::NAN; whole],
                ];
                let [p, v, a] = &mut lanes;
                sm.blocks(x, from, count, &mut buffers, [p, v, a]);
                for f in (from..from + count).step_by(BLOCK) {
                    let to = (f + BLOCK).min(from + count);
                    let mut one = [vec![0.0; to - f], vec![0.0; to - f], vec![0.0; to - f]];
                    let [p, v, a] = &mut one;
                    sm.block(x, f, to, [p, v, a]);
                    for (lane, block) in lanes.iter().zip(&one) {
                        for (a, b) in lane[f - from..to - from].iter().zip(block) {
                            assert_eq!(a.to_bits(), b.to_bits(), "Q {Q} from {f} count {count}");
                        }
                    }
                }
                // A longer window first: rows kept are cut to this one's.
                let rows = &mut buffers.rows;
                rows.resize(rows.len().max(BLOCK + 2 * half + 40), [7.0; LANES]);
            }
        }
        let x: Vec<f64> = (0..700)
            .map(|i| 3.0 + (i as f64 * 0.05).sin() + 0.01 * ((i * i) % 13) as f64)
            .collect();
        check::<2>(&x, 7);
        check::<3>(&x, 20);
        check::<4>(&x, 3);
        check::<MAX_ORDER>(&x, 31);
    }

    #[test]
    fn sliding_moments_match_direct_fits_on_a_long_offset_signal() {
        // 10^5 samples, an offset of 1000 amplitudes: the moments restart
        // every block, so the rounding of their updates does not build up.
        let n = 100_000;
        let t: Vec<f64> = (0..n).map(|i| i as f64 * 0.01).collect();
        let w = 2.0 * std::f64::consts::PI / 1.3;
        let x: Vec<f64> = t
            .iter()
            .map(|&s| 1000.0 + (w * s).sin() + 0.2 * (3.0 * w * s + 0.4).cos())
            .collect();
        for order in [2, 3] {
            let d = deviation_from_direct(&t, &x, (0.77, order), 0, (1.0, w));
            assert!(d.iter().all(|&v| v < 1e-10), "order {order}: {d:?}");
        }
        // Order 5: the interior (the direct fits at the ends, off-centre up
        // to u = 2, are the less accurate ones; see the quintic test).
        let d = deviation_from_direct(&t, &x, (0.77, 5), 38, (1.0, w));
        assert!(d.iter().all(|&v| v < 1e-10), "order 5: {d:?}");
        // A longer window and a shorter signal with a negative offset.
        let x: Vec<f64> = t[..20_000]
            .iter()
            .map(|&s| -5e3 + 5.0 * (w * s).cos())
            .collect();
        let d = deviation_from_direct(&t[..20_000], &x, (2.51, 4), 0, (5.0, w));
        assert!(d.iter().all(|&v| v < 1e-10), "{d:?}");
    }

    #[test]
    fn quintic_is_reproduced_on_a_uniform_grid_ends_included() {
        let t: Vec<f64> = (0..400).map(|i| 10.0 + i as f64 * 0.01).collect();
        let f = |s: f64| {
            let u = s - 12.0;
            [
                300.0 + u - 2.0 * u.powi(2) + 0.5 * u.powi(3) + 0.25 * u.powi(4) - 0.1 * u.powi(5),
                1.0 - 4.0 * u + 1.5 * u.powi(2) + u.powi(3) - 0.5 * u.powi(4),
                -4.0 + 3.0 * u + 3.0 * u.powi(2) - 2.0 * u.powi(3),
            ]
        };
        let x: Vec<f64> = t.iter().map(|&s| f(s)[0]).collect();
        let sm = smooth_validated(&t, &x, grid(&t), 0.51, 5);
        assert_eq!(sm.report.window_samples, 51);
        for (i, &s) in t.iter().enumerate() {
            let [p, v, a] = f(s);
            assert!((sm.position[i] - p).abs() < 1e-10, "{i}");
            assert!((sm.velocity[i] - v).abs() < 1e-8, "{i}");
            assert!((sm.acceleration[i] - a).abs() < 1e-6, "{i}");
        }
    }

    #[test]
    fn tiny_window_interpolates() {
        let t: Vec<f64> = (0..11).map(|i| i as f64).collect();
        let x: Vec<f64> = t.iter().map(|&s| (s * 0.57).sin()).collect();
        let sm = smooth_with_derivatives(&t, &x, 1.0, 3).unwrap();
        assert_eq!(sm.report.window_samples, 3);
        assert_eq!(sm.report.order, 2);
        for (p, v) in sm.position.iter().zip(&x) {
            assert!((p - v).abs() < 1e-12);
        }
    }

    #[test]
    fn bad_arguments_are_errors() {
        let t = [0.0, 1.0, 2.0, 3.0];
        let x = [0.0; 4];
        assert!(smooth_with_derivatives(&t, &x, 0.0, 3).is_err());
        assert!(smooth_with_derivatives(&t, &x, 1.0, 6).is_err());
        assert!(smooth_with_derivatives(&t, &x[..3], 1.0, 3).is_err());
    }

    /// The block buffers kept from call to call carry nothing over: a
    /// signal smoothed after others (longer, shorter, other orders) on this
    /// thread has the bits it has on a fresh thread.
    #[test]
    fn reused_block_buffers_give_a_fresh_threads_bits() {
        let signal = |n: usize, f: f64| -> (Vec<f64>, Vec<f64>) {
            let t: Vec<f64> = (0..n).map(|i| i as f64 * 0.01).collect();
            let x = t.iter().map(|&s| (f * s).sin() + 0.1 * s).collect();
            (t, x)
        };
        let (t, x) = signal(777, 5.0);
        let fresh = std::thread::scope(|sc| {
            sc.spawn(|| smooth_with_derivatives(&t, &x, 0.11, 3).unwrap())
                .join()
                .unwrap()
        });
        for (n, f, order) in [(2000, 9.0, 5), (300, 2.0, 2), (1500, 3.0, 4)] {
            let (to, xo) = signal(n, f);
            smooth_with_derivatives(&to, &xo, 0.23, order).unwrap();
            let again = smooth_with_derivatives(&t, &x, 0.11, 3).unwrap();
            assert_eq!(again.position, fresh.position);
            assert_eq!(again.velocity, fresh.velocity);
            assert_eq!(again.acceleration, fresh.acceleration);
        }
    }

    /// The weights kept from the previous call are used only for the same
    /// window and order: after the same window at another order, another
    /// window at the same order and the same pair again, always the
    /// weights computed afresh.
    #[test]
    fn kept_moment_weights_are_the_windows_own() {
        let bits = |w: &MomentWeights| {
            let g: Vec<u64> = w.g.iter().flatten().map(|v| v.to_bits()).collect();
            (w.half, w.order, g, w.gz.map(f64::to_bits))
        };
        let mut distinct = std::collections::HashSet::new();
        for (half, order) in [
            (5, 3),
            (5, 3),
            (5, 5),
            (5, 3),
            (6, 3),
            (6, 2),
            (1, 2),
            (5, 3),
        ] {
            let kept = MomentWeights::of_window(half, order);
            let fresh = MomentWeights::new(half, order);
            assert_eq!(bits(&kept), bits(&fresh), "{half} {order}");
            distinct.insert(bits(&fresh).2);
        }
        assert_eq!(distinct.len(), 5);
    }
}
