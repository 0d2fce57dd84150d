//! From raw demonstrations to what learning needs: every coordinate analysed
//! with the reference coordinate's window, and one phase per demonstration.

use rayon::prelude::*;

use cyclic_phase::{
    DemoPhase, DemoPhaseInput, PhaseConfig, PhaseEstimator, PhaseInput, PhaseMap, PhaseMethod,
};
use cyclic_signal::{
    Analysis, AnalysisConfig, Analyzer, Extremum, Trajectory, check_same_coordinates,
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
/// Every coordinate is first analysed on its own; the reference is the one
/// named, or the one with the largest detrended cyclic amplitude summed over
/// the demonstrations. The other coordinates are then re-smoothed with the
/// reference's rough period, so all coordinates of a demonstration share one
/// smoothing window, and the phase is estimated on the reference.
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

    // First pass: every coordinate on its own, to find the reference. A
    // coordinate without cycles fails here and is simply not a candidate.
    let first_pass: Vec<Vec<Result<Analysis>>> = demos
        .par_iter()
        .map(|d| {
            (0..d.n_coordinates())
                .map(|i| Ok(analyzer.analyze(d.t(), column(d, i))?))
                .collect()
        })
        .collect();
    let reference = match reference {
        Some(name) => {
            names
                .iter()
                .position(|n| n == name)
                .ok_or_else(|| Error::UnknownReference {
                    name: name.to_owned(),
                    available: names.join(","),
                })?
        }
        None => largest_amplitude(&first_pass),
    };
    // Second pass: the other coordinates with the reference's rough period.
    let coordinates: Vec<Vec<Analysis>> = demos
        .par_iter()
        .zip(first_pass)
        .enumerate()
        .map(|(m, (d, first))| {
            let rough = match &first[reference] {
                Ok(a) => a.rough_period,
                Err(e) => {
                    return Err(Error::Reference {
                        demo: m,
                        source_name: d.source().to_owned(),
                        reference: names[reference].clone(),
                        message: e.to_string(),
                    });
                }
            };
            first
                .into_iter()
                .enumerate()
                .map(|(i, a)| match a {
                    Ok(a) if i == reference || a.rough_period.to_bits() == rough.to_bits() => Ok(a),
                    _ => Ok(analyzer.analyze_secondary(d.t(), column(d, i), rough)?),
                })
                .collect::<Result<Vec<_>>>()
        })
        .collect::<Result<_>>()?;

    let peak_times: Vec<Vec<f64>> = coordinates
        .iter()
        .map(|c| c[reference].peaks.iter().map(|e| e.t).collect())
        .collect();
    let valley_times: Vec<Vec<f64>> = coordinates
        .iter()
        .map(|c| c[reference].valleys.iter().map(|e| e.t).collect())
        .collect();
    let inputs: Vec<DemoPhaseInput<'_>> = coordinates
        .iter()
        .enumerate()
        .map(|(m, c)| {
            let a = &c[reference];
            DemoPhaseInput {
                signal: PhaseInput {
                    t: &a.t,
                    x: &a.position,
                    v: &a.velocity,
                    midline: &a.midline,
                    period: &a.period,
                    amplitude: &a.amplitude,
                },
                peak_times: &peak_times[m],
                valley_times: &valley_times[m],
                trusted: Some(trusted_range(a)),
            }
        })
        .collect();
    let set = estimator.estimate_set(&inputs)?;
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
fn largest_amplitude(analyses: &[Vec<Result<Analysis>>]) -> usize {
    let n = analyses.first().map_or(0, Vec::len);
    let score = |i: usize| -> f64 {
        analyses
            .iter()
            .map(|c| match &c[i] {
                Ok(a) if a.mean_amplitude().is_finite() => a.mean_amplitude(),
                _ => 0.0,
            })
            .sum()
    };
    let translates = |i: usize| -> bool {
        analyses.iter().any(|c| match &c[i] {
            Ok(a) => a
                .peak_line()
                .is_ok_and(|l| l.slope_per_cycle.abs() > 0.25 * a.mean_amplitude()),
            Err(_) => false,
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
