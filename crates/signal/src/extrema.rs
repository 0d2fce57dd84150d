//! Peaks and valleys: alternating, prominence-gated, relocated, sub-sample.
//!
//! Detection runs per cyclic stretch on the detrended signal $d$ as a
//! hysteresis (zig-zag) search: a running maximum becomes a peak once $d$ has
//! fallen more than the local threshold
//! $$\delta_i = p \cdot 2 \max(a_i,\\; f\\,\tilde a)$$
//! below it, then the running minimum becomes a valley once $d$ has risen
//! $\delta_i$ above it, and so on ($a_i$ the local amplitude, $\tilde a$ its median
//! over the cyclic stretches, $p$ = `min_prominence`, $f$ = `amplitude_floor`).
//! So peaks and valleys alternate by construction and every swing is
//! prominent. Two peak candidates without a qualifying valley between are
//! merged (the higher kept) only when closer than `merge_fraction` periods;
//! farther apart, the minimum between them (if it dips at least $\delta/2$) is
//! inserted as a valley (a knee angle has two valleys per stride). Valleys
//! likewise.
//!
//! Then: an extremum at the edge of a stretch is judged by its inner side
//! (kept if the signal turns back by at least $\delta/4$ there or its velocity
//! is below `edge_velocity` $\cdot \omega a$); pairs of consecutive extrema
//! closer than `min_spacing` periods are removed, smallest swing first
//! (step-like glitches); each extremum is relocated to the extreme of the smoothed,
//! non-detrended signal within `relocate_fraction` periods (between its
//! neighbours), and placed between samples by the parabola through its
//! three samples.

use std::cell::Cell;

use crate::stretches::Stretch;
use crate::util::{median_in_place, median_of_slice, parabola_vertex, with_buffer};

/// A peak or valley at sub-sample precision.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Extremum {
    /// Sample index nearest the extremum (on the smoothed signal).
    pub index: usize,
    /// Sub-sample time from the parabola through the three samples.
    pub t: f64,
    /// Sub-sample value of the smoothed, non-detrended signal.
    pub value: f64,
}

/// Relative parameters of the extrema search (see the module doc).
#[derive(Debug, Clone, Copy)]
pub(crate) struct ExtremaParams {
    pub(crate) min_prominence: f64,
    pub(crate) amplitude_floor: f64,
    pub(crate) merge_fraction: f64,
    pub(crate) min_spacing: f64,
    pub(crate) relocate_fraction: f64,
    pub(crate) edge_velocity: f64,
}

/// The signals the search looks at, all of one length.
pub(crate) struct Signals<'a> {
    pub(crate) t: &'a [f64],
    pub(crate) position: &'a [f64],
    pub(crate) velocity: &'a [f64],
    pub(crate) detrended: &'a [f64],
    pub(crate) local_amplitude: &'a [f64],
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Peak,
    Valley,
}

impl Kind {
    fn other(self) -> Self {
        match self {
            Kind::Peak => Kind::Valley,
            Kind::Valley => Kind::Peak,
        }
    }
}

#[derive(Debug, Clone, Copy)]
struct Raw {
    index: usize,
    kind: Kind,
}

/// Peaks and valleys of the cyclic stretches, in time order.
pub(crate) fn find_extrema(
    sig: &Signals<'_>,
    period: f64,
    stretches: &[Stretch],
    p: &ExtremaParams,
) -> (Vec<Extremum>, Vec<Extremum>) {
    let a_med = if let [s] = stretches {
        // One stretch: its amplitudes read in place.
        median_of_slice(&sig.local_amplitude[s.start..=s.end])
    } else {
        let mut inside: Vec<f64> =
            Vec::with_capacity(stretches.iter().map(|s| s.end + 1 - s.start).sum());
        for s in stretches {
            inside.extend_from_slice(&sig.local_amplitude[s.start..=s.end]);
        }
        median_in_place(&mut inside)
    };
    let floor = p.amplitude_floor * if a_med.is_finite() { a_med } else { 0.0 };
    // The local thresholds of every sample, mapped once, into this
    // thread's buffer (kept from call to call; filled before it is read).
    thread_local! {
        static THRESHOLDS: Cell<Vec<f64>> = const { Cell::new(Vec::new()) };
    }
    with_buffer(&THRESHOLDS, |thresholds| {
        cyclic_simd::vectorized(
            #[inline(always)]
            || {
                thresholds.extend(
                    sig.local_amplitude
                        .iter()
                        .map(|a| p.min_prominence * 2.0 * a.max(floor)),
                );
            },
        );
        search(sig, period, stretches, p, floor, thresholds)
    })
}

/// [`find_extrema`] with the local thresholds `thresholds` and the
/// amplitude floor `floor`.
#[inline(always)]
fn search(
    sig: &Signals<'_>,
    period: f64,
    stretches: &[Stretch],
    p: &ExtremaParams,
    floor: f64,
    thresholds: &[f64],
) -> (Vec<Extremum>, Vec<Extremum>) {
    let thr = |i: usize| thresholds[i];
    let climb = all_positive(thresholds);
    let omega = 2.0 * std::f64::consts::PI / period;
    let mut all: Vec<Raw> = Vec::new();
    for s in stretches {
        let mut raw = zigzag(sig, period, (s.start, s.end), p, &thr, climb);
        let edge_ok = |r: &Raw, towards_end: bool| -> bool {
            let i = r.index;
            let range = if towards_end { i..=s.end } else { s.start..=i };
            let d = &sig.detrended[range];
            let turn = match r.kind {
                Kind::Peak => sig.detrended[i] - d.iter().copied().fold(f64::INFINITY, f64::min),
                Kind::Valley => {
                    d.iter().copied().fold(f64::NEG_INFINITY, f64::max) - sig.detrended[i]
                }
            };
            let slow = sig.velocity[i].abs()
                <= p.edge_velocity * omega * sig.local_amplitude[i].max(floor);
            turn >= 0.25 * thr(i) || slow
        };
        if raw.first().is_some_and(|r| !edge_ok(r, false)) {
            raw.remove(0);
        }
        if raw.last().is_some_and(|r| !edge_ok(r, true)) {
            raw.pop();
        }
        remove_close_pairs(sig, &mut raw, period * p.min_spacing);
        all.extend(raw);
    }
    relocate(sig, &all, period * p.relocate_fraction)
}

/// Whether every threshold's half is positive (so [`Run::follow`] may
/// climb: the insertion rule compares a swing with half the threshold, and
/// the smallest subnormal threshold halves to 0).
fn all_positive(thresholds: &[f64]) -> bool {
    cyclic_simd::vectorized(
        #[inline(always)]
        || thresholds.iter().fold(true, |ok, &v| ok & (0.5 * v > 0.0)),
    )
}

/// Hysteresis search on `d[start..=end]`; the pending candidate at the end is
/// emitted too (the edge rule judges it). `climb`: every threshold is
/// positive ([`Run::climb`]).
fn zigzag(
    sig: &Signals<'_>,
    period: f64,
    (start, end): (usize, usize),
    p: &ExtremaParams,
    thr: &impl Fn(usize) -> f64,
    climb: bool,
) -> Vec<Raw> {
    let d = sig.detrended;
    let mut out = Vec::new();
    let (mut mx, mut mn) = (start, start);
    // Until the first swing: the running maximum and minimum.
    let mut first: Option<(Kind, usize)> = None;
    for i in start..end + 1 {
        if d[i] > d[mx] {
            mx = i;
        }
        if d[i] < d[mn] {
            mn = i;
        }
        if d[i] < d[mx] - thr(mx) {
            out.push(Raw {
                index: mx,
                kind: Kind::Peak,
            });
            first = Some((Kind::Valley, i));
            break;
        } else if d[i] > d[mn] + thr(mn) {
            out.push(Raw {
                index: mn,
                kind: Kind::Valley,
            });
            first = Some((Kind::Peak, i));
            break;
        }
    }
    let Some((mut kind, mut at)) = first else {
        return out;
    };
    let run = Run {
        d,
        t: sig.t,
        merge: p.merge_fraction * period,
        end,
        climb,
    };
    // One kind looked for at a time, each search with its comparisons
    // fixed.
    loop {
        let next = match kind {
            Kind::Peak => run.follow::<true>(at, thr, &mut out),
            Kind::Valley => run.follow::<false>(at, thr, &mut out),
        };
        match next {
            Some(i) => (kind, at) = (kind.other(), i),
            None => return out,
        }
    }
}

/// The signals and limits of one stretch's hysteresis search.
struct Run<'a> {
    d: &'a [f64],
    t: &'a [f64],
    merge: f64,
    end: usize,
    /// Every threshold is positive: a rising run is followed to its top
    /// in one step ([`Run::climb`]).
    climb: bool,
}

impl Run<'_> {
    /// Looks for a peak (`PEAK`, maximising `d`) or a valley (maximising
    /// `-d`) from the candidate `at` on; returns the sample where `d` has
    /// turned back by the candidate's threshold (the candidate emitted, the
    /// other kind looked for from there), or `None` at the end of the
    /// stretch (the pending candidate emitted).
    #[inline(always)]
    fn follow<const PEAK: bool>(
        &self,
        at: usize,
        thr: &impl Fn(usize) -> f64,
        out: &mut Vec<Raw>,
    ) -> Option<usize> {
        let (d, t) = (self.d, self.t);
        let kind = if PEAK { Kind::Peak } else { Kind::Valley };
        let f = |v: f64| if PEAK { v } else { -v };
        // The candidate, the deepest point since it on the other side (for
        // the insertion rule) and their values; from the candidate's
        // threshold, the level below which the turn is taken (`f_cand -
        // thr`) and the dip the insertion rule asks for (`0.5 thr`), formed
        // once per candidate.
        let (mut cand, mut dip) = (at, at);
        let (mut f_cand, mut f_dip) = (f(d[at]), f(d[at]));
        let thr_at = thr(at);
        let (mut limit, mut half) = (f_cand - thr_at, 0.5 * thr_at);
        let stretch = d.get(..self.end + 1).unwrap_or(&[]);
        let mut i = at + 1;
        while let Some(&v) = stretch.get(i) {
            let mut fi = f(v);
            if fi > f_cand {
                // While the signal keeps rising the dip is the candidate and
                // the swing test fails before the times are read.
                if f_cand - f_dip >= half && t[i] - t[cand] > self.merge {
                    insert(out, cand, dip, kind);
                }
                if self.climb {
                    (i, fi) = climb::<PEAK>(stretch, i, fi);
                }
                (cand, dip) = (i, i);
                (f_cand, f_dip) = (fi, fi);
                let thr_i = thr(i);
                (limit, half) = (fi - thr_i, 0.5 * thr_i);
            } else if fi < f_dip {
                (i, fi) = descend::<PEAK>(stretch, i, fi, limit);
                (dip, f_dip) = (i, fi);
            }
            if fi < limit {
                out.push(Raw { index: cand, kind });
                return Some(i);
            }
            i += 1;
        }
        out.push(Raw { index: cand, kind });
        None
    }
}

/// The end of the falling run of `d` from the new dip `from` (value
/// `f_from`, `PEAK` as in [`Run::follow`]): the last sample of the run, or
/// the first below `limit` (where the search turns), and its value. Every
/// sample on the way is below the dip before it, so below the candidate:
/// it becomes the dip and, above `limit`, does nothing else.
#[inline(always)]
fn descend<const PEAK: bool>(d: &[f64], from: usize, f_from: f64, limit: f64) -> (usize, f64) {
    let f = |v: f64| if PEAK { v } else { -v };
    let (mut low, mut f_low) = (from, f_from);
    if f_low < limit {
        return (low, f_low);
    }
    for &v in d.get(from + 1..).unwrap_or(&[]) {
        let fv = f(v);
        if fv < f_low {
            (low, f_low) = (low + 1, fv);
            if fv < limit {
                break;
            }
        } else {
            break;
        }
    }
    (low, f_low)
}

/// The top of the rising run of `d` from the candidate `from` (value
/// `f_from`, `PEAK` as in [`Run::follow`]): the last sample before `f(d)`
/// stops rising, and its value. With positive thresholds every sample on
/// the way would become the candidate and do nothing else: its dip is
/// itself, so the insertion rule's swing `0` is short of half a positive
/// threshold, and `f_i < f_i - thr_i` never holds.
#[inline(always)]
fn climb<const PEAK: bool>(d: &[f64], from: usize, f_from: f64) -> (usize, f64) {
    let f = |v: f64| if PEAK { v } else { -v };
    let (mut top, mut f_top) = (from, f_from);
    for &v in d.get(from + 1..).unwrap_or(&[]) {
        let fv = f(v);
        if fv > f_top {
            (top, f_top) = (top + 1, fv);
        } else {
            break;
        }
    }
    (top, f_top)
}

/// Emits the candidate `cand` of `kind` and the dip `dip` after it (of the
/// other kind), both kept by the insertion rule.
#[inline(always)]
fn insert(out: &mut Vec<Raw>, cand: usize, dip: usize, kind: Kind) {
    out.push(Raw { index: cand, kind });
    out.push(Raw {
        index: dip,
        kind: kind.other(),
    });
}

/// Removes pairs of consecutive extrema closer than `min_gap` in time,
/// smallest swing first, so alternation is kept.
fn remove_close_pairs(sig: &Signals<'_>, raw: &mut Vec<Raw>, min_gap: f64) {
    loop {
        let mut worst: Option<(usize, f64)> = None;
        for k in 0..raw.len().saturating_sub(1) {
            let (a, b) = (raw[k].index, raw[k + 1].index);
            if sig.t[b] - sig.t[a] < min_gap {
                let swing = (sig.detrended[a] - sig.detrended[b]).abs();
                if worst.is_none_or(|(_, w)| swing < w) {
                    worst = Some((k, swing));
                }
            }
        }
        match worst {
            Some((k, _)) => {
                raw.drain(k..k + 2);
            }
            None => return,
        }
    }
}

/// Moves each extremum to the extreme of the smoothed signal within `reach`
/// (strictly between its neighbours) and refines it by a parabola.
fn relocate(sig: &Signals<'_>, raw: &[Raw], reach: f64) -> (Vec<Extremum>, Vec<Extremum>) {
    let (t, s) = (sig.t, sig.position);
    let n = t.len();
    let mut peaks = Vec::new();
    let mut valleys = Vec::new();
    let mut prev: Option<usize> = None;
    for (k, r) in raw.iter().enumerate() {
        let lo_bound = prev.map_or(0, |p| p + 1);
        let hi_bound = raw.get(k + 1).map_or(n - 1, |q| q.index.saturating_sub(1));
        let ti = t[r.index];
        // The distances from `ti` grow monotonically away from it (`t`
        // increases, rounding is monotone): the samples within reach are
        // found by bisection.
        let lo = lo_bound.min(r.index)
            + t[lo_bound.min(r.index)..r.index].partition_point(|&tj| ti - tj > reach);
        let hi = r.index
            + t[r.index + 1..=hi_bound.max(r.index)].partition_point(|&tj| tj - ti <= reach);
        let best = match r.kind {
            Kind::Peak => extreme_in(s, lo, hi, r.index, |a, b| a > b),
            Kind::Valley => extreme_in(s, lo, hi, r.index, |a, b| a < b),
        };
        if prev.is_some_and(|p| best <= p) {
            continue;
        }
        prev = Some(best);
        let (te, ve) = if best > 0 && best + 1 < n {
            parabola_vertex(
                [t[best - 1], t[best], t[best + 1]],
                [s[best - 1], s[best], s[best + 1]],
            )
        } else {
            (t[best], s[best])
        };
        let e = Extremum {
            index: best,
            t: te,
            value: ve,
        };
        match r.kind {
            Kind::Peak => peaks.push(e),
            Kind::Valley => valleys.push(e),
        }
    }
    (peaks, valleys)
}

/// The sample of `s[lo..=hi]` that is `better` than all before it, starting
/// from `index`; at an edge of the range that is a slope, not a turn (a
/// translating coordinate): the most extreme local turn inside the range,
/// or `index` if there is none.
#[inline(always)]
fn extreme_in(
    s: &[f64],
    lo: usize,
    hi: usize,
    index: usize,
    better: impl Fn(f64, f64) -> bool,
) -> usize {
    let n = s.len();
    let mut best = index.clamp(lo, hi);
    let mut best_v = s[best];
    for (j, &v) in (lo..hi + 1).zip(&s[lo..hi + 1]) {
        if better(v, best_v) {
            (best, best_v) = (j, v);
        }
    }
    if (best == lo && lo > 0) || (best == hi && hi + 1 < n) {
        // The samples `lo + 1 .. hi` with both neighbours (inside the
        // recording), each as the middle of three.
        let mut found: Option<usize> = None;
        for (j, w) in (lo + 1..).zip(s[lo..hi + 1].windows(3)) {
            let turn = !better(w[0], w[1]) && !better(w[2], w[1]);
            if turn && found.is_none_or(|f| better(w[1], s[f])) {
                found = Some(j);
            }
        }
        best = found.unwrap_or(index);
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    /// [`Run::follow`] as first written: the turn level and the insertion
    /// rule's dip formed from the candidate's threshold at every sample.
    fn follow_reference(
        run: &Run<'_>,
        peak: bool,
        at: usize,
        thr: &[f64],
    ) -> (Option<usize>, Vec<Raw>) {
        let mut out = Vec::new();
        let (d, t, thr) = (run.d, run.t, |i: usize| thr[i]);
        let (kind, sign) = if peak {
            (Kind::Peak, 1.0)
        } else {
            (Kind::Valley, -1.0)
        };
        let f = |v: f64| sign * v;
        let (mut cand, mut dip) = (at, at);
        let (mut f_cand, mut f_dip, mut thr_cand) = (f(d[at]), f(d[at]), thr(at));
        for i in at + 1..run.end + 1 {
            let fi = f(d[i]);
            if fi > f_cand {
                if f_cand - f_dip >= 0.5 * thr_cand && t[i] - t[cand] > run.merge {
                    insert(&mut out, cand, dip, kind);
                }
                (cand, dip) = (i, i);
                (f_cand, f_dip, thr_cand) = (fi, fi, thr(i));
            } else if fi < f_dip {
                dip = i;
                f_dip = fi;
            }
            if fi < f_cand - thr_cand {
                out.push(Raw { index: cand, kind });
                return (Some(i), out);
            }
        }
        out.push(Raw { index: cand, kind });
        (None, out)
    }

    #[test]
    fn follow_turns_where_the_reference_does() {
        // Few distinct levels (ties), a two-dip wave, zero and unit
        // thresholds, irregular times.
        let n = 240;
        let levels = [0.0, 1.0, -1.0, 0.5, 2.0, -0.0, 1.0, -2.5];
        let signals: [Vec<f64>; 2] = [
            (0..n).map(|i| levels[(i * i + 5 * i) % 8]).collect(),
            (0..n)
                .map(|i| {
                    let x = i as f64 * 0.21;
                    x.sin() + 0.6 * (2.0 * x).sin() + 0.05 * ((i * 7) % 5) as f64
                })
                .collect(),
        ];
        let t: Vec<f64> = (0..n)
            .map(|i| i as f64 + 0.4 * ((i * 3) % 4) as f64)
            .collect();
        let key = |v: &[Raw]| v.iter().map(|r| (r.index, r.kind)).collect::<Vec<_>>();
        let mut turns = 0;
        for d in &signals {
            let tiny = f64::from_bits(1);
            for (scale, merge) in [
                (0.0, 0.5),
                (tiny, 0.5),
                (0.3, 3.0),
                (1.0, 12.0),
                (2.5, 40.0),
            ] {
                let thresholds: Vec<f64> = (0..n)
                    .map(|i| scale * (1.0 + ((i * 11) % 3) as f64))
                    .collect();
                let thr = |i: usize| thresholds[i];
                // Climbing only where every threshold's half is positive.
                let climbs: &[bool] = if all_positive(&thresholds) {
                    &[false, true]
                } else {
                    &[false]
                };
                for (end, &climb) in [n - 1, n / 2, 17]
                    .into_iter()
                    .flat_map(|e| climbs.iter().map(move |c| (e, c)))
                {
                    let run = Run {
                        d,
                        t: &t,
                        merge,
                        end,
                        climb,
                    };
                    for at in (0..=end).step_by(7) {
                        let mut fast = Vec::new();
                        let a = run.follow::<true>(at, &thr, &mut fast);
                        let (b, slow) = follow_reference(&run, true, at, &thresholds);
                        assert_eq!((a, key(&fast)), (b, key(&slow)), "peak {at} {end} {scale}");
                        let mut fast = Vec::new();
                        let a = run.follow::<false>(at, &thr, &mut fast);
                        let (b, slow) = follow_reference(&run, false, at, &thresholds);
                        assert_eq!(
                            (a, key(&fast)),
                            (b, key(&slow)),
                            "valley {at} {end} {scale}"
                        );
                        turns += usize::from(a.is_some()) + fast.len();
                    }
                }
            }
        }
        assert!(turns > 500, "{turns}");
    }

    #[test]
    fn the_smallest_subnormal_threshold_does_not_climb() {
        // Its half is 0, which a swing of 0 reaches (the insertion rule).
        assert!(!all_positive(&[1.0, f64::from_bits(1), 2.0]));
        assert!(all_positive(&[1.0, f64::from_bits(2), 2.0]));
        assert!(!all_positive(&[1.0, 0.0]) && !all_positive(&[f64::NAN]));
        assert!(all_positive(&[]));
    }
}
