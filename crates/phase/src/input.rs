//! Borrowed per-sample inputs and their validation.

use crate::{Error, Result};

/// One demonstration's reference coordinate, sample by sample.
///
/// All slices have the length of `t`; the signal analysis produces them
/// (smoothed position, its velocity, the baseline, and the instantaneous
/// period and amplitude interpolated to every sample).
#[derive(Debug, Clone, Copy)]
pub struct PhaseInput<'a> {
    /// Sample times `t_j` (s), strictly increasing.
    pub t: &'a [f64],
    /// Smoothed position `x_j`.
    pub x: &'a [f64],
    /// Velocity `v_j = dx/dt` (position units per second).
    pub v: &'a [f64],
    /// Baseline (midline) `b_j` of the oscillation.
    pub midline: &'a [f64],
    /// Instantaneous period `T_j` (s), positive.
    pub period: &'a [f64],
    /// Instantaneous amplitude `A_j` (half peak-to-valley), non-negative.
    pub amplitude: &'a [f64],
}

/// A demonstration for [`crate::PhaseEstimator::estimate_set`]: the
/// per-sample signal and its detected extrema.
#[derive(Debug, Clone, Copy)]
pub struct DemoPhaseInput<'a> {
    /// The reference coordinate, sample by sample.
    pub signal: PhaseInput<'a>,
    /// Peak times (s), strictly increasing; needed by [`crate::PhaseMethod::Peaks`].
    pub peak_times: &'a [f64],
    /// Valley times (s), strictly increasing; used for the valley phase of the
    /// constant-frequency and peak-interpolated methods (may be empty).
    pub valley_times: &'a [f64],
    /// Samples whose position and velocity are trustworthy: the
    /// [`crate::PhaseMap`] is fitted only on cycles inside this range, so a
    /// smoother's end effects (derivatives distorted within half a window of
    /// either end) do not bias it. `None`: every sample.
    pub trusted: Option<(usize, usize)>,
}

impl PhaseInput<'_> {
    /// Checks lengths, finiteness, time order, periods and amplitudes;
    /// returns the number of samples.
    pub fn validate(&self) -> Result<usize> {
        let n = self.t.len();
        if n == 0 {
            return Err(Error::Empty { name: "t" });
        }
        check_times("t", self.t)?;
        for (name, s) in [
            ("x", self.x),
            ("v", self.v),
            ("midline", self.midline),
            ("period", self.period),
            ("amplitude", self.amplitude),
        ] {
            check_len(name, n, s)?;
            check_finite(name, s)?;
        }
        // Branch-free scans on the common path (the values are finite, so
        // `p > 0` fails exactly where `p <= 0`, `a >= 0` where `a < 0`);
        // the offending value is looked for only when there is one.
        if !all(self.period, |p| p > 0.0)
            && let Some((index, &value)) = self.period.iter().enumerate().find(|(_, p)| **p <= 0.0)
        {
            return Err(Error::NonPositivePeriod { index, value });
        }
        if !all(self.amplitude, |a| a >= 0.0)
            && let Some((index, &value)) =
                self.amplitude.iter().enumerate().find(|(_, a)| **a < 0.0)
        {
            return Err(Error::NegativeAmplitude { index, value });
        }
        Ok(n)
    }
}

/// `Err` unless `s.len() == expected`.
pub(crate) fn check_len(name: &'static str, expected: usize, s: &[f64]) -> Result<()> {
    if s.len() == expected {
        Ok(())
    } else {
        Err(Error::LengthMismatch {
            name,
            expected,
            found: s.len(),
        })
    }
}

/// `Err` on the first NaN or infinity. One branch-free scan (vectorised:
/// $0 \cdot v$ is 0 exactly for a finite $v$) on the common path; the
/// offending value is looked for only when there is one.
pub(crate) fn check_finite(name: &'static str, s: &[f64]) -> Result<()> {
    if all(s, |v| v * 0.0 == 0.0) {
        return Ok(());
    }
    match s.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        Some((index, &value)) => Err(Error::NonFinite { name, index, value }),
        None => Ok(()),
    }
}

/// `true` if `keep` holds for every value: one branch-free scan without an
/// early exit, in vectors of four where the processor has them.
#[inline]
fn all(s: &[f64], keep: impl Fn(f64) -> bool) -> bool {
    cyclic_simd::vectorized(
        #[inline(always)]
        || s.iter().fold(true, |ok, &v| ok & keep(v)),
    )
}

/// `Err` unless every value is finite and strictly greater than the one before.
pub(crate) fn check_times(name: &'static str, s: &[f64]) -> Result<()> {
    check_finite(name, s)?;
    // The values are finite: `b > a` fails exactly where `b <= a`. One
    // branch-free scan on the common path.
    let next = s.get(1..).unwrap_or_default();
    let increasing = cyclic_simd::vectorized(
        #[inline(always)]
        || s.iter().zip(next).fold(true, |ok, (a, b)| ok & (b > a)),
    );
    if increasing {
        return Ok(());
    }
    match s.windows(2).position(|w| w[1] <= w[0]) {
        Some(i) => Err(Error::NonIncreasing {
            name,
            index: i + 1,
            previous: s[i],
            value: s[i + 1],
        }),
        None => Ok(()),
    }
}

/// Linear interpolation of `y(t)` at `tq`, `None` outside `[t_0, t_{n-1}]`.
/// `t` must be strictly increasing and as long as `y`.
pub(crate) fn interp(t: &[f64], y: &[f64], tq: f64) -> Option<f64> {
    let n = t.len();
    if n == 0 || !(tq >= t[0] && tq <= t[n - 1]) {
        return None;
    }
    let j = t.partition_point(|&ti| ti < tq);
    if j == 0 {
        return Some(y[0]);
    }
    let s = (tq - t[j - 1]) / (t[j] - t[j - 1]);
    Some(y[j - 1] + s * (y[j] - y[j - 1]))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ones(n: usize) -> Vec<f64> {
        vec![1.0; n]
    }

    /// Times `t` and every other series `good`.
    fn uniform<'a>(t: &'a [f64], good: &'a [f64]) -> PhaseInput<'a> {
        PhaseInput {
            t,
            x: good,
            v: good,
            midline: good,
            period: good,
            amplitude: good,
        }
    }

    #[test]
    fn validation_reports_each_mistake() {
        let t = [0.0, 0.1, 0.2];
        let good = ones(3);
        let short = ones(2);
        let mut bad = ones(3);
        bad[1] = f64::NAN;
        let base = uniform(&t, &good);
        assert_eq!(base.validate(), Ok(3));
        let e = PhaseInput { v: &short, ..base }.validate();
        assert!(matches!(
            e,
            Err(Error::LengthMismatch {
                name: "v",
                expected: 3,
                found: 2
            })
        ));
        let e = PhaseInput { x: &bad, ..base }.validate();
        assert!(matches!(
            e,
            Err(Error::NonFinite {
                name: "x",
                index: 1,
                ..
            })
        ));
        let zero = [1.0, 0.0, 1.0];
        let e = PhaseInput {
            period: &zero,
            ..base
        }
        .validate();
        assert!(matches!(e, Err(Error::NonPositivePeriod { index: 1, .. })));
        let neg = [1.0, 1.0, -1.0];
        let e = PhaseInput {
            amplitude: &neg,
            ..base
        }
        .validate();
        assert!(matches!(e, Err(Error::NegativeAmplitude { index: 2, .. })));
        let back = [0.0, 0.2, 0.2];
        let e = PhaseInput { t: &back, ..base }.validate();
        assert!(matches!(e, Err(Error::NonIncreasing { index: 2, .. })));
        let e = PhaseInput { t: &[], ..base }.validate();
        assert!(matches!(e, Err(Error::Empty { name: "t" })));
    }

    /// Past the branch-free scans, the first offending sample is the one
    /// reported, with its value; edge values pass.
    #[test]
    fn the_first_offending_sample_is_reported() {
        let n = 40;
        let t: Vec<f64> = (0..n).map(|j| j as f64).collect();
        let good = ones(n);
        let base = uniform(&t, &good);
        let mut period = ones(n);
        period[0] = 5e-324;
        let mut amplitude = ones(n);
        amplitude[0] = 0.0;
        amplitude[1] = -0.0;
        let edge = PhaseInput {
            period: &period,
            amplitude: &amplitude,
            ..base
        };
        assert_eq!(edge.validate(), Ok(n));
        period[17] = 0.0;
        period[30] = -2.0;
        amplitude[23] = -1e-300;
        amplitude[31] = -3.0;
        let e = PhaseInput {
            period: &period,
            ..base
        }
        .validate();
        assert_eq!(
            e,
            Err(Error::NonPositivePeriod {
                index: 17,
                value: 0.0
            })
        );
        let e = PhaseInput {
            amplitude: &amplitude,
            ..base
        }
        .validate();
        assert_eq!(
            e,
            Err(Error::NegativeAmplitude {
                index: 23,
                value: -1e-300
            })
        );
        let mut back = t.clone();
        back[12] = 11.0;
        back[25] = 0.0;
        assert!(matches!(
            check_times("t", &back),
            Err(Error::NonIncreasing { index: 12, .. })
        ));
        assert_eq!(check_times("t", &t[..1]), Ok(()));
        assert_eq!(check_times("t", &[]), Ok(()));
    }

    #[test]
    fn interp_is_linear_and_bounded() {
        let t = [0.0, 1.0, 3.0];
        let y = [0.0, 2.0, 6.0];
        assert!((interp(&t, &y, 2.0).unwrap() - 4.0).abs() < 1e-15);
        assert!((interp(&t, &y, 0.0).unwrap()).abs() < 1e-15);
        assert!((interp(&t, &y, 3.0).unwrap() - 6.0).abs() < 1e-15);
        assert!(interp(&t, &y, 3.5).is_none());
        assert!(interp(&t, &y, f64::NAN).is_none());
    }
}
