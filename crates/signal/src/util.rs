//! Small numeric helpers shared by the analysis modules: input validation,
//! medians, uniform-grid detection, resampling and sparse-to-dense
//! interpolation.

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

/// Median of `v` (reordered in place, linear time); the mean of the two middle values for an
/// even length; `NaN` for an empty slice.
pub(crate) fn median_in_place(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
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

/// Median of the time steps of a strictly increasing `t` (at least 2 samples).
pub(crate) fn median_step(t: &[f64]) -> f64 {
    let mut steps: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    median_in_place(&mut steps)
}

/// Whether every time step is within `1e-6` (relative) of `dt`.
pub(crate) fn is_uniform(t: &[f64], dt: f64) -> bool {
    let tol = 1e-6 * dt;
    t.windows(2).all(|w| ((w[1] - w[0]) - dt).abs() <= tol)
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
    out.clear();
    let last = pt.len() - 1;
    let mut k = 0;
    for &ti in t {
        if ti <= pt[0] {
            out.push(pv[0]);
        } else if ti >= pt[last] {
            out.push(pv[last]);
        } else {
            while pt[k + 1] < ti {
                k += 1;
            }
            let u = (ti - pt[k]) / (pt[k + 1] - pt[k]);
            out.push(pv[k] + u * (pv[k + 1] - pv[k]));
        }
    }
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

    #[test]
    fn interpolation_holds_ends() {
        let mut out = Vec::new();
        interpolate_points(&[1.0, 2.0], &[10.0, 20.0], &[0.0, 1.5, 3.0], &mut out);
        assert_eq!(out, vec![10.0, 15.0, 20.0]);
    }
}
