//! From raw demonstrations to what learning needs: every coordinate analysed
//! with the reference coordinate's window, and one phase per demonstration.

use std::sync::OnceLock;

use rayon::prelude::*;

use cyclic_phase::{
    DemoPhase, DemoPhaseInput, PhaseConfig, PhaseEstimator, PhaseInput, PhaseMap, PhaseMethod,
    UnalignedPhase,
};
use cyclic_signal::{
    Analysis, AnalysisConfig, Analyzer, Extremum, Trajectory, check_same_coordinates,
    from_total_order_key, ranked_keys,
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
        self.moving_peaks_iter(m).copied().collect()
    }

    /// [`SetAnalysis::moving_peaks`] in order, without collecting them.
    pub(crate) fn moving_peaks_iter(&self, m: usize) -> impl Iterator<Item = &Extremum> {
        let onset = self.demos[m].phase.diagnostics.onset;
        self.reference_of(m)
            .peaks
            .iter()
            .filter(move |e| e.index > onset)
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
    /// Each coordinate's [`Analysis::mean_amplitude`].
    mean_amplitudes: Vec<f64>,
}

impl AsRef<[Analysis]> for WithReference {
    fn as_ref(&self) -> &[Analysis] {
        &self.coordinates
    }
}

/// Every coordinate of every demonstration analysed with the rough period
/// of coordinate `r` in that demonstration: `r` itself in full (no cycles is
/// an [`Error::Reference`]), the others as secondary coordinates (no cycles
/// is not an error); and the phase of `r`, estimated in the same job as its
/// analysis. One queue of jobs ([`crate::schedule::queue`]): first each
/// reference's rough period, analysis and phase (the longest jobs), then
/// the other coordinates, each reading its demonstration's rough period
/// (or finding it again, with the same bits, if that reference's job still
/// runs on another worker: no job waits for another).
/// One fork, and the workers end within about one analysis of each other,
/// where a parallel loop over the demonstrations with each one's
/// coordinates in parallel inside left a thread asleep waiting for
/// another's part. The first error in demonstration and coordinate order
/// is reported, whatever the schedule.
fn with_reference(
    demos: &[Trajectory],
    analyzer: &Analyzer,
    estimator: &PhaseEstimator,
    r: usize,
    names: &[String],
) -> Result<Vec<WithReference>> {
    let n_demos = demos.len();
    // Every demonstration has the same coordinates (`check_same_coordinates`).
    let n = demos.first().map_or(0, Trajectory::n_coordinates);
    let others = n.saturating_sub(1);
    let reference_error = |m: usize, message: String| Error::Reference {
        demo: m,
        source_name: demos[m].source().to_owned(),
        reference: names[r].clone(),
        message,
    };
    // Each demonstration's rough period, set by its reference's job (`None`
    // where it failed) and read by the other coordinates' jobs, which come
    // after every reference's in the queue.
    let periods: Vec<OnceLock<Option<f64>>> = (0..n_demos).map(|_| OnceLock::new()).collect();
    // Jobs `0..n_demos` are the references (each with its rough period
    // and phase); then each demonstration's other coordinates in order.
    let done = crate::schedule::queue(n_demos * (1 + others), |k| {
        // Each analysis with its mean amplitude: the reference choice reads
        // them all at once.
        let with_mean = |a: Analysis| {
            let mean = a.mean_amplitude();
            (a, mean)
        };
        if k >= n_demos {
            let (m, o) = ((k - n_demos) / others, (k - n_demos) % others);
            let (d, i) = (&demos[m], if o < r { o } else { o + 1 });
            // Set by now unless the reference's job still runs on another
            // worker: then found here too, with the same bits (no job waits
            // for another).
            let rough = periods[m]
                .get()
                .copied()
                .unwrap_or_else(|| analyzer.rough_period(d.t(), column(d, r)).ok());
            let Some(rough) = rough else {
                return Analysed::NoPeriod;
            };
            return Analysed::Secondary(
                analyzer
                    .analyze_secondary(d.t(), column(d, i), rough)
                    .map(with_mean),
            );
        }
        let (m, d) = (k, &demos[k]);
        let rough = analyzer.rough_period(d.t(), column(d, r));
        // Only this job sets it.
        let _ = periods[m].set(rough.as_ref().ok().copied());
        Analysed::Reference(
            rough
                .and_then(|rough| analyzer.analyze_with_period(d.t(), column(d, r), rough))
                .map(|a| {
                    let phase = estimator.demo_phase(&phase_input(&a, &ExtremumTimes::of(&a)));
                    (with_mean(a), phase)
                })
                .map_err(|e| reference_error(m, e.to_string())),
        )
    });
    let mut done = done.into_iter();
    let references: Vec<Analysed> = done.by_ref().take(n_demos).collect();
    references
        .into_iter()
        .enumerate()
        .map(|(m, reference)| {
            let mut secondaries: Vec<Analysed> = done.by_ref().take(others).collect();
            // In coordinate order: those before `r`, `r`, those after (with
            // no rough period there is no other analysis, and the
            // reference's error is the demonstration's).
            let after = secondaries.split_off(r.min(secondaries.len()));
            let mut coordinates = Vec::with_capacity(n);
            let mut mean_amplitudes = Vec::with_capacity(n);
            let mut phase = None;
            for job in secondaries.into_iter().chain([reference]).chain(after) {
                let (a, mean) = match job {
                    Analysed::Secondary(a) => a?,
                    Analysed::Reference(a) => {
                        let (a, p) = a?;
                        phase = Some(p);
                        a
                    }
                    // Only where the rough period failed: the reference's
                    // error.
                    Analysed::NoPeriod => continue,
                };
                coordinates.push(a);
                mean_amplitudes.push(mean);
            }
            let phase = phase.ok_or_else(|| reference_error(m, "no such coordinate".to_owned()))?;
            Ok(WithReference {
                coordinates,
                phase,
                mean_amplitudes,
            })
        })
        .collect()
}

/// One job of [`with_reference`]'s analysis queue: an analysis with its
/// [`Analysis::mean_amplitude`].
enum Analysed {
    /// The reference coordinate's, with its phase.
    Reference(Result<((Analysis, f64), cyclic_phase::Result<UnalignedPhase>)>),
    /// Another coordinate's.
    Secondary(cyclic_signal::Result<(Analysis, f64)>),
    /// None: the demonstration's rough period failed.
    NoPeriod,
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
        let means: Vec<Vec<Option<f64>>> = coordinates
            .iter()
            .map(|w| w.mean_amplitudes.iter().copied().map(Some).collect())
            .collect();
        let chosen = largest_amplitude(&coordinates, |a| Some(a), &means);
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
    let chosen = largest_amplitude(
        &own,
        |a| a.as_ref().ok(),
        &mean_amplitudes(&own, |a| a.as_ref().ok()),
    );
    Ok((
        chosen,
        with_reference(demos, analyzer, estimator, chosen, names)?,
    ))
}

/// The coordinate whose positions vary most about their least-squares line
/// against time, summed over the demonstrations (an RMS, in the
/// coordinates' unit): a first guess at `largest_amplitude`'s choice
/// that needs no analysis. Each RMS is two vector passes over one
/// coordinate ([`rms_about_line`]), all of them on this thread: about
/// 26 us for the painting set, where scalar passes forked over the
/// coordinates took about 87 us of work.
fn provisional_reference(demos: &[Trajectory]) -> usize {
    let n = demos.first().map_or(0, Trajectory::n_coordinates);
    let spread: Vec<f64> = (0..n)
        .map(|i| {
            demos
                .iter()
                .map(|d| rms_about_line(d.t(), column(d, i)))
                .sum()
        })
        .collect();
    (0..n).fold(0, |best, i| if spread[i] > spread[best] { i } else { best })
}

/// Root mean square of `x` about its least-squares line against `t`
/// (equally long): with the means $\bar t$, $\bar x$ and the centred sums
/// $S_{tt} = \sum (t - \bar t)^2$, $S_{tx} = \sum (t - \bar t)(x - \bar x)$,
/// $S_{xx} = \sum (x - \bar x)^2$, the residual sum of squares is
/// $S_{xx} - S_{tx}^2 / S_{tt}$ ($S_{xx}$ when every `t` is equal). Two
/// passes (means, centred sums), each sum in [`LANES`] independent lanes
/// (lane `q` takes the samples `j = q mod LANES` in order; about a third of
/// the time of the residuals summed one by one). The subtraction costs
/// precision where the line explains nearly all of `x`: the RMS is then
/// within about $\sqrt{\epsilon\, S_{xx} / n}$ of the residuals' (near
/// zero, where a coordinate is not the largest anyway); and the guess only
/// decides which reference is analysed first, never the one chosen.
fn rms_about_line(t: &[f64], x: &[f64]) -> f64 {
    cyclic_simd::vectorized(
        #[inline(always)]
        || {
            let n = t.len().min(x.len());
            let (t, x) = (&t[..n], &x[..n]);
            let count = n.max(1) as f64;
            let (tc, t_rest) = t.as_chunks::<LANES>();
            let (xc, x_rest) = x.as_chunks::<LANES>();
            let (mut lt, mut lx) = ([0.0; LANES], [0.0; LANES]);
            for (tq, xq) in tc.iter().zip(xc) {
                for q in 0..LANES {
                    lt[q] += tq[q];
                    lx[q] += xq[q];
                }
            }
            let (mut st, mut sx) = (pairwise(lt), pairwise(lx));
            for (&tj, &xj) in t_rest.iter().zip(x_rest) {
                (st, sx) = (st + tj, sx + xj);
            }
            let (mt, mx) = (st / count, sx / count);
            let (mut ltt, mut ltx, mut lxx) = ([0.0; LANES], [0.0; LANES], [0.0; LANES]);
            for (tq, xq) in tc.iter().zip(xc) {
                for q in 0..LANES {
                    let (dt, dx) = (tq[q] - mt, xq[q] - mx);
                    ltt[q] += dt * dt;
                    ltx[q] += dt * dx;
                    lxx[q] += dx * dx;
                }
            }
            let (mut stt, mut stx, mut sxx) = (pairwise(ltt), pairwise(ltx), pairwise(lxx));
            for (&tj, &xj) in t_rest.iter().zip(x_rest) {
                let (dt, dx) = (tj - mt, xj - mx);
                (stt, stx, sxx) = (stt + dt * dt, stx + dt * dx, sxx + dx * dx);
            }
            let explained = if stt > 0.0 { stx * stx / stt } else { 0.0 };
            ((sxx - explained).max(0.0) / count).sqrt()
        },
    )
}

/// Independent lanes of each sum of [`rms_about_line`], so the additions
/// of one sum do not wait for each other.
const LANES: usize = 16;

/// The total of `l` by neighbouring pairs, then pairs of those, and so on
/// (`LANES` a power of two).
#[inline(always)]
fn pairwise(mut l: [f64; LANES]) -> f64 {
    let mut len = LANES;
    while len > 1 {
        len /= 2;
        // Entry `i` reads `2 i` and `2 i + 1`, not yet overwritten.
        for i in 0..len {
            l[i] = l[2 * i] + l[2 * i + 1];
        }
    }
    l[0]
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
/// `means[m][i]` is the [`Analysis::mean_amplitude`] of coordinate `i` in
/// demonstration `m` (`None` where it failed; [`mean_amplitudes`]).
fn largest_amplitude<R: AsRef<[T]>, T>(
    analyses: &[R],
    analysis: impl Fn(&T) -> Option<&Analysis>,
    means: &[Vec<Option<f64>>],
) -> usize {
    let n = analyses.first().map_or(0, |c| c.as_ref().len());
    let scores: Vec<f64> = (0..n)
        .map(|i| {
            means
                .iter()
                .map(|c| match c[i] {
                    Some(mean) if mean.is_finite() => mean,
                    _ => 0.0,
                })
                .sum()
        })
        .collect();
    let score = |i: usize| scores[i];
    let translates = |i: usize| -> bool {
        analyses.iter().zip(means).any(|(c, means)| {
            analysis(&c.as_ref()[i])
                .zip(means[i])
                .is_some_and(|(a, mean)| {
                    a.peak_line()
                        .is_ok_and(|l| l.slope_per_cycle.abs() > 0.25 * mean)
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

/// Each analysis's [`Analysis::mean_amplitude`] for [`largest_amplitude`],
/// formed once (`None` where it failed).
fn mean_amplitudes<R: AsRef<[T]>, T>(
    analyses: &[R],
    analysis: impl Fn(&T) -> Option<&Analysis>,
) -> Vec<Vec<Option<f64>>> {
    analyses
        .iter()
        .map(|c| {
            c.as_ref()
                .iter()
                .map(|a| analysis(a).map(Analysis::mean_amplitude))
                .collect()
        })
        .collect()
}

/// The median of `values`, the mean of the two middle values for an even
/// length (the values a total-order sort puts there), `NaN` for none; by
/// selection in linear time on integer keys of that order
/// ([`ranked_keys`]).
pub(crate) fn median(values: &[f64]) -> f64 {
    let odd = values.len() % 2 == 1;
    let Some((below, mid)) = ranked_keys(values, values.len() / 2, !odd) else {
        return f64::NAN;
    };
    if odd {
        from_total_order_key(mid)
    } else {
        0.5 * (from_total_order_key(below) + from_total_order_key(mid))
    }
}

/// The upper median of `values` (the value a total-order sort puts at
/// `len / 2`), `None` for none; as [`median`].
pub(crate) fn upper_median(values: &[f64]) -> Option<f64> {
    ranked_keys(values, values.len() / 2, false).map(|keys| from_total_order_key(keys.1))
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use cyclic_signal::total_order_key;

    /// The demonstrations of fixture set `set` (`demo_01.csv`,
    /// `demo_02.csv`, ... while they exist).
    pub(crate) fn fixture_demos(set: &str) -> Vec<Trajectory> {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../fixtures")
            .join(set);
        (1..)
            .map(|k| dir.join(format!("demo_{k:02}.csv")))
            .take_while(|p| p.exists())
            .map(|p| Trajectory::from_csv_path(p, &cyclic_signal::CsvOptions::default()).unwrap())
            .collect()
    }

    /// The RMS about the line of [`cyclic_signal::line_fit`], its residuals
    /// summed one by one (as the provisional reference was first found).
    fn rms_by_residuals(t: &[f64], x: &[f64]) -> f64 {
        let (a, s) = cyclic_signal::line_fit(t.iter().copied().zip(x.iter().copied()));
        let sum: f64 = t
            .iter()
            .zip(x)
            .map(|(&t, &x)| (x - (a + s * t)).powi(2))
            .sum();
        (sum / t.len() as f64).sqrt()
    }

    /// The documented bound `sqrt(eps S_xx / n)` (times ten) of
    /// [`rms_about_line`] for a nearly straight `x`.
    fn near_zero(x: &[f64]) -> f64 {
        let mean = x.iter().sum::<f64>() / x.len() as f64;
        let sxx: f64 = x.iter().map(|v| (v - mean).powi(2)).sum();
        10.0 * (f64::EPSILON * sxx / x.len() as f64).sqrt()
    }

    /// The lane sums' RMS is the residuals' to rounding, for every length
    /// around the lanes' multiples, a line with a wave on it, a pure line
    /// and a constant (both RMS zero), and offsets far from zero; on every
    /// coordinate of the fixture sets; and it picks the same provisional
    /// reference as the residuals on them.
    #[test]
    fn rms_about_line_is_the_residuals_rms() {
        for n in (1..=40).chain([255, 256, 257, 1000]) {
            let t: Vec<f64> = (0..n).map(|i| 12.5 + 0.01 * i as f64).collect();
            let wave: Vec<f64> = t
                .iter()
                .map(|&s| 3e3 + 0.4 * s + 0.05 * (7.0 * s).sin() + 0.01 * (31.0 * s).cos())
                .collect();
            let (got, want) = (rms_about_line(&t, &wave), rms_by_residuals(&t, &wave));
            assert!(
                (got - want).abs() <= 1e-9 * want + near_zero(&wave),
                "{n}: {got} vs {want}"
            );
            let line: Vec<f64> = t.iter().map(|&s| 2.0 - 0.5 * s).collect();
            assert!(rms_about_line(&t, &line) <= near_zero(&line), "{n}");
            assert!(rms_about_line(&t, &vec![4.0; n]).abs() <= 0.0, "{n}");
        }
        for set in [
            "painting",
            "synthetic/translation",
            "synthetic/harmonics",
            "synthetic/baseline_step",
        ] {
            let demos = fixture_demos(set);
            assert!(!demos.is_empty(), "{set}");
            let by_residuals = (0..demos[0].n_coordinates())
                .map(|i| -> f64 {
                    demos
                        .iter()
                        .map(|d| {
                            let (t, x) = (d.t(), column(d, i));
                            let (got, want) = (rms_about_line(t, x), rms_by_residuals(t, x));
                            assert!(
                                (got - want).abs() <= 1e-9 * want + near_zero(x),
                                "{set} {i}: {got} vs {want}"
                            );
                            want
                        })
                        .sum()
                })
                .collect::<Vec<f64>>();
            let chosen = (0..by_residuals.len()).fold(0, |best, i| {
                if by_residuals[i] > by_residuals[best] {
                    i
                } else {
                    best
                }
            });
            assert_eq!(provisional_reference(&demos), chosen, "{set}");
        }
    }

    /// [`largest_amplitude`] as first written: every mean amplitude formed
    /// where it is read.
    fn largest_amplitude_reference(analyses: &[Vec<Option<Analysis>>]) -> usize {
        let n = analyses.first().map_or(0, Vec::len);
        let score = |i: usize| -> f64 {
            analyses
                .iter()
                .map(|c| match &c[i] {
                    Some(a) if a.mean_amplitude().is_finite() => a.mean_amplitude(),
                    _ => 0.0,
                })
                .sum()
        };
        let translates = |i: usize| -> bool {
            analyses.iter().any(|c| {
                c[i].as_ref().is_some_and(|a| {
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
        candidates.iter().copied().fold(candidates[0], |best, i| {
            if score(i) > score(best) { i } else { best }
        })
    }

    /// The mean amplitudes formed once choose the coordinate the reference
    /// computation chooses, on fixture sets with translating, failing
    /// (`None`) and reordered coordinates.
    #[test]
    fn largest_amplitude_chooses_as_the_reference_computation() {
        let analyzer = Analyzer::new(AnalysisConfig::default()).unwrap();
        let mut chosen = Vec::new();
        for set in ["painting", "synthetic/drifting", "synthetic/translation"] {
            let demos = fixture_demos(set);
            let own: Vec<Vec<Option<Analysis>>> = demos
                .iter()
                .map(|d| {
                    (0..d.n_coordinates())
                        .map(|i| analyzer.analyze(d.t(), column(d, i)).ok())
                        .collect()
                })
                .collect();
            let n = own[0].len();
            // As analysed, reversed, and with each coordinate's first
            // demonstration failed.
            let mut variants = vec![own.clone()];
            variants.push(
                own.iter()
                    .map(|c| c.iter().rev().cloned().collect())
                    .collect(),
            );
            for i in 0..n {
                let mut v = own.clone();
                v[0][i] = None;
                variants.push(v);
            }
            for v in &variants {
                let expected = largest_amplitude_reference(v);
                let means = mean_amplitudes(v, |a| a.as_ref());
                assert_eq!(
                    largest_amplitude(v, |a| a.as_ref(), &means),
                    expected,
                    "{set}"
                );
                chosen.push(expected);
            }
        }
        // Not always the first coordinate.
        assert!(chosen.iter().any(|&i| i != 0));
    }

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
}
