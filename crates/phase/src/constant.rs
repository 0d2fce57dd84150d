//! Constant-frequency phase from a Fourier estimate (the paper's eq. 3 baseline).

use std::f64::consts::TAU;

use crate::{
    Error, Result,
    input::{check_finite, check_len, check_times},
};

/// A constant-frequency phase `phi(t) = w t + phi_0`.
#[derive(Debug, Clone, PartialEq)]
pub struct ConstantPhase {
    /// Angular frequency `w` (rad/s).
    pub omega: f64,
    /// Offset `phi_0` (rad, in `(-pi, pi]`), peaks at `phi = 0 mod 2 pi`.
    pub phi0: f64,
    /// `w t_j + phi_0` at every sample.
    pub phase: Vec<f64>,
}

/// Fewest samples the estimate accepts.
const MIN_SAMPLES: usize = 8;

/// `P(f_k)` on the grid `f_k = f_min + k df`, `k < count`, by per-sample
/// phasor recurrences (no trigonometry in the inner loop). Four samples are
/// rotated side by side for instruction-level parallelism; each sum still
/// adds the samples one at a time in order.
fn power_grid(t: &[f64], y: &[f64], f_min: f64, df: f64, count: usize) -> Vec<f64> {
    const LANES: usize = 4;
    let mut re = vec![0.0; count];
    let mut im = vec![0.0; count];
    // Start phasor and per-step rotation of sample j.
    let phasors = |j: usize| {
        let tau = t[j] - t[0];
        let (s0, c0) = (-TAU * f_min * tau).sin_cos();
        let (sr, cr) = (-TAU * df * tau).sin_cos();
        ([c0, s0], [cr, sr])
    };
    let n = t.len();
    let mut j = 0;
    while j < n {
        let lanes = LANES.min(n - j);
        let mut z = [[0.0; 2]; LANES];
        let mut rot = [[1.0, 0.0]; LANES];
        let mut w = [0.0; LANES];
        for l in 0..lanes {
            (z[l], rot[l]) = phasors(j + l);
            w[l] = y[j + l];
        }
        for (r, i) in re.iter_mut().zip(im.iter_mut()) {
            for l in 0..lanes {
                *r += w[l] * z[l][0];
                *i += w[l] * z[l][1];
            }
            for (zl, rl) in z.iter_mut().zip(&rot) {
                *zl = [zl[0] * rl[0] - zl[1] * rl[1], zl[0] * rl[1] + zl[1] * rl[0]];
            }
        }
        j += lanes;
    }
    re.iter().zip(&im).map(|(r, i)| r * r + i * i).collect()
}

/// Golden-section search for the maximum of `p` on `[a, b]`.
fn golden_max(mut a: f64, mut b: f64, p: impl Fn(f64) -> f64) -> f64 {
    let g = (5f64.sqrt() - 1.0) / 2.0;
    let mut c = b - g * (b - a);
    let mut d = a + g * (b - a);
    let (mut pc, mut pd) = (p(c), p(d));
    for _ in 0..80 {
        if b - a <= 1e-13 * b.abs() {
            break;
        }
        if pc >= pd {
            b = d;
            d = c;
            pd = pc;
            c = b - g * (b - a);
            pc = p(c);
        } else {
            a = c;
            c = d;
            pc = pd;
            d = a + g * (b - a);
            pd = p(d);
        }
    }
    0.5 * (a + b)
}

/// Constant-frequency phase of one demonstration, `phi(t) = w t + phi_0`.
///
/// 1. Detrend: `y_j = x_j - b_j` minus its least-squares line in `t`.
/// 2. Frequency: the largest value of the non-uniform DFT periodogram
///    `P(f) = |sum_j y_j exp(-i 2 pi f t_j)|^2` on a grid from one cycle per
///    recording (`1 / D`, `D` the duration) to the Nyquist frequency of the
///    mean sampling step, spaced `1 / (oversampling D)`, refined by a
///    golden-section search within one grid step either side on the
///    least-squares (Lomb-Scargle) periodogram, the energy of the best fit
///    of a line plus `a cos(w t) + c sin(w t)` to `x - b`, whose maximum is unbiased for a sinusoid
///    even over a non-integer number of cycles. Irregular sampling needs no
///    resampling.
/// 3. Offset: the same least-squares fit at the final `w`,
///    `a cos(w t) + c sin(w t) = R cos(w t - delta)`, `delta = atan2(c, a)`, so
///    `phi_0 = -delta` puts the peaks at `0 mod 2 pi`.
///
/// Cost `O(n^2 oversampling / 2)` for the grid. Errors: length, finiteness
/// and time-order errors, [`Error::TooFewSamples`] below 8 samples,
/// [`Error::InvalidConfig`] for `oversampling` outside `[1, 64]`,
/// [`Error::NoSpectralPeak`] for a signal without oscillation.
pub fn constant_frequency_phase(
    t: &[f64],
    x: &[f64],
    midline: &[f64],
    oversampling: usize,
) -> Result<ConstantPhase> {
    let n = t.len();
    if n < MIN_SAMPLES {
        return Err(Error::TooFewSamples {
            found: n,
            required: MIN_SAMPLES,
        });
    }
    if !(1..=64).contains(&oversampling) {
        return Err(Error::InvalidConfig {
            field: "spectral_oversampling",
            value: oversampling as f64,
            reason: "must lie in [1, 64]",
        });
    }
    check_times("t", t)?;
    check_len("x", n, x)?;
    check_len("midline", n, midline)?;
    check_finite("x", x)?;
    check_finite("midline", midline)?;
    let raw: Vec<f64> = x.iter().zip(midline).map(|(x, b)| x - b).collect();
    let y = detrend(t, &raw);
    let duration = t[n - 1] - t[0];
    let f_min = 1.0 / duration;
    let f_max = 0.5 * (n - 1) as f64 / duration;
    let df = f_min / oversampling as f64;
    let count = ((f_max - f_min) / df).floor() as usize + 1;
    let grid = power_grid(t, &y, f_min, df, count);
    let no_peak = Error::NoSpectralPeak {
        min_frequency: f_min,
        max_frequency: f_max,
    };
    let (k, &p_max) = grid
        .iter()
        .enumerate()
        .fold(None, |best: Option<(usize, &f64)>, (k, p)| match best {
            Some((_, bp)) if bp >= p => best,
            _ => Some((k, p)),
        })
        .ok_or_else(|| no_peak.clone())?;
    let energy: f64 = y.iter().map(|v| v * v).sum();
    // Inputs are finite, so both are non-negative numbers here.
    if p_max <= 0.0 || energy <= 0.0 {
        return Err(no_peak);
    }
    let fk = f_min + k as f64 * df;
    let lo = (fk - df).max(0.5 * f_min);
    let f = golden_max(lo, fk + df, |f| {
        sinusoid_fit(t, &raw, TAU * f).map_or(f64::NEG_INFINITY, |fit| fit.2)
    });
    let omega = TAU * f;
    let (a, c, _) = sinusoid_fit(t, &raw, omega).ok_or_else(|| no_peak.clone())?;
    if a == 0.0 && c == 0.0 {
        return Err(no_peak);
    }
    // Fitted about t_0: y ~ R cos(w (t - t_0) - delta), delta = atan2(c, a).
    let phi0 = super::protophase::wrap(-(c.atan2(a)) - omega * t[0]);
    let phase = t.iter().map(|ti| omega * ti + phi0).collect();
    Ok(ConstantPhase { omega, phi0, phase })
}

/// `d` minus its least-squares line in `t`.
fn detrend(t: &[f64], d: &[f64]) -> Vec<f64> {
    let n = t.len() as f64;
    let t_mean = t.iter().sum::<f64>() / n;
    let d_mean = d.iter().sum::<f64>() / n;
    let (mut stt, mut sty) = (0.0, 0.0);
    for (ti, di) in t.iter().zip(d) {
        stt += (ti - t_mean) * (ti - t_mean);
        sty += (ti - t_mean) * (di - d_mean);
    }
    let slope = if stt > 0.0 { sty / stt } else { 0.0 };
    t.iter()
        .zip(d)
        .map(|(ti, di)| di - d_mean - slope * (ti - t_mean))
        .collect()
}

/// Least-squares fit `d ~ p + q (t - t_0) + a cos(w (t - t_0)) + c sin(w (t - t_0))`
/// at angular frequency `omega` (line and sinusoid jointly, so a line does
/// not bias the sinusoid over a non-integer number of cycles): returns
/// `(a, c, explained)`, `explained = beta . X^T d` the energy of the fit (the
/// least-squares periodogram, up to the frequency-independent line part).
/// `None` when the normal equations are singular.
fn sinusoid_fit(t: &[f64], d: &[f64], omega: f64) -> Option<(f64, f64, f64)> {
    let mut g = [[0.0; 4]; 4];
    let mut r = [0.0; 4];
    for (ti, di) in t.iter().zip(d) {
        let tau = ti - t[0];
        let (s, c) = (omega * tau).sin_cos();
        let x = [1.0, tau, c, s];
        for i in 0..4 {
            for k in 0..4 {
                g[i][k] += x[i] * x[k];
            }
            r[i] += x[i] * di;
        }
    }
    let beta = solve4(g, r)?;
    let explained = (0..4).map(|i| beta[i] * r[i]).sum();
    Some((beta[2], beta[3], explained))
}

/// Gaussian elimination with partial pivoting on a 4x4 system; `None` if a
/// pivot is negligible relative to the matrix's diagonal.
fn solve4(mut g: [[f64; 4]; 4], mut r: [f64; 4]) -> Option<[f64; 4]> {
    let scale = (0..4).map(|i| g[i][i].abs()).fold(0.0, f64::max);
    for col in 0..4 {
        let piv = (col..4).fold(col, |best, i| {
            if g[i][col].abs() > g[best][col].abs() {
                i
            } else {
                best
            }
        });
        let usable = g[piv][col].abs() > 1e-13 * scale;
        if !usable {
            return None;
        }
        g.swap(col, piv);
        r.swap(col, piv);
        let (head, tail) = g.split_at_mut(col + 1);
        let pivot = head[col];
        let (r_head, r_tail) = r.split_at_mut(col + 1);
        for (row, ri) in tail.iter_mut().zip(r_tail.iter_mut()) {
            let f = row[col] / pivot[col];
            for (a, p) in row[col..].iter_mut().zip(&pivot[col..]) {
                *a -= f * p;
            }
            *ri -= f * r_head[col];
        }
    }
    let mut beta = [0.0; 4];
    for i in (0..4).rev() {
        let tail: f64 = (i + 1..4).map(|k| g[i][k] * beta[k]).sum();
        beta[i] = (r[i] - tail) / g[i][i];
    }
    Some(beta)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_frequency_and_offset_of_a_cosine_on_irregular_samples() {
        let (w, p) = (TAU / 1.7, 0.9);
        // Jittered sample times, deterministic.
        let t: Vec<f64> = (0..1500)
            .map(|j| j as f64 * 0.01 + 0.003 * ((j * 7919 % 13) as f64 / 13.0))
            .collect();
        let x: Vec<f64> = t
            .iter()
            .map(|ti| 2.0 + 0.3 * (w * ti + p).cos() + 0.01 * ti)
            .collect();
        let b = vec![2.0; t.len()];
        let c = constant_frequency_phase(&t, &x, &b, 2).unwrap();
        assert!((c.omega - w).abs() < 1e-6 * w, "{} vs {w}", c.omega);
        assert!((c.phi0 - p).abs() < 1e-4, "{} vs {p}", c.phi0);
    }

    #[test]
    fn rejects_bad_input() {
        let t: Vec<f64> = (0..20).map(f64::from).collect();
        let flat = vec![1.0; 20];
        assert!(matches!(
            constant_frequency_phase(&t, &flat, &flat, 2),
            Err(Error::NoSpectralPeak { .. })
        ));
        assert!(matches!(
            constant_frequency_phase(&t[..5], &flat[..5], &flat[..5], 2),
            Err(Error::TooFewSamples { found: 5, .. })
        ));
        assert!(matches!(
            constant_frequency_phase(&t, &flat[..19], &flat, 2),
            Err(Error::LengthMismatch { name: "x", .. })
        ));
    }
}
