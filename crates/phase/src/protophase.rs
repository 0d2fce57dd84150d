//! The instantaneous protophase of paper eq. 6.

use std::cell::RefCell;
use std::f64::consts::{PI, TAU};

use crate::{Error, PhaseConfig, PhaseInput, Result};

/// The protophase of one demonstration and its diagnostics.
#[derive(Debug, Clone, PartialEq)]
pub struct Protophase {
    /// Unwrapped, non-decreasing protophase `theta_j` (rad), one per sample.
    pub theta: Vec<f64>,
    /// Samples raised to the running maximum because noise stepped the angle
    /// backwards.
    pub repairs: usize,
    /// Index of the first moving sample (`|v_j| >= onset_fraction * w_j * A_j`);
    /// `theta` is held at `theta[onset]` before it.
    pub onset: usize,
    /// Circularity of the frequency-scaled phase plot, see [`circularity`].
    pub circularity: f64,
}

/// Wraps an angle difference into `(-pi, pi]`.
///
/// Below 3 in magnitude `d / 2 pi` lies within `(-0.48, 0.48)` and rounds
/// to a zero, so `d - 2 pi round(d / 2 pi)` is `d` (a zero made `+0`):
/// `d + 0` without the rounding call, the same bits.
pub(crate) fn wrap(d: f64) -> f64 {
    if d.abs() < 3.0 {
        d + 0.0
    } else {
        rounded_wrap(d)
    }
}

/// [`wrap`] as `d - 2 pi round(d / 2 pi)` for every `d`.
fn rounded_wrap(d: f64) -> f64 {
    let r = d - TAU * (d / TAU).round();
    if r <= -PI {
        r + TAU
    } else if r > PI {
        r - TAU
    } else {
        r
    }
}

/// Index of the first moving sample, `|v_j| >= fraction * w_j * A_j`,
/// `w_j = 2 pi / T_j`.
fn onset_index(input: &PhaseInput<'_>, fraction: f64) -> Result<usize> {
    let n = input.t.len();
    (0..n)
        .find(|&j| input.v[j].abs() >= fraction * (TAU / input.period[j]) * input.amplitude[j])
        .ok_or(Error::NoMotion {
            fraction,
            samples: n,
        })
}

/// Circularity of the frequency-scaled phase plot `(w_j (x_j - b_j), v_j)`
/// over the samples from `from` on:
///
/// $$c = \max\left(0,\\; 1 - \frac{\sigma_r}{\bar r}\right), \quad
///   r_j = \sqrt{(w_j (x_j - b_j))^2 + v_j^2}$$
///
/// with $\bar r$ the mean and $\sigma_r$ the (population) standard deviation
/// of the radius. A pure cosine with exact period gives a circle of radius
/// `w A`, so `c = 1`; 0 means the spread equals the mean radius (or all
/// radii are zero). Inputs are assumed validated.
pub fn circularity(input: &PhaseInput<'_>, from: usize) -> f64 {
    let n = input.t.len();
    if from >= n {
        return 0.0;
    }
    let radii: Vec<f64> = (from..n)
        .map(|j| {
            let wx = scaled(input.x[j], input.midline[j], input.period[j]);
            radius(wx, input.v[j])
        })
        .collect();
    circularity_of(&radii)
}

/// The frequency-scaled position `w (x - b)`, `w = 2 pi / T`.
#[inline]
fn scaled(x: f64, b: f64, period: f64) -> f64 {
    (TAU / period) * (x - b)
}

/// The radius `sqrt(wx^2 + v^2)` of a point `(wx, v)` of the phase plot.
#[inline]
fn radius(wx: f64, v: f64) -> f64 {
    (wx * wx + v * v).sqrt()
}

/// [`circularity`] of the radii of a non-empty run of samples, each
/// computed once and read by both passes.
fn circularity_of(radii: &[f64]) -> f64 {
    let count = radii.len() as f64;
    let mean = radii.iter().sum::<f64>() / count;
    if mean <= 0.0 {
        return 0.0;
    }
    let var = radii
        .iter()
        .map(|r| {
            let d = r - mean;
            d * d
        })
        .sum::<f64>()
        / count;
    (1.0 - var.sqrt() / mean).max(0.0)
}

/// Protophase of one demonstration (paper eq. 6, with the sign fixed so that
/// the phase increases with time):
///
/// $$\theta_j = \operatorname{unwrap}\\,\operatorname{atan2}\big(-v_j,\\; w_j (x_j - b_j)\big),
///   \quad w_j = \frac{2\pi}{T_j}$$
///
/// For `x = b + A cos(w t + p)` this is `theta = w t + p`: peaks at
/// `0 mod 2 pi`, valleys at `pi`.
///
/// - Unwrapping starts at the motion onset (the first sample with
///   `|v_j| >= onset_fraction * w_j * A_j`), so `theta[onset]` lies in
///   `(-pi, pi]`; before the onset the angle is noise and `theta` is held at
///   `theta[onset]`.
/// - Each later sample is unwrapped against the previous angle (steps in
///   `(-pi, pi]`); a backward step (noise near an extremum) is repaired by
///   holding the running maximum, and every raised sample is counted in
///   [`Protophase::repairs`]. The result never decreases and never steps by
///   more than `pi`.
///
/// Uses `cfg.onset_fraction` (validated here). Errors: any invalid input
/// ([`PhaseInput::validate`]), [`Error::NoMotion`] if no sample moves, and
/// [`Error::NonFinite`] (`protophase`) if an angle is not finite although the
/// input is (a period so small that $2\pi / T_j$ overflows).
pub fn protophase(input: &PhaseInput<'_>, cfg: &PhaseConfig) -> Result<Protophase> {
    cfg.validate()?;
    let n = input.validate()?;
    let onset = onset_index(input, cfg.onset_fraction)?;
    let wx = scaled(input.x[onset], input.midline[onset], input.period[onset]);
    let start = (-input.v[onset]).atan2(wx);
    let m = n - onset;
    let (theta, repairs, circularity) = RADII.with_borrow_mut(|buffer| {
        // Grown, never zeroed: every entry read is written first.
        if buffer.len() < m {
            buffer.resize(m, 0.0);
        }
        let radii = &mut buffer[..m];
        radii[0] = radius(wx, input.v[onset]);
        let (theta, repairs) = unwrap_from(input, onset, start, &mut radii[1..]);
        (theta, repairs, circularity_of(radii))
    });
    // A NaN angle stays in every later sample (the sum and the running
    // maximum carry it), so the last sample tells. A validated input can
    // give one: a period so small that 2 pi / T overflows, at a sample on
    // the midline.
    if !theta.last().is_some_and(|v| v.is_finite()) {
        let index = theta.iter().position(|v| !v.is_finite()).unwrap_or(0);
        return Err(Error::NonFinite {
            name: "protophase",
            index,
            value: theta.get(index).copied().unwrap_or(f64::NAN),
        });
    }
    Ok(Protophase {
        theta,
        repairs,
        onset,
        circularity,
    })
}

thread_local! {
    /// Per-thread radii of [`protophase`]'s circularity, kept from call to
    /// call.
    static RADII: RefCell<Vec<f64>> = const { RefCell::new(Vec::new()) };
}

/// The unwrapped protophase held at `start` up to `onset` and its repairs,
/// in one pass from the onset on: each sample's scaled position
/// `w_j (x_j - b_j)` (the circularity's too), its angle, and its radius
/// written to `radii` (one per sample after the onset).
fn unwrap_from(
    input: &PhaseInput<'_>,
    onset: usize,
    start: f64,
    radii: &mut [f64],
) -> (Vec<f64>, usize) {
    let n = input.t.len();
    let mut theta = Vec::with_capacity(n);
    theta.resize(onset + 1, start);
    let mut repairs = 0;
    let mut prev_angle = start;
    let mut unwrapped = start;
    let mut level = start;
    let tail = onset + 1..n;
    let samples = input.x[tail.clone()]
        .iter()
        .zip(&input.v[tail.clone()])
        .zip(&input.midline[tail.clone()])
        .zip(&input.period[tail])
        .zip(radii);
    theta.extend(samples.map(|((((&x, &v), &b), &p), r)| {
        let wx = scaled(x, b, p);
        *r = radius(wx, v);
        let a = (-v).atan2(wx);
        unwrapped += wrap(a - prev_angle);
        prev_angle = a;
        if unwrapped < level {
            repairs += 1;
        } else {
            level = unwrapped;
        }
        level
    }));
    (theta, repairs)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_lands_in_half_open_interval() {
        for d in [-7.0, -PI, -3.0, 0.0, 3.0, PI, 7.0, 100.0] {
            let r = wrap(d);
            assert!(r > -PI && r <= PI, "{d} -> {r}");
            let k = (d - r) / TAU;
            assert!((k - k.round()).abs() < 1e-9);
        }
        assert!((wrap(-PI) - PI).abs() < 1e-15);
    }

    /// The short cut below 3 has the rounded wrap's bits: zeros of both
    /// signs, the ends of the cut, steps of a turn, far values, NaN.
    #[test]
    fn wrap_has_the_rounded_bits() {
        let three = 3.0_f64;
        let mut values = vec![
            0.0,
            -0.0,
            5e-324,
            -5e-324,
            f64::MIN_POSITIVE,
            three,
            -three,
            f64::from_bits(three.to_bits() - 1),
            -f64::from_bits(three.to_bits() - 1),
            PI,
            -PI,
            TAU,
            -TAU,
            1e300,
            f64::INFINITY,
            f64::NAN,
        ];
        values.extend((-4000..4000).map(|k| k as f64 * 0.003_7 + 1e-9));
        for x in values {
            assert_eq!(wrap(x).to_bits(), rounded_wrap(x).to_bits(), "{x}");
        }
    }

    /// Protophase computed sample by sample as in its definition: the angle,
    /// the rounded wrap, the running maximum, and the circularity's own
    /// radii pass.
    fn plain_protophase(input: &PhaseInput<'_>, onset: usize) -> (Vec<f64>, usize, f64) {
        let n = input.t.len();
        let angle = |j: usize| {
            let w = TAU / input.period[j];
            (-input.v[j]).atan2(w * (input.x[j] - input.midline[j]))
        };
        let start = angle(onset);
        let mut theta = vec![start; onset + 1];
        let (mut repairs, mut prev, mut unwrapped, mut level) = (0, start, start, start);
        for j in onset + 1..n {
            let a = angle(j);
            unwrapped += rounded_wrap(a - prev);
            prev = a;
            if unwrapped < level {
                repairs += 1;
            } else {
                level = unwrapped;
            }
            theta.push(level);
        }
        (theta, repairs, circularity(input, onset))
    }

    /// `t, x, v, midline, period, amplitude` of a noisy cosine with a
    /// drifting period and midline, still for its first `still` samples.
    type Series = [Vec<f64>; 6];

    fn series(n: usize, still: usize, level: f64, start: f64, seed: u64) -> Series {
        let mut seed = seed;
        let mut noise = move || {
            seed = seed
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let t: Vec<f64> = (0..n).map(|j| 0.01 * j as f64).collect();
        let period: Vec<f64> = t.iter().map(|t| 1.3 + 0.2 * (0.4 * t).sin()).collect();
        let midline: Vec<f64> = t.iter().map(|t| 0.1 * t).collect();
        let phase = |t: f64| TAU * t / 1.3 + start;
        let mut x: Vec<f64> = t.iter().map(|&t| phase(t).cos() + 0.1 * t).collect();
        let mut v: Vec<f64> = t.iter().map(|&t| -TAU / 1.3 * phase(t).sin()).collect();
        for j in 0..n {
            x[j] += level * noise();
            v[j] += level * noise();
            if j < still {
                v[j] = 0.0;
            }
        }
        [t, x, v, midline, period, vec![1.0; n]]
    }

    fn input(s: &Series) -> PhaseInput<'_> {
        PhaseInput {
            t: &s[0],
            x: &s[1],
            v: &s[2],
            midline: &s[3],
            period: &s[4],
            amplitude: &s[5],
        }
    }

    fn bits(s: &[f64]) -> Vec<u64> {
        s.iter().map(|v| v.to_bits()).collect()
    }

    /// The one-pass protophase has the plain computation's bits (phase,
    /// repairs, circularity) on noisy cosines with drifting periods and
    /// midlines, late onsets and a lone sample.
    #[test]
    fn one_pass_has_the_plain_bits() {
        for (case, &(n, still, level)) in [
            (1, 0, 0.0),
            (2, 0, 0.3),
            (700, 0, 0.05),
            (1500, 200, 0.2),
            (3000, 35, 0.6),
        ]
        .iter()
        .enumerate()
        {
            let s = series(n, still, level, case as f64 + 0.5, case as u64 + 11);
            let input = input(&s);
            let p = protophase(&input, &PhaseConfig::default()).unwrap();
            let (theta, repairs, circ) = plain_protophase(&input, p.onset);
            assert!(p.onset >= still, "case {case}");
            assert_eq!(bits(&p.theta), bits(&theta), "case {case}");
            assert_eq!(p.repairs, repairs, "case {case}");
            assert_eq!(p.circularity.to_bits(), circ.to_bits(), "case {case}");
            if level > 0.1 && n > 100 {
                assert!(p.repairs > 0, "case {case}: the noise should step back");
            }
        }
    }

    /// A thread's radii buffer, grown by a long recording and left holding
    /// its radii, gives a shorter recording a fresh thread's bits.
    #[test]
    fn reused_radii_give_a_fresh_threads_bits() {
        let long = series(4000, 0, 0.3, 2.0, 5);
        let short = series(900, 120, 0.1, 0.7, 6);
        let cfg = PhaseConfig::default();
        let fresh = std::thread::scope(|scope| {
            scope
                .spawn(|| protophase(&input(&short), &cfg).unwrap())
                .join()
                .unwrap()
        });
        protophase(&input(&long), &cfg).unwrap();
        let again = protophase(&input(&short), &cfg).unwrap();
        assert_eq!(bits(&again.theta), bits(&fresh.theta));
        assert_eq!(again.circularity.to_bits(), fresh.circularity.to_bits());
        assert_eq!((again.repairs, again.onset), (fresh.repairs, fresh.onset));
    }

    #[test]
    fn no_motion_is_an_error() {
        let z = [0.0; 4];
        let one = [1.0; 4];
        let t = [0.0, 1.0, 2.0, 3.0];
        let input = PhaseInput {
            t: &t,
            x: &one,
            v: &z,
            midline: &z,
            period: &one,
            amplitude: &one,
        };
        assert!(matches!(
            protophase(&input, &PhaseConfig::default()),
            Err(Error::NoMotion { samples: 4, .. })
        ));
    }
}
