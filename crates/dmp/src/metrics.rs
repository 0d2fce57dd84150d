//! Evaluation metrics shared by every experiment, so numbers compare.
//!
//! - `rmse`: position error of a reproduction against the *mean of the
//!   demonstrations*, aligned sample by sample, over the samples where at
//!   least half of the demonstrations are defined.
//! - `max_acc`: the largest absolute acceleration of the reproduction in the
//!   experiment's window; `demo_max_acc`: the largest over the
//!   demonstrations in the same window.
//!
//! Two alignments, neither produced by a method under test:
//!
//! - **Neutral phase** (E1, E3, E4): $\varphi_n = 2\pi (k + (t - t_k) /
//!   (t_{k+1} - t_k))$ between the reference coordinate's $k$-th and
//!   $(k+1)$-th peaks, undefined outside the first and last peak. A
//!   reproduction sample at neutral phase $\varphi_n$ is compared with each
//!   demonstration interpolated at the same neutral phase.
//! - **Start time** (E2): a demonstration of median period $T_d$ is compared
//!   at time $t \\, T_d / T$ from its start with the reproduction (period
//!   $T$) at time $t$, because the instantaneous phase stands still while a
//!   demonstration rests.

use serde::Serialize;

/// The three numbers every experiment reports for one coordinate.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Metrics {
    /// Position RMSE against the aligned mean of the demonstrations (demo
    /// units); `NaN` when no sample has at least half the demos defined.
    pub rmse: f64,
    /// Largest |acceleration| of the reproduction in the window (units/s^2).
    pub max_acc: f64,
    /// Largest |acceleration| of the demonstrations in the window.
    pub demo_max_acc: f64,
}

/// One signal to align: time stamps, values and its reference peak times.
#[derive(Debug, Clone, Copy)]
pub struct Aligned<'a> {
    /// Time stamps (s), increasing.
    pub t: &'a [f64],
    /// Values at those instants.
    pub y: &'a [f64],
    /// Times of the reference coordinate's peaks (s), increasing.
    pub peaks: &'a [f64],
}

/// Neutral phase of each sample: `2 pi k` at the k-th peak, linear between
/// peaks, `NaN` before the first and after the last.
pub fn neutral_phase(t: &[f64], peaks: &[f64]) -> Vec<f64> {
    let mut out = vec![f64::NAN; t.len()];
    if peaks.len() < 2 {
        return out;
    }
    let mut k = 0;
    for (o, &ti) in out.iter_mut().zip(t) {
        if ti < peaks[0] || ti > peaks[peaks.len() - 1] {
            continue;
        }
        while k + 2 < peaks.len() && ti > peaks[k + 1] {
            k += 1;
        }
        let frac = (ti - peaks[k]) / (peaks[k + 1] - peaks[k]);
        *o = std::f64::consts::TAU * (k as f64 + frac);
    }
    out
}

/// Linear interpolation of `y(x)` at `x0` on increasing `x`; `None` outside.
fn interpolate(x: &[f64], y: &[f64], x0: f64) -> Option<f64> {
    if x.is_empty() || !(x0 >= x[0] && x0 <= x[x.len() - 1]) {
        return None;
    }
    let i = x.partition_point(|&v| v < x0);
    if i == 0 {
        return Some(y[0]);
    }
    let (x1, x2) = (x[i - 1], x[i]);
    let w = if x2 > x1 { (x0 - x1) / (x2 - x1) } else { 0.0 };
    Some(y[i - 1] + w * (y[i] - y[i - 1]))
}

/// RMSE of `repro` against the mean of `demos`, aligned by neutral phase.
pub fn rmse_neutral_phase(repro: Aligned<'_>, demos: &[Aligned<'_>]) -> f64 {
    // Each demo as y against neutral phase, restricted to where it is defined.
    let curves: Vec<(Vec<f64>, Vec<f64>)> = demos
        .iter()
        .map(|d| {
            let phase = neutral_phase(d.t, d.peaks);
            phase
                .iter()
                .zip(d.y)
                .filter(|(p, _)| p.is_finite())
                .map(|(&p, &y)| (p, y))
                .unzip()
        })
        .collect();
    let phase = neutral_phase(repro.t, repro.peaks);
    let pairs = phase.iter().zip(repro.y).filter(|(p, _)| p.is_finite());
    rmse_against_mean(pairs.map(|(&p, &y)| (y, p)), &curves)
}

/// RMSE of `repro` (period `period`) against the mean of `demos`, each
/// demo's time scaled by `period / demo_periods[m]` from its start, over
/// the reproduction samples with `t - t0 <= window`.
pub fn rmse_start_aligned(
    repro: Aligned<'_>,
    period: f64,
    demos: &[Aligned<'_>],
    demo_periods: &[f64],
    window: f64,
) -> f64 {
    let curves: Vec<(Vec<f64>, Vec<f64>)> = demos
        .iter()
        .zip(demo_periods)
        .map(|(d, &td)| {
            let t0 = d.t[0];
            (
                d.t.iter().map(|&t| (t - t0) * period / td).collect(),
                d.y.to_vec(),
            )
        })
        .collect();
    let t0 = repro.t[0];
    let pairs = repro
        .t
        .iter()
        .zip(repro.y)
        .map(|(&t, &y)| (y, t - t0))
        .filter(|&(_, s)| s <= window);
    rmse_against_mean(pairs, &curves)
}

/// `pairs` yields `(value, abscissa)` of the reproduction; `curves` are the
/// demos as `(abscissa, value)`, increasing abscissa.
fn rmse_against_mean(
    pairs: impl Iterator<Item = (f64, f64)>,
    curves: &[(Vec<f64>, Vec<f64>)],
) -> f64 {
    let needed = curves.len().div_ceil(2).max(1);
    let (mut sum, mut count) = (0.0, 0usize);
    for (y, x) in pairs {
        let (mut acc, mut n) = (0.0, 0usize);
        for (cx, cy) in curves {
            if let Some(v) = interpolate(cx, cy, x) {
                acc += v;
                n += 1;
            }
        }
        if n >= needed {
            let e = y - acc / n as f64;
            sum += e * e;
            count += 1;
        }
    }
    if count == 0 {
        f64::NAN
    } else {
        (sum / count as f64).sqrt()
    }
}

/// Largest |a| over the samples with `lo <= t <= hi`; 0 when none.
pub fn max_abs_in(t: &[f64], a: &[f64], lo: f64, hi: f64) -> f64 {
    t.iter()
        .zip(a)
        .filter(|(t, _)| **t >= lo && **t <= hi)
        .map(|(_, a)| a.abs())
        .fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    fn cosine(n: usize, dt: f64, period: f64, shift: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let t: Vec<f64> = (0..n).map(|i| i as f64 * dt).collect();
        let y = t
            .iter()
            .map(|&t| (TAU * (t - shift) / period).cos())
            .collect();
        let first = shift.rem_euclid(period);
        let peaks = (0..)
            .map(|k| first + k as f64 * period)
            .take_while(|&p| p <= t[n - 1])
            .collect();
        (t, y, peaks)
    }

    #[test]
    fn neutral_phase_is_linear_between_peaks() {
        let t = [0.0, 0.5, 1.0, 1.5, 2.0, 3.0, 4.0];
        let p = neutral_phase(&t, &[0.5, 1.5, 3.5]);
        assert!(p[0].is_nan() && p[6].is_nan());
        assert!((p[1] - 0.0).abs() < 1e-15);
        assert!((p[2] - TAU / 2.0).abs() < 1e-15);
        assert!((p[3] - TAU).abs() < 1e-15);
        assert!((p[5] - TAU * 1.75).abs() < 1e-15);
    }

    #[test]
    fn time_warped_copies_have_zero_neutral_phase_error() {
        // Same shape at different periods and shifts: the neutral phase aligns them.
        let (t1, y1, p1) = cosine(2000, 0.01, 2.0, 0.3);
        let (t2, y2, p2) = cosine(2600, 0.01, 2.5, 0.1);
        let (tr, yr, pr) = cosine(1500, 0.01, 1.8, 0.0);
        let demos = [
            Aligned {
                t: &t1,
                y: &y1,
                peaks: &p1,
            },
            Aligned {
                t: &t2,
                y: &y2,
                peaks: &p2,
            },
        ];
        let repro = Aligned {
            t: &tr,
            y: &yr,
            peaks: &pr,
        };
        let e = rmse_neutral_phase(repro, &demos);
        // Linear interpolation of sampled cosines: tiny but nonzero.
        assert!(e < 2e-3, "{e}");
        // An offset shows up one to one.
        let shifted: Vec<f64> = yr.iter().map(|y| y + 0.1).collect();
        let repro = Aligned {
            t: &tr,
            y: &shifted,
            peaks: &pr,
        };
        let e = rmse_neutral_phase(repro, &demos);
        assert!((e - 0.1).abs() < 2e-3, "{e}");
    }

    #[test]
    fn start_alignment_scales_demo_time() {
        let (t1, y1, _) = cosine(400, 0.01, 2.0, 0.0);
        let (t2, y2, _) = cosine(500, 0.01, 2.5, 0.0);
        let (tr, yr, _) = cosine(300, 0.01, 3.0, 0.0);
        let demos = [
            Aligned {
                t: &t1,
                y: &y1,
                peaks: &[],
            },
            Aligned {
                t: &t2,
                y: &y2,
                peaks: &[],
            },
        ];
        let repro = Aligned {
            t: &tr,
            y: &yr,
            peaks: &[],
        };
        let e = rmse_start_aligned(repro, 3.0, &demos, &[2.0, 2.5], 3.0);
        assert!(e < 1e-3, "{e}");
        let e_wrong = rmse_start_aligned(repro, 3.0, &demos, &[2.5, 2.0], 3.0);
        assert!(e_wrong > 0.05, "{e_wrong}");
    }

    #[test]
    fn too_few_defined_demos_give_nan() {
        let t = [0.0, 1.0, 2.0];
        let y = [0.0; 3];
        let d = Aligned {
            t: &t,
            y: &y,
            peaks: &[0.0],
        };
        assert!(rmse_neutral_phase(d, &[d]).is_nan());
    }

    #[test]
    fn max_abs_respects_the_window() {
        let t = [0.0, 1.0, 2.0, 3.0];
        let a = [-5.0, 1.0, -2.0, 9.0];
        assert!((max_abs_in(&t, &a, 0.5, 2.5) - 2.0).abs() < 1e-15);
        assert!((max_abs_in(&t, &a, 0.0, 3.0) - 9.0).abs() < 1e-15);
    }
}
