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
//! the interior uses precomputed convolution coefficients.
//!
//! Values enter the fit relative to $x_i$, so an offset of the signal does not
//! cost precision.

use crate::error::{Error, Result};
use crate::util::{is_uniform, median_step, validate};

/// Highest polynomial order accepted.
pub const MAX_ORDER: usize = 5;

/// The smoothing window that was used.
#[derive(Debug, Clone, Copy, PartialEq)]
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
    Ok(smooth_validated(
        t,
        x,
        median_step(t),
        window_seconds,
        order,
    ))
}

/// [`smooth_with_derivatives`] without the checks, `dt` the median step of `t`.
pub(crate) fn smooth_validated(
    t: &[f64],
    x: &[f64],
    dt: f64,
    window_seconds: f64,
    order: usize,
) -> Smoothed {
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
    let mut out = Smoothed {
        position: vec![0.0; n],
        velocity: vec![0.0; n],
        acceleration: vec![0.0; n],
        report,
    };
    let ht = (half as f64 + 0.5) * dt;
    if n > 2 * half && is_uniform(t, dt) {
        smooth_uniform(t, x, half, order, ht, &mut out);
    } else {
        for i in 0..n {
            let (lo, hi) = window_at(t, i, ht, order);
            let c = fit(t, x, lo, hi, i, ht, order);
            store(&mut out, i, x[i], c, ht);
        }
    }
    out
}

fn store(out: &mut Smoothed, i: usize, xi: f64, c: [f64; 3], ht: f64) {
    out.position[i] = xi + c[0];
    out.velocity[i] = c[1] / ht;
    out.acceleration[i] = 2.0 * c[2] / (ht * ht);
}

/// Interior by convolution, the `half` samples at each end by direct fits.
fn smooth_uniform(t: &[f64], x: &[f64], half: usize, order: usize, ht: f64, out: &mut Smoothed) {
    let n = t.len();
    let w = 2 * half + 1;
    // Coefficients from the normal equations on the ideal offsets u_j = j dt / ht.
    let dt = ht / (half as f64 + 0.5);
    let offsets: Vec<f64> = (0..w).map(|j| (j as f64 - half as f64) * dt / ht).collect();
    let inv = normal_inverse(&offsets, order);
    // Coefficient rows for c_0, c_1, c_2 (zero beyond the order).
    let mut coef = [vec![0.0; w], vec![0.0; w], vec![0.0; w]];
    for (j, &u) in offsets.iter().enumerate() {
        for (k, row) in coef.iter_mut().enumerate().take(order.min(2) + 1) {
            let mut s = 0.0;
            let mut p = 1.0;
            for inv_km in inv[k].iter().take(order + 1) {
                s += inv_km * p;
                p *= u;
            }
            row[j] = s;
        }
    }
    convolve_centred(&coef, x, half, ht, out);
    for i in (0..half).chain(n - half..n) {
        let (lo, hi) = window_at(t, i, ht, order);
        let c = fit(t, x, lo, hi, i, ht, order);
        store(out, i, x[i], c, ht);
    }
}

/// Samples per block of the convolution: the block's slices of `x` and of
/// the three outputs stay in the first-level cache.
const BLOCK: usize = 512;

/// Interior samples `half .. n - half`: `sum_j c_kj (x_{i+j} - x_i)` for the
/// three coefficient rows, stored as position, velocity and acceleration.
/// The rows of position and acceleration are even and the velocity row odd
/// in `j`, so each pair `x_{i+j}, x_{i-j}` enters once as sum and once as
/// difference. Every output has two partial sums, over the odd and over the
/// even `j`, each in increasing `j` (a fixed order, so the result is the same
/// on every run); the loop over the samples is innermost, so consecutive
/// samples are computed side by side.
fn convolve_centred(c: &[Vec<f64>; 3], x: &[f64], half: usize, ht: f64, out: &mut Smoothed) {
    let n = x.len();
    // Taps `j` (odd) and `j + 1` (even) per pass; an odd last tap is paired
    // with itself at zero weight (adding `0 * s` changes nothing).
    let passes: Vec<Pass> = (1..=half)
        .step_by(2)
        .map(|j| {
            let jb = if j < half { j + 1 } else { j };
            let wb = if j < half { 1.0 } else { 0.0 };
            Pass {
                ja: j,
                jb,
                a: [c[0][half + j], c[1][half + j], c[2][half + j]],
                b: [
                    wb * c[0][half + jb],
                    wb * c[1][half + jb],
                    wb * c[2][half + jb],
                ],
            }
        })
        .collect();
    // Partial sums over the even `j`; the odd ones accumulate in `out`.
    let mut even = [vec![0.0; BLOCK], vec![0.0; BLOCK], vec![0.0; BLOCK]];
    let mut from = half;
    while from < n - half {
        let to = (from + BLOCK).min(n - half);
        let m = to - from;
        let pos = &mut out.position[from..to];
        let vel = &mut out.velocity[from..to];
        let acc = &mut out.acceleration[from..to];
        let [pos_e, vel_e, acc_e] = &mut even;
        let (pos_e, vel_e, acc_e) = (&mut pos_e[..m], &mut vel_e[..m], &mut acc_e[..m]);
        for buf in [&mut *pos_e, &mut *vel_e, &mut *acc_e] {
            buf.fill(0.0);
        }
        let mid = &x[from..to];
        // `SWEEP` passes per sweep over the block (each output still adds
        // its terms in increasing `j`), so the partial sums are loaded and
        // stored once per sweep.
        for group in passes.chunks(SWEEP) {
            let sums = [
                &mut *pos,
                &mut *vel,
                &mut *acc,
                &mut *pos_e,
                &mut *vel_e,
                &mut *acc_e,
            ];
            match group.len() {
                4 => sweep::<4>(group, x, from, to, sums),
                3 => sweep::<3>(group, x, from, to, sums),
                2 => sweep::<2>(group, x, from, to, sums),
                _ => sweep::<1>(group, x, from, to, sums),
            }
        }
        for (k, (i, xc)) in (from..to).zip(mid).enumerate() {
            let c = [
                out.position[i] + even[0][k],
                out.velocity[i] + even[1][k],
                out.acceleration[i] + even[2][k],
            ];
            store(out, i, *xc, c, ht);
        }
        from = to;
    }
}

/// Passes per sweep of [`convolve_centred`] over a block.
const SWEEP: usize = 4;

/// `P` passes over the block `from..to`: each of the six partial sums (odd
/// `j`: position, velocity, acceleration; then even `j`) adds its `P` terms
/// in increasing `j`, as `P` separate passes would, but is loaded and
/// stored once.
fn sweep<const P: usize>(
    passes: &[Pass],
    x: &[f64],
    from: usize,
    to: usize,
    sums: [&mut [f64]; 6],
) {
    let m = to - from;
    let mid = &x[from..to];
    let up_a: [&[f64]; P] = std::array::from_fn(|q| &x[from + passes[q].ja..][..m]);
    let down_a: [&[f64]; P] = std::array::from_fn(|q| &x[from - passes[q].ja..][..m]);
    let up_b: [&[f64]; P] = std::array::from_fn(|q| &x[from + passes[q].jb..][..m]);
    let down_b: [&[f64]; P] = std::array::from_fn(|q| &x[from - passes[q].jb..][..m]);
    let [p_o, v_o, a_o, p_e, v_e, a_e] = sums;
    let (p_o, v_o, a_o) = (&mut p_o[..m], &mut v_o[..m], &mut a_o[..m]);
    let (p_e, v_e, a_e) = (&mut p_e[..m], &mut v_e[..m], &mut a_e[..m]);
    for i in 0..m {
        let xc = mid[i];
        let (mut po, mut vo, mut ao) = (p_o[i], v_o[i], a_o[i]);
        let (mut pe, mut ve, mut ae) = (p_e[i], v_e[i], a_e[i]);
        for q in 0..P {
            let (a, b) = (passes[q].a, passes[q].b);
            let (ua, da, ub, db) = (up_a[q][i], down_a[q][i], up_b[q][i], down_b[q][i]);
            let sa = ua - xc + (da - xc);
            let sb = ub - xc + (db - xc);
            po += a[0] * sa;
            vo += a[1] * (ua - da);
            ao += a[2] * sa;
            pe += b[0] * sb;
            ve += b[1] * (ub - db);
            ae += b[2] * sb;
        }
        (p_o[i], v_o[i], a_o[i]) = (po, vo, ao);
        (p_e[i], v_e[i], a_e[i]) = (pe, ve, ae);
    }
}

/// One pass of [`convolve_centred`]: the odd tap `ja`, the even tap `jb`
/// and their coefficients for position, velocity and acceleration.
struct Pass {
    ja: usize,
    jb: usize,
    a: [f64; 3],
    b: [f64; 3],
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
    let sol = solve(a, rhs, m);
    [
        sol[0],
        sol.get(1).copied().unwrap_or(0.0),
        if order >= 2 { sol[2] } else { 0.0 },
    ]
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
        let fast = smooth_validated(&t, &x, median_step(&t), 0.31, 3);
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
}
