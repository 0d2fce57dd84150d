//! Analytic test signals with known phase.
#![allow(dead_code, unreachable_pub)]

use std::f64::consts::TAU;

use cyclic_phase::{DemoPhaseInput, PhaseInput};

/// One synthetic demonstration with its true phase.
pub struct Demo {
    pub t: Vec<f64>,
    pub x: Vec<f64>,
    pub v: Vec<f64>,
    pub b: Vec<f64>,
    pub period: Vec<f64>,
    pub amp: Vec<f64>,
    /// True generator phase at every sample.
    pub truth: Vec<f64>,
    pub peaks: Vec<f64>,
    pub valleys: Vec<f64>,
}

impl Demo {
    pub fn signal(&self) -> PhaseInput<'_> {
        PhaseInput {
            t: &self.t,
            x: &self.x,
            v: &self.v,
            midline: &self.b,
            period: &self.period,
            amplitude: &self.amp,
        }
    }

    pub fn input(&self) -> DemoPhaseInput<'_> {
        DemoPhaseInput {
            signal: self.signal(),
            peak_times: &self.peaks,
            valley_times: &self.valleys,
            trusted: None,
        }
    }
}

/// Times `0, dt, 2 dt, ...`.
pub fn times(n: usize, dt: f64) -> Vec<f64> {
    (0..n).map(|j| j as f64 * dt).collect()
}

/// Times at which a non-decreasing `phase(t)` on `[0, t_end]` crosses
/// `offset + 2 pi k`, by bisection.
pub fn crossings(phase: &dyn Fn(f64) -> f64, t_end: f64, offset: f64) -> Vec<f64> {
    let (p0, p1) = (phase(0.0), phase(t_end));
    let k0 = ((p0 - offset) / TAU).floor() as i64 + 1;
    let k1 = ((p1 - offset) / TAU).floor() as i64;
    (k0..=k1)
        .map(|k| {
            let level = offset + TAU * k as f64;
            let (mut a, mut b) = (0.0, t_end);
            for _ in 0..100 {
                let m = 0.5 * (a + b);
                if phase(m) < level {
                    a = m;
                } else {
                    b = m;
                }
            }
            0.5 * (a + b)
        })
        .collect()
}

/// `x = b + A w(phi)`, with `phi(t)`, `phi'(t)` and the per-sample true period
/// given; `shape` returns the waveform and its derivative in `phi`.
pub fn generate(
    t: Vec<f64>,
    b: f64,
    a: f64,
    phi: &dyn Fn(f64) -> f64,
    dphi: &dyn Fn(f64) -> f64,
    period: &dyn Fn(f64) -> f64,
    shape: &dyn Fn(f64) -> (f64, f64),
) -> Demo {
    let n = t.len();
    let truth: Vec<f64> = t.iter().map(|&ti| phi(ti)).collect();
    let x = truth.iter().map(|&p| b + a * shape(p).0).collect();
    let v = t
        .iter()
        .zip(&truth)
        .map(|(&ti, &p)| a * shape(p).1 * dphi(ti))
        .collect();
    let t_end = t[n - 1];
    let peaks = crossings(phi, t_end, 0.0);
    let valleys = crossings(phi, t_end, std::f64::consts::PI);
    Demo {
        period: t.iter().map(|&ti| period(ti)).collect(),
        b: vec![b; n],
        amp: vec![a; n],
        x,
        v,
        truth,
        peaks,
        valleys,
        t,
    }
}

/// `x = b + A cos(w t + p)` with exact velocity.
pub fn cosine(n: usize, dt: f64, b: f64, a: f64, period: f64, p: f64) -> Demo {
    let w = TAU / period;
    generate(
        times(n, dt),
        b,
        a,
        &|t| w * t + p,
        &|_| w,
        &|_| period,
        &|phi| (phi.cos(), -phi.sin()),
    )
}

/// Instantaneous frequency `w(t) = w0 (1 + depth sin(2 pi t / p_mod))`,
/// `phi(t) = p + w0 t - depth w0 p_mod / (2 pi) (cos(2 pi t / p_mod) - 1)`.
pub fn drifting(n: usize, dt: f64, period0: f64, depth: f64, p_mod: f64, p: f64) -> Demo {
    let w0 = TAU / period0;
    let wm = TAU / p_mod;
    let w = move |t: f64| w0 * (1.0 + depth * (wm * t).sin());
    generate(
        times(n, dt),
        0.3,
        0.05,
        &|t| p + w0 * t - depth * w0 / wm * ((wm * t).cos() - 1.0),
        &w,
        &|t| TAU / w(t),
        &|phi| (phi.cos(), -phi.sin()),
    )
}

/// Non-sinusoidal wave `cos phi + 0.15 cos(2 phi + 0.6) + 0.06 cos(3 phi - 0.4)`
/// and its derivative in `phi`.
pub fn skewed_shape(phi: f64) -> (f64, f64) {
    (
        phi.cos() + 0.15 * (2.0 * phi + 0.6).cos() + 0.06 * (3.0 * phi - 0.4).cos(),
        -phi.sin() - 0.3 * (2.0 * phi + 0.6).sin() - 0.18 * (3.0 * phi - 0.4).sin(),
    )
}

/// The skewed wave at constant period; midline and amplitude from its
/// extremes (as peak/valley analysis would give them).
pub fn skewed(n: usize, dt: f64, period: f64, p: f64) -> Demo {
    let w = TAU / period;
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for i in 0..100_000 {
        let y = skewed_shape(TAU * i as f64 / 100_000.0).0;
        lo = lo.min(y);
        hi = hi.max(y);
    }
    let (b, a) = (0.5 * (hi + lo), 0.5 * (hi - lo));
    let mut d = generate(
        times(n, dt),
        0.0,
        1.0,
        &|t| w * t + p,
        &|_| w,
        &|_| period,
        &skewed_shape,
    );
    d.b = vec![b; n];
    d.amp = vec![a; n];
    d
}

/// Smoothstep `3 u^2 - 2 u^3` on `[0, 1]`, clamped.
pub fn smoothstep(u: f64) -> f64 {
    let u = u.clamp(0.0, 1.0);
    u * u * (3.0 - 2.0 * u)
}

/// At rest at phase `p` until `t0`, then the phase rate ramps from 0 to
/// `w = 2 pi / period` by a smoothstep over `ramp` seconds.
pub fn rest_then_ramp(n: usize, dt: f64, period: f64, p: f64, t0: f64, ramp: f64) -> Demo {
    let w = TAU / period;
    // Integral of the smoothstep: ramp (u^3 - u^4 / 2).
    let phi = move |t: f64| {
        let u = ((t - t0) / ramp).clamp(0.0, 1.0);
        let after = (t - t0 - ramp).max(0.0);
        p + w * (ramp * (u * u * u - 0.5 * u * u * u * u) + after)
    };
    generate(
        times(n, dt),
        0.0,
        0.2,
        &phi,
        &|t| w * smoothstep((t - t0) / ramp),
        &|_| period,
        &|phi| (phi.cos(), -phi.sin()),
    )
}

/// Central differences (one-sided at the ends).
pub fn finite_difference(t: &[f64], x: &[f64]) -> Vec<f64> {
    let n = t.len();
    (0..n)
        .map(|j| {
            let (a, b) = (j.saturating_sub(1), (j + 1).min(n - 1));
            (x[b] - x[a]) / (t[b] - t[a])
        })
        .collect()
}

/// Deterministic uniform noise in `[-1, 1]` (xorshift64*).
pub fn noise(seed: u64, n: usize) -> Vec<f64> {
    let mut s = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    (0..n)
        .map(|_| {
            s ^= s >> 12;
            s ^= s << 25;
            s ^= s >> 27;
            let r = s.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11;
            2.0 * (r as f64 / (1u64 << 53) as f64) - 1.0
        })
        .collect()
}

/// `a - b` wrapped into `(-pi, pi]`.
pub fn wrapped(a: f64, b: f64) -> f64 {
    let d = a - b;
    d - TAU * (d / TAU).round()
}

/// RMS of the wrapped differences after removing their circular mean
/// (phases compared up to a constant offset), over `range`.
pub fn rms_up_to_offset(phase: &[f64], truth: &[f64], range: std::ops::Range<usize>) -> f64 {
    let (mut s, mut c) = (0.0, 0.0);
    for j in range.clone() {
        let d = wrapped(phase[j], truth[j]);
        s += d.sin();
        c += d.cos();
    }
    let offset = s.atan2(c);
    rms(phase, truth, range, offset)
}

/// RMS of `wrap(phase - truth - offset)` over `range`.
pub fn rms(phase: &[f64], truth: &[f64], range: std::ops::Range<usize>, offset: f64) -> f64 {
    let count = range.len() as f64;
    let ss: f64 = range
        .map(|j| {
            let d = wrapped(phase[j] - offset, truth[j]);
            d * d
        })
        .sum();
    (ss / count).sqrt()
}
