//! From raw demonstrations to what learning needs: every coordinate analysed
//! with the reference coordinate's window, and one phase per demonstration.

use rayon::prelude::*;

use cyclic_phase::{
    DemoPhase, DemoPhaseInput, PhaseConfig, PhaseEstimator, PhaseInput, PhaseMap, PhaseMethod,
    UnalignedPhase,
};
use cyclic_signal::{
    Analysis, AnalysisConfig, Analyzer, Extremum, Trajectory, check_same_coordinates,
    from_total_order_key, total_order_key,
};

use crate::error::{Error, Result};

/// One demonstration, analysed.
#[derive(Debug, Clone)]
pub struct DemoAnalysis {
    /// Source label (file name).
    pub source: String,
    /// Time stamps (s).
    pub t: Vec<f64>,
    /// Per coordinate, all smoothed with the reference coordinate's rough period.
    pub coordinates: Vec<Analysis>,
    /// The demonstration's phase, shared by all coordinates.
    pub phase: DemoPhase,
}

/// A set of demonstrations, analysed together.
#[derive(Debug, Clone)]
pub struct SetAnalysis {
    /// Coordinate names.
    pub names: Vec<String>,
    /// Index of the phase reference coordinate.
    pub reference: usize,
    /// Per demonstration, in input order.
    pub demos: Vec<DemoAnalysis>,
    /// Mean of the aligned start phases (rad).
    pub mean_initial_phase: f64,
    /// Protophase-to-phase map.
    pub map: PhaseMap,
    /// Phase of the reference coordinate's valleys (rad).
    pub valley_phase: f64,
    /// Phase estimator used.
    pub method: PhaseMethod,
}

impl SetAnalysis {
    /// The reference coordinate's analysis of demonstration `m`.
    pub fn reference_of(&self, m: usize) -> &Analysis {
        &self.demos[m].coordinates[self.reference]
    }

    /// The reference coordinate's peaks of demonstration `m` after its motion
    /// onset: a demonstration that starts at rest at the top of a stroke
    /// shows a peak at its first sample, and the interval from it to the next
    /// peak holds the rest and the ramp, not a cycle.
    pub fn moving_peaks(&self, m: usize) -> Vec<Extremum> {
        let onset = self.demos[m].phase.diagnostics.onset;
        self.reference_of(m)
            .peaks
            .iter()
            .copied()
            .filter(|e| e.index > onset)
            .collect()
    }

    /// Peak-to-peak intervals of [`SetAnalysis::moving_peaks`] inside one
    /// cyclic stretch (s).
    pub fn moving_periods(&self, m: usize) -> Vec<f64> {
        let a = self.reference_of(m);
        let onset = self.demos[m].phase.diagnostics.onset;
        let peaks = &a.peaks;
        peaks
            .windows(2)
            .filter(|w| w[0].index > onset)
            .filter(|w| {
                a.stretches
                    .iter()
                    .any(|s| s.start <= w[0].index && w[1].index <= s.end)
            })
            .map(|w| w[1].t - w[0].t)
            .collect()
    }
}

/// Analyses a set of demonstrations sharing the same coordinates.
///
/// The reference is the one named, or the one with the largest detrended
/// cyclic amplitude summed over the demonstrations among those that do not
/// translate (`largest_amplitude`). Every coordinate of a demonstration is
/// analysed with the reference's rough period, so all share one smoothing
/// window, and the phase is estimated on the reference.
///
/// Choosing the reference takes no extra analyses when the first guess is
/// right: the coordinates are analysed with a provisional reference's rough
/// period (the coordinate whose positions vary most about a line against
/// time, `provisional_reference`), the choice is made from those analyses,
/// and only if it differs is the set analysed again with the chosen one's
/// rough period and the choice confirmed. So the scores come from analyses
/// with one rough period per demonstration rather than each coordinate's own
/// (the same choice on every fixture and test set of the project). A set on
/// which the choice does not settle, or whose provisional reference has no
/// period in some demonstration, is scored from every coordinate analysed
/// with its own rough period. The common case costs one rough period per
/// demonstration and one analysis per coordinate (7 and 21 on the painting
/// set; scoring every coordinate on its own first costs 21 and 35).
pub fn analyze_set(
    demos: &[Trajectory],
    analysis: &AnalysisConfig,
    phase: &PhaseConfig,
    reference: Option<&str>,
) -> Result<SetAnalysis> {
    check_same_coordinates(demos)?;
    let analyzer = Analyzer::new(analysis.clone())?;
    let estimator = PhaseEstimator::new(phase.clone())?;
    let names = demos[0].names().to_vec();
    let (reference, analysed) =
        match reference {
            Some(name) => {
                let r = names.iter().position(|n| n == name).ok_or_else(|| {
                    Error::UnknownReference {
                        name: name.to_owned(),
                        available: names.join(","),
                    }
                })?;
                (r, with_reference(demos, &analyzer, &estimator, r, &names)?)
            }
            None => choose_reference(demos, &analyzer, &estimator, &names)?,
        };
    let (coordinates, phases): (Vec<Vec<Analysis>>, Vec<_>) = analysed
        .into_iter()
        .map(|d| (d.coordinates, d.phase))
        .unzip();
    let times: Vec<ExtremumTimes> = coordinates
        .iter()
        .map(|c| ExtremumTimes::of(&c[reference]))
        .collect();
    let inputs: Vec<DemoPhaseInput<'_>> = coordinates
        .iter()
        .zip(&times)
        .map(|(c, times)| phase_input(&c[reference], times))
        .collect();
    let set = estimator.finish_set(&inputs, phases)?;
    let demos_out = demos
        .iter()
        .zip(coordinates)
        .zip(set.demos)
        .map(|((d, coordinates), phase)| DemoAnalysis {
            source: d.source().to_owned(),
            t: d.t().to_vec(),
            coordinates,
            phase,
        })
        .collect();
    Ok(SetAnalysis {
        names,
        reference,
        demos: demos_out,
        mean_initial_phase: set.mean_initial_phase,
        map: set.map,
        valley_phase: set.valley_phase,
        method: set.method,
    })
}

/// The times of a reference analysis' peaks and valleys.
struct ExtremumTimes {
    peaks: Vec<f64>,
    valleys: Vec<f64>,
}

impl ExtremumTimes {
    fn of(a: &Analysis) -> Self {
        Self {
            peaks: a.peaks.iter().map(|e| e.t).collect(),
            valleys: a.valleys.iter().map(|e| e.t).collect(),
        }
    }
}

/// The phase estimator's view of a reference analysis `a`.
fn phase_input<'a>(a: &'a Analysis, times: &'a ExtremumTimes) -> DemoPhaseInput<'a> {
    DemoPhaseInput {
        signal: PhaseInput {
            t: &a.t,
            x: &a.position,
            v: &a.velocity,
            midline: &a.midline,
            period: &a.period,
            amplitude: &a.amplitude,
        },
        peak_times: &times.peaks,
        valley_times: &times.valleys,
        trusted: Some(trusted_range(a)),
    }
}

/// One demonstration analysed with one reference coordinate: every
/// coordinate, and the phase of the reference
/// ([`PhaseEstimator::demo_phase`]; its error is the set's to report).
struct WithReference {
    coordinates: Vec<Analysis>,
    phase: cyclic_phase::Result<UnalignedPhase>,
}

impl AsRef<[Analysis]> for WithReference {
    fn as_ref(&self) -> &[Analysis] {
        &self.coordinates
    }
}

/// Every coordinate of every demonstration analysed with the rough period
/// of coordinate `r` in that demonstration: `r` itself in full (no cycles is
/// an [`Error::Reference`]), the others as secondary coordinates (no cycles
/// is not an error); and the phase of `r`, estimated as soon as its
/// analysis is done, beside the secondary coordinates. The first error in
/// demonstration and coordinate order is reported, whatever the schedule.
fn with_reference(
    demos: &[Trajectory],
    analyzer: &Analyzer,
    estimator: &PhaseEstimator,
    r: usize,
    names: &[String],
) -> Result<Vec<WithReference>> {
    let per_demo: Vec<Result<WithReference>> = demos
        .par_iter()
        .enumerate()
        .map(|(m, d)| {
            let reference_error = |e: cyclic_signal::Error| Error::Reference {
                demo: m,
                source_name: d.source().to_owned(),
                reference: names[r].clone(),
                message: e.to_string(),
            };
            let rough = analyzer
                .rough_period(d.t(), column(d, r))
                .map_err(reference_error)?;
            let (reference, secondaries) = rayon::join(
                || -> Result<_> {
                    let a = analyzer
                        .analyze_with_period(d.t(), column(d, r), rough)
                        .map_err(reference_error)?;
                    let phase = estimator.demo_phase(&phase_input(&a, &ExtremumTimes::of(&a)));
                    Ok((a, phase))
                },
                || {
                    (0..d.n_coordinates())
                        .into_par_iter()
                        .filter(|&i| i != r)
                        .map(|i| analyzer.analyze_secondary(d.t(), column(d, i), rough))
                        .collect::<Vec<_>>()
                },
            );
            // In coordinate order: those before `r`, `r`, those after.
            let mut secondaries = secondaries.into_iter();
            let mut coordinates = Vec::with_capacity(d.n_coordinates());
            for a in secondaries.by_ref().take(r) {
                coordinates.push(a?);
            }
            let (a, phase) = reference?;
            coordinates.push(a);
            for a in secondaries {
                coordinates.push(a?);
            }
            Ok(WithReference { coordinates, phase })
        })
        .collect();
    per_demo.into_iter().collect()
}

/// The reference of `largest_amplitude` and every coordinate analysed with
/// its rough period (see [`analyze_set`] for how the analyses are shared).
fn choose_reference(
    demos: &[Trajectory],
    analyzer: &Analyzer,
    estimator: &PhaseEstimator,
    names: &[String],
) -> Result<(usize, Vec<WithReference>)> {
    let mut guess = provisional_reference(demos);
    for _ in 0..2 {
        let Ok(coordinates) = with_reference(demos, analyzer, estimator, guess, names) else {
            break;
        };
        let chosen = largest_amplitude(&coordinates, |a| Some(a));
        if chosen == guess {
            return Ok((guess, coordinates));
        }
        guess = chosen;
    }
    // Scored from every coordinate on its own. A coordinate without cycles
    // fails here and is simply not a candidate.
    let own: Vec<Vec<Result<Analysis>>> = demos
        .par_iter()
        .map(|d| {
            (0..d.n_coordinates())
                .map(|i| Ok(analyzer.analyze(d.t(), column(d, i))?))
                .collect()
        })
        .collect();
    let chosen = largest_amplitude(&own, |a| a.as_ref().ok());
    Ok((
        chosen,
        with_reference(demos, analyzer, estimator, chosen, names)?,
    ))
}

/// The coordinate whose positions vary most about their least-squares line
/// against time, summed over the demonstrations (an RMS, in the
/// coordinates' unit): a first guess at `largest_amplitude`'s choice
/// that needs no analysis.
fn provisional_reference(demos: &[Trajectory]) -> usize {
    let n = demos.first().map_or(0, Trajectory::n_coordinates);
    let n_demos = demos.len();
    // One task per coordinate and demonstration; each coordinate's RMS
    // values summed in demonstration order, whatever the schedule.
    let rms: Vec<f64> = (0..n * n_demos)
        .into_par_iter()
        .map(|k| {
            let (i, d) = (k / n_demos, &demos[k % n_demos]);
            let t = d.t();
            let x = column(d, i);
            let points = t.iter().copied().zip(x.iter().copied());
            let (a, s) = cyclic_signal::line_fit(points);
            let residual = t.iter().zip(x).map(|(&t, &x)| x - (a + s * t));
            let (sum, count) = residual.fold((0.0, 0usize), |(q, c), r| (q + r * r, c + 1));
            (sum / count.max(1) as f64).sqrt()
        })
        .collect();
    let spread: Vec<f64> = rms.chunks(n_demos.max(1)).map(|c| c.iter().sum()).collect();
    (0..n).fold(0, |best, i| if spread[i] > spread[best] { i } else { best })
}

/// Samples more than half a smoothing window from either end of the
/// recording, where the smoothed derivatives are trustworthy.
pub(crate) fn trusted_range(a: &Analysis) -> (usize, usize) {
    let n = a.t.len();
    let half = a.smoothing.window_samples.div_ceil(2);
    let lo = half.min(n / 2);
    (lo, n.saturating_sub(half).max(lo + 1).min(n))
}

fn column(d: &Trajectory, i: usize) -> &[f64] {
    // `i` ranges over the trajectory's own coordinates.
    d.column(i).unwrap_or(&[])
}

/// The coordinate with the largest detrended cyclic amplitude, summed over
/// demos, among the coordinates that do not translate (a line through the
/// peaks advancing less than a quarter amplitude per cycle): a translating
/// coordinate's phase plot is not a circle, so it is a poor phase
/// reference. When every coordinate translates, all are candidates.
/// `analysis(c)` is the analysis of a coordinate, or `None` where it failed
/// (not a candidate: it scores 0).
fn largest_amplitude<R: AsRef<[T]>, T>(
    analyses: &[R],
    analysis: impl Fn(&T) -> Option<&Analysis>,
) -> usize {
    let n = analyses.first().map_or(0, |c| c.as_ref().len());
    let score = |i: usize| -> f64 {
        analyses
            .iter()
            .map(|c| match analysis(&c.as_ref()[i]) {
                Some(a) if a.mean_amplitude().is_finite() => a.mean_amplitude(),
                _ => 0.0,
            })
            .sum()
    };
    let translates = |i: usize| -> bool {
        analyses.iter().any(|c| {
            analysis(&c.as_ref()[i]).is_some_and(|a| {
                a.peak_line()
                    .is_ok_and(|l| l.slope_per_cycle.abs() > 0.25 * a.mean_amplitude())
            })
        })
    };
    let candidates: Vec<usize> = (0..n).filter(|&i| !translates(i)).collect();
    let candidates = if candidates.is_empty() {
        (0..n).collect()
    } else {
        candidates
    };
    candidates.iter().copied().fold(
        candidates[0],
        |best, i| if score(i) > score(best) { i } else { best },
    )
}

/// Values at least this many are first narrowed to a band of keys by a
/// sample; fewer are selected whole.
const BAND_MIN: usize = 1024;

/// About this many evenly spread values sampled to place the band.
const BAND_SAMPLE: usize = 128;

/// Sample ranks the band reaches beyond the wanted ranks' expected places in
/// the sample (its share of the values is about twice this over the
/// sample's size; a band that misses the wanted ranks costs a selection of
/// every value, with the same result).
const BAND_MARGIN: usize = 9;

/// Values gathered per pass over a small buffer (a power of two, so that a
/// mask keeps an index inside it).
const BAND_CHUNK: usize = 256;
const _: () = assert!(BAND_CHUNK.is_power_of_two());

/// The [`total_order_key`]s of the values at ranks `first` and `last` of a
/// total-order sort of `values` (`first == last` or `first + 1 == last`,
/// `last < values.len()`): an order statistic is one of the values, so
/// however it is found, it has the same bits.
fn ranked_keys(values: &[f64], first: usize, last: usize) -> (u64, u64) {
    if let Some(keys) = banded_keys(values, first, last) {
        return keys;
    }
    let mut keys: Vec<u64> = values.iter().map(|&x| total_order_key(x)).collect();
    let (lower, at, _) = keys.select_nth_unstable(last);
    let at = *at;
    let below = if first < last {
        lower.iter().copied().max().unwrap_or(at)
    } else {
        at
    };
    (below, at)
}

/// [`ranked_keys`] from a band: an evenly spread sample's order statistics
/// bracket the keys whose ranks in the sample are near the wanted ranks'
/// expected places, one pass counts the keys below the bracket and gathers
/// those in it, and only those are selected. `None` for fewer than
/// [`BAND_MIN`] values or when the wanted ranks fall outside the band.
fn banded_keys(values: &[f64], first: usize, last: usize) -> Option<(u64, u64)> {
    let n = values.len();
    if n < BAND_MIN {
        return None;
    }
    let stride = n / BAND_SAMPLE;
    let mut sample: Vec<u64> = values
        .iter()
        .skip(stride / 2)
        .step_by(stride)
        .map(|&x| total_order_key(x))
        .collect();
    let size = sample.len();
    let from = (first * size / n).saturating_sub(BAND_MARGIN);
    let to = (last * size / n + BAND_MARGIN).min(size - 1);
    let (_, &mut lo, upper) = sample.select_nth_unstable(from);
    let hi = if to > from {
        *upper.select_nth_unstable(to - from - 1).1
    } else {
        lo
    };
    let width = hi - lo;
    let (below, mut band) = if lo >= SIGN {
        // A bracket of non-negative values (sign bit clear; their keys are
        // their bits with it set): every negative value, whose bits read as
        // a negative integer, lies below it and outside it, and the others
        // order as their bits; no key is formed to place a value.
        let lo_bits = lo ^ SIGN;
        gather(values, width, |x| {
            let bits = x.to_bits();
            (
                (bits as i64) < lo_bits as i64,
                bits.wrapping_sub(lo_bits),
                bits | SIGN,
            )
        })
    } else {
        gather(values, width, |x| {
            let key = total_order_key(x);
            (key < lo, key.wrapping_sub(lo), key)
        })
    };
    let len = band.len();
    if below > first || below + len <= last {
        return None;
    }
    let (lower, &mut at, _) = band.select_nth_unstable(last - below);
    // `below <= first`: rank `first` is in the band too.
    let below_key = if first < last {
        lower.iter().copied().max().unwrap_or(at)
    } else {
        at
    };
    Some((below_key, at))
}

/// The sign bit of an `f64`, set in the [`total_order_key`] of every
/// non-negative value.
const SIGN: u64 = 1 << 63;

/// The number of `values` below a bracket and the keys of those in it, in
/// their order; `place(x)` gives whether `x` lies below the bracket, its
/// key's offset from the bracket's lowest (above `width` outside it) and
/// its key. A chunk at a time, every key is written to the next free entry
/// of a small buffer, which advances only past a key in the bracket (no
/// branch on the data); the chunk's keys in the bracket then join the
/// band.
#[inline(always)]
fn gather(
    values: &[f64],
    width: u64,
    place: impl Fn(f64) -> (bool, u64, u64),
) -> (usize, Vec<u64>) {
    let mut band: Vec<u64> = Vec::with_capacity(values.len() / 4);
    let mut chunk_keys = [0u64; BAND_CHUNK];
    let mut below = 0usize;
    for chunk in values.chunks(BAND_CHUNK) {
        let mut len = 0usize;
        for &x in chunk {
            let (under, offset, key) = place(x);
            below += usize::from(under);
            // `len` stays below the chunk's length; the mask only shows it.
            chunk_keys[len & (BAND_CHUNK - 1)] = key;
            len += usize::from(offset <= width);
        }
        band.extend_from_slice(&chunk_keys[..len]);
    }
    (below, band)
}

/// The median of `values`, the mean of the two middle values for an even
/// length (the values a total-order sort puts there), `NaN` for none; by
/// selection in linear time on integer keys of that order
/// ([`ranked_keys`]).
pub(crate) fn median(values: &[f64]) -> f64 {
    let n = values.len();
    if n == 0 {
        return f64::NAN;
    }
    let last = n / 2;
    if n % 2 == 1 {
        from_total_order_key(ranked_keys(values, last, last).1)
    } else {
        let (below, mid) = ranked_keys(values, last - 1, last);
        0.5 * (from_total_order_key(below) + from_total_order_key(mid))
    }
}

/// The upper median of `values` (the value a total-order sort puts at
/// `len / 2`), `None` for none; as [`median`].
pub(crate) fn upper_median(values: &[f64]) -> Option<f64> {
    let mid = values.len() / 2;
    (!values.is_empty()).then(|| from_total_order_key(ranked_keys(values, mid, mid).1))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The keys order as `total_cmp` and give the values back; the medians
    /// are the middle values of a sorted copy.
    #[test]
    fn medians_are_the_total_order_middle_values() {
        let special = [
            -f64::NAN,
            f64::NEG_INFINITY,
            -1.5,
            -f64::MIN_POSITIVE,
            -0.0,
            0.0,
            5e-324,
            2.25,
            f64::MAX,
            f64::INFINITY,
            f64::NAN,
        ];
        for (a, b) in special.iter().zip(&special[1..]) {
            assert!(total_order_key(*a) < total_order_key(*b), "{a} {b}");
        }
        for &x in &special {
            assert_eq!(
                from_total_order_key(total_order_key(x)).to_bits(),
                x.to_bits()
            );
        }
        let mut state = 12345u64;
        for n in [1usize, 2, 3, 10, 11, 200, 201] {
            let values: Vec<f64> = (0..n)
                .map(|_| {
                    state = state
                        .wrapping_mul(6364136223846793005)
                        .wrapping_add(1442695040888963407);
                    // Repeated values and both signs.
                    ((state >> 40) % 17) as f64 - 8.0 + ((state >> 20) % 3) as f64 * 0.25
                })
                .collect();
            let mut sorted = values.clone();
            sorted.sort_by(f64::total_cmp);
            let expected = if n % 2 == 1 {
                sorted[n / 2]
            } else {
                0.5 * (sorted[n / 2 - 1] + sorted[n / 2])
            };
            assert_eq!(median(&values).to_bits(), expected.to_bits(), "n = {n}");
            assert_eq!(
                upper_median(&values).map(f64::to_bits),
                Some(sorted[n / 2].to_bits())
            );
        }
        assert!(median(&[]).is_nan());
        assert_eq!(upper_median(&[]), None);
    }

    /// The middle values of a total-order sort of `values`, as bits: the
    /// median, the upper median.
    fn sorted_medians(values: &[f64]) -> (u64, u64) {
        let mut sorted = values.to_vec();
        sorted.sort_by(f64::total_cmp);
        let n = sorted.len();
        let median = if n % 2 == 1 {
            sorted[n / 2]
        } else {
            0.5 * (sorted[n / 2 - 1] + sorted[n / 2])
        };
        (median.to_bits(), sorted[n / 2].to_bits())
    }

    /// The band's medians are a sort's, whether the band holds the middle
    /// ranks (a smooth signal always; noise, ties, signed zeros and NaN
    /// mostly) or misses them (a sample that sees only the largest values),
    /// either side of the banded length.
    #[test]
    fn banded_medians_are_the_sorted_ones() {
        let mut state = 987654321u64;
        let mut next = move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let (mut banded, mut random) = (0, 0);
        for n in [
            BAND_MIN - 1,
            BAND_MIN,
            BAND_MIN + 1,
            1500,
            2399,
            2400,
            4097,
            16_500,
        ] {
            let stride = n / BAND_SAMPLE.max(1);
            let sets: Vec<(Vec<f64>, Option<bool>)> = vec![
                // A slow sine with a drift: the sample brackets the middle.
                (
                    (0..n)
                        .map(|i| (i as f64 * 0.0123).sin() + 1e-4 * i as f64)
                        .collect(),
                    Some(true),
                ),
                // Noise with few levels: ties at the bracket's ends.
                (
                    (0..n).map(|_| (next() * 7.0).floor() * 0.5 - 1.5).collect(),
                    None,
                ),
                ((0..n).map(|_| next() - 0.5).collect(), None),
                // Signed zeros and NaN among the values.
                (
                    (0..n)
                        .map(|_| match (next() * 5.0) as usize {
                            0 => 0.0,
                            1 => -0.0,
                            2 => f64::NAN,
                            3 => -f64::NAN,
                            _ => next(),
                        })
                        .collect(),
                    None,
                ),
                // A bracket of positive values (placed by their bits), with
                // and without negative values, signed zeros and NaN below
                // and above it.
                (
                    (0..n).map(|i| 2.0 + (i as f64 * 0.0123).sin()).collect(),
                    Some(true),
                ),
                (
                    (0..n)
                        .map(|_| match (next() * 10.0) as usize {
                            0 => -next(),
                            1 => -0.0,
                            2 => -f64::NAN,
                            3 => 0.0,
                            4 => f64::NAN,
                            _ => next(),
                        })
                        .collect(),
                    None,
                ),
                // Every sampled value the largest: the band misses the middle.
                (
                    (0..n)
                        .map(|i| {
                            if stride > 0
                                && i >= stride / 2
                                && (i - stride / 2).is_multiple_of(stride)
                            {
                                1e9 + i as f64
                            } else {
                                next()
                            }
                        })
                        .collect(),
                    Some(false),
                ),
            ];
            for (values, in_band) in sets {
                let (median_bits, upper_bits) = sorted_medians(&values);
                assert_eq!(median(&values).to_bits(), median_bits, "n = {n}");
                assert_eq!(upper_median(&values).map(f64::to_bits), Some(upper_bits));
                let mid = n / 2;
                let band = banded_keys(&values, mid - 1, mid);
                if n >= BAND_MIN {
                    if let Some(in_band) = in_band {
                        assert_eq!(band.is_some(), in_band, "n = {n}");
                    } else {
                        // Random values: the band usually holds the middle.
                        random += 1;
                        banded += usize::from(band.is_some());
                    }
                } else {
                    assert!(band.is_none());
                }
            }
        }
        assert_eq!(random, 28);
        assert!(banded >= 18, "{banded} of {random}");
    }
}
