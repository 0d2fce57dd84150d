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
    // give one: a period so small that 2 pi / T overflows (an infinite
    // scaled position makes the step NaN).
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
/// `w_j (x_j - b_j)` (the circularity's too), its radius written to `radii`
/// (one per sample after the onset), and the angle it has turned through
/// since the previous point of the phase plot ([`step_angle`]), added to the
/// running angle. Mathematically this is `unwrap(atan2(-v_j, w_j (x_j -
/// b_j)))`: each step is the wrapped difference of consecutive angles, got
/// from the two points without an `atan2` per sample. A point at the origin
/// has no angle: it steps by 0, and the next step is measured from the last
/// point that has one.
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
    let mut unwrapped = start;
    let mut level = start;
    // The last point with an angle, `(w (x - b), -v)`.
    let mut from = (
        scaled(input.x[onset], input.midline[onset], input.period[onset]),
        -input.v[onset],
    );
    let tail = onset + 1..n;
    let samples = input.x[tail.clone()]
        .iter()
        .zip(&input.v[tail.clone()])
        .zip(&input.midline[tail.clone()])
        .zip(&input.period[tail])
        .zip(radii);
    theta.extend(samples.map(|((((&x, &v), &b), &p), r)| {
        let to = (scaled(x, b, p), -v);
        *r = radius(to.0, v);
        if to.0 != 0.0 || to.1 != 0.0 {
            unwrapped += step_angle(from, to);
            from = to;
        }
        if unwrapped < level {
            repairs += 1;
        } else {
            level = unwrapped;
        }
        level
    }));
    (theta, repairs)
}

/// Largest tangent `|c / d|` of a step that [`step_angle`] takes by its
/// series: steps up to about 3.6 degrees (a cycle of 100 samples or more
/// at an even pace).
const SERIES_TANGENT: f64 = 0.0625;

/// $(-1)^k / (2k + 1)$, $k = 1, \dots, 6$: the series
/// $\arctan t = t + t \sum_k c_k t^{2k}$, whose first term left out,
/// $t^{15} / 15$, is below $1.4 \cdot 10^{-18}$ of $t$ for $|t| \le$
/// [`SERIES_TANGENT`].
const ATAN_SERIES: [f64; 6] = [
    -1.0 / 3.0,
    1.0 / 5.0,
    -1.0 / 7.0,
    1.0 / 9.0,
    -1.0 / 11.0,
    1.0 / 13.0,
];

/// The angle in $(-\pi, \pi]$ from the point `from` to the point `to` of the
/// phase plot (neither at the origin), counterclockwise positive:
/// $\operatorname{atan2}(c, d)$ with $c = x_0 y_1 - y_0 x_1$ and
/// $d = x_0 x_1 + y_0 y_1$, the wrapped difference of the two points' angles.
/// A step that stays well within a quarter turn ($d > 0$, $|c| \le$
/// [`SERIES_TANGENT`] $d$, every step of a recording with more than about a
/// hundred samples per cycle) is the series of $\arctan(c / d)$, within a
/// few units in the last place; any other, and a NaN, goes through `atan2`.
#[inline]
fn step_angle(from: (f64, f64), to: (f64, f64)) -> f64 {
    let ((x0, y0), (x1, y1)) = (from, to);
    let c = x0 * y1 - y0 * x1;
    let d = x0 * x1 + y0 * y1;
    if d > 0.0 && c.abs() <= SERIES_TANGENT * d {
        let t = c / d;
        let u = t * t;
        let [c1, c2, c3, c4, c5, c6] = ATAN_SERIES;
        let tail = u * (c1 + u * (c2 + u * (c3 + u * (c4 + u * (c5 + u * c6)))));
        t + t * tail
    } else {
        c.atan2(d)
    }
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

    /// The one-pass protophase is the plain computation's (phase to a few
    /// units in the last place, the same repairs, the circularity's bits) on
    /// noisy cosines with drifting periods and midlines, late onsets and a
    /// lone sample.
    #[test]
    fn one_pass_is_the_plain_protophase() {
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
            // The two sums round differently at each step: within twice the
            // square root of the steps taken in units of the running angle's
            // last place (measured: 8.5e-14 after 3,000 steps at 145 rad).
            for (j, (a, b)) in p.theta.iter().zip(&theta).enumerate() {
                let steps = j.saturating_sub(p.onset) as f64;
                let tolerance = 2.0 * steps.sqrt().max(1.0) * f64::EPSILON * b.abs().max(1.0);
                assert!(
                    (a - b).abs() <= tolerance,
                    "case {case} sample {j}: {a} vs {b}"
                );
            }
            assert_eq!(p.repairs, repairs, "case {case}");
            assert_eq!(p.circularity.to_bits(), circ.to_bits(), "case {case}");
            if level > 0.1 && n > 100 {
                assert!(p.repairs > 0, "case {case}: the noise should step back");
            }
        }
    }

    /// A step's angle is the wrapped difference of its points' `atan2`
    /// angles, to a few units in the last place of a half-turn, on both
    /// sides of the series' limit and through the fallback (large steps, half
    /// turns, points of every quadrant and scale).
    #[test]
    fn step_angle_is_the_wrapped_difference_of_the_angles() {
        let mut seed = 7u64;
        let mut uniform = move || {
            seed = seed
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut series = 0;
        for k in 0..20_000 {
            let (a0, r0) = (TAU * uniform() - PI, 10f64.powf(6.0 * uniform() - 3.0));
            // Steps from 1e-9 rad to a full half turn, most of them small.
            let step = match k % 4 {
                0 => (uniform() - 0.5) * 1e-6,
                1 => (uniform() - 0.5) * 0.13,
                2 => (uniform() - 0.5) * 0.2,
                _ => (uniform() - 0.5) * TAU,
            };
            let r1 = r0 * (0.5 + uniform());
            let from = (r0 * a0.cos(), r0 * a0.sin());
            let to = (r1 * (a0 + step).cos(), r1 * (a0 + step).sin());
            let want = rounded_wrap(to.1.atan2(to.0) - from.1.atan2(from.0));
            let got = step_angle(from, to);
            assert!(
                (got - want).abs() <= 8.0 * f64::EPSILON * PI,
                "{from:?} -> {to:?}: {got} vs {want}"
            );
            let (c, d) = (from.0 * to.1 - from.1 * to.0, from.0 * to.0 + from.1 * to.1);
            series += usize::from(d > 0.0 && c.abs() <= SERIES_TANGENT * d);
        }
        // Both paths were taken.
        assert!(series > 5_000 && series < 15_000, "{series}");
        assert!(step_angle((1.0, 0.0), (f64::NAN, 1.0)).is_nan());
        assert_eq!(step_angle((1.0, 0.0), (-1.0, 0.0)).to_bits(), PI.to_bits());
    }

    /// The protophase of the unit cosine `cos(w t + p)` at `t` (midline 0,
    /// amplitude 1, period `2 pi / w`) after `edit` has changed its
    /// positions, velocities or periods.
    fn cosine_protophase(
        t: &[f64],
        w: f64,
        p: f64,
        edit: impl FnOnce(&mut [f64], &mut [f64], &mut [f64]),
    ) -> Result<Protophase> {
        let n = t.len();
        let mut x: Vec<f64> = t.iter().map(|&t| (w * t + p).cos()).collect();
        let mut v: Vec<f64> = t.iter().map(|&t| -w * (w * t + p).sin()).collect();
        let mut period = vec![TAU / w; n];
        edit(&mut x, &mut v, &mut period);
        let (midline, amplitude) = (vec![0.0; n], vec![1.0; n]);
        let input = PhaseInput {
            t,
            x: &x,
            v: &v,
            midline: &midline,
            period: &period,
            amplitude: &amplitude,
        };
        protophase(&input, &PhaseConfig::default())
    }

    /// A point at the origin steps by 0, and the next step is measured from
    /// the point before it: a cosine passing exactly through the origin
    /// keeps its phase, where the plain angles would jump there.
    #[test]
    fn a_point_at_the_origin_takes_no_step() {
        let t: Vec<f64> = (0..400).map(|j| 0.01 * j as f64).collect();
        let p = cosine_protophase(&t, TAU, 0.0, |x, v, _| (x[150], v[150]) = (0.0, 0.0)).unwrap();
        assert!(p.onset < 150);
        assert_eq!(p.theta[150].to_bits(), p.theta[149].to_bits());
        for (j, (theta, t)) in p.theta.iter().zip(&t).enumerate().skip(p.onset) {
            if j != 150 {
                assert!((theta - TAU * t).abs() < 1e-12, "sample {j}: {theta}");
            }
        }
        assert_eq!(p.repairs, 0);
    }

    /// A period so small that `2 pi / T` overflows makes the scaled position
    /// infinite: the protophase is refused from that sample on, not a
    /// finite angle made up from it.
    #[test]
    fn an_overflowing_frequency_is_an_error() {
        let t: Vec<f64> = (0..300).map(|j| 0.01 * j as f64).collect();
        let p = cosine_protophase(&t, TAU, 0.0, |_, _, period| period[200] = 1e-310);
        assert!(matches!(
            p,
            Err(Error::NonFinite {
                name: "protophase",
                index: 200,
                ..
            })
        ));
    }

    /// A cycle of 11 samples takes the `atan2` path at every step and still
    /// follows the phase.
    #[test]
    fn coarse_cycles_take_the_fallback() {
        let t: Vec<f64> = (0..60).map(f64::from).collect();
        let w = TAU / 11.0;
        let p = cosine_protophase(&t, w, 0.3, |_, _, _| {}).unwrap();
        for (j, (theta, t)) in p.theta.iter().zip(&t).enumerate().skip(p.onset) {
            assert!((theta - (w * t + 0.3)).abs() < 1e-12, "sample {j}: {theta}");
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
