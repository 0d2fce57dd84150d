//! The protophase-to-phase transform.

use rayon::prelude::*;
use std::f64::consts::{PI, TAU};

use serde::{Deserialize, Serialize};

use crate::{
    Error, Result,
    input::{check_finite, check_len, check_times},
};

/// Monotone map from protophase `theta` to phase `phi`:
///
/// $$\phi = 2\pi\\,\big(k + F(\theta - 2\pi k)\big), \quad k = \lfloor \theta / 2\pi \rfloor$$
///
/// `F` is tabulated on `K` uniform knots `theta_i = 2 pi i / (K - 1)` with
/// `F_0 = 0`, `F_{K-1} = 1`, non-decreasing, and interpolated linearly (which
/// keeps it monotone and exactly invertible). Peaks (`theta = 0 mod 2 pi`) stay
/// at `phi = 0 mod 2 pi`; valleys move to [`PhaseMap::valley_phase`].
/// [`PhaseMap::fit`] sets `F` to the mean fraction of a cycle's time elapsed
/// at each protophase, so that `phi` advances uniformly in time on average.
///
/// Deserialization validates the table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "PhaseMapTable", into = "PhaseMapTable")]
pub struct PhaseMap {
    f: Vec<f64>,
    cycles: usize,
}

/// Serialized form of [`PhaseMap`].
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct PhaseMapTable {
    /// `F` at the knots.
    knots: Vec<f64>,
    /// Cycles the table was fitted on (0 for the identity).
    cycles: usize,
}

impl TryFrom<PhaseMapTable> for PhaseMap {
    type Error = Error;
    fn try_from(t: PhaseMapTable) -> Result<Self> {
        PhaseMap::from_knots(t.knots, t.cycles)
    }
}

impl From<PhaseMap> for PhaseMapTable {
    fn from(m: PhaseMap) -> Self {
        PhaseMapTable {
            knots: m.f,
            cycles: m.cycles,
        }
    }
}

impl PhaseMap {
    /// The identity map `phi = theta` (the raw-protophase option).
    pub fn identity() -> Self {
        PhaseMap {
            f: vec![0.0, 1.0],
            cycles: 0,
        }
    }

    /// A map from a table of `F` at uniform knots on `[0, 2 pi]`.
    ///
    /// Errors: [`Error::InvalidMap`] unless there are at least 2 finite,
    /// non-decreasing values with `F_0 = 0` and `F_{K-1} = 1`.
    #[allow(clippy::float_cmp)] // the end values are exact by definition
    pub fn from_knots(f: Vec<f64>, cycles: usize) -> Result<Self> {
        let bad = |index, reason| Err(Error::InvalidMap { index, reason });
        if f.len() < 2 {
            return bad(f.len(), "need at least 2 knots");
        }
        if let Some(i) = f.iter().position(|v| !v.is_finite()) {
            return bad(i, "not finite");
        }
        if f[0] != 0.0 {
            return bad(0, "F(0) must be 0");
        }
        if f[f.len() - 1] != 1.0 {
            return bad(f.len() - 1, "F(2 pi) must be 1");
        }
        if let Some(i) = f.windows(2).position(|w| w[1] < w[0]) {
            return bad(i + 1, "F must not decrease");
        }
        Ok(PhaseMap { f, cycles })
    }

    /// Fits the map over the steady cycles of several demonstrations, each
    /// given as `(t, theta)`: sample times and a protophase that never
    /// decreases and steps by less than `2 pi` per sample ([`crate::protophase`]
    /// steps by at most `pi`).
    ///
    /// A demonstration contributes every complete cycle `k`, the span
    /// `[2 pi k, 2 pi (k + 1))` with `theta_0 < 2 pi k` and
    /// `theta_{n-1} >= 2 pi (k + 1)` (so a start held at a multiple of
    /// `2 pi` does not count its rest). With `t_k(theta)` the time at which
    /// the protophase first reaches `theta` (linear between samples),
    ///
    /// $$F(\vartheta_i) = \frac{1}{C} \sum_{\text{cycles}}
    ///   \frac{t_k(2\pi k + \vartheta_i) - t_k(2\pi k)}{t_k(2\pi (k + 1)) - t_k(2\pi k)}$$
    ///
    /// averaged over all `C` cycles of all demonstrations with equal weight.
    ///
    /// Errors: [`Error::InvalidConfig`] for `knots < 2`, input errors
    /// (lengths, finiteness, time order, [`Error::BadProtophaseStep`]), each
    /// tagged with its demonstration, and [`Error::NoSteadyCycle`] when no
    /// demonstration holds a complete cycle.
    pub fn fit(demos: &[(&[f64], &[f64])], knots: usize) -> Result<Self> {
        check_knots(knots)?;
        if demos.is_empty() {
            return Err(Error::NoDemos);
        }
        // Each demonstration's cycles on its own, in parallel, joined in
        // input order; the first error in input order is reported.
        let per_demo: Vec<Result<Vec<Vec<f64>>>> = demos
            .par_iter()
            .map(|&(t, theta)| cycles_of(t, theta, knots))
            .collect();
        let mut fractions: Vec<Vec<f64>> = Vec::new();
        for (m, cycles) in per_demo.into_iter().enumerate() {
            fractions.extend(cycles.map_err(|e| e.in_demo(m))?);
        }
        Self::from_cycles(&fractions, knots, demos.len())
    }

    /// The map of the cycles' time fractions ([`cycles_of`]) of `demos`
    /// demonstrations, `knots` per cycle: their mean at each knot, made
    /// non-decreasing from 0 to 1.
    pub(crate) fn from_cycles(fractions: &[Vec<f64>], knots: usize, demos: usize) -> Result<Self> {
        let cycles = fractions.len();
        if cycles == 0 {
            return Err(Error::NoSteadyCycle { demos });
        }
        // The mean over cycles at each knot. (A trimmed mean was tried: it
        // resists one transition cycle but sharpens the map of irregular
        // gait cycles until kernels go unvisited; the mean was better on
        // every experiment.)
        let c = cycles as f64;
        let mut level = 0.0;
        let mut f: Vec<f64> = (0..knots)
            .map(|i| {
                let mean = fractions.iter().map(|fr| fr[i]).sum::<f64>() / c;
                level = mean.clamp(level, 1.0);
                level
            })
            .collect();
        f[0] = 0.0;
        f[knots - 1] = 1.0;
        Ok(PhaseMap { f, cycles })
    }

    /// `F` at the knots `2 pi i / (K - 1)`.
    pub fn knots(&self) -> &[f64] {
        &self.f
    }

    /// Number of cycles the map was fitted on (0 for the identity).
    pub fn cycles(&self) -> usize {
        self.cycles
    }

    /// `true` if `F` is the identity.
    pub fn is_identity(&self) -> bool {
        let k = (self.f.len() - 1) as f64;
        self.f
            .iter()
            .enumerate()
            .all(|(i, v)| (v - i as f64 / k).abs() <= 4.0 * f64::EPSILON)
    }

    /// `F(r)` for `r` in `[0, 2 pi]`.
    #[inline(always)]
    fn f_of(&self, r: f64) -> f64 {
        let segments = self.f.len() - 1;
        let u = (r / TAU).clamp(0.0, 1.0) * segments as f64;
        // `u` is at least 0 (or NaN, which casts to 0 either way): the cast
        // truncates as `floor` would. Indices below 2^63 convert through
        // `i64` (one instruction each way, unlike `usize`) to the same
        // values.
        let i = (u as i64 as usize).min(segments - 1);
        let s = u - i as i64 as f64;
        self.f[i] + s * (self.f[i + 1] - self.f[i])
    }

    /// Phase of a protophase, `phi = 2 pi (k + F(theta mod 2 pi))`. NaN maps to NaN.
    #[inline]
    pub fn map(&self, theta: f64) -> f64 {
        let k = floor(theta / TAU);
        let r = theta - TAU * k;
        TAU * (k + self.f_of(r))
    }

    /// [`PhaseMap::map`] of every value in place, then `+ shift` if given:
    /// each value's bits as `map(theta)` (and `map(theta) + shift`) one at
    /// a time.
    pub(crate) fn map_all(&self, values: &mut [f64], shift: Option<f64>) {
        match shift {
            Some(s) => self.map_each(values, |phi| phi + s),
            None => self.map_each(values, |phi| phi),
        }
    }

    /// `then(map(theta))` in place, the turn `floor(theta / 2 pi)` kept from
    /// value to value: it is the previous value's turn `k` while
    /// `k <= theta / 2 pi < k + 1` (exact comparisons with an integer `k`),
    /// except at a zero, whose sign `floor` keeps (`k` is kept as `+0`,
    /// never `-0`). A non-decreasing protophase changes turn once a cycle.
    /// `F` is read as one `(F_i, F_{i+1} - F_i)` pair per segment, the
    /// difference [`PhaseMap::map`] forms per value formed once.
    #[inline(always)]
    fn map_each(&self, values: &mut [f64], then: impl Fn(f64) -> f64) {
        let pairs: Vec<(f64, f64)> = self.f.windows(2).map(|w| (w[0], w[1] - w[0])).collect();
        let last = pairs.len().saturating_sub(1);
        let segments = pairs.len() as f64;
        let (mut k, mut next) = (f64::NAN, f64::NAN);
        for v in values {
            let q = *v / TAU;
            let turn = if q >= k && q < next && q != 0.0 {
                k
            } else {
                let f = floor(q);
                k = f + 0.0;
                next = k + 1.0;
                f
            };
            let r = *v - TAU * turn;
            // As in `f_of`.
            let u = (r / TAU).clamp(0.0, 1.0) * segments;
            let i = (u as i64 as usize).min(last);
            let s = u - i as i64 as f64;
            let Some(&(f, df)) = pairs.get(i) else {
                continue;
            };
            *v = then(TAU * (turn + (f + s * df)));
        }
    }

    /// Protophase of a phase: the inverse of [`PhaseMap::map`]. Where `F` is
    /// flat (a protophase span that no cycle spent time in) the smallest
    /// protophase is returned.
    pub fn unmap(&self, phi: f64) -> f64 {
        let k = (phi / TAU).floor();
        let target = (phi / TAU - k).clamp(0.0, 1.0);
        let segments = self.f.len() - 1;
        // First knot with F > target; the segment ends there.
        let hi = self.f.partition_point(|&v| v <= target).clamp(1, segments);
        let lo = hi - 1;
        let df = self.f[hi] - self.f[lo];
        let s = if df > 0.0 {
            ((target - self.f[lo]) / df).clamp(0.0, 1.0)
        } else {
            0.0
        };
        TAU * (k + (lo as f64 + s) / segments as f64)
    }

    /// Phase of the valleys, `phi_v = 2 pi F(pi)` (`pi` for the identity).
    pub fn valley_phase(&self) -> f64 {
        TAU * self.f_of(PI)
    }
}

/// `x.floor()` without the library call that the baseline x86-64 build
/// makes for it (it has no rounding instruction): the same value, and the
/// same sign of a zero, for every input. Below $2^{52}$ in magnitude the
/// truncation through `i64` is exact; from there on every value is an
/// integer already (or infinite or NaN).
#[inline]
fn floor(x: f64) -> f64 {
    if x.abs() < 4_503_599_627_370_496.0 {
        let t = x as i64 as f64;
        let f = if t > x { t - 1.0 } else { t };
        if f == 0.0 { 0.0f64.copysign(x) } else { f }
    } else {
        x.floor()
    }
}

/// The knot count of [`PhaseMap::fit`] in `[2, 65536]`.
pub(crate) fn check_knots(knots: usize) -> Result<()> {
    if (2..=1 << 16).contains(&knots) {
        Ok(())
    } else {
        Err(Error::InvalidConfig {
            field: "map_knots",
            value: knots as f64,
            reason: "must lie in [2, 65536]",
        })
    }
}

/// The time fractions of every complete cycle of one `(t, theta)` pair of
/// [`PhaseMap::fit`] (one vector of `knots` fractions per cycle), after
/// checking it.
pub(crate) fn cycles_of(t: &[f64], theta: &[f64], knots: usize) -> Result<Vec<Vec<f64>>> {
    check_fit_input(t, theta)?;
    let mut cycles = Vec::new();
    collect_cycles(t, theta, knots, &mut cycles);
    Ok(cycles)
}

/// [`cycles_of`] for a protophase made by [`crate::protophase`] from a
/// validated input, read over a range of its samples: such a pair always
/// passes [`cycles_of`]'s checks (the times are a validated input's, the
/// protophase is finite, since [`crate::protophase`] rejects one that is
/// not, never decreases and steps by at most `pi`), so only an empty range
/// is an error, the one [`cycles_of`] reports for it.
pub(crate) fn protophase_cycles(t: &[f64], theta: &[f64], knots: usize) -> Result<Vec<Vec<f64>>> {
    if t.is_empty() {
        return Err(Error::Empty { name: "t" });
    }
    let mut cycles = Vec::new();
    collect_cycles(t, theta, knots, &mut cycles);
    Ok(cycles)
}

/// Checks one `(t, theta)` pair for [`PhaseMap::fit`].
fn check_fit_input(t: &[f64], theta: &[f64]) -> Result<()> {
    if t.is_empty() {
        return Err(Error::Empty { name: "t" });
    }
    check_times("t", t)?;
    check_len("theta", t.len(), theta)?;
    check_finite("theta", theta)?;
    match theta
        .windows(2)
        .position(|w| !(w[1] - w[0] >= 0.0 && w[1] - w[0] < TAU))
    {
        Some(i) => Err(Error::BadProtophaseStep {
            index: i + 1,
            step: theta[i + 1] - theta[i],
        }),
        None => Ok(()),
    }
}

/// Adds the time fractions of every complete cycle of one demonstration to
/// `out` (one vector of `knots` fractions per cycle).
fn collect_cycles(t: &[f64], theta: &[f64], knots: usize, out: &mut Vec<Vec<f64>>) {
    // The callers' pairs are as long as each other; both slices cut to one
    // length spare the per-knot index checks of each.
    let n = theta.len().min(t.len());
    let (t, theta) = (&t[..n], &theta[..n]);
    if n < 2 {
        return;
    }
    let first = (theta[0] / TAU).floor() as i64 + 1;
    let last = (theta[n - 1] / TAU).floor() as i64 - 1;
    if last < first {
        return;
    }
    let segments = (knots - 1) as f64;
    // Each knot's offset into a cycle, `2 pi i / (K - 1)`, once per
    // demonstration rather than once per cycle.
    let offsets: Vec<f64> = (0..knots).map(|i| TAU * (i as f64 / segments)).collect();
    let mut times = vec![0.0; knots];
    let mut j = 1;
    for k in first..=last {
        let base = TAU * k as f64;
        for (ti, &offset) in times.iter_mut().zip(&offsets) {
            // Time at which theta first reaches `level`, scanning forward
            // from `j` (levels are visited in increasing order).
            let level = base + offset;
            while j < n - 1 && theta[j] < level {
                j += 1;
            }
            let (a, b) = (theta[j - 1], theta[j]);
            let s = if b > a { (level - a) / (b - a) } else { 1.0 };
            *ti = t[j - 1] + s.clamp(0.0, 1.0) * (t[j] - t[j - 1]);
        }
        let t0 = times[0];
        let span = times[times.len() - 1] - t0;
        out.push(times.iter().map(|ti| (ti - t0) / span).collect());
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The inline floor has the bits of `f64::floor`, zeros' signs, the
    /// ends of the exact range, infinities and NaN included.
    #[test]
    fn floor_is_the_library_floor() {
        let two52 = 4_503_599_627_370_496.0_f64;
        let mut values = vec![
            0.0,
            -0.0,
            0.5,
            -0.5,
            1.0,
            -1.0,
            0.999_999_999_999_999_9,
            -0.999_999_999_999_999_9,
            f64::MIN_POSITIVE,
            -f64::MIN_POSITIVE,
            5e-324,
            -5e-324,
            two52,
            -two52,
            two52 - 0.5,
            -(two52 - 0.5),
            two52 * 2.0 + 2.0,
            f64::MAX,
            f64::MIN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ];
        values.extend((-2000..2000).map(|k| k as f64 * 0.37 + 0.001));
        values.extend((-60..60).map(|k| 3.0 * k as f64 * TAU));
        for x in values {
            assert_eq!(floor(x).to_bits(), x.floor().to_bits(), "{x}");
        }
    }

    /// `F(r)` as interpolated through `usize` indices.
    fn plain_f_of(m: &PhaseMap, r: f64) -> f64 {
        let segments = m.f.len() - 1;
        let u = (r / TAU).clamp(0.0, 1.0) * segments as f64;
        let i = (u as usize).min(segments - 1);
        let s = u - i as f64;
        m.f[i] + s * (m.f[i + 1] - m.f[i])
    }

    /// The map through `i64` indices has the `usize` interpolation's bits
    /// on the identity, a 3-knot and a 256-knot table, at knots, between
    /// them, at both ends, past them and at NaN.
    #[test]
    fn map_has_the_plain_bits() {
        let skew: Vec<f64> = (0..256).map(|i| (i as f64 / 255.0).powf(1.3)).collect();
        for m in [
            PhaseMap::identity(),
            PhaseMap::from_knots(vec![0.0, 0.7, 1.0], 1).unwrap(),
            PhaseMap::from_knots(skew, 9).unwrap(),
        ] {
            let segments = (m.f.len() - 1) as f64;
            let mut values = vec![-0.0, 0.0, TAU, -TAU, 1e-300, f64::NAN, 1e17, -1e17];
            values.extend((0..=1024).map(|i| TAU * i as f64 / 1024.0));
            values.extend((0..=4 * 255).map(|i| TAU * (i as f64 / 4.0) / segments));
            values.extend((-3000..3000).map(|i| i as f64 * 0.011 + 1e-7));
            for th in values {
                let k = floor(th / TAU);
                let want = TAU * (k + plain_f_of(&m, th - TAU * k));
                assert_eq!(m.map(th).to_bits(), want.to_bits(), "{th}");
            }
            assert_eq!(
                m.valley_phase().to_bits(),
                (TAU * plain_f_of(&m, PI)).to_bits()
            );
        }
    }

    /// Mapping in place with the turn kept from value to value has
    /// `map`'s bits (and `map(theta) + shift`'s): rising, falling and
    /// jumping values, zeros of both signs after values of the first turn
    /// and of the turn below, turn ends, huge values, infinities and NaN.
    #[test]
    fn map_all_has_the_bits_of_map() {
        let m = PhaseMap::from_knots(vec![0.0, 0.1, 0.15, 0.5, 0.5, 0.8, 1.0], 3).unwrap();
        let two53 = 9_007_199_254_740_992.0_f64;
        let mut values: Vec<f64> = (-400..900).map(|i| i as f64 * 0.05).collect();
        values.extend((0..300).rev().map(|i| i as f64 * 0.07 - 5.0));
        values.extend([
            0.3, -0.0, 0.2, 0.0, -0.0, -0.1, -0.0, 0.0, 0.5, -0.0, 7.0, -0.0,
        ]);
        values.extend([
            TAU,
            TAU,
            f64::from_bits(TAU.to_bits() - 1),
            -TAU,
            -TAU * 0.5,
        ]);
        values.extend([two53 * TAU, two53 * TAU + 2.0 * TAU, -two53 * TAU, 1e300]);
        values.extend([
            f64::INFINITY,
            f64::INFINITY,
            f64::NAN,
            1.0,
            f64::NEG_INFINITY,
            2.0,
        ]);
        for shift in [None, Some(0.0), Some(-TAU), Some(3.0 * TAU)] {
            let mut mapped = values.clone();
            m.map_all(&mut mapped, shift);
            for (th, got) in values.iter().zip(&mapped) {
                let want = shift.map_or(m.map(*th), |s| m.map(*th) + s);
                assert_eq!(got.to_bits(), want.to_bits(), "{th} {shift:?}");
            }
        }
    }

    /// A protophase's cycles read without the checks are the checked
    /// cycles, and both are the time fractions at levels
    /// `2 pi k + 2 pi (i / (K - 1))` formed per cycle; an empty range is
    /// the checked path's error.
    #[test]
    fn protophase_cycles_are_the_checked_cycles() {
        let n = 3000;
        let t: Vec<f64> = (0..n)
            .map(|j| 0.004 * j as f64 + 1e-3 * (j as f64).sin())
            .collect();
        let theta: Vec<f64> = t
            .iter()
            .map(|&ti| TAU * ti / 0.9 + 0.4 * (TAU * ti / 0.9).sin().max(0.0))
            .collect();
        for knots in [2, 3, 256] {
            for (lo, hi) in [(0, n), (40, n - 40), (700, 1400)] {
                let (t, theta) = (&t[lo..hi], &theta[lo..hi]);
                let checked = cycles_of(t, theta, knots).unwrap();
                assert_eq!(protophase_cycles(t, theta, knots).unwrap(), checked);
                // The levels formed per cycle, as the fit defines them.
                let segments = (knots - 1) as f64;
                let first = (theta[0] / TAU).floor() as i64 + 1;
                let last = (theta[theta.len() - 1] / TAU).floor() as i64 - 1;
                assert_eq!(checked.len() as i64, last - first + 1);
                for (c, k) in checked.iter().zip(first..) {
                    let times: Vec<f64> = (0..knots)
                        .map(|i| {
                            let level = TAU * k as f64 + TAU * (i as f64 / segments);
                            let j = theta.partition_point(|&v| v < level).max(1);
                            let (a, b) = (theta[j - 1], theta[j]);
                            let s = if b > a { (level - a) / (b - a) } else { 1.0 };
                            t[j - 1] + s.clamp(0.0, 1.0) * (t[j] - t[j - 1])
                        })
                        .collect();
                    let span = times[knots - 1] - times[0];
                    for (f, ti) in c.iter().zip(&times) {
                        assert_eq!(f.to_bits(), ((ti - times[0]) / span).to_bits());
                    }
                }
            }
        }
        assert_eq!(
            protophase_cycles(&[], &[], 256),
            Err(Error::Empty { name: "t" })
        );
        assert_eq!(cycles_of(&[], &[], 256), Err(Error::Empty { name: "t" }));
    }

    #[test]
    fn identity_maps_and_unmaps_exactly() {
        let m = PhaseMap::identity();
        assert!(m.is_identity());
        for th in [-7.3, -PI, 0.0, 0.4, PI, 6.0, 40.1] {
            assert!((m.map(th) - th).abs() < 1e-12, "{th}");
            assert!((m.unmap(th) - th).abs() < 1e-12, "{th}");
        }
        assert!((m.valley_phase() - PI).abs() < 1e-15);
    }

    #[test]
    fn table_invariants_are_checked() {
        assert!(PhaseMap::from_knots(vec![0.0], 0).is_err());
        assert!(PhaseMap::from_knots(vec![0.1, 1.0], 0).is_err());
        assert!(PhaseMap::from_knots(vec![0.0, 0.9], 0).is_err());
        assert!(PhaseMap::from_knots(vec![0.0, 0.6, 0.5, 1.0], 0).is_err());
        assert!(PhaseMap::from_knots(vec![0.0, f64::NAN, 1.0], 0).is_err());
        let m = PhaseMap::from_knots(vec![0.0, 0.7, 1.0], 1).unwrap();
        assert!((m.valley_phase() - 0.7 * TAU).abs() < 1e-12);
    }

    #[test]
    fn unmap_inverts_a_skewed_map() {
        let m = PhaseMap::from_knots(vec![0.0, 0.1, 0.15, 0.5, 0.5, 0.8, 1.0], 3).unwrap();
        for i in 0..200 {
            let th = -10.0 + 0.13 * i as f64;
            let back = m.unmap(m.map(th));
            // Exact except inside the flat knot span [3, 4] of F.
            let r = th.rem_euclid(TAU) / TAU * 6.0;
            if !(3.0..=4.0).contains(&r) {
                assert!((back - th).abs() < 1e-12, "{th} -> {back}");
            }
            assert!(m.map(back) - m.map(th) < 1e-12);
        }
    }

    #[test]
    fn fit_recovers_a_known_warp() {
        // theta(t) within each cycle: theta = 2 pi g(s), s the time fraction,
        // g(s) = s + 0.1 sin(2 pi s) / (2 pi) ... with F = g^{-1}.
        let g = |s: f64| s + 0.12 * (TAU * s).sin() / TAU;
        let n = 4000;
        let t: Vec<f64> = (0..n).map(|j| j as f64 * 0.005).collect();
        let period = 1.3;
        let theta: Vec<f64> = t
            .iter()
            .map(|&ti| {
                let c = (ti / period + 0.3).floor();
                let s = ti / period + 0.3 - c;
                TAU * (c + g(s))
            })
            .collect();
        let m = PhaseMap::fit(&[(&t, &theta)], 129).unwrap();
        assert_eq!(m.cycles(), 14);
        for (i, &f) in m.knots().iter().enumerate() {
            let th = i as f64 / 128.0;
            // g(F) = theta / 2 pi.
            assert!((g(f) - th).abs() < 2e-4, "knot {i}: {f}");
        }
        assert!(matches!(
            PhaseMap::fit(&[(&t[..100], &theta[..100])], 129),
            Err(Error::NoSteadyCycle { demos: 1 })
        ));
        let back: Vec<f64> = theta.iter().rev().copied().collect();
        assert!(matches!(
            PhaseMap::fit(&[(&t, &back)], 129),
            Err(Error::Demo { index: 0, .. })
        ));
    }
}
